#include "boundaries/boundary_akinci2012.h"

#include <algorithm>
#include <cmath>

namespace rivulet {

namespace {

constexpr double kPi = 3.14159265358979323846;

template <int D>
Vec<D> to_vec(const Vec3d& v) {
    Vec<D> r;
    for (int a = 0; a < D; ++a) r[a] = static_cast<float>(v[a]);
    return r;
}

// Coordinates along one axis: `layers` outside below, the interior evenly spaced, `layers` outside above.
// Returns the coordinates and, for each, whether it lies outside [lo, hi].
void axis_coordinates(float lo, float hi, float spacing, int layers, std::vector<float>& coord,
                      std::vector<char>& outside) {
    const int n = std::max(1, static_cast<int>(std::lround((hi - lo) / spacing)));
    const float s = (hi - lo) / static_cast<float>(n);
    coord.clear();
    outside.clear();
    for (int k = layers - 1; k >= 0; --k) {
        coord.push_back(lo - (static_cast<float>(k) + 0.5f) * spacing);
        outside.push_back(1);
    }
    for (int i = 0; i < n; ++i) {
        coord.push_back(lo + (static_cast<float>(i) + 0.5f) * s);
        outside.push_back(0);
    }
    for (int k = 0; k < layers; ++k) {
        coord.push_back(hi + (static_cast<float>(k) + 0.5f) * spacing);
        outside.push_back(1);
    }
}

}  // namespace

template <int D>
std::vector<Vec<D>> sample_box_walls(const Vec<D>& lower, const Vec<D>& upper, float spacing, int layers) {
    std::vector<float> coord[D];
    std::vector<char> outside[D];
    for (int a = 0; a < D; ++a) axis_coordinates(lower[a], upper[a], spacing, layers, coord[a], outside[a]);
    std::vector<Vec<D>> out;
    if constexpr (D == 2) {
        for (size_t j = 0; j < coord[1].size(); ++j)
            for (size_t i = 0; i < coord[0].size(); ++i)
                if (outside[0][i] || outside[1][j]) out.push_back(Vec<2>{{coord[0][i], coord[1][j]}});
    } else {
        for (size_t k = 0; k < coord[2].size(); ++k)
            for (size_t j = 0; j < coord[1].size(); ++j)
                for (size_t i = 0; i < coord[0].size(); ++i)
                    if (outside[0][i] || outside[1][j] || outside[2][k])
                        out.push_back(Vec<3>{{coord[0][i], coord[1][j], coord[2][k]}});
    }
    return out;
}

template <int D>
ObstacleShape<D>::ObstacleShape(const ObstacleDef& obstacle) : def_(&obstacle) {
    if (obstacle.shape == "mesh" || obstacle.shape == "polygon") surface_ = make_surface_obstacle<D>(obstacle);
}

template <int D>
float ObstacleShape<D>::signed_distance(const Vec<D>& x) const {
    const ObstacleDef& obstacle = *def_;
    if (obstacle.shape == "mesh" || obstacle.shape == "polygon") return surface_signed_distance<D>(surface_, x);
    if (obstacle.shape == "sphere") {
        return length(x - to_vec<D>(obstacle.center)) - static_cast<float>(obstacle.radius);
    }
    // Box: exact signed distance.
    float outside2 = 0.0f, inside = -1e30f;
    for (int a = 0; a < D; ++a) {
        const float lo = static_cast<float>(obstacle.min[a]), hi = static_cast<float>(obstacle.max[a]);
        const float d = std::max(lo - x[a], x[a] - hi);  // > 0 outside along this axis
        if (d > 0.0f) outside2 += d * d;
        inside = std::max(inside, d);
    }
    return outside2 > 0.0f ? std::sqrt(outside2) : inside;
}

template <int D>
std::vector<Vec<D>> ObstacleShape<D>::sample(float spacing, int layers) const {
    const ObstacleDef& obstacle = *def_;
    if (obstacle.shape == "mesh" || obstacle.shape == "polygon") return sample_surface_obstacle<D>(surface_, spacing, layers);
    std::vector<Vec<D>> out;
    const float thickness = static_cast<float>(layers) * spacing;
    if (obstacle.shape == "sphere") {
        const Vec<D> c = to_vec<D>(obstacle.center);
        const float R = static_cast<float>(obstacle.radius);
        for (int k = 0; k < layers; ++k) {
            const float r = R - (static_cast<float>(k) + 0.5f) * spacing;
            if (r <= 0.0f) {
                if (k == 0 || r > -0.5f * spacing) out.push_back(c);
                break;
            }
            if constexpr (D == 2) {
                const int n = std::max(3, static_cast<int>(std::lround(2.0 * kPi * r / spacing)));
                for (int i = 0; i < n; ++i) {
                    const double t = 2.0 * kPi * (i + 0.5 * (k % 2)) / n;
                    out.push_back(c + Vec<2>{{static_cast<float>(r * std::cos(t)), static_cast<float>(r * std::sin(t))}});
                }
            } else {
                // Fibonacci sphere: near-uniform points, about one per spacing^2 of surface.
                const int n = std::max(4, static_cast<int>(std::lround(4.0 * kPi * r * r / (spacing * spacing))));
                const double golden = kPi * (3.0 - std::sqrt(5.0));
                for (int i = 0; i < n; ++i) {
                    const double z = 1.0 - 2.0 * (i + 0.5) / n;
                    const double rad = std::sqrt(std::max(0.0, 1.0 - z * z));
                    const double t = golden * i;
                    out.push_back(c + Vec<3>{{static_cast<float>(r * rad * std::cos(t)),
                                              static_cast<float>(r * rad * std::sin(t)), static_cast<float>(r * z)}});
                }
            }
        }
        return out;
    }
    // Box: a lattice fitted to the box, keeping the shell within `thickness` of the surface.
    int n[3] = {1, 1, 1};
    float s[3] = {spacing, spacing, spacing};
    for (int a = 0; a < D; ++a) {
        const float len = static_cast<float>(obstacle.max[a] - obstacle.min[a]);
        n[a] = std::max(1, static_cast<int>(std::lround(len / spacing)));
        s[a] = len / static_cast<float>(n[a]);
    }
    for (int k = 0; k < (D == 3 ? n[2] : 1); ++k)
        for (int j = 0; j < n[1]; ++j)
            for (int i = 0; i < n[0]; ++i) {
                Vec<D> x;
                const int idx[3] = {i, j, k};
                for (int a = 0; a < D; ++a)
                    x[a] = static_cast<float>(obstacle.min[a]) + (static_cast<float>(idx[a]) + 0.5f) * s[a];
                if (signed_distance(x) > -thickness) out.push_back(x);
            }
    return out;
}

template <int D>
std::vector<ObstacleShape<D>> obstacle_shapes(const std::vector<ObstacleDef>& obstacles) {
    std::vector<ObstacleShape<D>> shapes;
    shapes.reserve(obstacles.size());
    for (const ObstacleDef& o : obstacles) shapes.emplace_back(o);
    return shapes;
}

template std::vector<Vec<2>> sample_box_walls<2>(const Vec<2>&, const Vec<2>&, float, int);
template std::vector<Vec<3>> sample_box_walls<3>(const Vec<3>&, const Vec<3>&, float, int);
template class ObstacleShape<2>;
template class ObstacleShape<3>;
template std::vector<ObstacleShape<2>> obstacle_shapes<2>(const std::vector<ObstacleDef>&);
template std::vector<ObstacleShape<3>> obstacle_shapes<3>(const std::vector<ObstacleDef>&);

}  // namespace rivulet

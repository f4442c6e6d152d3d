#include "boundaries/mesh_obstacle_jacobson2013.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <unordered_map>
#include <utility>

#include "params.h"

namespace rivulet {

namespace {

constexpr double kPi = 3.14159265358979323846;

Vec3d operator-(const Vec3d& a, const Vec3d& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3d operator+(const Vec3d& a, const Vec3d& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Vec3d operator*(const Vec3d& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double dot3(const Vec3d& a, const Vec3d& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3d cross3(const Vec3d& a, const Vec3d& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm3(const Vec3d& a) { return std::sqrt(dot3(a, a)); }
double cross2(const Vec3d& a, const Vec3d& b) { return a[0] * b[1] - a[1] * b[0]; }

template <int D>
Vec3d to3(const Vec<D>& v) {
    Vec3d r{0.0, 0.0, 0.0};
    for (int a = 0; a < D; ++a) r[a] = v[a];
    return r;
}

template <int D>
Vec<D> from3(const Vec3d& v) {
    Vec<D> r;
    for (int a = 0; a < D; ++a) r[a] = static_cast<float>(v[a]);
    return r;
}

/// "[x, y, z]" (or "[x, y]") to 9 significant digits: transformed corners carry round-off.
std::string point_text(const Vec3d& p, int dimension) {
    std::vector<double> rounded;
    for (int a = 0; a < dimension; ++a) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.9g", p[a]);
        rounded.push_back(std::strtod(buf, nullptr));
    }
    return to_string(ParamValue{rounded});
}

std::vector<Vec3d> polygon_points(const ObstacleDef& o) {
    std::vector<Vec3d> p;
    for (const auto& q : o.points) p.push_back({q[0], q[1], 0.0});
    return p;
}

double polygon_area(const std::vector<Vec3d>& p) {
    double a = 0.0;
    for (size_t i = 0; i < p.size(); ++i) a += cross2(p[i], p[(i + 1) % p.size()]);
    return 0.5 * a;
}

/// Sign of the turn a -> b -> c: > 0 left, < 0 right, 0 collinear (within round-off of the scale).
int turn(const Vec3d& a, const Vec3d& b, const Vec3d& c, double eps) {
    const double t = cross2(b - a, c - a);
    return t > eps ? 1 : (t < -eps ? -1 : 0);
}

bool on_segment(const Vec3d& a, const Vec3d& b, const Vec3d& p) {
    return std::min(a[0], b[0]) <= p[0] && p[0] <= std::max(a[0], b[0]) && std::min(a[1], b[1]) <= p[1] &&
           p[1] <= std::max(a[1], b[1]);
}

/// Closed segments ab and cd share a point.
bool segments_meet(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d, double eps) {
    const int o1 = turn(a, b, c, eps), o2 = turn(a, b, d, eps), o3 = turn(c, d, a, eps), o4 = turn(c, d, b, eps);
    if (o1 != o2 && o3 != o4 && o1 * o2 <= 0 && o3 * o4 <= 0) return true;
    return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) ||
           (o3 == 0 && on_segment(c, d, a)) || (o4 == 0 && on_segment(c, d, b));
}

std::string polygon_problem(const ObstacleDef& o) {
    const std::vector<Vec3d> p = polygon_points(o);
    const size_t n = p.size();
    if (n < 3) return "a polygon needs at least 3 points, got " + std::to_string(n);
    Vec3d lo = p[0], hi = p[0];
    for (const Vec3d& q : p)
        for (int a = 0; a < 2; ++a) {
            lo[a] = std::min(lo[a], q[a]);
            hi[a] = std::max(hi[a], q[a]);
        }
    const double size = std::max(norm3(hi - lo), 1e-300);
    size_t far = 0;
    for (size_t i = 1; i < n; ++i)
        if (norm3(p[i] - p[0]) > norm3(p[far] - p[0])) far = i;
    bool collinear = true;
    for (size_t i = 0; i < n && collinear; ++i)
        collinear = std::fabs(cross2(p[far] - p[0], p[i] - p[0])) <= 1e-12 * size * size;
    for (size_t i = 0; i < n; ++i) {
        const size_t j = (i + 1) % n;
        if (norm3(p[j] - p[i]) <= 1e-9 * size)
            return "points " + std::to_string(i) + " and " + std::to_string(j) + " are the same point " +
                   point_text(p[i], 2) + " (a zero-length edge)";
    }
    if (collinear) return "the points enclose no area (they lie on one line)";
    const double eps = 1e-12 * size * size;
    auto edge_text = [&](size_t i) {
        return std::to_string(i) + " (" + point_text(p[i], 2) + " to " + point_text(p[(i + 1) % n], 2) + ")";
    };
    for (size_t i = 0; i < n; ++i)
        for (size_t j = i + 1; j < n; ++j) {
            const Vec3d &a = p[i], &b = p[(i + 1) % n], &c = p[j], &d = p[(j + 1) % n];
            const bool adjacent = j == i + 1 || (i == 0 && j == n - 1);
            bool bad;
            if (adjacent) {
                // Neighbours share a corner; they overlap only when the second turns straight back.
                const Vec3d &first = j == i + 1 ? a : c, &shared = j == i + 1 ? b : a, &last = j == i + 1 ? d : b;
                bad = turn(first, shared, last, eps) == 0 && dot3(shared - first, last - shared) < 0.0;
            } else {
                bad = segments_meet(a, b, c, d, eps);
            }
            if (bad) return "edges " + edge_text(i) + " and " + edge_text(j) + " cross: the polygon intersects itself";
        }
    if (std::fabs(polygon_area(p)) <= 1e-12 * size * size) return "the points enclose no area (they lie on one line)";
    return "";
}

std::string mesh_problem(const ObstacleDef& o) {
    const MeshDef& m = o.mesh;
    if (m.triangles.empty()) return "the mesh has no triangles";
    for (size_t t = 0; t < m.triangles.size(); ++t)
        for (uint32_t v : m.triangles[t])
            if (v >= m.vertices.size())
                return "triangle " + std::to_string(t) + " refers to vertex " + std::to_string(v) + " of " +
                       std::to_string(m.vertices.size());
    const std::vector<Vec3d> x = mesh_world_vertices(o);
    // Corners at the same position are one vertex (STL files repeat them per triangle).
    std::map<Vec3d, uint32_t> welded;
    std::vector<uint32_t> id(x.size());
    for (size_t v = 0; v < x.size(); ++v) id[v] = welded.emplace(x[v], static_cast<uint32_t>(welded.size())).first->second;
    size_t degenerate = 0, first_degenerate = 0;
    for (size_t t = 0; t < m.triangles.size(); ++t) {
        const Vec3d &a = x[m.triangles[t][0]], &b = x[m.triangles[t][1]], &c = x[m.triangles[t][2]];
        const double area2 = norm3(cross3(b - a, c - a));
        const double longest2 = std::max({dot3(b - a, b - a), dot3(c - b, c - b), dot3(a - c, a - c)});
        // Zero area, or a sliver whose height is below 2e-6 of its longest side: no direction to its normal.
        if (!(area2 > 2e-6 * longest2)) {
            if (degenerate++ == 0) first_degenerate = t;
        }
    }
    if (degenerate > 0) {
        const auto& t = m.triangles[first_degenerate];
        return std::to_string(degenerate) + " of the " + std::to_string(m.triangles.size()) +
               " triangles are degenerate (zero area); the first is triangle " + std::to_string(first_degenerate) +
               " with corners " + point_text(x[t[0]], 3) + ", " + point_text(x[t[1]], 3) + ", " + point_text(x[t[2]], 3);
    }
    struct Edge {
        int forward = 0, backward = 0;  // uses from the lower to the higher vertex id, and the other way
        size_t first = 0, second = 0;   // the first two triangles on it
    };
    std::map<std::pair<uint32_t, uint32_t>, Edge> edges;
    for (size_t t = 0; t < m.triangles.size(); ++t)
        for (int k = 0; k < 3; ++k) {
            const uint32_t a = id[m.triangles[t][k]], b = id[m.triangles[t][(k + 1) % 3]];
            Edge& e = edges[{std::min(a, b), std::max(a, b)}];
            if (e.forward + e.backward == 0) e.first = t;
            if (e.forward + e.backward == 1) e.second = t;
            (a < b ? e.forward : e.backward) += 1;
        }
    std::vector<Vec3d> position(welded.size());
    for (size_t v = 0; v < x.size(); ++v) position[id[v]] = x[v];
    auto edge_text = [&](const std::pair<uint32_t, uint32_t>& key) {
        return point_text(position[key.first], 3) + " to " + point_text(position[key.second], 3);
    };
    size_t open = 0;
    const std::pair<uint32_t, uint32_t>* first_open = nullptr;
    for (const auto& [key, e] : edges) {
        const int uses = e.forward + e.backward;
        if (uses == 1 && open++ == 0) first_open = &key;
        if (uses > 2)
            return "the edge " + edge_text(key) + " is shared by " + std::to_string(uses) +
                   " triangles; a closed surface has two on each edge";
    }
    if (open > 0)
        return "the mesh is not closed: " + std::to_string(open) + " open edge" + (open == 1 ? "" : "s") +
               " (edges of one triangle only), e.g. " + edge_text(*first_open) + " of triangle " +
               std::to_string(edges[*first_open].first);
    for (const auto& [key, e] : edges)
        if (e.forward == 2 || e.backward == 2)
            return "triangles " + std::to_string(e.first) + " and " + std::to_string(e.second) +
                   " face opposite ways across their shared edge " + edge_text(key) +
                   "; orient every triangle the same way (counter-clockwise seen from outside)";
    double volume = 0.0;
    Vec3d lo = x[0], hi = x[0];
    for (const Vec3d& v : x)
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], v[a]);
            hi[a] = std::max(hi[a], v[a]);
        }
    for (const auto& t : m.triangles) volume += dot3(x[t[0]] - lo, cross3(x[t[1]] - lo, x[t[2]] - lo)) / 6.0;
    const double size = norm3(hi - lo);
    if (!(std::fabs(volume) > 1e-9 * size * size * size)) return "the mesh encloses no volume";
    return "";
}

/// Closest point to p on triangle abc (Ericson 2004, 5.1.5).
Vec3d closest_on_triangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
    const Vec3d ab = b - a, ac = c - a, ap = p - a;
    const double d1 = dot3(ab, ap), d2 = dot3(ac, ap);
    if (d1 <= 0.0 && d2 <= 0.0) return a;
    const Vec3d bp = p - b;
    const double d3 = dot3(ab, bp), d4 = dot3(ac, bp);
    if (d3 >= 0.0 && d4 <= d3) return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + ab * (d1 / (d1 - d3));
    const Vec3d cp = p - c;
    const double d5 = dot3(ab, cp), d6 = dot3(ac, cp);
    if (d6 >= 0.0 && d5 <= d6) return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + ac * (d2 / (d2 - d6));
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    const double denom = 1.0 / (va + vb + vc);
    return a + ab * (vb * denom) + ac * (vc * denom);
}

/// Greedy Poisson-disk selection: a point is taken when no taken point is within `radius`.
template <int D>
class PoissonSet {
public:
    explicit PoissonSet(double radius) : radius_(radius), inv_(1.0 / radius) {}

    bool is_free(const Vec<D>& x) const {
        int cell[3] = {0, 0, 0};
        cell_of(x, cell);
        const float r2 = static_cast<float>(radius_ * radius_);
        for (int dz = (D == 3 ? -1 : 0); dz <= (D == 3 ? 1 : 0); ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const auto it = cells_.find(key(cell[0] + dx, cell[1] + dy, cell[2] + dz));
                    if (it == cells_.end()) continue;
                    for (uint32_t i : it->second)
                        if (length_squared(points_[i] - x) < r2) return false;
                }
        return true;
    }

    void add(const Vec<D>& x) {
        int cell[3] = {0, 0, 0};
        cell_of(x, cell);
        cells_[key(cell[0], cell[1], cell[2])].push_back(static_cast<uint32_t>(points_.size()));
        points_.push_back(x);
    }

    std::vector<Vec<D>>& points() { return points_; }

private:
    void cell_of(const Vec<D>& x, int* cell) const {
        for (int a = 0; a < D; ++a) cell[a] = static_cast<int>(std::floor(x[a] * inv_));
    }
    static uint64_t key(int x, int y, int z) {
        return (static_cast<uint64_t>(static_cast<uint32_t>(x)) * 73856093u) ^
               (static_cast<uint64_t>(static_cast<uint32_t>(y)) * 19349663u << 21) ^
               (static_cast<uint64_t>(static_cast<uint32_t>(z)) * 83492791u << 42);
    }

    double radius_, inv_;
    std::vector<Vec<D>> points_;
    std::unordered_map<uint64_t, std::vector<uint32_t>> cells_;  // a key may hold several cells; only looked up
};

/// Points (i + 1/2) h, (j + 1/2) h of the lattice in the face's plane that lie on the face (edges included), in
/// a fixed order. On a face in a lattice plane of the fluid (at whole spacings from the origin) the points
/// continue the fluid's lattice.
std::vector<Vec3d> face_lattice(const Vec3d* corner, int D, const Vec3d& n, double h) {
    std::vector<Vec3d> out;
    const double offset = dot3(n, corner[0]);
    if (D == 2) {
        const Vec3d u{-n[1], n[0], 0.0};  // along the edge
        double s0 = dot3(u, corner[0]), s1 = dot3(u, corner[1]);
        if (s0 > s1) std::swap(s0, s1);
        for (long long i = static_cast<long long>(std::ceil(s0 / h - 0.5 - 1e-9)); (i + 0.5) * h <= s1 + 1e-9 * h; ++i)
            out.push_back(n * offset + u * ((static_cast<double>(i) + 0.5) * h));
        return out;
    }
    // One frame per plane direction: u from the axis least aligned with n, so coplanar faces share the lattice.
    int axis = 0;
    for (int a = 1; a < 3; ++a)
        if (std::fabs(n[a]) < std::fabs(n[axis])) axis = a;
    Vec3d e{0.0, 0.0, 0.0};
    e[axis] = 1.0;
    Vec3d u = cross3(n, e);
    u = u * (1.0 / norm3(u));
    const Vec3d v = cross3(n, u);
    double s[3], t[3];
    for (int k = 0; k < 3; ++k) {
        s[k] = dot3(u, corner[k]);
        t[k] = dot3(v, corner[k]);
    }
    const double area = (s[1] - s[0]) * (t[2] - t[0]) - (s[2] - s[0]) * (t[1] - t[0]);
    const double tolerance = 1e-9 * std::fabs(area);
    const long long i0 = static_cast<long long>(std::ceil(std::min({s[0], s[1], s[2]}) / h - 0.5 - 1e-9));
    const long long i1 = static_cast<long long>(std::floor(std::max({s[0], s[1], s[2]}) / h - 0.5 + 1e-9));
    const long long j0 = static_cast<long long>(std::ceil(std::min({t[0], t[1], t[2]}) / h - 0.5 - 1e-9));
    const long long j1 = static_cast<long long>(std::floor(std::max({t[0], t[1], t[2]}) / h - 0.5 + 1e-9));
    for (long long i = i0; i <= i1; ++i)
        for (long long j = j0; j <= j1; ++j) {
            const double ps = (static_cast<double>(i) + 0.5) * h, pt = (static_cast<double>(j) + 0.5) * h;
            bool inside = true;
            for (int k = 0; k < 3 && inside; ++k) {
                const int l = (k + 1) % 3;
                const double side = (s[l] - s[k]) * (pt - t[k]) - (t[l] - t[k]) * (ps - s[k]);
                inside = (area > 0.0 ? side : -side) >= -tolerance;
            }
            if (inside) out.push_back(n * offset + u * ps + v * pt);
        }
    return out;
}

}  // namespace

std::vector<Vec3d> mesh_world_vertices(const ObstacleDef& o) {
    const double rad = kPi / 180.0;
    const double cx = std::cos(o.rotation[0] * rad), sx = std::sin(o.rotation[0] * rad);
    const double cy = std::cos(o.rotation[1] * rad), sy = std::sin(o.rotation[1] * rad);
    const double cz = std::cos(o.rotation[2] * rad), sz = std::sin(o.rotation[2] * rad);
    std::vector<Vec3d> out;
    out.reserve(o.mesh.vertices.size());
    for (const Vec3d& v : o.mesh.vertices) {
        Vec3d p{v[0] * o.scale[0], v[1] * o.scale[1], v[2] * o.scale[2]};
        p = {p[0], cx * p[1] - sx * p[2], sx * p[1] + cx * p[2]};
        p = {cy * p[0] + sy * p[2], p[1], -sy * p[0] + cy * p[2]};
        p = {cz * p[0] - sz * p[1], sz * p[0] + cz * p[1], p[2]};
        out.push_back(p + o.translation);
    }
    return out;
}

bool surface_bounds(const ObstacleDef& o, Vec3d& lower, Vec3d& upper) {
    const std::vector<Vec3d> p = o.shape == "mesh" ? mesh_world_vertices(o) : polygon_points(o);
    if (p.empty()) return false;
    lower = upper = p[0];
    for (const Vec3d& q : p)
        for (int a = 0; a < 3; ++a) {
            lower[a] = std::min(lower[a], q[a]);
            upper[a] = std::max(upper[a], q[a]);
        }
    return true;
}

double surface_measure(const ObstacleDef& o) {
    double total = 0.0;
    if (o.shape == "mesh") {
        const std::vector<Vec3d> x = mesh_world_vertices(o);
        for (const auto& t : o.mesh.triangles)
            if (t[0] < x.size() && t[1] < x.size() && t[2] < x.size())
                total += 0.5 * norm3(cross3(x[t[1]] - x[t[0]], x[t[2]] - x[t[0]]));
        return total;
    }
    const std::vector<Vec3d> p = polygon_points(o);
    for (size_t i = 0; i < p.size(); ++i) total += norm3(p[(i + 1) % p.size()] - p[i]);
    return total;
}

std::string surface_problem(const ObstacleDef& o, int dimension) {
    if (o.shape == "mesh") {
        if (dimension != 3)
            return "a mesh is a 3D obstacle (this scene has dimension = " + std::to_string(dimension) +
                   "); in 2D give it as a polygon: \"shape\": \"polygon\", \"points\": [[x, y], ...]";
        return mesh_problem(o);
    }
    if (o.shape == "polygon") {
        if (dimension != 2)
            return "a polygon is a 2D obstacle (this scene has dimension = " + std::to_string(dimension) +
                   "); in 3D give it as a mesh: \"shape\": \"mesh\", \"file\": \"NAME.obj\"";
        return polygon_problem(o);
    }
    return "";
}

template <int D>
SurfaceObstacle<D> make_surface_obstacle(const ObstacleDef& o) {
    SurfaceObstacle<D> s;
    std::vector<Vec3d> corners;  // D per face
    if constexpr (D == 3) {
        const std::vector<Vec3d> x = mesh_world_vertices(o);
        double volume = 0.0;
        for (const auto& t : o.mesh.triangles) volume += dot3(x[t[0]], cross3(x[t[1]], x[t[2]]));
        for (const auto& t : o.mesh.triangles) {
            corners.push_back(x[t[0]]);
            corners.push_back(x[volume < 0.0 ? t[2] : t[1]]);
            corners.push_back(x[volume < 0.0 ? t[1] : t[2]]);
        }
    } else {
        std::vector<Vec3d> p = polygon_points(o);
        if (polygon_area(p) < 0.0) std::reverse(p.begin(), p.end());
        for (size_t i = 0; i < p.size(); ++i) {
            corners.push_back(p[i]);
            corners.push_back(p[(i + 1) % p.size()]);
        }
    }
    for (size_t f = 0; f * D < corners.size(); ++f) {
        const Vec3d* c = &corners[f * D];
        Vec3d n = D == 3 ? cross3(c[1] - c[0], c[2] - c[0]) : Vec3d{c[1][1] - c[0][1], c[0][0] - c[1][0], 0.0};
        n = n * (1.0 / norm3(n));
        for (int k = 0; k < D; ++k) s.corners.push_back(from3<D>(c[k]));
        s.normals.push_back(from3<D>(n));
    }
    s.lower = s.upper = s.corners.empty() ? Vec<D>{} : s.corners[0];
    for (const Vec<D>& c : s.corners)
        for (int a = 0; a < D; ++a) {
            s.lower[a] = std::min(s.lower[a], c[a]);
            s.upper[a] = std::max(s.upper[a], c[a]);
        }
    return s;
}

template <int D>
float surface_signed_distance(const SurfaceObstacle<D>& s, const Vec<D>& x) {
    const Vec3d p = to3<D>(x);
    double best2 = std::numeric_limits<double>::infinity(), winding = 0.0;
    for (size_t f = 0; f * D < s.corners.size(); ++f) {
        const Vec3d a = to3<D>(s.corners[f * D]) - p, b = to3<D>(s.corners[f * D + 1]) - p;
        if constexpr (D == 3) {
            const Vec3d c = to3<D>(s.corners[f * D + 2]) - p;
            const Vec3d q = closest_on_triangle(Vec3d{0.0, 0.0, 0.0}, a, b, c);
            best2 = std::min(best2, dot3(q, q));
            // Solid angle of the triangle seen from x (Van Oosterom & Strackee 1983).
            const double la = norm3(a), lb = norm3(b), lc = norm3(c);
            const double num = dot3(a, cross3(b, c));
            const double den = la * lb * lc + dot3(a, b) * lc + dot3(a, c) * lb + dot3(b, c) * la;
            winding += 2.0 * std::atan2(num, den);
        } else {
            const Vec3d e = b - a;
            const double t = std::clamp(-dot3(a, e) / dot3(e, e), 0.0, 1.0);
            const Vec3d q = a + e * t;
            best2 = std::min(best2, dot3(q, q));
            winding += std::atan2(cross2(a, b), dot3(a, b));
        }
    }
    const double full = D == 3 ? 4.0 * kPi : 2.0 * kPi;
    const float d = static_cast<float>(std::sqrt(best2));
    return winding > 0.5 * full ? -d : d;
}

template <int D>
std::vector<Vec<D>> sample_surface_obstacle(const SurfaceObstacle<D>& s, float spacing, int layers) {
    const double dx = spacing;
    PoissonSet<D> set(0.95 * dx);
    for (int k = 0; k < layers; ++k) {
        const float depth = (static_cast<float>(k) + 0.5f) * spacing;
        for (size_t f = 0; f < s.normals.size(); ++f) {
            Vec3d corner[3];
            for (int c = 0; c < D; ++c) corner[c] = to3<D>(s.corners[f * D + c]);
            const Vec3d n = to3<D>(s.normals[f]);
            for (const Vec3d& p : face_lattice(corner, D, n, dx)) {
                const Vec<D> x = from3<D>(p - n * static_cast<double>(depth));
                if (!set.is_free(x)) continue;
                // Kept only at its depth: near a convex edge the moved face passes under its neighbour.
                if (std::fabs(surface_signed_distance<D>(s, x) + depth) > 0.25f * spacing) continue;
                set.add(x);
            }
        }
    }
    // What the moved faces leave open (behind concave edges): a lattice through the solid.
    int n[3] = {1, 1, 1};
    for (int a = 0; a < D; ++a) n[a] = std::max(1, static_cast<int>(std::ceil((s.upper[a] - s.lower[a]) / spacing)));
    const float thickness = static_cast<float>(layers) * spacing;
    for (int k = 0; k < (D == 3 ? n[2] : 1); ++k)
        for (int j = 0; j < n[1]; ++j)
            for (int i = 0; i < n[0]; ++i) {
                const int idx[3] = {i, j, k};
                Vec<D> x;
                for (int a = 0; a < D; ++a) x[a] = s.lower[a] + (static_cast<float>(idx[a]) + 0.5f) * spacing;
                if (!set.is_free(x)) continue;
                const float d = surface_signed_distance<D>(s, x);
                if (d <= -0.5f * spacing && d > -thickness) set.add(x);
            }
    return std::move(set.points());
}

template SurfaceObstacle<2> make_surface_obstacle<2>(const ObstacleDef&);
template SurfaceObstacle<3> make_surface_obstacle<3>(const ObstacleDef&);
template float surface_signed_distance<2>(const SurfaceObstacle<2>&, const Vec<2>&);
template float surface_signed_distance<3>(const SurfaceObstacle<3>&, const Vec<3>&);
template std::vector<Vec<2>> sample_surface_obstacle<2>(const SurfaceObstacle<2>&, float, int);
template std::vector<Vec<3>> sample_surface_obstacle<3>(const SurfaceObstacle<3>&, float, int);

}  // namespace rivulet

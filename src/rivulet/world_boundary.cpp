// World<D>: the boundary particles' sampling, their volumes (Akinci et al. 2012) and the rest-state parts
// of their densities, from a virtual rest-lattice fluid along the walls.
#include "world.h"

#include <algorithm>
#include <cmath>

#include "boundaries/boundary_akinci2012.h"
#include "world_internal.h"

namespace rivulet {

// Domain walls and obstacle shells, sampled twice as thick as kept: the kept layers go to `kept_out`, the
// outer half to `solid`, which only serves as virtual solid completing the kept layers' neighbourhoods when
// their volumes are computed.
template <int D>
void World<D>::sample_boundary(std::vector<Vec<D>>& kept_out, std::vector<Vec<D>>& solid) const {
    const float dx = static_cast<float>(def.particle_spacing);
    const int layers = boundary_layers(def.fluid.kernel.support_ratio);
    const Vec<D> lower = to_vec<D>(def.domain.min), upper = to_vec<D>(def.domain.max);
    const float kept = static_cast<float>(layers) * dx;
    for (const Vec<D>& x : sample_box_walls<D>(lower, upper, dx, 2 * layers)) {
        float outside = 0.0f;
        for (int a = 0; a < D; ++a) outside = std::max(outside, std::max(lower[a] - x[a], x[a] - upper[a]));
        (outside < kept ? kept_out : solid).push_back(x);
    }
    for (const ObstacleShape<D>& o : obstacle_shapes<D>(def.obstacles))
        for (const Vec<D>& x : o.sample(dx, 2 * layers)) (o.signed_distance(x) > -kept ? kept_out : solid).push_back(x);
}

// The virtual rest-lattice fluid in a band of one support radius along walls and obstacles, plus the
// virtual solid behind the kept wall layers (flagged in is_solid), sorted into `vgrid`. Only the boundary
// volumes need it; it is rebuilt for them instead of being kept (~22 B per fluid particle).
template <int D>
void World<D>::build_virtual_band(std::vector<Vec<D>>& virtual_fluid, std::vector<char>& is_solid,
                                  UniformGrid<D>& vgrid) const {
    const float dx = static_cast<float>(def.particle_spacing);
    const float H = c.H;
    const Vec<D> lower = to_vec<D>(def.domain.min), upper = to_vec<D>(def.domain.max);
    std::vector<Vec<D>> kept, solid;
    sample_boundary(kept, solid);
    std::vector<uint32_t> order, keys;
    int cells[3] = {1, 1, 1};
    for (int a = 0; a < D; ++a) cells[a] = std::max(1, static_cast<int>(std::lround((upper[a] - lower[a]) / dx)));
    std::vector<Vec<D>> band;
    const std::vector<ObstacleShape<D>> shapes = obstacle_shapes<D>(def.obstacles);
    for (int k = 0; k < (D == 3 ? cells[2] : 1); ++k)
        for (int jj = 0; jj < cells[1]; ++jj)
            for (int i = 0; i < cells[0]; ++i) {
                const int idx[3] = {i, jj, k};
                Vec<D> x;
                float wall = 1e30f;
                for (int a = 0; a < D; ++a) {
                    const float s = (upper[a] - lower[a]) / static_cast<float>(cells[a]);
                    x[a] = lower[a] + (static_cast<float>(idx[a]) + 0.5f) * s;
                    wall = std::min(wall, std::min(x[a] - lower[a], upper[a] - x[a]));
                }
                bool near = wall < H, blocked = false;
                for (const ObstacleShape<D>& o : shapes) {
                    const float d = o.signed_distance(x);
                    if (d < 0.5f * dx * 0.999f) blocked = true;
                    if (d < H) near = true;
                }
                if (near && !blocked) band.push_back(x);
            }
    const size_t fluid_band = band.size();
    band.insert(band.end(), solid.begin(), solid.end());
    vgrid = grid;
    vgrid.sort(band.data(), band.size(), order, keys);
    virtual_fluid.resize(band.size());
    is_solid.resize(band.size());
    for (size_t k = 0; k < order.size(); ++k) {
        virtual_fluid[k] = band[order[k]];
        is_solid[k] = order[k] >= fluid_band;
    }
}

template <int D>
void World<D>::compute_boundary_volumes() {
    const Kernel<D>& W = c.kernel;
    std::vector<Vec<D>> virtual_fluid;
    std::vector<char> virtual_is_solid;
    UniformGrid<D> virtual_grid;
    build_virtual_band(virtual_fluid, virtual_is_solid, virtual_grid);
    parallel_for(*jobs, boundary.size(), kGrain, [&](size_t b0, size_t b1) {
        for (size_t b = b0; b < b1; ++b) {
            // Akinci et al. (2012), eq. (4): V_b = 1 / sum_k W_bk over boundary neighbours, here with the
            // rest-lattice fluid side included (see build_virtual_band).
            const Vec<D> xb = boundary.x[b];
            float sum = 0.0f;
            for_each_boundary_neighbor(xb, [&](uint32_t, const Vec<D>&, float r2) { sum += W.value(std::sqrt(r2)); });
            const float H2 = c.H * c.H;
            virtual_grid.for_each_range(xb, [&](uint32_t v0, uint32_t v1) {
                for (uint32_t v = v0; v < v1; ++v) {
                    const float r2 = length_squared(xb - virtual_fluid[v]);
                    if (r2 < H2) sum += W.value(std::sqrt(r2));
                }
            });
            boundary.volume[b] = 1.0f / sum;
        }
    });
    if (wall_density_) compute_wall_rest_parts(virtual_fluid, virtual_is_solid, virtual_grid);
}

template <int D>
void World<D>::use_wall_density(bool on) {
    wall_density_ = on;
    if (!on) {
        for (std::vector<float>* a : {&boundary.rest_fluid_part, &boundary.gain, &boundary.hydrostatic_offset, &boundary.pressure_term})
            std::vector<float>().swap(*a);
        return;
    }
    std::vector<Vec<D>> virtual_fluid;
    std::vector<char> virtual_is_solid;
    UniformGrid<D> virtual_grid;
    build_virtual_band(virtual_fluid, virtual_is_solid, virtual_grid);
    compute_wall_rest_parts(virtual_fluid, virtual_is_solid, virtual_grid);
}

template <int D>
void World<D>::compute_wall_rest_parts(const std::vector<Vec<D>>& virtual_fluid, const std::vector<char>& virtual_is_solid,
                                       const UniformGrid<D>& virtual_grid) {
    const Kernel<D>& W = c.kernel;
    // Rest fluid part of each boundary particle's density, from the virtual rest-lattice fluid.
    boundary.rest_fluid_part.assign(boundary.size(), 0.0f);
    boundary.gain.assign(boundary.size(), 0.0f);
    boundary.hydrostatic_offset.assign(boundary.size(), 0.0f);
    boundary.pressure_term.assign(boundary.size(), 0.0f);
    parallel_for(*jobs, boundary.size(), kGrain, [&](size_t b0, size_t b1) {
        const float H2 = c.H * c.H;
        for (size_t b = b0; b < b1; ++b) {
            const Vec<D> xb = boundary.x[b];
            float sum = 0.0f, head = 0.0f;
            virtual_grid.for_each_range(xb, [&](uint32_t v0, uint32_t v1) {
                for (uint32_t v = v0; v < v1; ++v) {
                    if (virtual_is_solid[v]) continue;
                    const Vec<D> xbv = xb - virtual_fluid[v];
                    const float r2 = length_squared(xbv);
                    if (r2 >= H2) continue;
                    const float w = W.value(std::sqrt(r2));
                    sum += w;
                    head += dot(c.gravity, xbv) * w;
                }
            });
            boundary.rest_fluid_part[b] = c.mass * sum;
            const float c0 = c.eos.speed_of_sound;
            boundary.hydrostatic_offset[b] = sum > 0.0f ? std::max(0.0f, c.rest_density * head / sum) / (c0 * c0) : 0.0f;
            boundary.gain[b] = boundary.rest_fluid_part[b] * kMaxBoundaryGain > c.rest_density
                                   ? c.rest_density / boundary.rest_fluid_part[b]
                                   : kMaxBoundaryGain;
        }
    });
}


template class World<2>;
template class World<3>;

}  // namespace rivulet

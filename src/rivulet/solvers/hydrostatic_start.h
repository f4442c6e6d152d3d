// The hydrostatic state of a scene's fluid blocks, for a run's first step:
//
//     hydrostatic_start_density(w);                        // WCSPH with continuity density
//     hydrostatic_start_pressure(w);                       // a projection solver's first warm start
//
// A block filled at rest on the tank's floor has the hydrostatic pressure p = rho0 |g| d, d the depth below
// the top of its block along gravity, wherever walls hold its sides. A run that starts from zero pressure
// must build it first: WCSPH by sagging and ringing, a Jacobi projection by carrying it up about one support
// radius per iteration while the column falls onto its floor layers (docs/solvers.md, Time stepping). A
// block whose bottom is not on the floor falls freely at first, and fluid in no block starts at zero
// pressure; fluid stacked on a block is not counted.
#pragma once
#include <algorithm>
#include <cmath>
#include <vector>

#include "parallel/job_system.h"
#include "world.h"

namespace rivulet {

/// Calls visit(i, depth, lattice_density) for every fluid particle i owned by this rank that lies in a
/// fluid block: its depth (m) below the block's top along gravity if the block stands on the domain's floor
/// (its lowest face along gravity within a spacing of the domain's) and, with `walled_sides`, its faces
/// across gravity lie on the domain's walls as well, else 0; and the block's rest-lattice density
/// rho0 / s^D (s its spacing_scale). Particles in no block are not visited. With zero gravity, or gravity
/// off the axes with `walled_sides`, the depth is 0.
template <int D, class Visit>
void for_each_block_depth(World<D>& w, bool walled_sides, Visit&& visit) {
    const float rho0 = w.c.rest_density;
    const float g = length(w.c.gravity);
    const Vec<D> up = g > 0.0f ? w.c.gravity * (-1.0f / g) : Vec<D>{};
    const std::vector<FluidBlockDef>& blocks = w.def.fluid_blocks;
    // Heights along `up` of a box's top and bottom faces.
    auto extent = [&](const Vec3d& lo, const Vec3d& hi, float& bottom, float& top) {
        bottom = top = 0.0f;
        for (int a = 0; a < D; ++a) {
            const float l = up[a] * static_cast<float>(lo[a]), h = up[a] * static_cast<float>(hi[a]);
            top += std::max(l, h);
            bottom += std::min(l, h);
        }
    };
    float floor = 0.0f, ceiling = 0.0f;
    extent(w.def.domain.min, w.def.domain.max, floor, ceiling);
    std::vector<float> top(blocks.size()), lattice(blocks.size());
    std::vector<char> standing(blocks.size());
    for (size_t k = 0; k < blocks.size(); ++k) {
        float bottom = 0.0f;
        extent(blocks[k].min, blocks[k].max, bottom, top[k]);
        standing[k] = g > 0.0f && bottom <= floor + w.c.spacing;
        for (int a = 0; a < D && walled_sides; ++a) {
            if (std::abs(up[a]) == 1.0f) continue;  // the axis of gravity
            standing[k] = standing[k] && up[a] == 0.0f && blocks[k].min[a] <= w.def.domain.min[a] + w.c.spacing &&
                          blocks[k].max[a] >= w.def.domain.max[a] - w.c.spacing;
        }
        lattice[k] = rho0 / static_cast<float>(std::pow(blocks[k].spacing_scale, D));
    }
    const float slack = 1e-3f * w.c.spacing;
    parallel_for(*w.jobs, w.owned_count(), kGrain, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            const Vec<D> x = w.fluid.x[i];
            for (size_t k = 0; k < blocks.size(); ++k) {
                bool inside = true;
                for (int a = 0; a < D; ++a)
                    inside &= x[a] >= blocks[k].min[a] - slack && x[a] <= blocks[k].max[a] + slack;
                if (!inside) continue;
                visit(i, standing[k] ? std::max(0.0f, top[k] - dot(up, x)) : 0.0f, lattice[k]);
                break;
            }
        }
    });
}

/// Sets every fluid particle's density to its start value for a run with continuity density: its block's
/// lattice density compressed by the hydrostatic pressure through the equation of state (rho0 for a
/// particle in no block), and its pressure from it.
template <int D>
void hydrostatic_start_density(World<D>& w) {
    const float rho0 = w.c.rest_density, g = length(w.c.gravity);
    parallel_for(*w.jobs, w.owned_count(), kGrain, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) w.fluid.rho[i] = rho0;
    });
    for_each_block_depth(w, false, [&](size_t i, float depth, float lattice) {
        w.fluid.rho[i] = w.c.eos.density(rho0 * g * depth) * (lattice / rho0);
    });
    parallel_for(*w.jobs, w.owned_count(), kGrain, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) w.fluid.p[i] = w.c.eos.pressure(w.fluid.rho[i]);
    });
}

/// Writes every owned fluid particle's hydrostatic start pressure, p_i = rho0 |g| d (Pa), into out[i] in
/// blocks on the floor whose sides lie on walls, else 0: the warm start of a projection solver's first step.
/// A block with a free side (a dam break's column) is not hydrostatic at t = 0+, as its pressure vanishes on
/// that face, and its full hydrostatic pressure beside the face blows the face's particles out
/// (docs/solvers.md).
template <int D>
void hydrostatic_start_pressures(World<D>& w, float* out) {
    const float rho0 = w.c.rest_density, g = length(w.c.gravity);
    parallel_for(*w.jobs, w.owned_count(), kGrain, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) out[i] = 0.0f;
    });
    for_each_block_depth(w, true, [&](size_t i, float depth, float) { out[i] = rho0 * g * depth; });
}

/// Sets every fluid particle's pressure to its hydrostatic start (hydrostatic_start_pressures).
template <int D>
void hydrostatic_start_pressure(World<D>& w) {
    hydrostatic_start_pressures(w, w.fluid.p.data());
}

}  // namespace rivulet

// World<D>: the time-step limits (force and viscous conditions) and the symplectic Euler kick-drift.
#include "world.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "parallel/communicator.h"
#include "world_internal.h"

namespace rivulet {

template <int D>
void World<D>::max_speed_and_acceleration(float& vmax, float& amax) const {
    const size_t chunks = chunk_count(owned_count(), kGrain);
    std::vector<float> v2(chunks, 0.0f), a2(chunks, 0.0f);
    parallel_for(*jobs, owned_count(), kGrain, [&](size_t b, size_t e) {
        float mv = 0.0f, ma = 0.0f;
        for (size_t i = b; i < e; ++i) {
            mv = std::max(mv, length_squared(fluid.v[i]));
            ma = std::max(ma, length_squared(fluid.a[i]));
        }
        v2[b / kGrain] = mv;
        a2[b / kGrain] = ma;
    });
    float mv = 0.0f, ma = 0.0f;
    for (size_t k = 0; k < chunks; ++k) {
        mv = std::max(mv, v2[k]);
        ma = std::max(ma, a2[k]);
    }
    if (comm) {  // the largest over all ranks
        const double mine[2] = {mv, ma};
        const std::vector<double> all = comm->all_gather(mine, 2);
        for (size_t r = 0; r < all.size(); r += 2) {
            mv = std::max(mv, static_cast<float>(all[r]));
            ma = std::max(ma, static_cast<float>(all[r + 1]));
        }
    }
    vmax = std::sqrt(mv);
    amax = std::sqrt(ma);
}

template <int D>
double World<D>::common_dt_limit(float amax) const {
    double limit = def.solver.dt_max;
    // Force condition, Monaghan (1992): dt <= 0.25 sqrt(h / |a|_max).
    if (amax > 0.0f) limit = std::min(limit, 0.25 * std::sqrt(static_cast<double>(c.h) / amax));
    // Viscous diffusion condition: dt <= 0.125 h^2 / nu.
    if (c.viscosity == ViscosityModel::laminar && c.nu > 0.0f)
        limit = std::min(limit, 0.125 * static_cast<double>(c.h) * c.h / c.nu);
    return limit;
}

template <int D>
bool World<D>::kick_drift(float step) {
    list_valid_ = false;
    const bool xsph = c.xsph > 0.0f && xsph_dv.size() == fluid.size();
    // check_positions()'s test on the new positions, in the same pass: lo <= x <= hi fails for NaN and Inf.
    const float slack = static_cast<float>(boundary_layers(def.fluid.kernel.support_ratio)) * c.spacing;
    const Vec<D> lo = c.lower - Vec<D>::splat(slack), hi = c.upper + Vec<D>::splat(slack);
    std::atomic<bool> inside{true};
    parallel_for(*jobs, owned_count(), 4 * kGrain, [&](size_t b, size_t e) {
        bool ok = true;
        for (size_t i = b; i < e; ++i) {
            fluid.v[i] += fluid.a[i] * step;
            Vec<D> move = fluid.v[i];
            if (xsph) move += xsph_dv[i];
            const Vec<D> x = fluid.x[i] + move * step;
            fluid.x[i] = x;
            for (int a = 0; a < D; ++a) ok &= x[a] >= lo[a] && x[a] <= hi[a];
        }
        if (!ok) inside.store(false, std::memory_order_relaxed);
    });
    if (comm) return global_min(*comm, inside.load(std::memory_order_relaxed) ? 1.0 : 0.0) > 0.0;  // all ranks' verdict
    return inside.load(std::memory_order_relaxed);
}

template <int D>
void World<D>::undo_kick_drift(float step) {
    list_valid_ = false;
    const bool xsph = c.xsph > 0.0f && xsph_dv.size() == fluid.size();
    parallel_for(*jobs, owned_count(), 4 * kGrain, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            Vec<D> move = fluid.v[i];
            if (xsph) move += xsph_dv[i];
            fluid.x[i] -= move * step;
            fluid.v[i] -= fluid.a[i] * step;
        }
    });
}


template class World<2>;
template class World<3>;

}  // namespace rivulet

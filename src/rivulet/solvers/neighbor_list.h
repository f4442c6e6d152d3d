// Cached neighbour lists for the iterative pressure solvers (PCISPH, IISPH, DFSPH). The grid query of
// World::for_each_fluid_neighbor visits 3^D cells, i.e. 3.4x (2D) to 6.4x (3D) more candidates than true
// neighbours; a solver that sweeps the neighbourhood 2 to 3 times per iteration and 5 to 50 times per step
// gains by doing that search once per step and keeping, for every particle, its neighbours with the
// kernel gradient at the step's start positions.
//
// Storage: one buffer per kGrain chunk of particles (the chunks of parallel_for), so the build is one
// parallel pass without atomics, and buffers keep their capacity from step to step (no allocation in a
// step once the neighbourhoods have reached their size).
//
//     NeighborList<D> list;
//     list.build(world);   // calls world.compute_density() (rho_i and the world's neighbour lists)
//     list.for_fluid(i, [&](uint32_t j, const Vec<D>& grad) { ... });     // j != i
//     list.for_boundary(i, [&](uint32_t b, const Vec<D>& grad) { ... });
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "solvers/pressure_solver.h"
#include "world.h"

namespace rivulet {

/// A neighbour and grad_i W(x_i - x_j) at the positions the list was built from (1/m^(D+1)).
template <int D>
struct NeighborPair {
    uint32_t j;    ///< Fluid or boundary index in cell order.
    Vec<D> grad;   ///< grad_i W_ij.
};

/// Per-step fluid and boundary neighbour lists of every fluid particle (the particle itself excluded).
template <int D>
class NeighborList {
public:
    /// Rebuilds the lists from the world's current, cell-sorted positions: World::compute_density() (rho_i
    /// and the world's own fluid neighbour lists, which the viscosity pass of the same step reuses), then
    /// the kernel gradients from those lists and a boundary grid query. One grid query per particle and
    /// step; two parallel passes.
    void build(World<D>& w) {
        w.compute_density();
        const size_t n = w.fluid.size();
        const size_t chunks = chunk_count(n, kGrain);
        if (chunks_.size() != chunks) chunks_.resize(chunks);
        fluid_begin_.resize(n);
        fluid_end_.resize(n);
        boundary_begin_.resize(n);
        boundary_end_.resize(n);
        const Kernel<D>& W = w.c.kernel;
        parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
            Chunk& ch = chunks_[b / kGrain];
            ch.fluid.clear();
            ch.boundary.clear();
            for (size_t i = b; i < e; ++i) {
                fluid_begin_[i] = static_cast<uint32_t>(ch.fluid.size());
                w.for_each_listed_fluid_neighbor(i, [&](uint32_t j, const Vec<D>& xij, float r2) {
                    if (r2 > 0.0f) ch.fluid.push_back({j, W.gradient(xij, std::sqrt(r2))});
                });
                fluid_end_[i] = static_cast<uint32_t>(ch.fluid.size());
                boundary_begin_[i] = static_cast<uint32_t>(ch.boundary.size());
                w.for_each_boundary_neighbor(w.fluid.x[i], [&](uint32_t k, const Vec<D>& xik, float r2) {
                    if (r2 > 0.0f) ch.boundary.push_back({k, W.gradient(xik, std::sqrt(r2))});
                });
                boundary_end_[i] = static_cast<uint32_t>(ch.boundary.size());
            }
        });
    }

    /// Fluid plus boundary neighbours of particle i.
    uint32_t count(size_t i) const { return fluid_end_[i] - fluid_begin_[i] + boundary_end_[i] - boundary_begin_[i]; }

    /// Calls f(j, grad_i W_ij) for every fluid neighbour j != i.
    template <class F>
    void for_fluid(size_t i, F&& f) const {
        const NeighborPair<D>* p = chunks_[i / kGrain].fluid.data();
        for (uint32_t k = fluid_begin_[i], e = fluid_end_[i]; k < e; ++k) f(p[k].j, p[k].grad);
    }
    /// Calls f(b, grad_i W_ib) for every boundary neighbour b.
    template <class F>
    void for_boundary(size_t i, F&& f) const {
        const NeighborPair<D>* p = chunks_[i / kGrain].boundary.data();
        for (uint32_t k = boundary_begin_[i], e = boundary_end_[i]; k < e; ++k) f(p[k].j, p[k].grad);
    }

    /// Bytes held.
    size_t memory_bytes() const {
        size_t total = (fluid_begin_.capacity() + fluid_end_.capacity() + boundary_begin_.capacity() +
                        boundary_end_.capacity()) * sizeof(uint32_t);
        for (const Chunk& c : chunks_)
            total += (c.fluid.capacity() + c.boundary.capacity()) * sizeof(NeighborPair<D>);
        return total;
    }

private:
    struct Chunk {
        std::vector<NeighborPair<D>> fluid, boundary;
    };
    std::vector<Chunk> chunks_;
    std::vector<uint32_t> fluid_begin_, fluid_end_, boundary_begin_, boundary_end_;
};

/// The common start of a projection solver's step: re-sort, neighbour lists and density, the blow-up check,
/// the non-pressure accelerations and dt (the CFL condition on particle speed, at most dt_cap, s). Returns
/// false with `early` set when the step ends there (a blow-up, reported with the mean compression in
/// `report`, or dt below solver.dt_min).
template <int D>
bool begin_projection_step(World<D>& w, NeighborList<D>& list, double dt_cap, double& dt, SolverReport& report,
                           StepResult& early) {
    w.sort_particles();
    list.build(w);
    double avg = 0.0;
    const std::string blew_up = density_blowup(w, avg);
    if (!blew_up.empty()) {
        report = SolverReport{0, 0, avg};
        early = step_failure(w, blew_up);
        return false;
    }
    w.compute_non_pressure_accelerations();
    dt = std::min(allowed_dt(w, 0.0), dt_cap);
    if (dt < w.def.solver.dt_min) {
        early = integrate_step(w, dt);  // reports the too-short step
        return false;
    }
    return true;
}

}  // namespace rivulet

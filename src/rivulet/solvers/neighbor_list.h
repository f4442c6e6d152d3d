// Neighbour lists for the iterative pressure solvers (PCISPH, IISPH, DFSPH). The grid query of
// World::for_each_fluid_neighbor visits 3^D cells, i.e. 3.4x (2D) to 6.4x (3D) more candidates than true
// neighbours; a solver that sweeps the neighbourhood 2 to 3 times per iteration and 5 to 50 times per step
// gains by doing that search once per step (World::compute_density keeps the indices) and visiting, for
// every particle, its neighbours with the kernel gradient at the step's start positions.
//
//     NeighborList<D> list;
//     list.build(world);   // calls world.compute_density() (rho_i and the world's neighbour lists)
//     list.for_fluid(i, [&](uint32_t j, const Vec<D>& grad) { ... });     // j != i
//     list.for_boundary(i, [&](uint32_t b, const Vec<D>& grad) { ... });
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "solvers/hydrostatic_start.h"
#include "solvers/pressure_solver.h"
#include "world.h"

namespace rivulet {

/// Fluid and boundary neighbours of every fluid particle with their kernel
/// gradients, for the sweeps of the iterative solvers: a view over the index lists and the gradients that
/// World::compute_density(true) builds (fluid pairs: grad_i W_ij per axis, 4 B of index + 12 B per pair, so
/// a four-lane sweep loads them instead of gathering x_j and multiplying by F = W'(r)/r; boundary pairs:
/// F). The gradients are written four listed pairs at a time in a second phase of the build; the layouts
/// measured against this one are in docs/benchmarks.md ("Memory", "Design choices").
template <int D>
class NeighborList {
public:
    /// Rebuilds the lists from the world's current, cell-sorted positions: World::compute_density(true)
    /// (rho_i, and the neighbour lists with their gradient factors, which the viscosity pass reuses).
    void build(World<D>& w) {
        w.compute_density(true);
        world_ = &w;
    }

    /// Fluid (self excluded) plus boundary neighbours of particle i.
    uint32_t count(size_t i) const { return world_->listed_fluid_count(i) - 1 + world_->listed_boundary_count(i); }

    /// Calls f(j, grad_i W_ij) for every fluid neighbour j, and for i itself with a zero gradient: sums of
    /// gradient terms need no test, counts use count().
    template <class F>
    void for_fluid(size_t i, F&& f) const { world_->for_each_listed_fluid_gradient(i, f); }
    /// Calls f(j, x_i - x_j, F_ij) for every fluid neighbour j (and i itself, with x_ii = 0 and F_ii = 0),
    /// for a pass that needs the offset besides the gradient (x_ij F_ij).
    template <class F>
    void for_fluid_pairs(size_t i, F&& f) const { world_->for_each_listed_fluid_pair(i, f); }
    /// Four at a time, for vectorised sweeps (math/simd.h): f(j, g) with j pointing at four fluid neighbour
    /// indices and g[d] the four gradients' component d; i itself and the padding of a last group of fewer
    /// than four come with zero gradients (and valid indices).
    template <class F>
    void for_fluid4(size_t i, F&& f) const { world_->for_each_listed_fluid_gradient4(i, f); }
    /// for_fluid4 for the particles [b, e) of one parallel_for chunk (grain kGrain) in order: f(i, each),
    /// each(g4) calling g4(j, g) for i's groups (World::for_each_kept_fluid_gradient4_in where the gradients
    /// are kept, else for_fluid4 per particle).
    template <class F>
    void for_fluid4_in(size_t b, size_t e, F&& f) const {
        if (world_->gradients_kept()) {
            world_->for_each_kept_fluid_gradient4_in(b, e, f);
            return;
        }
        for (size_t i = b; i < e; ++i) f(i, [&](auto&& g4) { world_->for_each_listed_fluid_gradient4(i, g4); });
    }
    /// Calls f(b, grad_i W_ib) for every boundary neighbour b.
    template <class F>
    void for_boundary(size_t i, F&& f) const { world_->for_each_listed_boundary_gradient(i, f); }

    /// Bytes held (none: the lists are the world's and counted there).
    size_t memory_bytes() const { return 0; }

private:
    const World<D>* world_ = nullptr;
};

/// The common start of a projection solver's step: re-sort, neighbour lists and density, the blow-up check,
/// the non-pressure accelerations and dt (the CFL condition, at most `limit` (s), evened out
/// to land on dt_cap (s) from now: landing_dt, pressure_solver.h). Returns
/// false with `early` set when the step ends there (a blow-up, reported with the mean compression in
/// `report`, or dt below solver.dt_min). The CFL condition includes the speed of `steady_pressure` (Pa, the
/// solver's warm-started part: steady_pressure_speed), which on a run's first step starts hydrostatic, as
/// does the fluid pressure (hydrostatic_start.h). `dt_free` (s) is the step the CFL condition allows.
template <int D>
bool begin_projection_step(World<D>& w, NeighborList<D>& list, double limit, double dt_cap, double& dt, double& dt_free,
                           SolverReport& report, StepResult& early, std::vector<float>& steady_pressure) {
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
    if (w.steps == 0) {
        hydrostatic_start_pressure(w);
        std::copy(w.fluid.p.begin(), w.fluid.p.begin() + static_cast<std::ptrdiff_t>(w.owned_count()), steady_pressure.begin());
    }
    dt_free = allowed_dt(w, 0.0, hydrostatic_speed(w));
    dt = landing_dt(std::min(dt_free, limit), dt_cap);
    if (dt < w.def.solver.dt_min) {
        early = integrate_step(w, dt);  // reports the too-short step
        return false;
    }
    return true;
}

}  // namespace rivulet

// A time-step limit driven by the pressure solver's convergence, for the iterative solvers (DFSPH, IISPH, PCISPH).
//
//     ConvergenceDtLimit limit;                               // a member of the solver
//     const double dt = landing_dt(std::min(dt_free, limit.limit()), dt_cap);   // the step's dt
//     ... solve ...
//     limit.record(world.def.solver, dt, converged, iterations);
//
// The CFL condition bounds dt by particle speed only. A Jacobi pressure solve carries pressure about one
// support radius per iteration, so a column of N particle layers needs many steps to build its pressure;
// with long steps it compresses faster than the solve can push back. The rule here: a step whose solve ends
// at solver.max_iterations short of its tolerance halves the longest step allowed for the next steps, and
// every step that converges in at most a quarter of solver.max_iterations lets it grow by 10% until it no
// longer binds (above solver.dt_max). Scenes whose solves converge are unchanged to the bit. Letting the
// solver's convergence choose the step is the idea of Ihmsen, Akinci, Gissler & Teschner (2010), "Boundary
// handling and adaptive time-stepping for PCISPH", VRIPHYS; the rule and its factors are ours
// (docs/solvers.md, Time stepping). solver.adaptive_dt = false turns it off.
//
// A converged solve does not make a long step safe at fine resolution (the solve linearises the density
// change over the step), so a solver may also call record_compression() with the largest compression at a
// step's start: above kMaxCompression, and larger than at the last step's start, the limit falls as after
// an unconverged solve.
#pragma once
#include <algorithm>
#include <limits>
#include <string>

#include "carried_state.h"

#include "simulation_def.h"

namespace rivulet {

/// The longest step an iterative solver may take after its recent solves (see the file comment).
class ConvergenceDtLimit {
public:
    /// Factor on the step's dt after a solve that did not converge.
    static constexpr double kShrink = 0.5;
    /// Shortest limit, as a fraction of solver.dt_max: a solve that no step length lets converge (a start
    /// compressed beyond what one step may correct, pressure_solver.h's start_density) costs at most 16x
    /// the steps instead of shrinking dt to solver.dt_min.
    static constexpr double kFloor = 1.0 / 16.0;
    /// Growth of the limit per step that converged in at most max_iterations / 4 iterations.
    static constexpr double kGrow = 1.1;

    /// The present limit (s); +infinity when none binds.
    double limit() const { return limit_; }
    /// Largest single compression (max rho_i / rho0 - 1) at a step's start above which, when it grew since
    /// the last step, the step is shortened (see record_compression()).
    static constexpr double kMaxCompression = 0.10;
    /// Records the largest compression at the start of the coming step, before limit() is read: above
    /// kMaxCompression and above the last call's, the limit falls to kShrink times the last step dt_last
    /// (s), as after a solve that did not converge.
    void record_compression(const SolverDef& s, double dt_last, double largest) {
        if (s.adaptive_dt && dt_last > 0.0 && largest > kMaxCompression && largest > last_largest_) {
            limit_ = std::max(kShrink * dt_last, kFloor * s.dt_max);
        }
        last_largest_ = largest;
    }
    /// Records the step just solved: its length dt (s), whether its pressure solve met its tolerance, and
    /// the iterations it took.
    void record(const SolverDef& s, double dt, bool converged, int iterations) {
        if (!s.adaptive_dt) {
            limit_ = kNone;
        } else if (!converged) {
            limit_ = std::max(kShrink * dt, kFloor * s.dt_max);
        } else if (limit_ != kNone && 4 * iterations <= s.max_iterations) {
            limit_ *= kGrow;
            if (limit_ > s.dt_max) limit_ = kNone;
        }
    }

    /// Lists the limit's state for checkpoints (CarriedState), its names starting with `prefix`.
    void carried_state(CarriedState& s, const std::string& prefix) {
        s.scalar(prefix + "limit", limit_);
        s.scalar(prefix + "last_largest", last_largest_);
    }

private:
    static constexpr double kNone = std::numeric_limits<double>::infinity();
    double limit_ = kNone;
    double last_largest_ = 0.0;  // the largest compression record_compression() saw last
};

}  // namespace rivulet

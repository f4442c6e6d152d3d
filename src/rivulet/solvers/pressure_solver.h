// The pressure-solver interface and the registry of solvers by name.
//
// A solver owns the whole time step of a World: it calls the shared building blocks (neighbour search,
// density, non-pressure forces, integration) and enforces incompressibility its own way. Adding a solver
// means one new file named after its paper plus one line in solver_registry.cpp; nothing else changes.
//
//     const rivulet::SolverEntry* e = rivulet::find_solver("wcsph");
//     std::unique_ptr<rivulet::PressureSolver<2>> solver = e->make2(world);
//     rivulet::StepResult r = solver->step(world, time_to_next_frame);   // or +infinity: a free step
#pragma once
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "simulation.h"
#include "world.h"

namespace rivulet {

/// One pressure solver for D-dimensional worlds.
template <int D>
class PressureSolver {
public:
    virtual ~PressureSolver() = default;
    /// Advances the world by one step. dt_cap (s) is the time left to a time the steps must land on (an
    /// output time), +infinity for a free step; the step is at most dt_cap and evens out the steps before
    /// it (landing_dt). On failure the world keeps its last good state and the result says when and why.
    virtual StepResult step(World<D>& world, double dt_cap) = 0;
    /// What the last step did.
    SolverReport report() const { return report_; }
    /// Bytes the solver holds beyond the World (its neighbour lists and scratch arrays).
    virtual size_t memory_bytes() const { return 0; }
    /// Lists what the solver carries from one step to the next beyond its World attributes: its report and
    /// the scalars of carried_scalars().
    void carried_state(CarriedState& s) {
        s.scalar("report.iterations", report_.iterations);
        s.scalar("report.divergence_iterations", report_.divergence_iterations);
        s.scalar("report.density_error", report_.density_error);
        carried_scalars(s);
    }

protected:
    /// Lists the scalars the solver carries between steps (warm-start scales, step-length limits), each named
    /// once, "solvername.field"; per-particle state is a World attribute instead (World::add_attribute).
    virtual void carried_scalars(CarriedState&) {}

    SolverReport report_;
};

/// A registered solver: its name, a description and factories for 2D and 3D worlds.
struct SolverEntry {
    const char* name;         ///< Name used in scenes (`solver.name`).
    const char* description;  ///< One line with the method and its paper.
    std::unique_ptr<PressureSolver<2>> (*make2)(World<2>&);  ///< Factory for 2D.
    std::unique_ptr<PressureSolver<3>> (*make3)(World<3>&);  ///< Factory for 3D.
};

/// Largest share of a particle's present compression, as a fraction of rest density, that a
/// pressure-projection solver removes in one step (the velocity divergence is always removed in full).
inline constexpr float kMaxCorrectionPerStep = 0.01f;

/// The density a projection solver starts its prediction from: rho0 plus the present compression, at most
/// kMaxCorrectionPerStep rho0 (kg/m^3). A compressed start (pressure_wave_2d, 11%) is then relaxed over
/// several steps: relaxed Jacobi converges slowly on an error smooth over a large block (its lowest modes),
/// and removing it in one step blows every projection solver up in step 1. Used by DFSPH, and by PCISPH and
/// IISPH on their density correction (the steady pressure solved apart; docs/solvers.md).
inline float start_density(float rho, float rest_density) {
    return rest_density + std::min(rho - rest_density, kMaxCorrectionPerStep * rest_density);
}

/// Calls f(x_ij, r) for every site j of a full rest lattice at the world's spacing around a particle at
/// the origin that lies within the support radius (0 < r < H), in a fixed order: the prototype particle of
/// PCISPH's delta, DFSPH's and IISPH's free-surface test and PBF's constraint force mixing.
template <int D, class F>
void for_each_rest_lattice_neighbor(const World<D>& w, F&& f) {
    const int reach = static_cast<int>(std::ceil(w.c.H / w.c.spacing));
    for (int k = (D == 3 ? -reach : 0); k <= (D == 3 ? reach : 0); ++k)
        for (int j = -reach; j <= reach; ++j)
            for (int i = -reach; i <= reach; ++i) {
                const int idx[3] = {i, j, k};
                Vec<D> xij;
                for (int a = 0; a < D; ++a) xij[a] = static_cast<float>(idx[a]) * w.c.spacing;
                const float r = length(xij);
                if (r > 0.0f && r < w.c.H) f(xij, r);
            }
}

/// Sum of the capacities in bytes of the vectors given.
template <class... V>
size_t vector_bytes(const V&... v) {
    return (size_t{0} + ... + (v.capacity() * sizeof(typename V::value_type)));
}

/// All registered solvers, in the order they are presented to users.
const std::vector<SolverEntry>& solver_registry();
/// The entry for a name, or nullptr.
const SolverEntry* find_solver(const std::string& name);

/// Builds a failure result for the world's current time: "t = 0.1234 s (step 56): <cause>".
template <int D>
StepResult step_failure(const World<D>& world, const std::string& cause);

/// Largest compression max(0, rho/rho0 - 1) and the mean compression over fluid particles.
template <int D>
void density_error(const World<D>& world, double& average, double& maximum);

/// The blow-up check every solver makes on the step's summation density: "" when the largest compression
/// is within solver.blowup_density_error, else the cause ("density error 0.42 exceeds ..."). `average`
/// returns the mean compression.
template <int D>
std::string density_blowup(const World<D>& world, double& average);

/// The step to take when dt_free (s) is allowed and dt_cap (s) is left to a time the steps must land on
/// (+infinity: none): dt_cap when it is within reach, half of it when it is within two allowed steps, else
/// dt_free. The last two steps before an output time are then even (each over half the allowed step) instead
/// of a full step and a remainder as short as the arithmetic leaves it. A remainder step makes the projection
/// solvers' warm starts wrong by the ratio of two consecutive steps: measured on pressure_wave_2d_rest with
/// PCISPH and frames every 5 ms (dt_max 2 ms: steps of 2, 2 and 1 ms), the steady solve ended at
/// solver.max_iterations after every remainder step (196 times in 1 s). Evening out all the steps to a far
/// target instead (dt_cap / ceil(dt_cap / dt_free)) makes every step of a long Simulation::advance_to a
/// shortened one. Free steps (dt_cap = +infinity) are unchanged.
inline double landing_dt(double dt_free, double dt_cap) {
    // Within 1e-9 of dt_free counts as within reach: the time left after whole steps carries their rounding
    // (0.005 s less ten steps of 0.5 ms is not exactly 0.5 ms).
    if (!(dt_free * (1.0 + 1e-9) < dt_cap)) return dt_cap;  // lands in this step
    if (dt_cap <= 2.0 * dt_free) return 0.5 * dt_cap;  // the first of two even steps
    return dt_free;
}

/// A step shorter than this share of the step a solver allowed is a remainder step: one shortened to land on
/// an output time closer than half a step (landing_dt makes every other landing step longer). The projection
/// solvers scale their warm starts by dt_last / dt only after such a step: their pressures carry a part ~1/dt
/// (the removal of the last step's divergence or compression) that a remainder step makes large, but
/// scaled after every shorter-than-this step as well they lost a share of the steady pressure at every
/// frame and whenever the CFL step grew (see each solver).
constexpr double kRemainderStep = 0.5;

/// The shared end of every solver's step: checks the accelerations, chooses dt from the common limits and
/// the CFL condition dt <= cfl h / (signal_speed + v_max) (signal_speed = c0 for WCSPH, 0 for the
/// incompressible solvers), integrates with kick_drift and checks positions (undoing the step if bad).
template <int D>
StepResult finish_step(World<D>& world, double signal_speed, double dt_cap);

/// Checks accelerations and dt (against solver.dt_min), integrates with a fixed dt (symplectic Euler via
/// World::kick_drift), checks positions (undoing the step if bad) and advances time. For solvers that
/// choose dt before their pressure solve.
template <int D>
StepResult integrate_step(World<D>& world, double dt);

/// Records a completed step of length dt (s): advances time, dt and the step count; returns its result.
template <int D>
StepResult advance_clock(World<D>& world, double dt);

/// The time step the CFL and common conditions allow for the current accelerations (s):
/// dt <= cfl h / max(signal_speed + v_max, pressure_speed), pressure_speed (m/s) from hydrostatic_speed().
template <int D>
double allowed_dt(const World<D>& world, double signal_speed, double pressure_speed = 0.0);

/// sqrt(|g| H) (m/s), H the fluid's extent along gravity (highest minus lowest particle, over all ranks): the
/// speed of the hydrostatic pressure rho0 |g| H, an upper bound of a liquid's pressure at rest; with the
/// dynamic part rho v^2 / 2 (Bernoulli), whose speed is below v_max, it bounds the pressure of a free-surface
/// flow. The projection solvers make density and divergence implicit, not the particle-scale modes they do
/// not see, on which the pressure acts explicitly with a stiffness ~ p / (rho h^2): their stable step is
/// ~ h over this speed (docs/solvers.md, Time stepping). 0 without gravity.
template <int D>
double hydrostatic_speed(const World<D>& world);

/// density_blowup() and allowed_dt(world, signal_speed, pressure_speed) in one parallel pass (for a step that checks the density after the
/// non-pressure accelerations): returns the blow-up cause or "", the mean compression in `average` and the
/// allowed time step in `dt` (s), the same values as the two calls, and the largest single compression
/// max(rho_i / rho0 - 1, 0) in `largest`.
template <int D>
std::string density_blowup_and_allowed_dt(const World<D>& world, double signal_speed, double pressure_speed, double& average,
                                          double& dt, double& largest);

}  // namespace rivulet

// Validation of the DFSPH solver (Bender & Koschier 2015, 2017; issue 4): the shared solver cases of
// test_solver_cases.h with solver.name = "dfsph" (hydrostatic density at rest, Martin & Moyce front, 3D no
// leak / no explosion, closed-tank energy, convergence with the iteration limit), plus a 2D dam break against
// a box obstacle. Each case documents its tolerance where it is defined.
#include "test_solver_cases.h"

namespace {

using namespace rivulet_solver_cases;

TEST(SolverDfsph, HydrostaticTankDensityAtRest) { hydrostatic_case("dfsph"); }
// Layer pressure averaged over the settled window 0.6-1 s against the weight of the liquid above, at support
// ratio 2.5 (the core hydrostatic validation's; see hydrostatic_case). Measured (Release, 2 threads): worst
// layer 1.11% of rho g H (2% asked), 0 of 201 steps at solver.max_iterations, mean density error 0.063%,
// 3.2 density + 1.8 divergence iterations per step. Before the divergence warm start was left unsmoothed
// (dfsph_bender2015.cpp): 2.53% and 7 steps at the limit at ratio 2.5; at ratio 2 the floor-layer
// checkerboard, +5.8, -3.0, +4.6% in the first layers (docs/solvers.md, Known gaps).
TEST(SolverDfsph, HydrostaticTankPressureProfile) { hydrostatic_case("dfsph", 0.001, true); }
TEST(SolverDfsph, DamBreak2DMatchesMartinMoyce1952) { dam_break_2d_case("dfsph"); }
TEST(SolverDfsph, DamBreak3DNoLeakNoExplosion) { dam_break_3d_case("dfsph"); }
TEST(SolverDfsph, ClosedTankNeverGainsEnergy) { energy_case("dfsph"); }
TEST(SolverDfsph, MoreIterationsLowerTheDensityError) { convergence_case("dfsph"); }

TEST(SolverDfsph, NoLeakageNoExplosion2DWithObstacle) { obstacle_2d_case("dfsph"); }

// Steps shortened to land on output times (what `rivulet run` and the web page do every frame) must not
// disturb the next full step: the density solver's warm start (kappa ~ 1/dt^2) was applied unscaled over a
// step 100x longer and the dam break at 5 mm spacing blew up at t = 0.82 s (density error 0.42). Frames every 0.02 s
// to t = 2 s (past the impact on the far wall and the run-up).
TEST(SolverDfsph, ShortStepsAtOutputTimesDoNotBlowUp) {
    rivulet::SimulationDef def = rivulet_validation::dam_break_2d(0.146, 29, 0.4);
    def.particle_spacing = 0.005;  // scenes/dam_break_2d.json at --set particle_spacing=0.005
    def.fluid.viscosity.model = "artificial";
    def.fluid.viscosity.alpha = 0.02;
    def.solver.name = "dfsph";
    rivulet::ThreadPoolJobSystem pool(2);
    rivulet::Simulation sim(def, &pool);
    for (int frame = 1; frame <= 100; ++frame) {
        const rivulet::StepResult r = sim.advance_to(0.02 * frame);
        ASSERT_TRUE(r.ok) << r.message;
    }
    EXPECT_EQ(rivulet_validation::count_outside_domain(sim), 0u);
    EXPECT_LT(sim.stats().density_error_max, 0.1);
}

// The same, isolated: a settled tank (max speed ~0.02 m/s after 0.6 s), one step of 1 us, then free steps,
// against a control run of the same tank without the 1 us step (runs are deterministic, so the two are the
// same state up to the short step). The short step may not raise the largest speed of the next 20 steps above
// twice the control's: the tank is not exactly still at support ratio 2 (without the short step its largest
// speed rises from 0.015 to 0.027 m/s in those 20 steps, a slow oscillation that decays to 0.007 m/s by
// t = 2 s), so the short step's effect is measured against the tank itself, not against one instant's speed.
// Measured: 1.55 times the control (0.041 against 0.027 m/s); with the warm starts applied unscaled after
// the short step (the bug this guards against) 15 times.
TEST(SolverDfsph, TinyStepThenFullStepKeepsATankAtRest) {
    rivulet::SimulationDef def = hydrostatic_def("dfsph");
    rivulet::ThreadPoolJobSystem pool(2);
    rivulet::Simulation sim(def, &pool), control(def, &pool);
    ASSERT_TRUE(sim.advance_to(0.6).ok);
    ASSERT_TRUE(control.advance_to(0.6).ok);
    ASSERT_TRUE(sim.advance_to(sim.time() + 1e-6).ok);
    double fastest = 0.0, fastest_control = 0.0;
    for (int k = 0; k < 20; ++k) {
        const rivulet::StepResult r = sim.step();
        ASSERT_TRUE(r.ok) << r.message;
        ASSERT_TRUE(control.step().ok);
        fastest = std::max(fastest, sim.stats().max_speed);
        fastest_control = std::max(fastest_control, control.stats().max_speed);
    }
    std::printf("[dfsph tiny step] largest speed of the 20 steps after the 1 us step %.4f m/s, without it %.4f m/s\n",
                fastest, fastest_control);
    EXPECT_LT(fastest, 2.0 * std::max(fastest_control, 0.01));
}

TEST(SolverDfsph, RecomputedGradientFactorsGiveTheSameRun) { recomputed_gradients_case("dfsph"); }

}  // namespace

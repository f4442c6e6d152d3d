// Validation of the PCISPH (Solenthaler & Pajarola 2009) pressure solver (issue 4): the shared cases of test_solver_cases.h with
// solver.name = "pcisph". Resolutions are coarse (600 to 3200 particles in 2D, 2000 in 3D) so that each case
// runs in seconds to tens of seconds in Release on 2 cores; each case documents its tolerance.
#include "test_solver_cases.h"

namespace {

using namespace rivulet_solver_cases;

TEST(SolverPcisph, HydrostaticTankDensityAtRest) { hydrostatic_case("pcisph"); }
// Layer pressure averaged over the settled window 0.6-1 s against the weight of the liquid above, at support
// ratio 2.5 (see hydrostatic_case). Measured (Release, 2 threads), the same at 4ac6a3c and at 0a2dde7 (other
// float rounding in the viscosity pass): 1.08% of rho g H worst, 0 of 201 settled steps at
// solver.max_iterations, 2.0 correction + 1.0 steady iterations per step. Before the steady pressure was
// solved apart (one pressure warm-started at half): 2.29% and 34 of 202 steps at the limit (2.10% and 33 at
// 0a2dde7). See pcisph_solenthaler2009.cpp and docs/solvers.md.
TEST(SolverPcisph, HydrostaticTankPressureProfile) { hydrostatic_case("pcisph", 0.001, true); }
TEST(SolverPcisph, DamBreak2DMatchesMartinMoyce1952) { dam_break_2d_case("pcisph"); }
TEST(SolverPcisph, DamBreak3DNoLeakNoExplosion) { dam_break_3d_case("pcisph"); }
TEST(SolverPcisph, ClosedTankNeverGainsEnergy) { energy_case("pcisph"); }
TEST(SolverPcisph, MoreIterationsLowerTheDensityError) { convergence_case("pcisph"); }
// No particle enters the obstacle or the walls, largest single-particle compression below 10%. Measured
// 8.1% (0a2dde7) and 8.8% (4ac6a3c); 3.2% and 8.6% without the 1% per step cap on the corrected compression
// (start_density(), which lets pressure_wave_2d run). Before: 10.4% (10.2% at 0a2dde7), particles caught in
// the obstacle's lee corner at MPa pressures.
TEST(SolverPcisph, NoLeakageNoExplosion2DWithObstacle) { obstacle_2d_case("pcisph"); }

// Steps shortened to land on output times (what `rivulet run` and the web page do every frame), as DFSPH's
// test of the same name: frames every 0.02 s to t = 2 s of the 5 mm dam break. It guards the rescaling of
// the steady pressure's warm start by dt_last / dt; the previous version, with one pressure, ran it too.
TEST(SolverPcisph, ShortStepsAtOutputTimesDoNotBlowUp) {
    rivulet::SimulationDef def = rivulet_validation::dam_break_2d(0.146, 29, 0.4);
    def.particle_spacing = 0.005;  // scenes/dam_break_2d.json at --set particle_spacing=0.005
    def.fluid.viscosity.model = "artificial";
    def.fluid.viscosity.alpha = 0.02;
    def.solver.name = "pcisph";
    rivulet::ThreadPoolJobSystem pool(2);
    rivulet::Simulation sim(def, &pool);
    for (int frame = 1; frame <= 100; ++frame) {
        const rivulet::StepResult r = sim.advance_to(0.02 * frame);
        ASSERT_TRUE(r.ok) << r.message;
    }
    EXPECT_EQ(rivulet_validation::count_outside_domain(sim), 0u);
    EXPECT_LT(sim.stats().density_error_max, 0.1);
}

// The same, isolated (DFSPH's TinyStepThenFullStepKeepsATankAtRest): a settled tank, one step of 1 us, then
// 20 free steps against a control run without the short step; the largest speed may not exceed twice the
// control's. The density correction of a step shorter than the CFL step removes only dt / dt_free of the
// present compression: without that, measured 2.15 m/s against the control's 0.039 m/s (55x); with it 0.75x
// (0a2dde7) and 1.15x (4ac6a3c).
TEST(SolverPcisph, TinyStepThenFullStepKeepsATankAtRest) {
    rivulet::SimulationDef def = hydrostatic_def("pcisph");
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
    std::printf("[pcisph tiny step] largest speed of the 20 steps after the 1 us step %.4f m/s, without it %.4f m/s\n",
                fastest, fastest_control);
    EXPECT_LT(fastest, 2.0 * std::max(fastest_control, 0.01));
}

}  // namespace

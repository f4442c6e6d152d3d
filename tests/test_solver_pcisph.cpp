// Validation of the PCISPH (Solenthaler & Pajarola 2009) pressure solver: the shared cases of test_solver_cases.h with
// solver.name = "pcisph". Resolutions are coarse (600 to 3200 particles in 2D, 2000 in 3D) so that each case
// runs in seconds to tens of seconds in Release on 2 cores; each case documents its tolerance.
#include "test_solver_cases.h"

namespace {

using namespace rivulet_solver_cases;

TEST(SolverPcisph, HydrostaticTankDensityAtRest) { hydrostatic_case("pcisph"); }
// Layer pressure averaged over the settled window 0.6-1 s against the weight of the liquid above, at support
// ratio 2.5 (see hydrostatic_case; 2% of rho g H asked). Measured (Release, 2 threads, five runs pooled):
// 0.95% worst, slope -0.06%; the first run 0 of 223 settled steps at solver.max_iterations
// (pcisph_solenthaler2009.cpp, docs/solvers.md).
TEST(SolverPcisph, HydrostaticTankPressureProfile) { hydrostatic_case("pcisph", 0.001, true); }
TEST(SolverPcisph, DamBreak2DMatchesMartinMoyce1952) { dam_break_2d_case("pcisph"); }
TEST(SolverPcisph, DamBreak3DNoLeakNoExplosion) { dam_break_3d_case("pcisph"); }
TEST(SolverPcisph, ClosedTankNeverGainsEnergy) { energy_case("pcisph"); }
TEST(SolverPcisph, MoreIterationsLowerTheDensityError) { convergence_case("pcisph"); }
// No particle enters the obstacle or the walls, largest single-particle compression below 10%. Measured
// 8.1-8.8% under two float roundings of the viscosity pass; the 1% per step cap on the corrected
// compression (start_density()) relaxes a particle hit by the surge over several steps.
TEST(SolverPcisph, NoLeakageNoExplosion2DWithObstacle) { obstacle_2d_case("pcisph"); }

// Frames landing on output times (short_steps_case, test_solver_cases.h) and the isolated 1 us step against
// a control run (tiny_step_case).
TEST(SolverPcisph, ShortStepsAtOutputTimesDoNotBlowUp) { short_steps_case("pcisph"); }
TEST(SolverPcisph, TinyStepThenFullStepKeepsATankAtRest) { tiny_step_case("pcisph"); }

// The shipped hydrostatic_2d and four variants (deep_tank_case; limit sqrt(2 g dx) = 0.28 m/s). Measured:
// largest speed over 1.5-2 s 0.0055 (shipped), 0.0325 (3.99 mm), 0.0146 m/s (g x (1 + 1e-6)), 0.086 and
// 0.068 m/s with the wall gap (4.01, 4.02 mm).
TEST(SolverPcisph, DeepTankAtRestStaysAtRest) { deep_tank_case("pcisph"); }

// The validation tank at support ratio 2 and four round-off variants (default_support_tank_case; limit
// 0.38 m/s). Measured: largest speed over 1.5-2 s 0.033-0.061 m/s.
TEST(SolverPcisph, DefaultSupportTankAtRestStaysAtRest) { default_support_tank_case("pcisph"); }

// pressure_wave_2d's compressed start (compressed_start_case): start_density()'s 1% per step cap keeps it
// from blowing up in step 1.
TEST(SolverPcisph, CompressedStartDoesNotBlowUp) { compressed_start_case("pcisph"); }

// deep_column_case at a / 142 (1.03 mm, 284 layers, 40,000 particles): at 2 ms steps PCISPH blows up here
// without the step limit of solvers/convergence_dt.h (t = 0.011 s, step 6).
TEST(SolverPcisph, DeepColumnAtLongStepsDoesNotBlowUp) { deep_column_case("pcisph", 142); }

// solver.pressure_gradient = "corrected" (gradient_correction_bonet1999.h), as for DFSPH
// (test_solver_dfsph.cpp): the tank at support ratio 2 and the shared cases. Measured (Release, 2 threads,
// five runs pooled): slope -0.08% and worst layer 1.59% of rho g H, against +1.59% and 1.94% with
// "symmetric" (which fails the 1% slope bound); livelier at rest: the deep tank's variants 0.013-0.26 m/s
// (limit 0.28; "symmetric": 0.006-0.086), the box obstacle's largest single compression 18.6% (bound 20%).
TEST(SolverPcisphCorrectedGradient, HydrostaticTankPressureAtSupportRatio2) {
    hydrostatic_case("pcisph/corrected", 0.001, true, 2.0, 0.01);
}
TEST(SolverPcisphCorrectedGradient, HydrostaticTankDensityAtRest) { hydrostatic_case("pcisph/corrected"); }
TEST(SolverPcisphCorrectedGradient, DamBreak2DMatchesMartinMoyce1952) { dam_break_2d_case("pcisph/corrected"); }
TEST(SolverPcisphCorrectedGradient, DamBreak3DNoLeakNoExplosion) { dam_break_3d_case("pcisph/corrected"); }
TEST(SolverPcisphCorrectedGradient, ClosedTankNeverGainsEnergy) { energy_case("pcisph/corrected"); }
TEST(SolverPcisphCorrectedGradient, NoLeakageNoExplosion2DWithObstacle) { obstacle_2d_case("pcisph/corrected"); }
TEST(SolverPcisphCorrectedGradient, ShortStepsAtOutputTimesDoNotBlowUp) { short_steps_case("pcisph/corrected"); }
TEST(SolverPcisphCorrectedGradient, CompressedStartDoesNotBlowUp) { compressed_start_case("pcisph/corrected"); }
TEST(SolverPcisphCorrectedGradient, DeepTankAtRestStaysAtRest) { deep_tank_case("pcisph/corrected"); }

}  // namespace

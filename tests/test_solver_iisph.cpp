// Validation of the IISPH (Ihmsen et al. 2014) pressure solver: the shared cases of test_solver_cases.h with
// solver.name = "iisph". Resolutions are coarse (600 to 3200 particles in 2D, 2000 in 3D) so that each case
// runs in seconds to tens of seconds in Release on 2 cores; each case documents its tolerance.
#include "test_solver_cases.h"

#include <cstdio>

namespace {

using namespace rivulet_solver_cases;

// Measured (Release, 2 threads): 12.2 correction + 1.0 steady iterations per settled step (at most 17), 0
// steps at the limit.
TEST(SolverIisph, HydrostaticTankDensityAtRest) { hydrostatic_case("iisph"); }
// Layer pressure averaged over the settled window 0.6-1 s against the weight of the liquid above, at support
// ratio 2.5 (the core hydrostatic validation's; see hydrostatic_case). Measured (five runs pooled): worst
// layer 1.05% of rho g H (2% asked), slope -0.07%. At ratio 2 a layer checkerboard above the floor (+2.6 /
// +0.9 / +2.9 / +0.2 / +2.8% in layers 1-5) exceeds 2% (docs/solvers.md, Known gaps), hence ratio 2.5.
TEST(SolverIisph, HydrostaticTankPressureProfile) { hydrostatic_case("iisph", 0.001, true); }
// Measured: front 5.8% worst (10% asked), 3.4 correction + 4.8 steady iterations per step.
TEST(SolverIisph, DamBreak2DMatchesMartinMoyce1952) { dam_break_2d_case("iisph"); }
TEST(SolverIisph, DamBreak3DNoLeakNoExplosion) { dam_break_3d_case("iisph"); }
TEST(SolverIisph, ClosedTankNeverGainsEnergy) { energy_case("iisph"); }
// Measured: 1, 3, 9 iterations give 0.1094%, 0.1079%, 0.1050%; the tolerance is met in 23.
TEST(SolverIisph, MoreIterationsLowerTheDensityError) { convergence_case("iisph"); }
// No particle enters the obstacle or the walls; the largest single-particle compression must stay below
// 10%. The case is chaotic for IISPH: with the source terms perturbed by up to +-3e-6 relative (nine runs)
// it spans 4.61-12.71% (one run above 10%); unperturbed 7.13% (iisph_ihmsen2014.cpp).
TEST(SolverIisph, NoLeakageNoExplosion2DWithObstacle) { obstacle_2d_case("iisph"); }

// Frames landing on output times (short_steps_case, test_solver_cases.h): fails (density error ~1 at t =
// 0.16 s) if a step shortened to land on an output time corrects the whole present error.
TEST(SolverIisph, ShortStepsAtOutputTimesDoNotBlowUp) { short_steps_case("iisph"); }
// The isolated 1 us step against a control run (tiny_step_case; the bound is 2 x max(control, 0.01 m/s)).
// Measured: 0.0245 against 0.0326 m/s; 0.98x to 1.32x with the sources perturbed by +-1e-6 to 3e-6
// relative.
TEST(SolverIisph, TinyStepThenFullStepKeepsATankAtRest) { tiny_step_case("iisph"); }

// The shipped hydrostatic_2d and its variants (deep_tank_case: limit sqrt(2 g dx) = 0.28 m/s, no particle
// more than half a spacing past a wall plane). Measured: largest speed over 1.5-2 s 0.0150 (shipped),
// 0.0225 (3.99 mm), 0.0114 m/s (g x (1 + 1e-6)), the wall-gap variants 0.0754 and 0.0729 m/s; mean density
// below y = 0.15 m 0.9991-1.0005 of rest; the 3.98 mm tank of the CLI sweep reaches 0.155 m/s. Shipped: 2.2
// correction + 1.8 steady iterations per step (`rivulet run hydrostatic_2d --set solver.name=iisph`: 5 s).
TEST(SolverIisph, DeepTankAtRestStaysAtRest) { deep_tank_case("iisph"); }

// The validation tank at support ratio 2 and four round-off variants (default_support_tank_case; limit
// 0.38 m/s). Measured: largest speed over 1.5-2 s 0.040-0.047 m/s.
TEST(SolverIisph, DefaultSupportTankAtRestStaysAtRest) { default_support_tank_case("iisph"); }

// pressure_wave_2d's compressed start (compressed_start_case): its largest speed to 0.3 s is printed by the
// case (to 2 s: 1.96 m/s).
TEST(SolverIisph, CompressedStartDoesNotBlowUp) { compressed_start_case("iisph"); }

// A column 200 layers deep at the default 2 ms steps (deep_column_case; the step limit of
// solvers/convergence_dt.h keeps it from blowing up).
TEST(SolverIisph, DeepColumnAtLongStepsDoesNotBlowUp) { deep_column_case("iisph"); }

TEST(SolverIisph, RecomputedGradientFactorsGiveTheSameRun) { recomputed_gradients_case("iisph"); }

// solver.chebyshev_rho (the Chebyshev weights of Wang 2015, solvers/chebyshev_wang2015.h, on both relaxed Jacobi
// solves) on a column 60 layers deep (the Martin & Moyce tank, 7,200 particles) from rest to t = 0.05 s, as
// SolverDfsph.ChebyshevAccelerationCutsTheIterationsOfADeepColumn: the same tolerances in about half the
// iterations, correction and steady solves counted together. Measured: 563 + 841 iterations in 87 steps
// plain against 317 + 344 in 87 accelerated (0.47). The bound 0.6 leaves room for rounding-level
// changes of either run and fails when the acceleration is lost (1.0). Both runs must end within 2x the
// solver's tolerance (as deep_column_case), and reach t = 0.05 s.
TEST(SolverIisph, ChebyshevAccelerationHalvesTheIterationsOfADeepColumn) {
    const DeepColumnIterations plain = deep_column_iterations("iisph", 0.0);
    const DeepColumnIterations accelerated = deep_column_iterations("iisph", 0.95);
    const double ratio = static_cast<double>(accelerated.iterations + accelerated.second_iterations) /
                         static_cast<double>(plain.iterations + plain.second_iterations);
    std::printf("[iisph chebyshev] deep column to t = 0.05 s: %ld correction + %ld steady iterations in %ld steps "
                "plain, %ld + %ld in %ld steps with rho = 0.95 (%.2f); mean compression at the end %.3f%% and %.3f%%\n",
                plain.iterations, plain.second_iterations, plain.steps, accelerated.iterations,
                accelerated.second_iterations, accelerated.steps, ratio, 100.0 * plain.end_error,
                100.0 * accelerated.end_error);
    EXPECT_LE(ratio, 0.6);
}

// solver.pressure_gradient = "corrected" (gradient_correction_bonet1999.h), as for DFSPH and PCISPH: the tank
// at support ratio 2 and the shared cases. Measured (Release, 2 threads, five runs pooled): slope -0.04% and
// worst layer 1.29% of rho g H, against +1.77% and 1.97% with "symmetric" (which fails the slope bound); 3D
// dam break energy at most +0.44% of E0 (1% asked); the deep tank's variants 0.010-0.27 m/s (limit 0.28; "symmetric":
// 0.011-0.075).
TEST(SolverIisphCorrectedGradient, HydrostaticTankPressureAtSupportRatio2) {
    hydrostatic_case("iisph/corrected", 0.001, true, 2.0, 0.01);
}
TEST(SolverIisphCorrectedGradient, HydrostaticTankDensityAtRest) { hydrostatic_case("iisph/corrected"); }
TEST(SolverIisphCorrectedGradient, DamBreak2DMatchesMartinMoyce1952) { dam_break_2d_case("iisph/corrected"); }
TEST(SolverIisphCorrectedGradient, DamBreak3DNoLeakNoExplosion) { dam_break_3d_case("iisph/corrected"); }
TEST(SolverIisphCorrectedGradient, ClosedTankNeverGainsEnergy) { energy_case("iisph/corrected"); }
TEST(SolverIisphCorrectedGradient, NoLeakageNoExplosion2DWithObstacle) { obstacle_2d_case("iisph/corrected"); }
TEST(SolverIisphCorrectedGradient, ShortStepsAtOutputTimesDoNotBlowUp) { short_steps_case("iisph/corrected"); }
TEST(SolverIisphCorrectedGradient, CompressedStartDoesNotBlowUp) { compressed_start_case("iisph/corrected"); }
TEST(SolverIisphCorrectedGradient, DeepTankAtRestStaysAtRest) { deep_tank_case("iisph/corrected"); }

}  // namespace

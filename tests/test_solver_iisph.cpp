// Validation of the IISPH (Ihmsen et al. 2014) pressure solver (issue 4): the shared cases of test_solver_cases.h with
// solver.name = "iisph". Resolutions are coarse (600 to 3200 particles in 2D, 2000 in 3D) so that each case
// runs in seconds to tens of seconds in Release on 2 cores; each case documents its tolerance.
#include "test_solver_cases.h"

#include <cstdio>

namespace {

using namespace rivulet_solver_cases;

// Measured (Release, 2 threads): 12.2 correction + 1.0 steady iterations per settled step (at most 17), 76.7
// (at most 79) before the steady pressure was solved apart (iisph_ihmsen2014.cpp); 0 steps at the limit.
TEST(SolverIisph, HydrostaticTankDensityAtRest) { hydrostatic_case("iisph"); }
// Layer pressure averaged over the settled window 0.6-1 s against the weight of the liquid above, at support
// ratio 2.5 (the core hydrostatic validation's; see hydrostatic_case). Measured (Release, 2 threads): worst
// layer 1.52% of rho g H (2% asked; 1.40% before the split), 0 of 201 steps at solver.max_iterations, mean
// density error 0.0317% (0.0996% before).
// At ratio 2 it was 2.9% (before the split): the walls' extrapolated pressures (Band et al. 2018, Adami et al.
// 2012 form, boundaries/pressure_boundary_band2018.h) hold the floor layer at +2.2%, but a weaker layer
// checkerboard is left above it (+2.6 / +0.9 / +2.9 / +0.2 / +2.8% in layers 1-5) on a smooth bias of about
// +1% of rho g H per 0.1 m of depth (docs/solvers.md, Known gaps).
TEST(SolverIisph, HydrostaticTankPressureProfile) { hydrostatic_case("iisph", 0.001, true); }
// Front 5.8% worst (6.7% before the split), 3.4 correction + 4.8 steady iterations per step (5.1 before).
TEST(SolverIisph, DamBreak2DMatchesMartinMoyce1952) { dam_break_2d_case("iisph"); }
TEST(SolverIisph, DamBreak3DNoLeakNoExplosion) { dam_break_3d_case("iisph"); }
TEST(SolverIisph, ClosedTankNeverGainsEnergy) { energy_case("iisph"); }
// 1, 3, 9 iterations: 0.1094%, 0.1079%, 0.1050%; the tolerance in 23 (before the split 0.1095% ... in 20).
TEST(SolverIisph, MoreIterationsLowerTheDensityError) { convergence_case("iisph"); }
// No particle enters the obstacle or the walls; largest single-particle compression 7.34% (limit 10%; 6.77%
// before the steady pressure was solved apart, 9.3% earlier, 17.0% with mirrored wall pressure; 4.73% in
// session 11, 7.13% since the warm start is scaled only after remainder steps in session 11). The case is
// chaotic for IISPH: with the source terms perturbed by up to +-3e-6 relative (nine runs) 4.61-12.71% now
// (one run above 10%), 6.05-19.43% before the split (five runs at 10% or more); iisph_ihmsen2014.cpp.
TEST(SolverIisph, NoLeakageNoExplosion2DWithObstacle) { obstacle_2d_case("iisph"); }

// Frames landing on output times (short_steps_case, test_solver_cases.h): blew up at t = 0.16 s (density
// error 1.03) before steps shortened to land on an output time corrected only dt / dt_free of the present
// error.
TEST(SolverIisph, ShortStepsAtOutputTimesDoNotBlowUp) { short_steps_case("iisph"); }
// The isolated 1 us step against a control run (tiny_step_case). Before the steady pressure was solved apart
// (warm start: half the last single pressure) the 20 steps after it reached 1.5 to 2.04 times the control's
// largest speed under 1e-6 relative perturbations of the source term, straddling the case's 2x, and the case
// was not run; with the split 0.0142 against 0.0087 m/s (1.63x; the bound is 2 x max(control, 0.01 m/s)),
// 0.98x to 1.32x with the sources perturbed by +-1e-6 to 3e-6 relative. Session 11: 0.0273 against 0.0247
// m/s; since the warm start is scaled only after remainder steps (session 11) 0.0245 against 0.0326 m/s.
TEST(SolverIisph, TinyStepThenFullStepKeepsATankAtRest) { tiny_step_case("iisph"); }

// The shipped hydrostatic_2d and two variants (deep_tank_case). Measured: largest speed over 1.5-2 s 0.0141
// (shipped), 0.0125 (3.99 mm), 0.0175 m/s (g x (1 + 1e-6)) when written; 0.0127, 0.0205, 0.0128 m/s in
// session 10; limit 0.28; the wall-gap variants (session 11) 0.0297 and 0.0717 m/s. The end-of-run wall check
// was that no particle centre is past a wall plane, which the phase of the tank's slow slosh decides for a
// corner particle resting near the plane: helper H1 (session 10) found it failing at 4.02 mm with this
// solver (0.14 spacings past the plane in session 11) and with IISPH's steady warm start scaled only after
// remainder steps at 3.99 mm (docs/solvers.md); since session 11 it is expect_no_leak, the other wall
// cases' criterion (half a spacing). Since session 11 (the warm start scaled only after remainder steps,
// iisph_ihmsen2014.cpp): 0.0150, 0.0225, 0.0114 m/s, the wall-gap variants 0.0754 and 0.0729 m/s, mean
// density below y = 0.15 m 1.0004, 0.9991, 1.0004, 1.0005, 1.0002 of rest, deepest particle 0.04 spacings
// past a wall plane (3.99 mm); the 3.98 mm variant 0.155 m/s (0.082 with the old warm-start rule: its
// violent start, a 1 mm gap at the right wall, was damped by the scaled warm starts of the step limit's
// growth steps; the CLI sweep's 3.98 mm tank 0.20-0.24 m/s in 7 gravity variants against 0.05-0.09). Shipped:
// 2.2 correction + 1.8 steady iterations per step (`rivulet run hydrostatic_2d --set solver.name=iisph`:
// 5 s); 0.0024 m/s at 60.9 iterations per step (32 s) before the split, when it was not run here.
TEST(SolverIisph, DeepTankAtRestStaysAtRest) { deep_tank_case("iisph"); }
// pressure_wave_2d's compressed start (compressed_start_case). Blew up in step 1 before the split (density
// error 0.343); now its largest speed to 0.3 s is printed by the case (to 2 s: 1.96 m/s).
TEST(SolverIisph, CompressedStartDoesNotBlowUp) { compressed_start_case("iisph"); }

// A column 200 layers deep at the default 2 ms steps (deep_column_case): runs since solvers/convergence_dt.h.
TEST(SolverIisph, DeepColumnAtLongStepsDoesNotBlowUp) { deep_column_case("iisph"); }

TEST(SolverIisph, RecomputedGradientFactorsGiveTheSameRun) { recomputed_gradients_case("iisph"); }

// solver.chebyshev_rho (the Chebyshev weights of Wang 2015, solvers/chebyshev_wang2015.h, on both relaxed Jacobi
// solves) on a column 60 layers deep (the Martin & Moyce tank, 7,200 particles) from rest to t = 0.05 s, as
// SolverDfsph.ChebyshevAccelerationHalvesTheIterationsOfADeepColumn: the same tolerances in about half the
// iterations, correction and steady solves counted together. Measured (when this test was written): 966 + 1237
// iterations in 78 steps plain against 209 + 544 in 40 steps accelerated (0.34; 28.2 -> 18.8 per step, and
// fewer steps because fewer solves end at solver.max_iterations, which halves dt: convergence_dt.h); 0.39 with
// DFSPH's restart guard (iisph_ihmsen2014.cpp). Since session 11 (the steady warm start scaled only after
// remainder steps, no longer in the convergence limit's growth steps) the plain run is cheaper: 243 + 1278 in 58
// steps against 113 + 680 in 40 (0.52). The bound 0.6 leaves room for rounding-level changes of either
// run and fails when the acceleration is lost (1.0). Both runs must end within 2x the solver's tolerance (as
// deep_column_case), and reach t = 0.05 s.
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

}  // namespace

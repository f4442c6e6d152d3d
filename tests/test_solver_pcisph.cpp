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

// Frames landing on output times (short_steps_case, test_solver_cases.h) and the isolated 1 us step against
// a control run (tiny_step_case).
TEST(SolverPcisph, ShortStepsAtOutputTimesDoNotBlowUp) { short_steps_case("pcisph"); }
TEST(SolverPcisph, TinyStepThenFullStepKeepsATankAtRest) { tiny_step_case("pcisph"); }

// The shipped hydrostatic_2d and four variants (deep_tank_case). Measured: largest speed over 1.5-2 s 0.052
// (shipped), 0.022 (3.99 mm), 0.039 m/s (g x (1 + 1e-6)) when written; 0.0055, 0.0325, 0.0146 in session 11,
// and 0.086 and 0.068 m/s with the wall gap (4.01, 4.02 mm); limit 0.28. Shipped: 0.085 m/s with the walls'
// hydrostatic pressure clamped at p_b >= p_i.
TEST(SolverPcisph, DeepTankAtRestStaysAtRest) { deep_tank_case("pcisph"); }

// pressure_wave_2d's compressed start (compressed_start_case): runs since start_density()'s 1% per step cap.
TEST(SolverPcisph, CompressedStartDoesNotBlowUp) { compressed_start_case("pcisph"); }

// deep_column_case at a / 142 (1.03 mm, 284 layers, 40,000 particles): PCISPH ran the a / 100 column at 2 ms
// steps and blew up at this spacing without solvers/convergence_dt.h (t = 0.011 s, step 6).
TEST(SolverPcisph, DeepColumnAtLongStepsDoesNotBlowUp) { deep_column_case("pcisph", 142); }

}  // namespace

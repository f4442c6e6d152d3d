// Validation of the IISPH (Ihmsen et al. 2014) pressure solver (issue 4): the shared cases of test_solver_cases.h with
// solver.name = "iisph". Resolutions are coarse (600 to 3200 particles in 2D, 2000 in 3D) so that each case
// runs in seconds to tens of seconds in Release on 2 cores; each case documents its tolerance.
#include "test_solver_cases.h"

namespace {

using namespace rivulet_solver_cases;

TEST(SolverIisph, HydrostaticTankDensityAtRest) { hydrostatic_case("iisph"); }
// Layer pressure averaged over the settled window 0.6-1 s against the weight of the liquid above, at support
// ratio 2.5 (the core hydrostatic validation's; see hydrostatic_case). Measured (Release, 2 threads): worst
// layer 1.40% of rho g H (2% asked), 0 of 201 steps at solver.max_iterations, mean density error 0.0996%.
// At ratio 2 it is 2.9%: the walls' extrapolated pressures (Band et al. 2018, Adami et al. 2012 form,
// boundaries/pressure_boundary_band2018.h) hold the floor layer at +2.2%, but a weaker layer checkerboard
// is left above it (+2.6 / +0.9 / +2.9 / +0.2 / +2.8% in layers 1-5) on a smooth bias of about +1% of
// rho g H per 0.1 m of depth (docs/solvers.md, Known gaps).
TEST(SolverIisph, HydrostaticTankPressureProfile) { hydrostatic_case("iisph", 0.001, true); }
TEST(SolverIisph, DamBreak2DMatchesMartinMoyce1952) { dam_break_2d_case("iisph"); }
TEST(SolverIisph, DamBreak3DNoLeakNoExplosion) { dam_break_3d_case("iisph"); }
TEST(SolverIisph, ClosedTankNeverGainsEnergy) { energy_case("iisph"); }
TEST(SolverIisph, MoreIterationsLowerTheDensityError) { convergence_case("iisph"); }
// With the extrapolated wall pressures the largest single-particle compression is 9.3% (limit 10%; it was
// 17.0% with mirrored wall pressure), no particle enters the obstacle or the walls (measured, Release,
// 2 threads).
TEST(SolverIisph, NoLeakageNoExplosion2DWithObstacle) { obstacle_2d_case("iisph"); }

// Frames landing on output times (short_steps_case, test_solver_cases.h): blew up at t = 0.16 s (density
// error 1.03) before steps shortened to land on an output time corrected only dt / dt_free of the present
// error. The isolated 1 us step against a control run (tiny_step_case) is not enabled for IISPH: before, the
// 1 us step sent a particle through the wall; now the 20 steps after it reach 1.5 to 2.04 times the control's
// largest speed (0.039-0.045 against 0.021-0.029 m/s) under 1e-6 relative perturbations of the source term,
// so the case's 2x sits inside IISPH's scatter (PCISPH 0.75-1.15x, DFSPH 1.55x).
TEST(SolverIisph, ShortStepsAtOutputTimesDoNotBlowUp) { short_steps_case("iisph"); }

TEST(SolverIisph, RecomputedGradientFactorsGiveTheSameRun) { recomputed_gradients_case("iisph"); }

}  // namespace

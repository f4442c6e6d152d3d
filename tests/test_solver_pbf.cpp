// Validation of the PBF solver (Macklin & Mueller 2013): the shared solver cases of
// test_solver_cases.h with solver.name = "pbf" (hydrostatic density at rest at PBF's usual 1% operating point,
// Martin & Moyce front, 3D no leak / no explosion, closed-tank energy, a box obstacle). Each case documents
// its tolerance where it is defined.
#include "test_solver_cases.h"

namespace {

using namespace rivulet_solver_cases;

// PBF is a position-level Jacobi solver without warm start: at 0.1% a 40-layer column takes more than 100
// iterations per step; the tank is judged at 1%, its usual operating point (Macklin & Mueller use 2 to 4
// iterations), where it takes 16.
TEST(SolverPbf, HydrostaticTankDensityAtRest) { hydrostatic_case("pbf", 0.01); }
// Layer pressure averaged over the settled window 0.6-1 s against the weight of the liquid above (with the
// fluid's own density; the tank runs at solver.max_density_error = 1%), at support ratio 2.5 (the core
// hydrostatic validation's; see hydrostatic_case). Measured (Release, 2 threads, five runs pooled): worst
// layer 1.70% of rho g H (2% asked), slope +0.59%; the first run 0 of 201 steps at solver.max_iterations.
// At ratio 2: +2.4% in the second layer from the floor (floor +1.7%, then +0.4%, +2.0%, +1.9%; within 0.8%
// above y = 5 cm). At
// solver.max_density_error 0.3% the floor layers alternate +7% / -3% (ratio 2), and at 0.1% the solver needs
// more than 100 iterations per step.
TEST(SolverPbf, HydrostaticTankPressureProfile) { hydrostatic_case("pbf", 0.01, true); }
TEST(SolverPbf, DamBreak2DMatchesMartinMoyce1952) { dam_break_2d_case("pbf"); }
TEST(SolverPbf, DamBreak3DNoLeakNoExplosion) { dam_break_3d_case("pbf"); }
TEST(SolverPbf, ClosedTankNeverGainsEnergy) { energy_case("pbf"); }
TEST(SolverPbf, NoLeakageNoExplosion2DWithObstacle) { obstacle_2d_case("pbf"); }
// From the 2D dam break at t = 0.12 s: 0.110% (1 iteration), 0.110%, 0.107%, 0.102%, 0.0998% (36 iterations used
// of 81).
TEST(SolverPbf, MoreIterationsLowerTheDensityError) { convergence_case("pbf"); }

}  // namespace

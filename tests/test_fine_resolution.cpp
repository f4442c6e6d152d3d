// The shipped 2D dam break (scenes/dam_break_2d.json, the default solver and settings) at the finest spacing
// that fits the test suite's time: 0.73 mm, 80,000 particles, a column 400 layers deep. From rest its floor
// carries sqrt(p / rho0) = 1.69 m/s of pressure speed while v_max = 0, the case whose explicit particle-scale
// modes blew it up at t = 0.024 s before the step followed the fluid's height (docs/solvers.md, Time
// stepping). scripts/resolution-sweep.sh runs 8 to 0.5 mm with every solver.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "scene/scene.h"
#include "simulation.h"
#include "test_solver_cases.h"
#include "test_validation_common.h"

namespace {

using namespace rivulet_solver_cases;

// To t = 0.3 s (T = 3.5, past the last point of Martin & Moyce's front used, T = 3.0): no blow-up, no leak,
// no energy gain, the mean compression within the tolerance's reach, and the surge front within 10% of the
// experiment with one shift |dT| <= 0.2, the criteria of the a/40 solver cases (dam_break_2d_case).
TEST(FineResolution, ShippedDamBreak2DAt073MillimetresRunsAndMatchesMartinMoyce) {
    const rivulet::SimulationDef def =
        rivulet::load_scene(rivulet::find_scene("dam_break_2d"), {"particle_spacing=0.00073"});
    const double a = def.fluid_blocks.at(0).max[0];  // the column's width (m)
    const double spacing = def.particle_spacing;
    const std::vector<FrontPoint> experiment = read_martin_moyce();
    ASSERT_GE(experiment.size(), 10u) << "could not read martin_moyce_1952_front.csv";
    rivulet::ThreadPoolJobSystem pool(2);
    rivulet::Simulation sim(def, &pool);
    ASSERT_GE(sim.fluid_count(), 79000u);
    const double T_of_t = std::sqrt(2.0 * kGravity / a);
    std::vector<FrontPoint> front;
    double penetration = 0.0, err_sum = 0.0, err_max = 0.0, vmax = 0.0;
    int samples = 0;
    const double E0 = total_energy(sim.stats());
    double E_max = E0;
    const std::string err = run_until(sim, 0.3, 10, [&](const rivulet::Simulation& s) {
        const rivulet::Stats st = s.stats();
        front.push_back({s.time() * T_of_t, surge_front(s, 1.5 * spacing, spacing) / a});
        penetration = std::max(penetration, wall_penetration(s));
        err_sum += st.density_error_avg;
        err_max = std::max(err_max, st.density_error_max);
        vmax = std::max(vmax, st.max_speed);
        E_max = std::max(E_max, total_energy(st));
        ++samples;
    });
    ASSERT_EQ(err, "") << "the fine dam break blew up at t = " << sim.time() << " s";
    const FrontFit fit = fit_front(front, experiment);
    const double best_shift = fit.shift, best_error = fit.error;
    std::printf("[fine dam break 2D] %zu particles, %llu steps to t = %.2f s; front: shift dT = %+.3f, worst error "
                "%.1f%%; mean compression %.3f%%, largest single %.2f%%; largest speed %.2f m/s; energy max %+.3f%% "
                "of E0; deepest wall penetration %.2f spacings\n",
                sim.fluid_count(), static_cast<unsigned long long>(sim.step_count()), sim.time(), best_shift,
                100.0 * best_error, 100.0 * err_sum / samples, 100.0 * err_max, vmax, 100.0 * (E_max - E0) / E0,
                penetration / spacing);
    // 10% with |dT| <= 0.2: the allowance of the a/40 case (the experiment's scatter and its gate's release).
    EXPECT_LE(best_error, 0.10) << "surge front off Martin & Moyce by more than 10% (best shift " << best_shift << ")";
    expect_no_leak(penetration, spacing, "fine 2D dam break");
    EXPECT_LE(E_max - E0, 0.01 * E0);  // a closed tank gains no energy (the energy test's 1%)
    EXPECT_LE(err_sum / samples, 2.0 * def.solver.max_density_error);
}

}  // namespace

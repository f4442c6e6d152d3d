// Validation: 2D dam break against the surge-front measurements of Martin & Moyce (1952), Table 2
// (tests/data/martin_moyce_1952_front.csv, with its citation).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "test_validation_common.h"

namespace {

using namespace rivulet_validation;

// Resolution: a / 40 (a = 0.146 m, spacing 3.65 mm, 40 x 80 = 3200 fluid particles), cubic spline with
// support radius 2 spacings, Tait EoS with c0 = 30 m/s (>= 10 x the ~2.4 m/s free-fall speed of the column
// top), artificial viscosity alpha = 0.02, free-slip walls.
TEST(ValidationDamBreak, SurgeFrontMatchesMartinMoyce1952) {
    const double a = 0.146;
    const int layers = 40;
    rivulet::SimulationDef def = dam_break_2d(a, layers, 0.4);
    def.fluid.eos.speed_of_sound = 30.0;
    def.fluid.viscosity.model = "artificial";
    def.fluid.viscosity.alpha = 0.02;
    const double spacing = def.particle_spacing;

    const std::vector<FrontPoint> experiment = read_martin_moyce();
    ASSERT_GE(experiment.size(), 10u) << "could not read " << RIVULET_TEST_DATA_DIR
                                      << "/martin_moyce_1952_front.csv";

    rivulet::ThreadPoolJobSystem pool(2);
    rivulet::Simulation sim(def, &pool);
    const double T_of_t = std::sqrt(2.0 * kGravity / a);  // T = t sqrt(2 g / a)
    const double T_end = 3.0 + 0.2 + 0.05;                // the largest shifted instant compared, plus margin
    std::vector<FrontPoint> front;
    size_t worst_outside = 0;
    double vmax = 0.0;
    const std::string err = run_until(sim, T_end / T_of_t, 4, [&](const rivulet::Simulation& s) {
        front.push_back({s.time() * T_of_t, surge_front(s, 1.5 * spacing, spacing) / a});
        worst_outside = std::max(worst_outside, count_outside_domain(s));
        vmax = std::max(vmax, s.stats().max_speed);
    });
    ASSERT_EQ(err, "") << "the dam break blew up";
    ASSERT_NEAR(front.front().Z, 1.0, 1e-4) << "the front at t = 0 must be the column's edge x = a";

    // One global time shift dT in [-0.2, 0.2] is allowed: the experiment's release instant is
    // uncertain (the gate was not removed instantly). Simulation instant = T_exp + dT. The shift that
    // minimises the worst relative error over T in [0.8, 3.0] is used.
    // Tolerance 10% of Z: at a / 40 the front is resolved to 1/40 of a (2.5% of Z = 1, less at
    // larger Z); the rest of the band covers the experiment's scatter (Martin & Moyce report repeated runs
    // differing by several per cent) and the free-slip floor of the model.
    const FrontFit fit = fit_front(front, experiment);
    const double best_shift = fit.shift, best_error = fit.error;
    std::printf("[dam break] a = %.3f m, spacing a/%d = %.5f m, %zu particles, %llu steps, max speed %.2f m/s\n", a,
                layers, spacing, sim.fluid_count(), static_cast<unsigned long long>(sim.step_count()), vmax);
    std::printf("[dam break] time shift used dT = %+.3f (simulation T = T_exp + dT); worst error %.1f%%\n",
                best_shift, 100.0 * best_error);
    for (const FrontPoint& e : experiment) {
        if (e.T < 0.8 || e.T > 3.0) continue;
        const double z = interpolate(front, e.T + best_shift);
        std::printf("[dam break] T = %.2f: Z_exp = %.2f, Z_sph = %.3f (%+.1f%%)\n", e.T, e.Z, z,
                    100.0 * (z - e.Z) / e.Z);
    }
    EXPECT_LE(best_error, 0.10) << "surge front off Martin & Moyce by more than 10% even with the best shift "
                                << best_shift;
    // Containment is judged by the hydrostatic and 3D tests; here it is only reported.
    std::printf("[dam break] most particles outside the tank at one instant: %zu\n", worst_outside);
    std::printf("[dam break] c0 / v_max = %.1f (rule of thumb: >= 10 for ~1%% density error)\n",
                def.fluid.eos.speed_of_sound / vmax);
}

}  // namespace

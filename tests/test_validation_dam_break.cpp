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

struct Point {
    double T, Z;
};

std::vector<Point> read_martin_moyce() {
    std::ifstream in(std::string(RIVULET_TEST_DATA_DIR) + "/martin_moyce_1952_front.csv");
    std::vector<Point> table;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#' || line[0] == 'T') continue;
        std::istringstream row(line);
        Point pt{};
        char comma = 0;
        if (row >> pt.T >> comma >> pt.Z) table.push_back(pt);
    }
    return table;
}

/// Surge-front position (m): the largest x among fluid particles that have at least two other fluid
/// particles within `radius` (isolated spray ahead of the front is not the front), plus half a spacing
/// (each particle stands for a cell of side `spacing`, so the column's edge at t = 0 is x = a exactly).
double surge_front(const rivulet::Simulation& sim, double radius, double spacing) {
    const size_t n = sim.fluid_count();
    const float* x = sim.positions();
    std::vector<size_t> order(n);
    for (size_t i = 0; i < n; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return x[2 * a] > x[2 * b]; });
    const double r2 = radius * radius;
    for (size_t k = 0; k < n; ++k) {
        const size_t i = order[k];
        int near = 0;
        // Neighbours in x order on both sides of k, as long as they are within `radius` in x.
        for (size_t l = k + 1; l < n && x[2 * i] - x[2 * order[l]] < radius; ++l) {
            const double dx = x[2 * i] - x[2 * order[l]], dy = x[2 * i + 1] - x[2 * order[l] + 1];
            if (dx * dx + dy * dy < r2) ++near;
        }
        for (size_t l = k; l-- > 0 && x[2 * order[l]] - x[2 * i] < radius;) {
            const double dx = x[2 * i] - x[2 * order[l]], dy = x[2 * i + 1] - x[2 * order[l] + 1];
            if (dx * dx + dy * dy < r2) ++near;
        }
        if (near >= 2) return x[2 * i] + 0.5 * spacing;
    }
    return 0.0;
}

/// Linear interpolation of the sampled Z(T); clamps outside the samples.
double interpolate(const std::vector<Point>& s, double T) {
    if (T <= s.front().T) return s.front().Z;
    if (T >= s.back().T) return s.back().Z;
    const auto it = std::lower_bound(s.begin(), s.end(), T, [](const Point& p, double t) { return p.T < t; });
    const Point& b = *it;
    const Point& a = *(it - 1);
    return a.Z + (b.Z - a.Z) * (T - a.T) / (b.T - a.T);
}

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

    const std::vector<Point> experiment = read_martin_moyce();
    ASSERT_GE(experiment.size(), 10u) << "could not read " << RIVULET_TEST_DATA_DIR
                                      << "/martin_moyce_1952_front.csv";

    rivulet::ThreadPoolJobSystem pool(2);
    rivulet::Simulation sim(def, &pool);
    const double T_of_t = std::sqrt(2.0 * kGravity / a);  // T = t sqrt(2 g / a)
    const double T_end = 3.0 + 0.2 + 0.05;                // the largest shifted instant compared, plus margin
    std::vector<Point> front;
    size_t worst_outside = 0;
    double vmax = 0.0;
    const std::string err = run_until(sim, T_end / T_of_t, 4, [&](const rivulet::Simulation& s) {
        front.push_back({s.time() * T_of_t, surge_front(s, 1.5 * spacing, spacing) / a});
        worst_outside = std::max(worst_outside, count_outside_domain(s));
        vmax = std::max(vmax, s.stats().max_speed);
    });
    ASSERT_EQ(err, "") << "the dam break blew up";
    ASSERT_NEAR(front.front().Z, 1.0, 1e-4) << "the front at t = 0 must be the column's edge x = a";

    // One global time shift dT in [-0.2, 0.2] is allowed (issue 2): the experiment's release instant is
    // uncertain (the gate was not removed instantly). Simulation instant = T_exp + dT. The shift that
    // minimises the worst relative error over T in [0.8, 3.0] is used.
    // Tolerance 10% of Z (issue 2): at a / 40 the front is resolved to 1/40 of a (2.5% of Z = 1, less at
    // larger Z); the rest of the band covers the experiment's scatter (Martin & Moyce report repeated runs
    // differing by several per cent) and the free-slip floor of the model.
    double best_shift = 0.0, best_error = 1e300;
    for (int k = -40; k <= 40; ++k) {
        const double dT = 0.005 * k;
        double worst = 0.0;
        for (const Point& e : experiment) {
            if (e.T < 0.8 || e.T > 3.0) continue;
            worst = std::max(worst, std::abs(interpolate(front, e.T + dT) - e.Z) / e.Z);
        }
        if (worst < best_error - 1e-12) {
            best_error = worst;
            best_shift = dT;
        }
    }
    std::printf("[dam break] a = %.3f m, spacing a/%d = %.5f m, %zu particles, %llu steps, max speed %.2f m/s\n", a,
                layers, spacing, sim.fluid_count(), static_cast<unsigned long long>(sim.step_count()), vmax);
    std::printf("[dam break] time shift used dT = %+.3f (simulation T = T_exp + dT); worst error %.1f%%\n",
                best_shift, 100.0 * best_error);
    for (const Point& e : experiment) {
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

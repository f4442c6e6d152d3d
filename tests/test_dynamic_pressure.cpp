// The dynamic-pressure view (Field::dynamic_pressure): free_surface_depths measures the depth below the
// liquid's own surface, column by column, and in a tank at rest the view takes the hydrostatic pressure off.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "free_surface_depth.h"
#include "scene/scene.h"
#include "simulation.h"

namespace {

using rivulet::Vec;

// A rest lattice block nx x ny at spacing s (particle centres at (i + 1/2) s), and a 3 x 3 drop whose bottom
// row is `gap` spacings above the block's top row: depths of the block are measured from the block's top face
// (top row + s/2), the drop's from its own, whether the drop hangs over the block or not.
TEST(FreeSurfaceDepth, MeasuresEachRunFromItsOwnTop) {
    const float s = 0.01f;
    const int nx = 12, ny = 8;
    std::vector<Vec<2>> x;
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) x.push_back(Vec<2>{(i + 0.5f) * s, (j + 0.5f) * s});
    const size_t block = x.size();
    const float gap = 4.0f;  // spacings between the block's top row and the drop's bottom row: > kSurfaceRunGap
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) x.push_back(Vec<2>{(i + 4.5f) * s, (ny - 0.5f + gap + j) * s});
    std::vector<float> depth(x.size());
    rivulet::free_surface_depths<2>(x.data(), x.size(), Vec<2>{0.0f, 1.0f}, s, depth.data());
    const float top = ny * s;  // the block's top face
    for (size_t i = 0; i < block; ++i) EXPECT_NEAR(depth[i], top - x[i][1], 1e-6f) << "block particle " << i;
    const float drop_top = (ny - 0.5f + gap + 2.0f) * s + 0.5f * s;
    for (size_t i = block; i < x.size(); ++i) EXPECT_NEAR(depth[i], drop_top - x[i][1], 1e-6f) << "drop particle " << i;
}

// The same in 3D with gravity along -z: columns are binned over x and y, and height is z.
TEST(FreeSurfaceDepth, UsesTheDirectionAgainstGravityIn3D) {
    const float s = 0.02f;
    std::vector<Vec<3>> x;
    for (int k = 0; k < 5; ++k)
        for (int j = 0; j < 4; ++j)
            for (int i = 0; i < 4; ++i) x.push_back(Vec<3>{(i + 0.5f) * s, (j + 0.5f) * s, (k + 0.5f) * s});
    std::vector<float> depth(x.size());
    rivulet::free_surface_depths<3>(x.data(), x.size(), Vec<3>{0.0f, 0.0f, 1.0f}, s, depth.data());
    for (size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(depth[i], 5 * s - x[i][2], 1e-6f) << "particle " << i;
}

// A 0.2 m tank settled for 1 s from rest (validation/hydrostatic_tank_2d): the particle pressure is
// rho0 g (H - y) up to the tank's layer errors (worst layer 6.4% of rho0 g H with DFSPH, docs/solvers.md),
// so the dynamic pressure's rms stays below 0.1 rho0 g H while the pressure's own rms is about
// rho0 g H / sqrt(3) = 0.58 rho0 g H; a depth off by the fill height, or of the wrong sign, fails.
TEST(DynamicPressure, TankAtRestHasNoneOfItsHydrostaticPressure) {
    rivulet::SimulationDef def =
        rivulet::load_scene(std::string(RIVULET_TEST_DATA_DIR) + "/../../validation/hydrostatic_tank_2d/scene.json", {});
    rivulet::Simulation sim(def);
    ASSERT_TRUE(sim.advance_to(1.0).ok);
    const size_t n = sim.fluid_count();
    std::vector<float> dynamic(n), pressure(n);
    sim.compute_field(rivulet::Field::dynamic_pressure, dynamic.data());
    sim.compute_field(rivulet::Field::pressure, pressure.data());
    double sum_d = 0.0, sum_p = 0.0;
    for (size_t i = 0; i < n; ++i) {
        sum_d += double(dynamic[i]) * dynamic[i];
        sum_p += double(pressure[i]) * pressure[i];
    }
    const double scale = def.fluid.rest_density * 9.81 * def.fluid_blocks[0].max[1];
    EXPECT_LT(std::sqrt(sum_d / n), 0.1 * scale);
    EXPECT_GT(std::sqrt(sum_p / n), 0.5 * scale);  // the pressure itself is hydrostatic
}

}  // namespace

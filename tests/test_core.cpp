// Core object behaviour: job systems, two simulations in one process, blow-up handling, bad definitions.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

#include "parallel/job_system.h"
#include "simulation.h"
#include "solvers/convergence_dt.h"
#include "solvers/pressure_solver.h"

using namespace rivulet;

namespace {

SimulationDef small_dam_break(int dimension) {
    SimulationDef def;
    def.solver.name = "wcsph";  // the core (WCSPH) validation; the default solver is DFSPH
    def.dimension = dimension;
    def.particle_spacing = 0.01;
    def.domain.min = {0, 0, 0};
    def.domain.max = {0.3, 0.2, 0.06};
    def.fluid_blocks.push_back({{0, 0, 0}, {0.1, 0.1, 0.06}, {0, 0, 0}, 1.0});
    return def;
}

}  // namespace

TEST(JobSystem, ThreadPoolRunsEveryTaskOnce) {
    ThreadPoolJobSystem pool(2);
    for (int round = 0; round < 50; ++round) {
        std::vector<std::atomic<int>> hits(1000);
        parallel_for(pool, hits.size(), 7, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) hits[i].fetch_add(1);
        });
        for (auto& h : hits) ASSERT_EQ(h.load(), 1);
    }
}

TEST(JobSystem, ThreadPoolHandsOffRunsWithoutLosingOrRepeatingTasks) {
    // The lock-free hand-off of a run (ThreadPoolJobSystem::run and worker_loop): many short runs back to
    // back (workers arriving late, after the caller did every task), runs after pauses longer than the spin
    // (workers asleep, woken through the condition variable), with more threads than this machine's cores.
    // A task lost or run twice shows as a count other than 1.
    for (int threads : {2, 3, 5}) {
        ThreadPoolJobSystem pool(threads);
        std::vector<std::atomic<int>> hits(64);
        for (int round = 0; round < 3000; ++round) {
            if (round % 500 == 499) std::this_thread::sleep_for(std::chrono::milliseconds(2));
            const size_t n = 1 + static_cast<size_t>(round % hits.size());
            for (auto& h : hits) h.store(0, std::memory_order_relaxed);
            parallel_for(pool, n, 1, [&](size_t b, size_t e) {
                for (size_t i = b; i < e; ++i) hits[i].fetch_add(1, std::memory_order_relaxed);
            });
            for (size_t i = 0; i < n; ++i) ASSERT_EQ(hits[i].load(), 1) << threads << " threads, round " << round;
        }
    }
}

TEST(Simulation, RestStateHasRestDensity) {
    // Mass is calibrated on the rest lattice and boundary volumes are completed with the rest lattice, so a
    // block resting in a corner starts with a summation density at rest density wherever its kernel
    // support is full (interior and along the walls); only the free surface has a deficit, which the
    // compression-only error ignores.
    for (int d : {2, 3}) {
        SimulationDef def = small_dam_break(d);
        def.fluid.density_diffusion = 0.0;  // density by summation
        Simulation sim(def);
        const Stats s = sim.stats();
        EXPECT_LT(s.density_error_max, 1e-4) << "dimension " << d;
    }
}

TEST(Simulation, ContinuityDensityStartsHydrostatic) {
    // With density diffusion the density evolves by continuity from the hydrostatic state:
    // the deepest particle, half a spacing above the floor of the 0.1 m block, at the Tait density of
    // rho0 g (0.1 m - 0.005 m). Tolerance: float32 round-off of rho (~1e-7 relative) over a 1e-3 compression.
    for (int d : {2, 3}) {
        SimulationDef def = small_dam_break(d);
        def.fluid.density_diffusion = 0.1;
        Simulation sim(def);
        const double B = def.fluid.rest_density * std::pow(def.fluid.eos.speed_of_sound, 2) / def.fluid.eos.gamma;
        const double p_bottom = def.fluid.rest_density * 9.81 * (0.1 - 0.005);
        const double expected = std::pow(1.0 + p_bottom / B, 1.0 / def.fluid.eos.gamma) - 1.0;
        EXPECT_NEAR(sim.stats().density_error_max, expected, 1e-5 * expected + 1e-6) << "dimension " << d;
    }
}

TEST(Simulation, StartPressuresAreHydrostaticBetweenWallsAndZeroBesideAFreeFace) {
    // Before the first step: rho0 |g| (top - y) in a block filling the tank's width (hydrostatic_start.h),
    // zero in the dam break's column, whose right face is free; after a step, the step's pressures.
    // Tolerance: float32 round-off of rho0 g d (~1e-7 relative of up to 2 kPa).
    for (int d : {2, 3}) {
        SimulationDef tank = small_dam_break(d);
        tank.solver.name = "dfsph";
        tank.fluid_blocks[0].max[0] = tank.domain.max[0];
        Simulation walled(tank);
        const size_t n = walled.fluid_count();
        std::vector<float> p(n);
        walled.start_pressures(p.data());
        const float* x = walled.positions();
        for (size_t i = 0; i < n; ++i) {
            const double expected = 1000.0 * 9.81 * (0.1 - x[i * d + 1]);
            ASSERT_NEAR(p[i], expected, 1e-3) << "dimension " << d << ", particle " << i;
        }
        walled.step();
        walled.start_pressures(p.data());
        for (size_t i = 0; i < n; ++i) ASSERT_EQ(p[i], walled.pressures()[i]) << "dimension " << d;

        SimulationDef column = small_dam_break(d);
        column.solver.name = "dfsph";
        Simulation free_face(column);
        std::vector<float> q(free_face.fluid_count(), -1.0f);
        free_face.start_pressures(q.data());
        for (float v : q) ASSERT_EQ(v, 0.0f) << "dimension " << d;
    }
}

TEST(Simulation, TwoSimulationsInOneProcessAreIndependent) {
    Simulation a(small_dam_break(2));
    SimulationDef def_b = small_dam_break(2);
    def_b.gravity = {0, 0, 0};
    Simulation b(def_b);
    for (int i = 0; i < 50; ++i) {
        ASSERT_TRUE(a.step().ok);
        ASSERT_TRUE(b.step().ok);
    }
    // Without gravity the block at rest stays at rest: the only motion is float32 round-off in the rest
    // density (~1e-7 relative) acting through the EoS, many orders below the falling block's energy.
    EXPECT_GT(a.stats().kinetic_energy, 0.0);
    EXPECT_LT(b.stats().kinetic_energy, 1e-6 * a.stats().kinetic_energy);
}

TEST(Simulation, BlowUpStopsWithTimeAndCauseAndKeepsState) {
    SimulationDef def = small_dam_break(2);
    def.fluid.eos.speed_of_sound = 0.5;  // far too soft for a 0.1 m column: the liquid collapses
    def.solver.blowup_density_error = 0.05;
    Simulation sim(def);
    StepResult r;
    for (int i = 0; i < 20000 && r.ok; ++i) r = sim.step();
    ASSERT_FALSE(r.ok);
    EXPECT_NE(r.message.find("blew up at t ="), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("density error"), std::string::npos) << r.message;
    // The state is finite and further steps report the same failure.
    const float* x = sim.positions();
    for (size_t i = 0; i < sim.fluid_count() * 2; ++i) ASSERT_TRUE(std::isfinite(x[i]));
    const double t = sim.time();
    EXPECT_FALSE(sim.step().ok);
    EXPECT_EQ(sim.time(), t);
}

TEST(Simulation, RejectsUnknownSolver) {
    SimulationDef def = small_dam_break(2);
    def.solver.name = "magic";
    try {
        Simulation sim(def);
        FAIL() << "expected SetupError";
    } catch (const SetupError& e) {
        EXPECT_NE(std::string(e.what()).find("wcsph"), std::string::npos) << e.what();
    }
}

TEST(Simulation, SwitchingSolversRemakesTheWallDensity) {
    // WCSPH's walls carry a density of their own (World::use_wall_density), which a switch to another solver
    // frees and a switch back remakes: WCSPH -> DFSPH -> WCSPH without a step in between must continue
    // exactly as WCSPH alone, and so must a run that re-applies its definition (configure() refreshes them).
    const SimulationDef wcsph = small_dam_break(3);
    SimulationDef dfsph = wcsph;
    dfsph.solver.name = "dfsph";
    Simulation alone(wcsph), switched(wcsph), updated(wcsph);
    for (int i = 0; i < 5; ++i) {
        ASSERT_TRUE(alone.step().ok);
        ASSERT_TRUE(switched.step().ok);
        ASSERT_TRUE(updated.step().ok);
    }
    const size_t with_walls = switched.memory_bytes();
    switched.update(dfsph);
    EXPECT_LT(switched.memory_bytes(), with_walls);  // DFSPH's own arrays are allocated at its first step
    switched.update(wcsph);
    updated.update(wcsph);
    for (int i = 0; i < 20; ++i) {
        ASSERT_TRUE(alone.step().ok);
        ASSERT_TRUE(switched.step().ok);
        ASSERT_TRUE(updated.step().ok);
    }
    const size_t n = alone.fluid_count() * 3;
    for (size_t k = 0; k < n; ++k) {
        ASSERT_EQ(alone.positions()[k], switched.positions()[k]) << "float " << k;
        ASSERT_EQ(alone.positions()[k], updated.positions()[k]) << "float " << k;
    }
}

TEST(Simulation, AdvanceToLandsOnTheRequestedTime) {
    Simulation sim(small_dam_break(2));
    ASSERT_TRUE(sim.advance_to(0.01).ok);
    EXPECT_NEAR(sim.time(), 0.01, sim.def().solver.dt_min);
}

TEST(Simulation, PointerForcePushesParticlesAway) {
    SimulationDef def = small_dam_break(2);
    def.gravity = {0, 0, 0};
    Simulation sim(def);
    PointerForce f;
    f.center[0] = 0.05;
    f.center[1] = 0.05;
    f.radius = 0.03;
    f.strength = 100.0;
    sim.set_user_force(make_pointer_force(f));
    for (int i = 0; i < 20; ++i) ASSERT_TRUE(sim.step().ok);
    // Particles right of the centre move right, those left of it move left.
    const float* x = sim.positions();
    const float* v = sim.velocities();
    int right = 0, left = 0;
    for (size_t i = 0; i < sim.fluid_count(); ++i) {
        const float dx = x[2 * i] - 0.05f, dy = x[2 * i + 1] - 0.05f;
        if (dx * dx + dy * dy > 0.02f * 0.02f || std::fabs(dy) > 0.006f) continue;
        if (dx > 0.005f && v[2 * i] > 0.0f) ++right;
        if (dx < -0.005f && v[2 * i] < 0.0f) ++left;
    }
    EXPECT_GT(right, 3);
    EXPECT_GT(left, 3);
}

// The step limit of the iterative solvers (solvers/convergence_dt.h): halved after a solve that did not
// converge, never below dt_max / 16, grown by 10% per step that converged in a quarter of max_iterations,
// released above dt_max, and off with solver.adaptive_dt = false. The numbers are the rule's own (exact
// binary fractions and products; the growth within 1e-15 s of 1.1 ms, its rounding).
TEST(ConvergenceDtLimit, HalvesGrowsBackAndCanBeTurnedOff) {
    rivulet::SolverDef s;  // dt_max 2 ms, max_iterations 100
    rivulet::ConvergenceDtLimit limit;
    EXPECT_TRUE(std::isinf(limit.limit()));  // nothing binds before a failure
    limit.record(s, 2e-3, false, 100);
    EXPECT_DOUBLE_EQ(limit.limit(), 1e-3);
    limit.record(s, 1e-3, true, 26);  // converged, but in more than a quarter of the limit: held
    EXPECT_DOUBLE_EQ(limit.limit(), 1e-3);
    limit.record(s, 1e-3, true, 25);
    EXPECT_NEAR(limit.limit(), 1.1e-3, 1e-15);
    for (int k = 0; k < 4; ++k) limit.record(s, std::min(s.dt_max, limit.limit()), false, 100);  // halvings stop at the floor
    EXPECT_DOUBLE_EQ(limit.limit(), s.dt_max / 16.0);
    for (int k = 0; k < 30; ++k) limit.record(s, std::min(s.dt_max, limit.limit()), true, 2);  // 1.1^30 > 16: released
    EXPECT_TRUE(std::isinf(limit.limit()));
    limit.record(s, 2e-3, false, 100);
    s.adaptive_dt = false;
    limit.record(s, 1e-3, false, 100);
    EXPECT_TRUE(std::isinf(limit.limit()));
}

// The last two steps before an output time are even (landing_dt, pressure_solver.h) instead of a full step
// and a short remainder. Exact: the expected values are the rule's own halves.
TEST(LandingDt, EvensOutTheLastTwoStepsBeforeAnOutputTime) {
    const double inf = std::numeric_limits<double>::infinity();
    EXPECT_EQ(rivulet::landing_dt(2e-3, inf), 2e-3);          // a free step
    EXPECT_EQ(rivulet::landing_dt(2e-3, 1e-3), 1e-3);         // lands in this step
    EXPECT_EQ(rivulet::landing_dt(2e-3, 2e-3), 2e-3);
    EXPECT_EQ(rivulet::landing_dt(2e-3, 2.1e-3), 1.05e-3);    // not 2 ms and a 0.1 ms remainder
    EXPECT_EQ(rivulet::landing_dt(2e-3, 4e-3), 2e-3);         // two full steps
    EXPECT_EQ(rivulet::landing_dt(2e-3, 5e-3), 2e-3);         // a full step, then 1.5 + 1.5 ms
}

// A run with frames every 5 ms at dt_max 2 ms reaches each frame in steps of 2, 1.5 and 1.5 ms
// (solver.adaptive_dt off: landing_dt alone chooses the steps).
TEST(LandingDt, FramesAreReachedWithoutARemainderStep) {
    SimulationDef def = small_dam_break(2);
    def.solver.name = "dfsph";
    def.solver.dt_max = 0.002;  // the CFL and force limits allow more at rest
    def.solver.adaptive_dt = false;
    Simulation sim(def);
    ASSERT_TRUE(sim.advance_to(0.005).ok);
    EXPECT_EQ(sim.step_count(), 3u);
    EXPECT_NEAR(sim.time(), 0.005, 1e-12);
    EXPECT_NEAR(sim.last_dt(), 0.0015, 1e-12);
}

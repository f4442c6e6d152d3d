// Micro-benchmarks of World<D>'s building blocks on a dam-break block (the shipped dam_break_2d /
// dam_break_3d scenes at a chosen spacing), taken after a few WCSPH steps so that the fluid moves
// (viscosity acts only on approaching pairs) and the particle order is that of a running simulation.
//
//     build-perf/bin/rivulet_microbench                              # all, 1 and 2 threads
//     build-perf/bin/rivulet_microbench --benchmark_filter=Density   # one pass
//
// Arguments of every benchmark: /spacing in micrometres/threads. Counters: particles (fluid), and
// items_per_second = fluid particles processed per second; ns per particle = 1e9 / items_per_second.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "parallel/job_system.h"
#include "scene/scene.h"
#include "solvers/pressure_solver.h"
#include "world.h"

namespace {

using namespace rivulet;

/// A world of the shipped dam break in D dimensions at `spacing` (m), advanced `steps` WCSPH steps.
template <int D>
struct Fixture {
    std::unique_ptr<JobSystem> jobs;
    std::unique_ptr<World<D>> world;
    std::unique_ptr<PressureSolver<D>> solver;

    Fixture(double spacing, int threads, int steps = 10) {
        const std::string scene = D == 2 ? "dam_break_2d" : "dam_break_3d";
        const SimulationDef def = load_scene(find_scene(scene), {"particle_spacing=" + std::to_string(spacing)});
        if (threads <= 1) jobs = std::make_unique<SerialJobSystem>();
        else jobs = std::make_unique<ThreadPoolJobSystem>(threads);
        world = std::make_unique<World<D>>(def, *jobs);
        const SolverEntry* e = find_solver("wcsph");
        if constexpr (D == 2) solver = e->make2(*world);
        else solver = e->make3(*world);
        for (int s = 0; s < steps; ++s) solver->step(*world, def.solver.dt_max);
        // Leave the world with every per-step field filled, as in the middle of a step.
        world->sort_particles();
        world->compute_density();
        world->compute_boundary_density();
        world->apply_eos();
        world->compute_non_pressure_accelerations();
    }
};

template <int D>
void finish(benchmark::State& state, const World<D>& w) {
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(w.fluid.size()));
    state.counters["particles"] = static_cast<double>(w.fluid.size());
    state.counters["boundary"] = static_cast<double>(w.boundary.size());
}

double spacing_of(const benchmark::State& state) { return 1e-6 * static_cast<double>(state.range(0)); }
int threads_of(const benchmark::State& state) { return static_cast<int>(state.range(1)); }

/// Counting sort by cell plus the reorder of every attribute (World::sort_particles).
template <int D>
void BM_SortParticles(benchmark::State& state) {
    Fixture<D> f(spacing_of(state), threads_of(state));
    for (auto _ : state) {
        f.world->sort_particles();
        benchmark::ClobberMemory();
    }
    finish(state, *f.world);
}

/// Neighbour query alone: counts fluid neighbours of every fluid particle (grid traversal + distance test).
template <int D>
void BM_NeighborQuery(benchmark::State& state) {
    Fixture<D> f(spacing_of(state), threads_of(state));
    World<D>& w = *f.world;
    std::vector<uint32_t> count(w.fluid.size());
    for (auto _ : state) {
        parallel_for(*w.jobs, w.fluid.size(), kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                uint32_t n = 0;
                w.for_each_fluid_neighbor(w.fluid.x[i], [&](uint32_t, const Vec<D>&, float) { ++n; });
                count[i] = n;
            }
        });
        benchmark::DoNotOptimize(count.data());
    }
    finish(state, w);
}

/// Fluid densities by summation over fluid and boundary neighbours (World::compute_density).
template <int D>
void BM_Density(benchmark::State& state) {
    Fixture<D> f(spacing_of(state), threads_of(state));
    for (auto _ : state) {
        f.world->compute_density();
        benchmark::ClobberMemory();
    }
    finish(state, *f.world);
}

/// Boundary-particle densities (World::compute_boundary_density); items are still fluid particles.
template <int D>
void BM_BoundaryDensity(benchmark::State& state) {
    Fixture<D> f(spacing_of(state), threads_of(state));
    for (auto _ : state) {
        f.world->compute_boundary_density();
        benchmark::ClobberMemory();
    }
    finish(state, *f.world);
}

/// Gravity + artificial viscosity (World::compute_non_pressure_accelerations).
template <int D>
void BM_NonPressure(benchmark::State& state) {
    Fixture<D> f(spacing_of(state), threads_of(state));
    for (auto _ : state) {
        f.world->compute_non_pressure_accelerations();
        benchmark::ClobberMemory();
    }
    finish(state, *f.world);
}

/// Symmetric pressure force from fluid and boundary neighbours (World::add_pressure_accelerations).
template <int D>
void BM_Pressure(benchmark::State& state) {
    Fixture<D> f(spacing_of(state), threads_of(state));
    for (auto _ : state) {
        f.world->add_pressure_accelerations();
        benchmark::ClobberMemory();
    }
    finish(state, *f.world);
}

/// One whole WCSPH step (sort, densities, EoS, forces, integration).
template <int D>
void BM_WcsphStep(benchmark::State& state) {
    Fixture<D> f(spacing_of(state), threads_of(state));
    for (auto _ : state) {
        f.solver->step(*f.world, f.world->def.solver.dt_max);
        benchmark::ClobberMemory();
    }
    finish(state, *f.world);
}

// 2D: spacing 2.92 mm (~5k particles, the shipped scene) and 1.46 mm (~20k).
// 3D: spacing 14.6 mm (~2k), 7.3 mm (~16k, the shipped scene) and 4.87 mm (~54k).
void args_2d(benchmark::internal::Benchmark* b) {
    for (int threads : {1, 2})
        for (int um : {2920, 1460}) b->Args({um, threads});
    b->ArgNames({"spacing_um", "threads"})->Unit(benchmark::kMicrosecond)->UseRealTime();
}
void args_3d(benchmark::internal::Benchmark* b) {
    for (int threads : {1, 2})
        for (int um : {14600, 7300, 4870}) b->Args({um, threads});
    b->ArgNames({"spacing_um", "threads"})->Unit(benchmark::kMicrosecond)->UseRealTime();
}

}  // namespace

BENCHMARK(BM_SortParticles<2>)->Apply(args_2d);
BENCHMARK(BM_SortParticles<3>)->Apply(args_3d);
BENCHMARK(BM_NeighborQuery<2>)->Apply(args_2d);
BENCHMARK(BM_NeighborQuery<3>)->Apply(args_3d);
BENCHMARK(BM_Density<2>)->Apply(args_2d);
BENCHMARK(BM_Density<3>)->Apply(args_3d);
BENCHMARK(BM_BoundaryDensity<2>)->Apply(args_2d);
BENCHMARK(BM_BoundaryDensity<3>)->Apply(args_3d);
BENCHMARK(BM_NonPressure<2>)->Apply(args_2d);
BENCHMARK(BM_NonPressure<3>)->Apply(args_3d);
BENCHMARK(BM_Pressure<2>)->Apply(args_2d);
BENCHMARK(BM_Pressure<3>)->Apply(args_3d);
BENCHMARK(BM_WcsphStep<2>)->Apply(args_2d);
BENCHMARK(BM_WcsphStep<3>)->Apply(args_3d);

BENCHMARK_MAIN();

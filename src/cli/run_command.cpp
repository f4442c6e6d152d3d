// `rivulet run`: load a scene, simulate it headless and write frames, stats and checkpoints; `rivulet resume`:
// continue such a run from its checkpoint.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "cli/commands.h"
#include "cli/progress.h"
#include "io/atomic_file.h"
#include "io/checkpoint.h"
#include "io/output.h"
#include "scene/scene.h"
#include "simulation.h"

namespace rivulet::cli {

namespace fs = std::filesystem;

std::unique_ptr<JobSystem> make_job_system(int threads) {
    if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    if (threads == 1) return std::make_unique<SerialJobSystem>();
    return std::make_unique<ThreadPoolJobSystem>(threads);
}

std::string number_arg(double x) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", x);
    return buf;
}

namespace {

/// Running totals between frames and over the whole run.
struct Tally {
    uint64_t steps = 0;
    double dt_sum = 0.0;
    double iterations = 0.0, divergence_iterations = 0.0;  // since the last frame
    uint64_t steps_since_frame = 0;
    double total_iterations = 0.0;
    double density_error_avg_sum = 0.0, density_error_max = 0.0;
    size_t frames = 0;

    /// `n` steps that advanced time by `elapsed`; `report` is the last one's (taken for all n).
    void steps_taken(uint64_t n, double elapsed, const SolverReport& report) {
        steps += n;
        steps_since_frame += n;
        dt_sum += elapsed;
        iterations += static_cast<double>(n) * report.iterations;
        divergence_iterations += static_cast<double>(n) * report.divergence_iterations;
        total_iterations += static_cast<double>(n) * report.iterations;
    }
    double frame_iterations() const { return steps_since_frame ? iterations / steps_since_frame : 0.0; }
    double frame_divergence_iterations() const {
        return steps_since_frame ? divergence_iterations / steps_since_frame : 0.0;
    }
    void frame(const Stats& s) {
        iterations = divergence_iterations = 0.0;
        steps_since_frame = 0;
        density_error_avg_sum += s.density_error_avg;
        density_error_max = std::max(density_error_max, s.density_error_max);
        ++frames;
    }
};

void print_summary(const Simulation& sim, const Tally& tally, double wall, const std::string& dir, bool ok,
                   Communicator* comm) {
    const double steps = static_cast<double>(tally.steps);
    const size_t particles = sim.total_fluid_count();
    if (comm) {
        // Per step, averaged over the ranks: the time inside communication calls (halo, migration,
        // reductions, gathers for output, and the waits for slower ranks) and the rest; the migration's wall
        // time (its packing and its exchange); bytes all ranks sent.
        const double calls = static_cast<double>(comm->calls);  // this rank's; every rank makes the same calls
        const double mine[3] = {comm->seconds, static_cast<double>(comm->bytes_sent), sim.migration_seconds()};
        const std::vector<double> all = comm->all_gather(mine, 3);
        double exchange = 0.0, bytes = 0.0, migration = 0.0;
        for (size_t r = 0; r < all.size(); r += 3) {
            exchange += all[r];
            bytes += all[r + 1];
            migration += all[r + 2];
        }
        exchange /= comm->size();
        migration /= comm->size();
        const double per = tally.steps ? 1e3 / steps : 0.0;
        std::printf("ranks: %d, %.3f ms per step: compute %.3f ms, communication %.3f ms in %.1f calls, migration "
                    "%.3f ms (packing included); %.0f bytes sent per step (all ranks)\n",
                    comm->size(), wall * per, (wall - exchange) * per, exchange * per, calls * per * 1e-3,
                    migration * per, tally.steps ? bytes / steps : 0.0);
    }
    std::printf("%s %s steps in %s (%.0f steps/s), %s particles, t = %.4g s, mean dt %.3g s, "
                "%.2f solver iterations/step, density error avg %.3g%% max %.3g%%; output in %s\n",
                ok ? "done:" : "stopped:", grouped(tally.steps).c_str(), duration_text(wall).c_str(),
                wall > 0 ? steps / wall : 0.0, grouped(particles).c_str(), sim.time(),
                tally.steps ? tally.dt_sum / steps : 0.0, tally.steps ? tally.total_iterations / steps : 0.0,
                tally.frames ? 100.0 * tally.density_error_avg_sum / static_cast<double>(tally.frames) : 0.0,
                100.0 * tally.density_error_max, dir.c_str());
    std::fflush(stdout);
}

/// Where a run stands in its schedule of frames and checkpoints.
struct Schedule {
    uint64_t next_frame = 0;        ///< k of the next output instant start_time + k output.interval (0: the start).
    double checkpoint_every = 0.0;  ///< s of simulated time; 0: no checkpoints.
    double next_checkpoint = 0.0;   ///< Simulated time of the next checkpoint (s).
};

/// What a run needs besides its simulation and output directory.
struct RunSetup {
    SimulationDef def;       ///< The definition in force (end time included).
    std::string scene_name;  ///< For messages and the checkpoint.
    std::string dir;         ///< Output directory.
    int threads = 0;         ///< --threads as given (0: all hardware threads), kept in checkpoints.
    bool quiet = false;      ///< No progress bar.
};

/// The checkpoint of the run's present state (just after a frame). Over several ranks: collective, whole on
/// rank 0 (Simulation::save_state).
Checkpoint make_checkpoint(const Simulation& sim, const OutputDir& out, const RunSetup& run, const Schedule& schedule) {
    Checkpoint c;
    c.scene_json = scene_to_json(run.def);
    c.scene_name = run.scene_name;
    c.threads = run.threads;
    c.checkpoint_every = schedule.checkpoint_every;
    c.next_checkpoint = schedule.next_checkpoint;
    c.next_frame = schedule.next_frame;
    c.time = sim.time();
    c.output = out.progress();
    c.dimension = sim.dimension();
    c.fluid_count = sim.total_fluid_count();
    c.boundary_count = sim.boundary_count();
    c.state = sim.save_state();
    return c;
}

/// Steps through the output instants from schedule.next_frame to the end time (frame 0: the state as
/// given), writing a frame at each and a checkpoint at the first at or after each multiple of
/// checkpoint_every; returns the exit code.
int simulate(Simulation& sim, OutputDir& out, const RunSetup& run, Schedule schedule, Communicator* comm = nullptr) {
    const SimulationDef& def = run.def;
    const bool progress_on = !run.quiet && isatty(fileno(stderr)) && (!comm || comm->rank() == 0);
    ProgressBar progress(progress_on, def.start_time, def.end_time, sim.total_fluid_count());
    Tally tally;
    if (comm) {  // the summary's communication share counts from here
        comm->seconds = 0.0;
        comm->bytes_sent = 0;
    }
    const auto began = std::chrono::steady_clock::now();
    auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count(); };
    try {
        const double interval = def.output.interval;
        const double tolerance = 1e-9 * interval;
        uint64_t& k = schedule.next_frame;
        for (;;) {
            const double target = std::min(def.start_time + static_cast<double>(k) * interval, def.end_time);
            // One step at a time toward `target`; the steps before it even out so that the frame is at
            // exactly `target` (Simulation::step_toward).
            while (!sim.arrived(target)) {
                const double t0 = sim.time();
                const uint64_t s0 = sim.step_count();
                const StepResult r = sim.step_toward(target);
                if (!r.ok) {
                    tally.steps_taken(sim.step_count() - s0, sim.time() - t0, sim.solver_report());
                    progress.finish();
                    std::fprintf(stderr, "rivulet: the simulation %s\n", r.message.c_str());
                    out.write_last_good(sim, tally.frame_iterations(), tally.frame_divergence_iterations());
                    std::fprintf(stderr, "rivulet: kept %zu frame(s) and wrote the last good state (t = %.6g s) as "
                                 "last_good in %s\n", out.frames_written(), sim.time(), run.dir.c_str());
                    print_summary(sim, tally, wall(), run.dir, false, comm);
                    return kExitBlowUp;
                }
                tally.steps_taken(sim.step_count() - s0, sim.time() - t0, sim.solver_report());
                progress.update(sim.time(), tally.steps);
            }
            tally.frame(out.write_frame(sim, tally.frame_iterations(), tally.frame_divergence_iterations()));
            ++k;
            const double every = schedule.checkpoint_every;
            if (every > 0 && target >= schedule.next_checkpoint - tolerance) {
                // The next multiple of `every` after this frame.
                const double passed = std::floor((target - def.start_time) / every + 1e-9);
                schedule.next_checkpoint = def.start_time + (passed + 1.0) * every;
                const Checkpoint checkpoint = make_checkpoint(sim, out, run, schedule);
                if (!comm) {
                    write_checkpoint(run.dir, checkpoint);
                } else {  // rank 0 writes it; a failure there stops every rank
                    std::string failure;
                    try {
                        if (comm->rank() == 0) write_checkpoint(run.dir, checkpoint);
                    } catch (const IoError& e) {
                        failure = e.what();
                    }
                    const std::string first = first_message(*comm, failure);
                    if (!first.empty()) throw IoError(first);
                }
            }
            if (target >= def.end_time - tolerance) break;
        }
    } catch (const IoError& e) {
        progress.finish();
        std::fprintf(stderr, "rivulet: %s\n", e.what());
        return kExitFailure;
    }
    progress.finish();
    print_summary(sim, tally, wall(), run.dir, true, comm);
    return kExitOk;
}

}  // namespace

int run_command(const RunArgs& args, Communicator* comm) {
    if (comm && comm->size() <= 1) comm = nullptr;  // one rank: the run in one process
    // 1. The scene, with the command line's overrides (all checked before anything is written).
    RunSetup run;
    std::string path;
    try {
        path = find_scene(args.scene);
        std::vector<std::string> overrides = args.sets;
        if (args.until >= 0) overrides.push_back("end_time=" + number_arg(args.until));
        if (args.every > 0) overrides.push_back("output.interval=" + number_arg(args.every));
        if (!args.format.empty()) overrides.push_back("output.format=" + args.format);
        run.def = load_scene(path, overrides);
    } catch (const SceneError& e) {
        std::fprintf(stderr, "rivulet: %s\n", e.what());
        return kExitBadInput;
    }
    const SimulationDef& def = run.def;
    run.scene_name = scene_name(path);
    run.threads = args.threads;
    run.quiet = args.quiet;

    // 2. The output directory: creatable and writable, before any simulation work.
    run.dir = args.out.empty() ? (fs::path("out") / run.scene_name).string() : args.out;
    const std::string& dir = run.dir;
    std::error_code ec;
    const bool existed = fs::exists(dir, ec);
    std::unique_ptr<OutputDir> out;
    try {
        out = std::make_unique<OutputDir>(dir, parse_frame_format(def.output.format), comm);
    } catch (const IoError& e) {
        std::fprintf(stderr, "rivulet: %s\n", e.what());
        return kExitBadInput;
    }

    // 3. The simulation.
    std::unique_ptr<JobSystem> jobs = make_job_system(args.threads);
    std::unique_ptr<Simulation> sim;
    try {
        sim = std::make_unique<Simulation>(def, jobs.get(), comm);
    } catch (const SetupError& e) {
        std::fprintf(stderr, "rivulet: %s: %s\n", path.c_str(), e.what());
        if (!existed && (!comm || comm->rank() == 0)) fs::remove(dir, ec);  // only removes it if still empty
        return kExitBadInput;
    }

    // An earlier run's checkpoint does not belong to this one.
    if (!comm || comm->rank() == 0) fs::remove(checkpoint_file(dir), ec);
    Schedule schedule;
    schedule.checkpoint_every = args.checkpoint_every;
    schedule.next_checkpoint = def.start_time + args.checkpoint_every;
    try {
        out->write_scene(scene_to_json(def));
        out->write_boundary(*sim);
    } catch (const IoError& e) {
        std::fprintf(stderr, "rivulet: %s\n", e.what());
        return kExitFailure;
    }
    return simulate(*sim, *out, run, schedule, comm);
}

int resume_command(const ResumeArgs& args, Communicator* comm) {
    if (comm && comm->size() <= 1) comm = nullptr;  // one rank: the run in one process
    // Everything is checked before anything is written: the checkpoint, its scene, the state's fit.
    Checkpoint cp;
    try {
        cp = read_checkpoint(args.dir);
    } catch (const CheckpointError& e) {
        std::fprintf(stderr, "rivulet: %s\n", e.what());
        return kExitBadInput;
    }
    const std::string path = checkpoint_file(args.dir);
    RunSetup run;
    try {
        std::vector<std::string> overrides;
        if (args.until >= 0) overrides.push_back("end_time=" + number_arg(args.until));
        run.def = parse_scene(cp.scene_json, path + " (its scene)", overrides);
    } catch (const SceneError& e) {
        std::fprintf(stderr, "rivulet: %s\n", e.what());
        return kExitBadInput;
    }
    const SimulationDef& def = run.def;
    if (def.end_time <= cp.time + 1e-9 * def.output.interval) {
        if (args.until >= 0)
            std::fprintf(stderr, "rivulet: --until %.6g is not after the time of %s, t = %.6g s\n", args.until,
                         path.c_str(), cp.time);
        else
            std::fprintf(stderr, "rivulet: %s is at the run's end time, t = %.6g s: nothing to resume (--until SECONDS "
                         "runs it further)\n", path.c_str(), cp.time);
        return kExitBadInput;
    }
    run.scene_name = cp.scene_name;
    run.dir = args.dir;
    run.threads = args.threads > 0 ? args.threads : cp.threads;
    run.quiet = args.quiet;

    std::unique_ptr<JobSystem> jobs = make_job_system(run.threads);
    std::unique_ptr<Simulation> sim;
    try {
        // Every rank reads the same checkpoint, so each finds the same problem, if any.
        sim = std::make_unique<Simulation>(def, jobs.get(), comm);
        const size_t fluid = sim->total_fluid_count();
        if (static_cast<uint64_t>(sim->dimension()) != static_cast<uint64_t>(cp.dimension) ||
            fluid != cp.fluid_count || sim->boundary_count() != cp.boundary_count) {
            std::fprintf(stderr, "rivulet: %s: its scene makes %zu fluid and %zu boundary particles in %dD, the "
                         "checkpoint has %llu and %llu in %dD\n", path.c_str(), fluid, sim->boundary_count(),
                         sim->dimension(), static_cast<unsigned long long>(cp.fluid_count),
                         static_cast<unsigned long long>(cp.boundary_count), cp.dimension);
            return kExitBadInput;
        }
        sim->load_state(cp.state);
    } catch (const SetupError& e) {
        std::fprintf(stderr, "rivulet: %s: %s\n", path.c_str(), e.what());
        return kExitBadInput;
    }

    std::unique_ptr<OutputDir> out;
    try {
        out = std::make_unique<OutputDir>(run.dir, parse_frame_format(def.output.format), cp.output, def.probes, comm);
        out->write_scene(scene_to_json(def));  // the end time of --until
    } catch (const IoError& e) {
        std::fprintf(stderr, "rivulet: %s\n", e.what());
        return kExitFailure;
    }
    Schedule schedule;
    schedule.next_frame = cp.next_frame;
    schedule.checkpoint_every = cp.checkpoint_every;
    schedule.next_checkpoint = cp.next_checkpoint;
    return simulate(*sim, *out, run, schedule, comm);
}

}  // namespace rivulet::cli

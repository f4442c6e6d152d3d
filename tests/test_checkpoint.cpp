// Checkpoints: Simulation::save_state / load_state continue a run bit for bit for every solver, with the
// state that only some runs exercise (the first steps, step-length limits after unconverged solves,
// remainder steps, continuity density, XSPH, surface tension); the file format refuses other
// versions, corruption and truncation, and a failed write keeps the previous checkpoint.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "io/atomic_file.h"
#include "io/checkpoint.h"
#include "scene/scene.h"
#include "simulation.h"

namespace {

namespace fs = std::filesystem;

// A run's continuation: the dam break (coarse, 200 particles) with `overrides`, stepped to landing times
// every `interval` as `rivulet run` does, saved at `save` (a multiple of interval), then continued to `end`.
struct ContinuationCase {
    const char* name;
    std::vector<std::string> overrides;
    double interval, save, end;
};

const std::vector<ContinuationCase>& continuation_cases() {
    static const std::vector<ContinuationCase> cases = {
        // Mid-run (the column collapsing, the front running), saved after a 0.3 ms remainder step: the next
        // steps' warm starts are rescaled by the last dt (pressure_solver.h, kRemainderStep).
        {"dam_break_after_remainder_step", {}, 0.02, 0.1003, 0.16},
        // Fifteen frames in, among the first steps after the hydrostatic start (hydrostatic_start.h).
        {"first_steps", {}, 0.0007, 0.0105, 0.021},
        // Solves end at max_iterations: the step-length limit halves and grows back (convergence_dt.h).
        {"unconverged_solves", {"solver.max_iterations=4"}, 0.01, 0.03, 0.05},
        // WCSPH's continuity density with delta-SPH; XSPH and surface tension for every solver.
        {"continuity_xsph_surface_tension",
         {"fluid.density_diffusion=0.1", "fluid.viscosity.xsph=0.1", "fluid.surface_tension=0.5"}, 0.02, 0.06, 0.1},
    };
    return cases;
}

rivulet::SimulationDef case_def(const ContinuationCase& c, const std::string& solver) {
    std::vector<std::string> overrides = {"particle_spacing=0.0146", "solver.name=" + solver};
    overrides.insert(overrides.end(), c.overrides.begin(), c.overrides.end());
    return rivulet::load_scene(rivulet::find_scene("dam_break_2d"), overrides);
}

// Steps to every landing time k interval up to `until` (from the present time), as the CLI does.
void run_to(rivulet::Simulation& sim, double interval, double until) {
    for (int k = 1;; ++k) {
        const double target = std::min(static_cast<double>(k) * interval, until);
        if (target > sim.time() - 1e-9 * interval) {
            const rivulet::StepResult r = sim.advance_to(target);
            ASSERT_TRUE(r.ok) << r.message;
        }
        if (target >= until - 1e-9 * interval) return;
    }
}

template <class T>
bool same_bits(const T* a, const T* b, size_t n) {
    return std::memcmp(a, b, n * sizeof(T)) == 0;
}

class Continuation : public ::testing::TestWithParam<std::string> {};

TEST_P(Continuation, LoadedStateContinuesBitForBit) {
    for (const ContinuationCase& c : continuation_cases()) {
        SCOPED_TRACE(c.name);
        const rivulet::SimulationDef def = case_def(c, GetParam());
        rivulet::Simulation a(def);
        run_to(a, c.interval, c.save);
        const std::vector<rivulet::StateBlock> saved = a.save_state();
        run_to(a, c.interval, c.end);

        rivulet::Simulation b(def);
        b.load_state(saved);
        run_to(b, c.interval, c.end);
        const size_t n = a.fluid_count(), d = static_cast<size_t>(a.dimension());
        ASSERT_EQ(b.fluid_count(), n);
        EXPECT_EQ(a.step_count(), b.step_count());
        EXPECT_EQ(a.time(), b.time());
        EXPECT_EQ(a.last_dt(), b.last_dt());
        EXPECT_TRUE(same_bits(a.positions(), b.positions(), n * d));
        EXPECT_TRUE(same_bits(a.velocities(), b.velocities(), n * d));
        EXPECT_TRUE(same_bits(a.densities(), b.densities(), n));
        EXPECT_TRUE(same_bits(a.pressures(), b.pressures(), n));
        EXPECT_TRUE(same_bits(a.ids(), b.ids(), n));
        EXPECT_EQ(a.solver_report().iterations, b.solver_report().iterations);
        EXPECT_EQ(a.solver_report().density_error, b.solver_report().density_error);
    }
}

INSTANTIATE_TEST_SUITE_P(EverySolver, Continuation, ::testing::ValuesIn(rivulet::solver_names()),
                         [](const auto& info) { return info.param; });

rivulet::SimulationDef small_def(const std::string& solver) {
    return rivulet::load_scene(rivulet::find_scene("dam_break_2d"), {"particle_spacing=0.0146", "solver.name=" + solver});
}

TEST(CheckpointState, AnotherSolversStateIsRefusedAndNothingChanges) {
    rivulet::Simulation dfsph(small_def("dfsph"));
    dfsph.advance_to(0.02);
    rivulet::Simulation wcsph(small_def("wcsph"));
    const std::vector<float> before(wcsph.positions(), wcsph.positions() + 2 * wcsph.fluid_count());
    try {
        wcsph.load_state(dfsph.save_state());
        FAIL() << "loaded";
    } catch (const rivulet::SetupError& e) {
        EXPECT_NE(std::string(e.what()).find("\"dfsph.kappa\", which solver wcsph does not carry"), std::string::npos)
            << e.what();
    }
    EXPECT_TRUE(same_bits(before.data(), wcsph.positions(), before.size()));
    EXPECT_EQ(wcsph.time(), 0.0);
}

TEST(CheckpointState, AnotherParticleCountIsRefused) {
    rivulet::Simulation coarse(small_def("dfsph"));
    rivulet::Simulation fine(rivulet::load_scene(rivulet::find_scene("dam_break_2d"), {"particle_spacing=0.01"}));
    try {
        fine.load_state(coarse.save_state());
        FAIL() << "loaded";
    } catch (const rivulet::SetupError& e) {
        EXPECT_NE(std::string(e.what()).find("\"fluid.x\" has 1600 bytes, expected"), std::string::npos) << e.what();
    }
}

// A checkpoint of the small dam break at 0.02 s.
rivulet::Checkpoint sample_checkpoint() {
    const rivulet::SimulationDef def = small_def("dfsph");
    rivulet::Simulation sim(def);
    sim.advance_to(0.02);
    rivulet::Checkpoint c;
    c.scene_json = rivulet::scene_to_json(def);
    c.scene_name = "dam_break_2d";
    c.threads = 1;
    c.checkpoint_every = 0.02;
    c.next_checkpoint = 0.04;
    c.next_frame = 2;
    c.time = sim.time();
    c.output.frames = 2;
    c.output.series = {{"frame_00000.vtp", 0.0}, {"frame_00001.vtp", sim.time()}};
    c.output.stats_rows = "row 0\nrow 1\n";
    c.output.stats_count = 2;
    c.dimension = 2;
    c.fluid_count = sim.fluid_count();
    c.boundary_count = sim.boundary_count();
    c.state = sim.save_state();
    return c;
}

// The error decode_checkpoint() gives for `bytes` ("" if none).
std::string decode_error(const std::string& bytes) {
    try {
        rivulet::decode_checkpoint(bytes, "dir/checkpoint/checkpoint.bin");
    } catch (const rivulet::CheckpointError& e) {
        return e.what();
    }
    return "";
}

TEST(CheckpointFormat, RoundTrip) {
    const rivulet::Checkpoint c = sample_checkpoint();
    const rivulet::Checkpoint r = rivulet::decode_checkpoint(rivulet::encode_checkpoint(c), "x");
    EXPECT_EQ(r.scene_json, c.scene_json);
    EXPECT_EQ(r.scene_name, c.scene_name);
    EXPECT_EQ(r.threads, c.threads);
    EXPECT_EQ(r.checkpoint_every, c.checkpoint_every);
    EXPECT_EQ(r.next_checkpoint, c.next_checkpoint);
    EXPECT_EQ(r.next_frame, c.next_frame);
    EXPECT_EQ(r.time, c.time);
    EXPECT_EQ(r.output.frames, c.output.frames);
    EXPECT_EQ(r.output.series, c.output.series);
    EXPECT_EQ(r.output.stats_rows, c.output.stats_rows);
    EXPECT_EQ(r.output.stats_count, c.output.stats_count);
    EXPECT_EQ(r.fluid_count, c.fluid_count);
    EXPECT_EQ(r.boundary_count, c.boundary_count);
    ASSERT_EQ(r.state.size(), c.state.size());
    for (size_t k = 0; k < c.state.size(); ++k) {
        EXPECT_EQ(r.state[k].name, c.state[k].name);
        EXPECT_EQ(r.state[k].bytes, c.state[k].bytes);
    }
}

TEST(CheckpointFormat, DamageIsRefusedWithTheFileAndTheCause) {
    const std::string good = rivulet::encode_checkpoint(sample_checkpoint());
    ASSERT_EQ(decode_error(good), "");
    const std::string file = "dir/checkpoint/checkpoint.bin: ";

    std::string flipped = good;
    flipped[good.size() - 100] ^= 0x10;
    EXPECT_EQ(decode_error(flipped).rfind(file + "corrupted: the payload's CRC-32 is 0x", 0), 0u) << decode_error(flipped);

    const std::string truncated = good.substr(0, good.size() - 7);
    EXPECT_EQ(decode_error(truncated).rfind(file + "truncated: the header gives ", 0), 0u) << decode_error(truncated);
    EXPECT_EQ(decode_error(good.substr(0, 20)).rfind(file + "truncated: the file ends inside its header", 0), 0u)
        << decode_error(good.substr(0, 20));

    std::string format = good;
    format[8] = 7;  // the u32 after the magic
    EXPECT_EQ(decode_error(format), file + "checkpoint format version 7; this build reads version 1 only");

    std::string other = good;
    const std::string ours = rivulet::version();
    const size_t at = other.find(ours);
    ASSERT_NE(at, std::string::npos);
    other.replace(at, ours.size(), std::string(ours.size(), '9'));
    EXPECT_EQ(decode_error(other), file + "written by Rivulet " + std::string(ours.size(), '9') + "; this is Rivulet " +
                                       ours + " (a checkpoint continues only in the version that wrote it)");

    EXPECT_EQ(decode_error("{\"version\": 1}"), file + "not a Rivulet checkpoint (it does not start with \"RIVCKPT\")");
}

TEST(CheckpointFormat, Crc32OfTheStandardCheckString) {
    // The CRC-32 check value of "123456789" (the zlib / IEEE 802.3 polynomial).
    EXPECT_EQ(rivulet::crc32("123456789", 9), 0xCBF43926u);
}

TEST(CheckpointFile, AFailedWriteKeepsThePreviousCheckpoint) {
    const fs::path dir = fs::temp_directory_path() / ("rivulet_checkpoint_test_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    rivulet::Checkpoint first = sample_checkpoint();
    rivulet::write_checkpoint(dir.string(), first);
    EXPECT_TRUE(fs::exists(dir / "checkpoint" / "checkpoint.bin"));
    EXPECT_FALSE(fs::exists(dir / "checkpoint" / "checkpoint.bin.part"));
    // A directory where the temporary file would go: the second write cannot start.
    fs::create_directory(dir / "checkpoint" / "checkpoint.bin.part");
    rivulet::Checkpoint second = first;
    second.time = 0.5;
    EXPECT_THROW(rivulet::write_checkpoint(dir.string(), second), rivulet::IoError);
    EXPECT_EQ(rivulet::read_checkpoint(dir.string()).time, first.time);
    fs::remove_all(dir);
    try {
        rivulet::read_checkpoint(dir.string());
        FAIL() << "read";
    } catch (const rivulet::CheckpointError& e) {
        EXPECT_EQ(std::string(e.what()), dir.string() + ": no such output directory");
    }
}

}  // namespace

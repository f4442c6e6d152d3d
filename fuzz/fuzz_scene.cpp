// libFuzzer target: scene text and --set overrides through the real loader (parse_scene), its validation,
// the written scene read back, and the initial state of small scenes.
//
// Input: the scene's JSON text, optionally followed by a line "--set" and one KEY=VALUE override per line,
// as `rivulet run SCENE --set KEY=VALUE ...` passes them. A SceneError or SetupError is the correct answer to
// bad input; any other exception, a sanitizer report, or a written scene that does not read back is a bug.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "scene/scene.h"
#include "simulation.h"

namespace {

/// Scenes of at most this many particles (the loader's own estimate) also build their initial state; larger
/// ones stop after validation so that one input takes milliseconds.
constexpr size_t kMaxBuiltParticles = 4000;

/// Splits the input into the scene text and the override lines after a "--set" line.
void split_input(const std::string& input, std::string& scene, std::vector<std::string>& overrides) {
    const std::string marker = "\n--set\n";
    const size_t at = input.find(marker);
    scene = input.substr(0, at);
    if (at == std::string::npos) return;
    size_t begin = at + marker.size();
    while (begin <= input.size()) {
        size_t end = input.find('\n', begin);
        if (end == std::string::npos) end = input.size();
        if (end > begin) overrides.push_back(input.substr(begin, end - begin));
        begin = end + 1;
    }
}

[[noreturn]] void fail(const char* what, const std::string& detail) {
    std::fprintf(stderr, "rivulet_fuzz_scene: %s\n%s\n", what, detail.c_str());
    std::abort();
}

}  // namespace

/// libFuzzer's entry point: one input, as described at the top of this file.
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string input(reinterpret_cast<const char*>(data), size);
    std::string text;
    std::vector<std::string> overrides;
    split_input(input, text, overrides);

    rivulet::SimulationDef def;
    try {
        // Named as a file in scenes/, so that the shipped scenes' relative mesh paths resolve.
        def = rivulet::parse_scene(text, rivulet::scenes_dir() + "/fuzz.json", overrides);
    } catch (const rivulet::SceneError&) {
        return 0;
    }

    // The effective scene, as `rivulet run` writes it, reads back to the same scene.
    const std::string written = rivulet::scene_to_json(def);
    try {
        const std::string again = rivulet::scene_to_json(rivulet::parse_scene(written, "scene.json"));
        if (again != written) fail("the written scene reads back differently", written + "\n---\n" + again);
    } catch (const rivulet::SceneError& e) {
        fail("the written scene does not read back", written + "\n---\n" + e.what());
    }

    // The initial state of scenes that the scene's own particle limit, lowered, still admits.
    rivulet::SimulationDef small = def;
    small.max_particles = std::min(small.max_particles, kMaxBuiltParticles);
    if (!rivulet::validate_def(small).empty()) return 0;
    try {
        rivulet::Simulation sim(def);
        (void)sim.fluid_count();
    } catch (const rivulet::SetupError&) {
    }
    return 0;
}

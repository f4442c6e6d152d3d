// Scene files: every shipped scene loads, round trips through scene_to_json, and every kind of bad input
// gives a SceneError that starts with the file name and names the key, value and valid range.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "scene/scene.h"
#include "simulation.h"

namespace rivulet {
namespace {

using Json = nlohmann::ordered_json;

/// A small valid 2D scene to break in one place per test.
Json base_scene() {
    return Json::parse(R"({
      "version": 1,
      "description": "test scene",
      "dimension": 2,
      "particle_spacing": 0.02,
      "domain": {"min": [0, 0], "max": [1, 1]},
      "fluid_blocks": [{"min": [0, 0], "max": [0.2, 0.4]}],
      "fluid": {"viscosity": {"model": "artificial", "alpha": 0.02}},
      "solver": {"name": "wcsph"}
    })");
}

/// The SceneError message of parsing `text` (as "test.json") with `overrides`; "" if it parsed.
std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
    try {
        parse_scene(text, "test.json", overrides);
    } catch (const SceneError& e) {
        return e.what();
    }
    return "";
}

std::string error_of(const Json& scene, const std::vector<std::string>& overrides = {}) {
    return error_of(scene.dump(2), overrides);
}

bool starts_with(const std::string& text, const std::string& prefix) { return text.rfind(prefix, 0) == 0; }
bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(Scene, BaseSceneIsValid) { EXPECT_EQ(error_of(base_scene()), ""); }

TEST(Scene, ShippedScenesAllLoadAndRoundTrip) {
    const std::vector<SceneInfo> scenes = list_scenes();
    std::set<std::string> names;
    for (const SceneInfo& s : scenes) {
        names.insert(s.name);
        EXPECT_FALSE(s.description.empty()) << s.name;
        SimulationDef def;
        ASSERT_NO_THROW(def = load_scene(s.path)) << s.name;
        EXPECT_EQ(def.description, s.description);
        EXPECT_TRUE(validate_def(def).empty()) << s.name;
        // scene_to_json writes what parse_scene reads back to the same definition.
        const std::string text = scene_to_json(def);
        SimulationDef back;
        ASSERT_NO_THROW(back = parse_scene(text, s.name + " (written)")) << text;
        EXPECT_EQ(scene_to_json(back), text) << s.name;
    }
    for (const char* required : {"dam_break_2d", "dam_break_3d", "double_dam_break_2d", "drop_2d", "hydrostatic_2d",
                                 "pressure_wave_2d", "obstacle_2d"})
        EXPECT_TRUE(names.count(required)) << "missing shipped scene " << required;
}

TEST(Scene, DamBreakIsMartinMoyceGeometry) {
    const SimulationDef def = load_scene(find_scene("dam_break_2d"));
    const double a = 0.146;
    EXPECT_EQ(def.dimension, 2);
    ASSERT_EQ(def.fluid_blocks.size(), 1u);
    EXPECT_DOUBLE_EQ(def.fluid_blocks[0].max[0], a);
    EXPECT_DOUBLE_EQ(def.fluid_blocks[0].max[1], 2 * a);
    EXPECT_DOUBLE_EQ(def.fluid_blocks[0].min[0], 0.0);
    EXPECT_DOUBLE_EQ(def.domain.min[0], 0.0);
    EXPECT_DOUBLE_EQ(def.domain.min[1], 0.0);
    EXPECT_DOUBLE_EQ(def.domain.max[0], 4 * a);
    EXPECT_DOUBLE_EQ(def.particle_spacing, a / 50);
    EXPECT_EQ(estimate_fluid_particles(def), 5000u);
    EXPECT_EQ(def.solver.name, "dfsph");
    EXPECT_EQ(def.output.format, "vtk");
}

TEST(Scene, ThreeDimensionalSceneReadsThreeComponents) {
    const SimulationDef def = load_scene(find_scene("dam_break_3d"));
    EXPECT_EQ(def.dimension, 3);
    EXPECT_DOUBLE_EQ(def.domain.max[2], 0.146);
    EXPECT_DOUBLE_EQ(def.fluid_blocks[0].max[2], 0.146);
    const size_t n = estimate_fluid_particles(def);
    EXPECT_GT(n, 10000u);
    EXPECT_LT(n, 30000u);
}

TEST(Scene, MissingFile) {
    try {
        load_scene("/nonexistent/dir/scene.json");
        FAIL() << "no error";
    } catch (const SceneError& e) {
        EXPECT_STREQ(e.what(), "/nonexistent/dir/scene.json: no such scene file");
    }
}

TEST(Scene, MalformedJsonGivesLineAndColumn) {
    // The stray second comma is on line 3, column 18.
    const std::string text = "{\n  \"version\": 1,\n  \"dimension\": 2,,\n  \"particle_spacing\": 0.02\n}\n";
    const std::string m = error_of(text);
    EXPECT_TRUE(starts_with(m, "test.json: malformed JSON at line 3, column 18: ")) << m;
}

TEST(Scene, MalformedJsonAtTheEnd) {
    const std::string m = error_of(std::string("{\n  \"version\": 1,\n"));
    EXPECT_TRUE(starts_with(m, "test.json: malformed JSON at line 3")) << m;
}

TEST(Scene, NumberBeyondADoubleGivesLineAndColumn) {
    // 1e400 overflows a double; it starts on line 3, column 23.
    const std::string text = "{\n  \"version\": 1,\n  \"particle_spacing\": 1e400\n}\n";
    EXPECT_EQ(error_of(text), "test.json: number 1e400 at line 3, column 23 is out of range (a number's "
                              "magnitude must be below 1.8e308)");
    EXPECT_EQ(error_of(base_scene(), {"fluid.viscosity.alpha=-1e999"}),
              "test.json: --set fluid.viscosity.alpha=-1e999: number -1e999 is out of range (a number's "
              "magnitude must be below 1.8e308)");
}

TEST(Scene, MissingAndUnsupportedVersion) {
    Json scene = base_scene();
    scene.erase("version");
    EXPECT_TRUE(starts_with(error_of(scene), "test.json: missing \"version\"")) << error_of(scene);
    scene["version"] = 2;
    EXPECT_EQ(error_of(scene), "test.json: unsupported scene version 2 (this Rivulet reads version 1)");
    scene["version"] = "1";
    EXPECT_TRUE(contains(error_of(scene), "unsupported scene version \"1\""));
}

TEST(Scene, UnknownKeySuggestsTheNearestValidKey) {
    Json scene = base_scene();
    scene["partcle_spacing"] = 0.01;
    EXPECT_EQ(error_of(scene), "test.json: unknown key \"partcle_spacing\" (did you mean "
                               "\"particle_spacing\"?)");
    scene = base_scene();
    scene["fluid"]["viscosity"]["alfa"] = 0.1;
    EXPECT_TRUE(contains(error_of(scene), "unknown key \"fluid.viscosity.alfa\" (did you mean "
                                          "\"fluid.viscosity.alpha\"?)"))
        << error_of(scene);
    scene = base_scene();
    scene["viscosity"] = Json::object();  // belongs under "fluid"
    EXPECT_TRUE(contains(error_of(scene), "did you mean \"fluid.viscosity\"")) << error_of(scene);
    scene = base_scene();
    scene["fluid_blocks"][0]["veloicty"] = {1, 0};
    EXPECT_TRUE(contains(error_of(scene), "did you mean \"fluid_blocks.0.velocity\"")) << error_of(scene);
}

TEST(Scene, WrongTypeNamesKeyAndExpectedType) {
    Json scene = base_scene();
    scene["particle_spacing"] = "small";
    EXPECT_EQ(error_of(scene), "test.json: particle_spacing: expected a number in (0, 1] m, got \"small\"");
    scene = base_scene();
    scene["fluid"] = 3;
    EXPECT_TRUE(starts_with(error_of(scene), "test.json: fluid: expected an object with keys rest_density, "))
        << error_of(scene);
    scene = base_scene();
    scene["gravity"] = {0, "down"};
    EXPECT_TRUE(contains(error_of(scene), "gravity: expected a list of 2 numbers")) << error_of(scene);
    EXPECT_TRUE(contains(error_of(scene), "got [0,\"down\"]")) << error_of(scene);
    scene = base_scene();
    scene["fluid"]["eos"] = {{"clamp_negative_pressure", "yes"}};
    EXPECT_TRUE(contains(error_of(scene), "fluid.eos.clamp_negative_pressure: expected true or false")) << error_of(scene);
}

TEST(Scene, OutOfRangeValues) {
    Json scene = base_scene();
    scene["particle_spacing"] = -0.004;
    EXPECT_EQ(error_of(scene), "test.json: particle_spacing: expected a number in (0, 1] m, got -0.004");
    scene = base_scene();
    scene["fluid"]["rest_density"] = 0;
    EXPECT_EQ(error_of(scene), "test.json: fluid.rest_density: expected a number in (0, 100000] kg/m^3, got 0");
    scene = base_scene();
    scene["dimension"] = 4;
    EXPECT_EQ(error_of(scene), "test.json: dimension: expected an integer in [2, 3], got 4");
}

TEST(Scene, VectorOfTheWrongLength) {
    Json scene = base_scene();
    scene["gravity"] = {0, -9.81, 0};  // 3 components in a 2D scene
    const std::string m = error_of(scene);
    EXPECT_TRUE(starts_with(m, "test.json: gravity: expected a list of 2 numbers (dimension = 2)")) << m;
    EXPECT_TRUE(contains(m, "got [0, -9.81, 0]")) << m;
}

TEST(Scene, BlockOutsideTheDomain) {
    Json scene = base_scene();
    scene["fluid_blocks"][0]["max"] = {1.2, 0.4};
    const std::string m = error_of(scene);
    EXPECT_EQ(m, "test.json: fluid_blocks.0: the block [0, 0] to [1.2, 0.4] is not inside the domain [0, 0] to [1, 1]");
}

TEST(Scene, UnknownSolverListsTheValidOnes) {
    Json scene = base_scene();
    scene["solver"]["name"] = "sph9000";
    const std::string m = error_of(scene);
    EXPECT_TRUE(starts_with(m, "test.json: solver.name: expected one of ")) << m;
    for (const std::string& name : solver_names()) EXPECT_TRUE(contains(m, "\"" + name + "\"")) << m;
    EXPECT_TRUE(contains(m, "got \"sph9000\"")) << m;
}

TEST(Scene, UnknownKernelListsTheValidOnes) {
    Json scene = base_scene();
    scene["fluid"]["kernel"] = {{"name", "gaussian"}};
    EXPECT_TRUE(starts_with(error_of(scene), "test.json: fluid.kernel.name: expected one of \"cubic_spline\", "
                                             "\"wendland_c2\", got \"gaussian\""))
        << error_of(scene);
}

TEST(Scene, ParticleCountOverTheLimit) {
    Json scene = base_scene();
    scene["max_particles"] = 100;
    const std::string m = error_of(scene);
    EXPECT_TRUE(starts_with(m, "test.json: scene would make ")) << m;
    EXPECT_TRUE(contains(m, "(200 fluid")) << m;  // 10 x 20 lattice
    EXPECT_TRUE(contains(m, "the limit is max_particles = 100")) << m;
}

TEST(Scene, ObstacleKeysDependOnTheShape) {
    Json scene = base_scene();
    scene["obstacles"] = Json::parse(R"([{"shape": "sphere", "center": [0.5, 0.5], "radius": 0.1}])");
    EXPECT_EQ(error_of(scene), "");
    scene["obstacles"][0]["min"] = {0, 0};
    EXPECT_TRUE(contains(error_of(scene), "obstacles.0.min: a sphere takes center and radius, not min"))
        << error_of(scene);
    scene["obstacles"] = Json::parse(R"([{"shape": "box", "min": [0.5, 0]}])");
    EXPECT_TRUE(contains(error_of(scene), "obstacles.0: a box needs \"max\"")) << error_of(scene);
    scene["obstacles"] = Json::parse(R"([{"shape": "cylinder"}])");
    EXPECT_TRUE(contains(error_of(scene), "expected one of \"box\", \"sphere\"")) << error_of(scene);
}

TEST(Scene, ProbesLoadAndRoundTrip) {
    Json scene = base_scene();
    scene["probes"] = Json::parse(R"([{"name": "P1", "kind": "pressure", "position": [0.5, 0.25]},
                                       {"name": "Pwall", "position": [1, 0.2]},
                                       {"name": "H1", "kind": "height", "position": [0.3]}])");
    const SimulationDef def = parse_scene(scene.dump(), "test.json");
    ASSERT_EQ(def.probes.size(), 3u);
    EXPECT_EQ(def.probes[1].kind, "pressure");  // the default kind
    EXPECT_DOUBLE_EQ(def.probes[1].position[0], 1.0);  // on the wall face x = domain.max.x
    EXPECT_EQ(def.probes[2].kind, "height");
    EXPECT_DOUBLE_EQ(def.probes[2].position[0], 0.3);
    const SimulationDef again = parse_scene(scene_to_json(def), "again.json");
    ASSERT_EQ(again.probes.size(), 3u);
    for (size_t i = 0; i < 3; ++i) {
        EXPECT_EQ(again.probes[i].name, def.probes[i].name);
        EXPECT_EQ(again.probes[i].kind, def.probes[i].kind);
        EXPECT_EQ(again.probes[i].position, def.probes[i].position);
    }
    // Without probes the written scene has no "probes" key.
    EXPECT_FALSE(contains(scene_to_json(parse_scene(base_scene().dump(), "test.json")), "probes"));
}

TEST(Scene, BadProbesNameTheProbeAndWhatIsValid) {
    auto with_probes = [](const char* probes) {
        Json scene = base_scene();
        scene["probes"] = Json::parse(probes);
        return error_of(scene);
    };
    EXPECT_EQ(with_probes(R"([{"name": "A", "position": [0.5, 0.5]}, {"name": "B", "position": [0.5, 0.5]},
                              {"name": "C", "position": [1.2, 0.1]}])"),
              "test.json: probes.2.position: [1.2, 0.1] is outside the domain [0, 0] to [1, 1]");
    EXPECT_EQ(with_probes(R"([{"name": "H", "kind": "height", "position": [1.5]}])"),
              "test.json: probes.0.position: [1.5] is outside the domain's x range [0, 1]");
    EXPECT_EQ(with_probes(R"([{"name": "P1", "position": [0.5, 0.5]}, {"name": "P1", "position": [0.2, 0.5]}])"),
              "test.json: probes.1.name: \"P1\" is already the name of probes.0");
    EXPECT_EQ(with_probes(R"([{"name": "", "position": [0.5, 0.5]}])"),
              "test.json: probes.0.name: a probe needs a name (its column in probes.csv)");
    EXPECT_EQ(with_probes(R"([{"position": [0.5, 0.5]}])"),
              "test.json: probes.0: a probe needs \"name\" (name and position)");
    EXPECT_TRUE(starts_with(with_probes(R"([{"name": "V", "kind": "velocity", "position": [0.5, 0.5]}])"),
                            "test.json: probes.0.kind: expected one of \"pressure\", \"height\", got \"velocity\""))
        << with_probes(R"([{"name": "V", "kind": "velocity", "position": [0.5, 0.5]}])");
    EXPECT_EQ(with_probes(R"([{"name": "P", "position": [0.5]}])"),
              "test.json: probes.0.position: a pressure probe takes 2 coordinates (x, y) in 2D, got [0.5]");
    EXPECT_EQ(with_probes(R"([{"name": "H", "position": [0.5, 0.5], "kind": "height"}])"),
              "test.json: probes.0.position: a height probe takes 1 coordinate (x) in 2D, got [0.5,0.5]");
    EXPECT_TRUE(contains(with_probes(R"([{"name": "P", "positon": [0.5, 0.5]}])"),
                         "unknown key \"probes.0.positon\" (did you mean \"probes.0.position\"?)"));
    for (const char* name : {"a,b", "a\\\"b", " P", "P ", "line\\nbreak"}) {
        Json scene = base_scene();
        const Json json_name = Json::parse(std::string("\"") + name + "\"");
        scene["probes"] = Json::array({{{"name", json_name}, {"position", {0.5, 0.5}}}});
        const std::string m = error_of(scene);
        EXPECT_TRUE(starts_with(m, "test.json: probes.0.name: ")) << name << ": " << m;
        EXPECT_TRUE(contains(m, "would break the probes.csv header")) << name << ": " << m;
    }
    EXPECT_TRUE(contains(with_probes(R"([{"name": "time", "position": [0.5, 0.5]}])"),
                         "probes.0.name: \"time\" is probes.csv's first column"));

    Json scene3 = Json::parse(R"({"version": 1, "dimension": 3, "particle_spacing": 0.05,
                                  "domain": {"min": [0, 0, 0], "max": [1, 1, 1]},
                                  "fluid_blocks": [{"min": [0, 0, 0], "max": [0.2, 0.2, 0.2]}],
                                  "probes": [{"name": "H", "kind": "height", "position": [0.5, 0.5, 0.5]}]})");
    EXPECT_EQ(error_of(scene3),
              "test.json: probes.0.position: a height probe takes 2 coordinates (x, z) in 3D, got [0.5,0.5,0.5]");
    scene3["probes"][0]["position"] = {0.5, 1.5};
    EXPECT_EQ(error_of(scene3),
              "test.json: probes.0.position: [0.5, 1.5] is outside the domain's x, z range [0, 0] to [1, 1]");
    scene3["probes"][0]["position"] = {0.5, 1.0};  // on the wall face z = domain.max.z
    EXPECT_EQ(error_of(scene3), "");
}

TEST(Scene, FluidBlocksNeedMinAndMax) {
    Json scene = base_scene();
    scene["fluid_blocks"][0].erase("max");
    EXPECT_TRUE(contains(error_of(scene), "fluid_blocks.0: a fluid block needs \"max\"")) << error_of(scene);
}

TEST(Scene, OverridesAreAppliedAndTypeChecked) {
    const std::string text = base_scene().dump();
    const SimulationDef def =
        parse_scene(text, "test.json",
                    {"particle_spacing=0.01", "fluid.viscosity.alpha=0.05", "solver.name=wcsph",
                     "fluid_blocks.0.max=[0.3,0.5]", "fluid.eos.clamp_negative_pressure=false", "description=42",
                     "fluid.kernel.name=wendland_c2", "end_time=0.25"});
    EXPECT_DOUBLE_EQ(def.particle_spacing, 0.01);
    EXPECT_DOUBLE_EQ(def.fluid.viscosity.alpha, 0.05);
    EXPECT_DOUBLE_EQ(def.fluid_blocks[0].max[0], 0.3);
    EXPECT_DOUBLE_EQ(def.fluid_blocks[0].max[1], 0.5);
    EXPECT_FALSE(def.fluid.eos.clamp_negative_pressure);
    EXPECT_EQ(def.description, "42");
    EXPECT_EQ(def.fluid.kernel.name, "wendland_c2");
    EXPECT_DOUBLE_EQ(def.end_time, 0.25);

    EXPECT_EQ(error_of(text, {"particle_spacing=abc"}),
              "test.json: --set particle_spacing=abc: expected a number in (0, 1] m, got \"abc\"");
    EXPECT_EQ(error_of(text, {"particle_spacing=-1"}),
              "test.json: --set particle_spacing=-1: expected a number in (0, 1] m, got -1");
    EXPECT_TRUE(contains(error_of(text, {"fluid.viscosty.alpha=0.1"}),
                         "--set fluid.viscosty.alpha=0.1: unknown key \"fluid.viscosty\" (did you mean "
                         "\"fluid.viscosity\"?)"))
        << error_of(text, {"fluid.viscosty.alpha=0.1"});
    EXPECT_TRUE(contains(error_of(text, {"fluid_blocks.0.max=[0.3,0.5,0.1]"}), "expected a list of 2 numbers"));
    EXPECT_TRUE(contains(error_of(text, {"fluid_blocks.4.max=[0.3,0.5]"}), "\"fluid_blocks\" has 1 items"));
    EXPECT_TRUE(contains(error_of(text, {"particle_spacing"}), "expected KEY=VALUE"));
    EXPECT_TRUE(contains(error_of(text, {"solver.name=nope"}), "--set solver.name=nope: expected one of"));
}

TEST(Scene, OverrideThatIsNotUtf8NamesTheByte) {
    // 0x81 cannot start a UTF-8 sequence; the scene written beside the frames could not hold it.
    EXPECT_EQ(error_of(base_scene(), {"description=ab\x81"}),
              "test.json: --set description=ab\x81: not UTF-8 text (invalid UTF-8 byte at index 14: 0x81)");
    const std::string m = error_of(base_scene(), {"fluid.kernel\xff.name=x"});
    EXPECT_TRUE(contains(m, ": not UTF-8 text (invalid UTF-8 byte")) << m;
}

TEST(Scene, OverrideOfTheVersionIsRefused) {
    EXPECT_EQ(error_of(base_scene(), {"version=2"}),
              "test.json: --set version=2: \"version\" is the scene file's format (this Rivulet reads version 1), "
              "not a value to override");
}

TEST(Scene, OverrideCanAddAListItem) {
    const SimulationDef def = parse_scene(base_scene().dump(), "test.json",
                                          {R"(fluid_blocks.1={"min":[0.5,0],"max":[0.7,0.2]})"});
    ASSERT_EQ(def.fluid_blocks.size(), 2u);
    EXPECT_DOUBLE_EQ(def.fluid_blocks[1].min[0], 0.5);
}

TEST(Scene, FindSceneByNameOrPath) {
    const std::string path = find_scene("dam_break_2d");
    EXPECT_TRUE(std::filesystem::is_regular_file(path)) << path;
    EXPECT_EQ(scene_name(path), "dam_break_2d");
    EXPECT_EQ(find_scene(path), path);
    EXPECT_EQ(find_scene("dam_break_2d.json"), path);
    try {
        find_scene("dam_brake_2d");
        FAIL() << "no error";
    } catch (const SceneError& e) {
        const std::string m = e.what();
        EXPECT_TRUE(starts_with(m, "dam_brake_2d: no such scene file")) << m;
        EXPECT_TRUE(contains(m, "did you mean \"dam_break_2d\"")) << m;
    }
}

TEST(Scene, ParametersJsonListsEveryDeclaration) {
    const Json j = Json::parse(parameters_json());
    std::set<std::string> paths;
    for (const Json& p : j["parameters"]) {
        paths.insert(p["path"].get<std::string>());
        for (const char* key : {"type", "unit", "default", "min", "max", "choices", "doc", "runtime"})
            EXPECT_TRUE(p.contains(key)) << p["path"] << " lacks " << key;
    }
    EXPECT_EQ(paths.size(), simulation_parameters().size());
    EXPECT_EQ(j["fluid_block_parameters"].size(), fluid_block_parameters().size());
    EXPECT_EQ(j["obstacle_parameters"].size(), obstacle_parameters().size());
    EXPECT_EQ(j["probe_parameters"].size(), probe_parameters().size());
}

}  // namespace
}  // namespace rivulet

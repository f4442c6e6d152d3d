// The parameter declarations (params.h): completeness, get/set round trips, value validation messages and
// whole-definition consistency checks.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "params.h"
#include "simulation.h"

namespace rivulet {
namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string joined(const std::vector<std::string>& messages) {
    std::string out;
    for (const std::string& m : messages) out += m + "\n";
    return out;
}

/// A definition that is valid: one block in the default 1 m box.
SimulationDef valid_def() {
    SimulationDef def;
    def.particle_spacing = 0.02;
    def.fluid_blocks.push_back({{0, 0, 0}, {0.2, 0.4, 0}});
    return def;
}

TEST(Params, EveryFieldOfSimulationDefIsDeclaredOnce) {
    const std::vector<std::string> expected = {
        "description", "dimension", "particle_spacing", "gravity", "domain.min", "domain.max",
        "fluid.rest_density", "fluid.kernel.name", "fluid.kernel.support_ratio", "fluid.eos.name",
        "fluid.eos.speed_of_sound", "fluid.eos.gamma", "fluid.eos.clamp_negative_pressure",
        "fluid.viscosity.model", "fluid.viscosity.alpha", "fluid.viscosity.kinematic",
        "fluid.viscosity.boundary_alpha", "fluid.viscosity.xsph", "fluid.surface_tension", "fluid.density_diffusion",
        "solver.name",
        "solver.cfl", "solver.dt_min", "solver.dt_max", "solver.max_density_error",
        "solver.max_divergence_error", "solver.min_iterations", "solver.max_iterations",
        "solver.blowup_density_error", "solver.cache_gradients", "solver.chebyshev_rho", "solver.pressure_gradient", "solver.adaptive_dt", "solver.pbf.vorticity_confinement", "start_time", "end_time", "output.interval", "output.format",
        "max_particles"};
    std::set<std::string> declared;
    for (const ParamDecl& p : simulation_parameters()) {
        EXPECT_TRUE(declared.insert(p.path).second) << "declared twice: " << p.path;
        EXPECT_NE(std::string(p.doc), "") << p.path << " has no doc";
    }
    EXPECT_EQ(declared, std::set<std::string>(expected.begin(), expected.end()));
    for (const std::string& path : expected) EXPECT_NE(find_parameter(path), nullptr) << path;
    EXPECT_EQ(find_parameter("fluid.viscosity"), nullptr);
}

TEST(Params, DefaultsAreValidAndRoundTrip) {
    const SimulationDef defaults;
    for (const ParamDecl& p : simulation_parameters()) {
        ParamValue v = p.get(defaults);
        if (auto* vec = std::get_if<std::vector<double>>(&v)) vec->resize(2);
        EXPECT_EQ(validate(p, v, 2), "") << p.path << " default " << to_string(v);
        SimulationDef def;
        p.set(def, v);
        ParamValue back = p.get(def);
        if (auto* vec = std::get_if<std::vector<double>>(&back)) vec->resize(2);
        EXPECT_EQ(back, v) << p.path;
    }
}

// Each setter must write its own field: setting a changed value through the declaration has to show up in
// the definition read back through every other declaration unchanged.
TEST(Params, SettersWriteTheirOwnField) {
    for (const ParamDecl& p : simulation_parameters()) {
        ParamValue changed;
        switch (p.type) {
            case ParamType::real: changed = p.max < 1e300 ? p.max : p.min + 1.0; break;
            case ParamType::integer: changed = p.max; break;
            case ParamType::boolean: changed = !std::get<bool>(p.get(SimulationDef{})); break;
            case ParamType::choice: changed = p.choices.back(); break;
            case ParamType::vector: changed = std::vector<double>{0.25, 0.5}; break;
            case ParamType::text: changed = std::string("changed"); break;
            case ParamType::points: changed = std::vector<double>{0.1, 0.2, 0.3, 0.2, 0.2, 0.4}; break;
        }
        SimulationDef def;
        ASSERT_EQ(set_parameter(def, p.path, changed), "") << p.path;
        for (const ParamDecl& q : simulation_parameters()) {
            ParamValue now = q.get(def);
            ParamValue before = q.get(SimulationDef{});
            if (auto* v = std::get_if<std::vector<double>>(&now)) v->resize(2);
            if (auto* v = std::get_if<std::vector<double>>(&before)) v->resize(2);
            if (q.path == p.path)
                EXPECT_EQ(now, changed) << p.path;
            else
                EXPECT_EQ(now, before) << "setting " << p.path << " changed " << q.path;
        }
    }
}

TEST(Params, RuntimeFlags) {
    for (const ParamDecl& p : simulation_parameters()) {
        const std::string path = p.path;
        const bool fluid = path.rfind("fluid.", 0) == 0 && path.rfind("fluid.kernel.", 0) != 0;
        const bool expected = fluid || path.rfind("solver.", 0) == 0 || path == "gravity";
        EXPECT_EQ(p.runtime, expected) << path;
    }
}

TEST(Params, SolverChoicesComeFromTheRegistry) {
    const ParamDecl* solver = find_parameter("solver.name");
    ASSERT_NE(solver, nullptr);
    EXPECT_EQ(solver->choices, solver_names());
    EXPECT_FALSE(solver->choices.empty());
}

TEST(Params, NegativeSpacingNamesRangeUnitAndValue) {
    const std::string m = validate(*find_parameter("particle_spacing"), ParamValue{-0.004}, 2);
    EXPECT_EQ(m, "expected a number in (0, 1] m, got -0.004");
}

TEST(Params, ZeroDensityIsRejected) {
    const std::string m = validate(*find_parameter("fluid.rest_density"), ParamValue{0.0}, 2);
    EXPECT_TRUE(contains(m, "(0, 100000] kg/m^3")) << m;
    EXPECT_TRUE(contains(m, "got 0")) << m;
}

TEST(Params, DimensionMustBeTwoOrThree) {
    const ParamDecl& d = *find_parameter("dimension");
    EXPECT_EQ(validate(d, ParamValue{4.0}, 2), "expected an integer in [2, 3], got 4");
    EXPECT_NE(validate(d, ParamValue{2.5}, 2), "");
    EXPECT_EQ(validate(d, ParamValue{3.0}, 2), "");
}

TEST(Params, WrongTypesAreRejected) {
    EXPECT_EQ(validate(*find_parameter("particle_spacing"), ParamValue{std::string("small")}, 2),
              "expected a number in (0, 1] m, got \"small\"");
    EXPECT_EQ(validate(*find_parameter("fluid.eos.clamp_negative_pressure"), ParamValue{1.0}, 2),
              "expected true or false, got 1");
    EXPECT_NE(validate(*find_parameter("description"), ParamValue{3.0}, 2), "");
}

TEST(Params, ChoicesListTheValidNamesAndSuggest) {
    const std::string m = validate(*find_parameter("fluid.kernel.name"), ParamValue{std::string("cubic")}, 2);
    EXPECT_EQ(m, "expected one of \"cubic_spline\", \"wendland_c2\", got \"cubic\" (did you mean \"cubic_spline\"?)");
    EXPECT_EQ(validate(*find_parameter("fluid.eos.name"), ParamValue{std::string("linear")}, 2), "");
}

TEST(Params, VectorsNeedDimensionComponents) {
    const ParamDecl& g = *find_parameter("gravity");
    EXPECT_EQ(validate(g, ParamValue{std::vector<double>{0, -9.81}}, 2), "");
    const std::string m = validate(g, ParamValue{std::vector<double>{0, -9.81, 0}}, 2);
    EXPECT_TRUE(contains(m, "a list of 2 numbers")) << m;
    EXPECT_TRUE(contains(m, "got [0, -9.81, 0]")) << m;
    EXPECT_NE(validate(g, ParamValue{std::vector<double>{0, -9.81}}, 3), "");
    EXPECT_NE(validate(g, ParamValue{std::vector<double>{0, -1e6}}, 2), "");
}

TEST(Params, SetParameterChecksAndSets) {
    SimulationDef def;
    EXPECT_EQ(set_parameter(def, "fluid.viscosity.alpha", ParamValue{0.05}), "");
    EXPECT_EQ(def.fluid.viscosity.alpha, 0.05);
    EXPECT_EQ(set_parameter(def, "max_particles", ParamValue{1234.0}), "");
    EXPECT_EQ(def.max_particles, 1234u);
    EXPECT_NE(set_parameter(def, "fluid.viscosity.alpha", ParamValue{-1.0}), "");
    EXPECT_EQ(def.fluid.viscosity.alpha, 0.05) << "a rejected value must not be set";
    const std::string unknown = set_parameter(def, "fluid.viscosity.alfa", ParamValue{0.1});
    EXPECT_TRUE(contains(unknown, "did you mean \"fluid.viscosity.alpha\"")) << unknown;
}

TEST(Params, NearestNameIsTheClosestByEditDistance) {
    EXPECT_EQ(nearest_name("partcle_spacing", {"particle_spacing", "dimension", "gravity"}), "particle_spacing");
    EXPECT_EQ(nearest_name("wcsp", {"pcisph", "wcsph", "iisph"}), "wcsph");
    EXPECT_EQ(nearest_name("x", {}), "");
}

TEST(Params, ToStringForms) {
    EXPECT_EQ(to_string(ParamValue{0.05}), "0.05");
    EXPECT_EQ(to_string(ParamValue{1000.0}), "1000");
    EXPECT_EQ(to_string(ParamValue{true}), "true");
    EXPECT_EQ(to_string(ParamValue{std::string("tait")}), "\"tait\"");
    EXPECT_EQ(to_string(ParamValue{std::vector<double>{0, 1.5}}), "[0, 1.5]");
}

TEST(Params, ValidDefinitionHasNoProblems) { EXPECT_EQ(joined(validate_def(valid_def())), ""); }

TEST(Params, BlockOutsideTheDomain) {
    SimulationDef def = valid_def();
    def.fluid_blocks[0].max = {1.5, 0.4, 0};
    const std::string m = joined(validate_def(def));
    EXPECT_TRUE(contains(m, "fluid_blocks.0: the block [0, 0] to [1.5, 0.4] is not inside the domain [0, 0] to [1, 1]"))
        << m;
}

TEST(Params, InvertedBoxes) {
    SimulationDef def = valid_def();
    def.domain.max = {1, 0, 0};
    def.fluid_blocks[0].min = {0.3, 0, 0};
    def.fluid_blocks[0].max = {0.2, 0.4, 0};
    const std::string m = joined(validate_def(def));
    EXPECT_TRUE(contains(m, "domain: min must be below max")) << m;
    EXPECT_TRUE(contains(m, "fluid_blocks.0: min must be below max")) << m;
}

TEST(Params, ObstaclesInsideTheDomain) {
    SimulationDef def = valid_def();
    ObstacleDef box;
    box.shape = "box";
    box.min = {0.5, 0, 0};
    box.max = {0.6, 0.1, 0};
    ObstacleDef sphere;
    sphere.shape = "sphere";
    sphere.center = {0.5, 0.5, 0};
    sphere.radius = 0.1;
    def.obstacles = {box, sphere};
    EXPECT_EQ(joined(validate_def(def)), "");
    def.obstacles[0].max = {1.2, 0.1, 0};
    def.obstacles[1].center = {0.95, 0.5, 0};
    const std::string m = joined(validate_def(def));
    EXPECT_TRUE(contains(m, "obstacles.0: the box")) << m;
    EXPECT_TRUE(contains(m, "obstacles.1: the sphere at [0.95, 0.5] with radius 0.1 m is not inside")) << m;
    def.obstacles[1].center = {0.5, 0.5, 0};
    def.obstacles[1].radius = 0;
    EXPECT_TRUE(contains(joined(validate_def(def)), "obstacles.1.radius: a sphere needs a radius > 0 m"));
}

TEST(Params, TimesAndIterationLimitsMustBeOrdered) {
    SimulationDef def = valid_def();
    def.start_time = 1.0;
    def.end_time = 0.5;
    def.solver.dt_min = 0.01;
    def.solver.dt_max = 0.001;
    def.solver.min_iterations = 50;
    def.solver.max_iterations = 10;
    const std::string m = joined(validate_def(def));
    EXPECT_TRUE(contains(m, "end_time: must be after start_time (1 s), got 0.5 s")) << m;
    EXPECT_TRUE(contains(m, "solver.dt_min: must be below solver.dt_max")) << m;
    EXPECT_TRUE(contains(m, "solver.min_iterations: must not exceed solver.max_iterations (10), got 50")) << m;
}

TEST(Params, FluidParticleEstimate) {
    // The 2D dam break: a = 0.146 m, column a x 2a at spacing a / 50 is a 50 x 100 lattice.
    SimulationDef def;
    def.particle_spacing = 0.00292;
    def.domain.max = {0.584, 0.4, 0};
    def.fluid_blocks.push_back({{0, 0, 0}, {0.146, 0.292, 0}});
    EXPECT_EQ(estimate_fluid_particles(def), 5000u);
    def.fluid_blocks[0].spacing_scale = 0.5;
    EXPECT_EQ(estimate_fluid_particles(def), 20000u);
    def.dimension = 3;
    def.fluid_blocks[0].spacing_scale = 1.0;
    def.domain.max = {0.584, 0.4, 0.146};
    def.fluid_blocks[0].max = {0.146, 0.292, 0.146};
    EXPECT_EQ(estimate_fluid_particles(def), 250000u);
}

TEST(Params, ParticleLimitNamesCountAndLimit) {
    SimulationDef def = valid_def();
    def.particle_spacing = 0.0001;  // 2000 x 4000 = 8,000,000 fluid particles
    const std::string m = joined(validate_def(def));
    EXPECT_TRUE(contains(m, "scene would make ")) << m;
    EXPECT_TRUE(contains(m, "(8,000,000 fluid")) << m;
    EXPECT_TRUE(contains(m, "the limit is max_particles = 5,000,000")) << m;
    def.max_particles = 20000000;
    EXPECT_EQ(joined(validate_def(def)), "");
}

TEST(Params, ParticleCountTooLargeToCountIsOverTheLimit) {
    SimulationDef def = valid_def();
    // 1e-300 m: the lattice and wall counts overflow a double (inf, and inf - inf for the walls).
    def.particle_spacing = 1e-300;
    const std::string m = joined(validate_def(def));
    EXPECT_TRUE(contains(m, "particle_spacing: 1e-300 m makes more particles than can be counted")) << m;
    EXPECT_TRUE(contains(m, "the limit is max_particles = 5,000,000")) << m;
    def.dimension = 3;
    def.particle_spacing = 1e-110;  // 1e110 particles along each axis of the 1 m box, whose cube overflows
    EXPECT_TRUE(contains(joined(validate_def(def)), "makes more particles than can be counted"))
        << joined(validate_def(def));
}

}  // namespace
}  // namespace rivulet

// The one declaration of every scene parameter: dotted path, type, unit, default, valid range and doc.
// The scene loader validates JSON against it, the CLI's --set type-checks overrides with it, error
// messages quote it, and the web UI builds its controls from it (through parameters_json in the web API).
//
//     for (const rivulet::ParamDecl& p : rivulet::simulation_parameters())
//         std::printf("%s [%s] %s\n", p.path, p.unit, p.doc);
//     rivulet::SimulationDef def;
//     std::string err = rivulet::set_parameter(def, "fluid.viscosity.alpha", rivulet::ParamValue{0.05});
#pragma once
#include <functional>
#include <string>
#include <variant>
#include <vector>

#include "simulation_def.h"

namespace rivulet {

/// The kind of value a parameter holds.
enum class ParamType {
    real,     ///< A floating-point number.
    integer,  ///< A whole number.
    boolean,  ///< true or false.
    choice,   ///< One of a fixed list of names.
    vector,   ///< A list of `dimension` numbers (2 or 3 in a scene, always stored as 3).
    text,     ///< Free text.
    points,   ///< A list of [x, y] points, held as one flat list of numbers (x0, y0, x1, y1, ...).
};

/// Name of a ParamType as written in messages ("number", "integer", ...).
const char* param_type_name(ParamType type);

/// A parameter value: a number (real or integer), a boolean, a name/text, or a vector (points: flat).
using ParamValue = std::variant<double, bool, std::string, std::vector<double>>;

/// Human-readable form of a value, as written in messages and JSON-like ("0.05", "true", "\"tait\"", "[0, 1]").
std::string to_string(const ParamValue& value);

/// Everything known about one parameter, independent of where it is stored.
struct ParamInfo {
    const char* path = "";      ///< Dotted path in the scene ("fluid.viscosity.alpha"); list items use "[]".
    ParamType type = ParamType::real;
    const char* unit = "";      ///< SI unit ("m", "kg/m^3", "1" for dimensionless, "" for none).
    double min = 0.0;           ///< Smallest valid value (numbers and vector components).
    double max = 0.0;           ///< Largest valid value.
    bool min_exclusive = false; ///< The value must be strictly greater than min.
    std::vector<std::string> choices;  ///< Valid names for a choice.
    const char* doc = "";       ///< One sentence for help texts and tooltips.
    bool runtime = false;       ///< Can change while a simulation runs (Simulation::update), without a reset.
};

/// A parameter stored in an object of type T (SimulationDef, FluidBlockDef, ObstacleDef or ProbeDef).
template <class T>
struct ParamDeclOf : ParamInfo {
    std::function<ParamValue(const T&)> get;            ///< Reads the value.
    std::function<void(T&, const ParamValue&)> set;     ///< Writes a value that passed validate().
};

/// A top-level scene parameter.
using ParamDecl = ParamDeclOf<SimulationDef>;

/// Every parameter of SimulationDef, in documentation order (lists excluded).
const std::vector<ParamDecl>& simulation_parameters();
/// Parameters of each item of `fluid_blocks` (paths relative to the item: "min", "max", ...).
const std::vector<ParamDeclOf<FluidBlockDef>>& fluid_block_parameters();
/// Parameters of each item of `obstacles` (paths relative to the item).
const std::vector<ParamDeclOf<ObstacleDef>>& obstacle_parameters();
/// Parameters of each item of `probes` (paths relative to the item).
const std::vector<ParamDeclOf<ProbeDef>>& probe_parameters();
/// Number of coordinates a probe's position takes: `dimension` for a pressure probe, `dimension` - 1 (the
/// horizontal ones, x and z) for a height probe.
int probe_coordinates(const ProbeDef& probe, int dimension);
/// "" when `name` can head a probes.csv column (printable ASCII other than ',' and '"', no leading or
/// trailing space, not "time"), else what is wrong with it.
std::string probe_name_problem(const std::string& name);

/// Finds a top-level parameter by dotted path, or nullptr.
const ParamDecl* find_parameter(const std::string& path);

/// Checks a value against a declaration. Returns "" when valid, else a message naming the expected type
/// or range (the caller adds the file and key). `dimension` is the vector length expected (2 or 3).
std::string validate(const ParamInfo& info, const ParamValue& value, int dimension);

/// Validates and sets a top-level parameter by path. Returns "" on success, else a message.
std::string set_parameter(SimulationDef& def, const std::string& path, const ParamValue& value);

/// The declared path closest to `path` by edit distance among `candidates` (for "did you mean").
std::string nearest_name(const std::string& path, const std::vector<std::string>& candidates);

/// Checks a whole definition for consistency beyond single values (blocks inside the domain,
/// particle count limit, ...). Returns one message per problem; empty when the definition is valid.
std::vector<std::string> validate_def(const SimulationDef& def);

/// Number of fluid particles the blocks of `def` produce (before obstacles carve them).
size_t estimate_fluid_particles(const SimulationDef& def);

}  // namespace rivulet

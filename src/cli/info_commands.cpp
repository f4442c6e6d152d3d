// `rivulet scenes` and `rivulet params`.
#include <cmath>
#include <cstdio>

#include "cli/commands.h"
#include "scene/scene.h"

namespace rivulet::cli {

namespace {

std::string range_of(const ParamInfo& p) {
    switch (p.type) {
        case ParamType::real:
        case ParamType::integer:
        case ParamType::vector:
        case ParamType::points: {
            std::string lo = to_string(ParamValue{p.min});
            if (std::isinf(p.max)) return (p.min_exclusive ? "> " : ">= ") + lo;
            return (p.min_exclusive ? "(" : "[") + lo + ", " + to_string(ParamValue{p.max}) + "]";
        }
        case ParamType::boolean: return "true|false";
        case ParamType::choice: {
            std::string out;
            for (size_t i = 0; i < p.choices.size(); ++i) out += (i ? "|" : "") + p.choices[i];
            return out;
        }
        case ParamType::text: return "text";
    }
    return "";
}

template <class T>
void print_params(const std::vector<ParamDeclOf<T>>& decls, const T& defaults, const std::string& prefix, int dim) {
    for (const auto& p : decls) {
        ParamValue value = p.get(defaults);
        if (auto* v = std::get_if<std::vector<double>>(&value); v && p.type == ParamType::vector) v->resize(static_cast<size_t>(dim));
        const std::string unit = std::string(p.unit).empty() || std::string(p.unit) == "1" ? "" : p.unit;
        std::printf("%-34s %-8s %-16s %-26s %s%s\n", (prefix + p.path).c_str(), unit.c_str(),
                    to_string(value).c_str(), range_of(p).c_str(), p.doc, p.runtime ? " (runtime)" : "");
    }
}

}  // namespace

int scenes_command() {
    const std::vector<SceneInfo> scenes = list_scenes();
    if (scenes.empty()) {
        std::fprintf(stderr, "rivulet: no scenes found in %s\n", scenes_dir().c_str());
        return kExitFailure;
    }
    size_t width = 0;
    for (const SceneInfo& s : scenes) width = std::max(width, s.name.size());
    for (const SceneInfo& s : scenes) std::printf("%-*s  %s\n", static_cast<int>(width), s.name.c_str(), s.description.c_str());
    std::printf("\n(in %s; run one with `rivulet run NAME`)\n", scenes_dir().c_str());
    return kExitOk;
}

int params_command(bool json) {
    if (json) {
        std::printf("%s\n", parameters_json().c_str());
        return kExitOk;
    }
    std::printf("%-34s %-8s %-16s %-26s %s\n", "PARAMETER", "UNIT", "DEFAULT (2D)", "VALID", "DESCRIPTION");
    print_params(simulation_parameters(), SimulationDef{}, "", 2);
    print_params(fluid_block_parameters(), FluidBlockDef{}, "fluid_blocks.N.", 2);
    print_params(obstacle_parameters(), ObstacleDef{}, "obstacles.N.", 2);
    print_params(probe_parameters(), ProbeDef{}, "probes.N.", 2);
    std::printf("\nVectors have `dimension` components. (runtime) parameters can change while a simulation runs.\n"
                "Set any of them with `rivulet run SCENE --set PATH=VALUE`.\n");
    return kExitOk;
}

}  // namespace rivulet::cli

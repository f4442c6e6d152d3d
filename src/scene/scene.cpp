// Scene loading, --set overrides and scene writing, all driven by the declarations in params.h.
#include "scene/scene.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "boundaries/mesh_obstacle_jacobson2013.h"
#include "scene/mesh_file.h"

#ifndef RIVULET_SCENES_DIR
#define RIVULET_SCENES_DIR "scenes"
#endif

namespace rivulet {

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

std::vector<std::string> split(const std::string& text, char separator) {
    std::vector<std::string> parts;
    std::string part;
    std::istringstream in(text);
    while (std::getline(in, part, separator)) parts.push_back(part);
    if (!text.empty() && text.back() == separator) parts.emplace_back();
    return parts;
}

std::string join(const std::vector<std::string>& parts, const std::string& separator) {
    std::string out;
    for (size_t i = 0; i < parts.size(); ++i) out += (i ? separator : "") + parts[i];
    return out;
}

/// "a", "a and b", "a, b and c".
std::string and_list(const std::vector<std::string>& items) {
    if (items.size() < 2) return join(items, "");
    return join(std::vector<std::string>(items.begin(), items.end() - 1), ", ") + " and " + items.back();
}

std::string last_segment(const std::string& path) {
    const size_t dot = path.rfind('.');
    return dot == std::string::npos ? path : path.substr(dot + 1);
}

std::string parent_of(const std::string& path) {
    const size_t dot = path.rfind('.');
    return dot == std::string::npos ? std::string() : path.substr(0, dot);
}

bool is_index(const std::string& s) {
    return !s.empty() && s.size() < 10 && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

/// JSON as written in a message, shortened.
std::string json_text(const Json& value) {
    std::string s = value.dump();
    if (s.size() > 60) s = s.substr(0, 57) + "...";
    return s;
}

/// The number text that the parser's out_of_range error quotes ("number overflow parsing '1e400'").
std::string overflowing_number(const nlohmann::json::out_of_range& e) {
    const std::string what = e.what();
    const size_t open = what.find('\''), close = what.rfind('\'');
    return open != std::string::npos && close > open ? what.substr(open + 1, close - open - 1) : "?";
}

/// Where a value came from: the file, or one of the --set overrides.
class Source {
public:
    explicit Source(std::string name) : name_(std::move(name)) {}

    const std::string& name() const { return name_; }

    /// The path of a file the scene names: relative paths are relative to the scene file's directory.
    std::string resolve(const std::string& file) const {
        const fs::path p(file);
        if (p.is_absolute()) return p.lexically_normal().string();
        std::error_code ec;
        const fs::path absolute = fs::absolute(fs::path(name_).parent_path() / p, ec);
        return (ec ? fs::path(name_).parent_path() / p : absolute).lexically_normal().string();
    }

    /// Remembers that the override `text` set `path` ("fluid_blocks.0.max").
    void add_override(const std::string& path, const std::string& text) { overrides_[path] = text; }

    /// Throws a SceneError about `path`, naming the --set that caused it when one did. `name_path`: start the
    /// message with the path (messages that quote the path themselves do not).
    [[noreturn]] void fail(const std::string& path, const std::string& message, bool name_path = true) const {
        for (const auto& [set_path, text] : overrides_) {
            const bool related = path == set_path || path.rfind(set_path + ".", 0) == 0 ||
                                 set_path.rfind(path + ".", 0) == 0;
            if (related) throw SceneError(name_ + ": --set " + text + ": " + message);
        }
        throw SceneError(name_ + ": " + (path.empty() || !name_path ? "" : path + ": ") + message);
    }

private:
    std::string name_;
    std::map<std::string, std::string> overrides_;
};

/// The object groups that contain declared parameters ("domain", "fluid", "fluid.kernel", ...).
std::set<std::string> parameter_groups() {
    std::set<std::string> groups;
    for (const ParamDecl& p : simulation_parameters()) {
        std::string g = parent_of(p.path);
        while (!g.empty()) {
            groups.insert(g);
            g = parent_of(g);
        }
    }
    return groups;
}

/// Every valid key path at the top level of a scene (parameters, groups and lists).
std::vector<std::string> top_level_paths() {
    std::vector<std::string> paths = {"version", "fluid_blocks", "obstacles", "probes"};
    for (const ParamDecl& p : simulation_parameters()) paths.emplace_back(p.path);
    for (const std::string& g : parameter_groups()) paths.push_back(g);
    return paths;
}

/// "unknown key ..." with the most likely intended key: one with the same name elsewhere, else the
/// nearest sibling by edit distance.
std::string unknown_key_message(const std::string& path, const std::vector<std::string>& valid) {
    const std::string parent = parent_of(path), key = last_segment(path);
    std::string suggestion;
    for (const std::string& v : valid)
        if (last_segment(v) == key) suggestion = v;
    if (suggestion.empty()) {
        std::vector<std::string> siblings;
        for (const std::string& v : valid)
            if (parent_of(v) == parent) siblings.push_back(v);
        suggestion = nearest_name(path, siblings.empty() ? valid : siblings);
    }
    std::string message = "unknown key \"" + path + "\"";
    if (!suggestion.empty()) message += " (did you mean \"" + suggestion + "\"?)";
    return message;
}

/// Converts JSON to a ParamValue and checks it against `info`; fails with the expected type and range.
ParamValue read_value(const Json& json, const ParamInfo& info, int dimension, const Source& source,
                      const std::string& path) {
    ParamValue value;
    bool convertible = true;
    if (info.type == ParamType::points) {
        // [[x, y], ...] as one flat list.
        std::vector<double> flat;
        convertible = json.is_array();
        for (size_t i = 0; convertible && i < json.size(); ++i) {
            const Json& q = json[i];
            convertible = q.is_array() && q.size() == 2 && q[0].is_number() && q[1].is_number();
            if (convertible) flat.insert(flat.end(), {q[0].get<double>(), q[1].get<double>()});
        }
        if (convertible) {
            value = flat;
            const std::string message = validate(info, value, dimension);
            if (!message.empty()) source.fail(path, message.substr(0, message.find(", got ")) + ", got " + json_text(json));
            return value;
        }
        source.fail(path, "expected a list of [x, y] points, got " + json_text(json));
    }
    if (json.is_number()) {
        value = json.get<double>();
    } else if (json.is_boolean()) {
        value = json.get<bool>();
    } else if (json.is_string()) {
        value = json.get<std::string>();
    } else if (json.is_array() && std::all_of(json.begin(), json.end(), [](const Json& x) { return x.is_number(); })) {
        std::vector<double> v;
        for (const Json& x : json) v.push_back(x.get<double>());
        value = v;
    } else {
        convertible = false;
    }
    if (convertible) {
        const std::string message = validate(info, value, dimension);
        if (!message.empty()) source.fail(path, message);
        return value;
    }
    // Objects, null and mixed lists: take the "expected ..." part of validate's message for a value of a
    // surely wrong type, and name the JSON given.
    const ParamValue wrong = info.type == ParamType::vector ? ParamValue{false} : ParamValue{std::vector<double>{}};
    std::string message = validate(info, wrong, dimension);
    message = message.substr(0, message.find(", got ")) + ", got " + json_text(json);
    source.fail(path, message);
}

/// Applies one "dotted.path=VALUE" override to the JSON tree.
void apply_override(Json& root, const std::string& text, Source& source) {
    const size_t eq = text.find('=');
    if (eq == std::string::npos || eq == 0)
        throw SceneError(source.name() + ": --set " + text + ": expected KEY=VALUE, e.g. particle_spacing=0.005");
    try {
        (void)Json(text).dump();  // the written scene and the messages are JSON: UTF-8 only
    } catch (const Json::type_error& e) {
        const std::string what = e.what();
        throw SceneError(source.name() + ": --set " + text + ": not UTF-8 text (" + what.substr(what.find("] ") + 2) +
                         ")");
    }
    const std::string key = text.substr(0, eq), raw = text.substr(eq + 1);
    const std::vector<std::string> segments = split(key, '.');
    for (const std::string& s : segments)
        if (s.empty()) throw SceneError(source.name() + ": --set " + text + ": empty name in key \"" + key + "\"");
    // The file's version was checked before the overrides; it says how to read the file, it is no setting.
    if (segments.front() == "version")
        throw SceneError(source.name() + ": --set " + text + ": \"version\" is the scene file's format (this Rivulet "
                         "reads version " + std::to_string(kSceneVersion) + "), not a value to override");
    Json value;
    try {
        value = Json::parse(raw);
    } catch (const Json::parse_error&) {
        value = raw;  // not JSON: a plain string (solver.name=wcsph)
    } catch (const Json::out_of_range& e) {
        throw SceneError(source.name() + ": --set " + text + ": number " + overflowing_number(e) +
                         " is out of range (a number's magnitude must be below 1.8e308)");
    }
    // Text and choice parameters take the text as written even when it also parses as JSON (description=42).
    if (const ParamDecl* decl = find_parameter(key))
        if ((decl->type == ParamType::text || decl->type == ParamType::choice) && !value.is_string()) value = raw;

    Json* node = &root;
    std::string path;
    for (size_t i = 0; i < segments.size(); ++i) {
        const std::string& s = segments[i];
        const bool last = i + 1 == segments.size();
        const std::string here = path.empty() ? s : path + "." + s;
        if (node->is_array()) {
            if (!is_index(s))
                throw SceneError(source.name() + ": --set " + text + ": \"" + path + "\" is a list; address its items as " +
                                 path + ".0, " + path + ".1, ...");
            const size_t index = std::stoul(s);
            if (index > node->size())
                throw SceneError(source.name() + ": --set " + text + ": \"" + path + "\" has " +
                                 std::to_string(node->size()) + " items; the next new one is " + path + "." +
                                 std::to_string(node->size()));
            if (index == node->size()) node->push_back(last ? value : Json::object());
            node = &(*node)[index];
        } else {
            if (!node->is_object())
                throw SceneError(source.name() + ": --set " + text + ": \"" + path + "\" is not an object or list");
            if (!node->contains(s)) {
                // A new list may only be started at index 0; anything else is a new object.
                const bool list = !last && (s == "fluid_blocks" || s == "obstacles" || s == "probes");
                (*node)[s] = list ? Json::array() : Json::object();
            }
            node = &(*node)[s];
        }
        if (last) *node = value;
        path = here;
    }
    source.add_override(join(segments, "."), text);
}

/// Reads a list item (a fluid block, obstacle or probe) from `json` into `item`; returns the keys it had.
/// `dimension_of(decl)` is the length of a vector parameter.
template <class T, class Dimension>
std::set<std::string> read_item_with(const Json& json, const std::vector<ParamDeclOf<T>>& decls, T& item,
                                     Dimension&& dimension_of, const std::string& prefix, const Source& source) {
    if (!json.is_object()) {
        std::vector<std::string> keys;
        for (const auto& d : decls) keys.emplace_back(d.path);
        source.fail(prefix, "expected an object with keys " + join(keys, ", ") + ", got " + json_text(json));
    }
    std::vector<std::string> valid;
    for (const auto& d : decls) valid.push_back(prefix + "." + d.path);
    std::set<std::string> seen;
    for (const auto& [key, value] : json.items()) {
        const std::string path = prefix + "." + key;
        const auto decl = std::find_if(decls.begin(), decls.end(), [&key = key](const auto& d) { return key == d.path; });
        if (decl == decls.end()) source.fail(path, unknown_key_message(path, valid), false);
        decl->set(item, read_value(value, *decl, dimension_of(*decl), source, path));
        seen.insert(key);
    }
    return seen;
}

/// read_item_with for items whose vectors all have `dimension` components.
template <class T>
std::set<std::string> read_item(const Json& json, const std::vector<ParamDeclOf<T>>& decls, T& item, int dimension,
                                const std::string& prefix, const Source& source) {
    return read_item_with(json, decls, item, [dimension](const ParamInfo&) { return dimension; }, prefix, source);
}

void require(const std::set<std::string>& seen, const std::vector<std::string>& keys, const std::string& prefix,
             const std::string& what, const Source& source) {
    for (const std::string& k : keys)
        if (!seen.count(k)) source.fail(prefix, what + " needs \"" + k + "\" (" + join(keys, " and ") + ")");
}

void read_fluid_blocks(const Json& json, SimulationDef& def, const Source& source) {
    if (!json.is_array()) source.fail("fluid_blocks", "expected a list of blocks, got " + json_text(json));
    for (size_t i = 0; i < json.size(); ++i) {
        const std::string prefix = "fluid_blocks." + std::to_string(i);
        FluidBlockDef block;
        const auto seen = read_item(json[i], fluid_block_parameters(), block, def.dimension, prefix, source);
        require(seen, {"min", "max"}, prefix, "a fluid block", source);
        def.fluid_blocks.push_back(block);
    }
}

/// The keys each obstacle shape takes: required, then optional.
std::pair<std::vector<std::string>, std::vector<std::string>> obstacle_keys(const std::string& shape) {
    if (shape == "sphere") return {{"center", "radius"}, {}};
    if (shape == "mesh") return {{"file"}, {"scale", "rotation", "translation"}};
    if (shape == "polygon") return {{"points"}, {}};
    return {{"min", "max"}, {}};
}

void read_obstacles(const Json& json, SimulationDef& def, const Source& source) {
    if (!json.is_array()) source.fail("obstacles", "expected a list of obstacles, got " + json_text(json));
    for (size_t i = 0; i < json.size(); ++i) {
        const std::string prefix = "obstacles." + std::to_string(i);
        ObstacleDef obstacle;
        // The shape first: it fixes the keys, and a mesh or polygon only exists in one dimension.
        if (json[i].is_object() && json[i].contains("shape")) {
            const auto shape = std::find_if(obstacle_parameters().begin(), obstacle_parameters().end(),
                                            [](const auto& d) { return std::string(d.path) == "shape"; });
            shape->set(obstacle, read_value(json[i]["shape"], *shape, def.dimension, source, prefix + ".shape"));
            if ((obstacle.shape == "mesh" && def.dimension != 3) || (obstacle.shape == "polygon" && def.dimension != 2))
                source.fail(prefix + ".shape", surface_problem(obstacle, def.dimension));
        }
        const auto seen = read_item(json[i], obstacle_parameters(), obstacle, def.dimension, prefix, source);
        const auto [required, optional] = obstacle_keys(obstacle.shape);
        const std::string what = obstacle.shape == "box" ? "a box" : "a " + obstacle.shape;
        require(seen, required, prefix, what, source);
        std::vector<std::string> keys = required;
        keys.insert(keys.end(), optional.begin(), optional.end());
        for (const std::string& k : seen)
            if (k != "shape" && std::find(keys.begin(), keys.end(), k) == keys.end())
                source.fail(prefix + "." + k, what + " takes " + and_list(keys) + ", not " + k);
        if (obstacle.shape == "mesh") {
            const std::string given = obstacle.file;
            obstacle.file = source.resolve(given);
            try {
                obstacle.mesh = read_mesh_file(obstacle.file);
            } catch (const MeshFileError& e) {
                source.fail(prefix + ".file", "mesh file \"" + given + "\" (" + obstacle.file + "): " + e.what());
            }
        }
        def.obstacles.push_back(obstacle);
    }
}

void read_probes(const Json& json, SimulationDef& def, const Source& source) {
    if (!json.is_array()) source.fail("probes", "expected a list of probes, got " + json_text(json));
    const char* axes[2][2] = {{"x, y", "x"}, {"x, y, z", "x, z"}};
    for (size_t i = 0; i < json.size(); ++i) {
        const std::string prefix = "probes." + std::to_string(i);
        ProbeDef probe;
        // The kind first: it fixes how many coordinates the position takes.
        if (json[i].is_object() && json[i].contains("kind")) {
            const auto kind = std::find_if(probe_parameters().begin(), probe_parameters().end(),
                                           [](const auto& d) { return std::string(d.path) == "kind"; });
            kind->set(probe, read_value(json[i]["kind"], *kind, def.dimension, source, prefix + ".kind"));
        }
        const int n = probe_coordinates(probe, def.dimension);
        if (json[i].is_object() && json[i].contains("position")) {
            const Json& position = json[i]["position"];
            if (position.is_array() && position.size() != static_cast<size_t>(n))
                source.fail(prefix + ".position",
                            "a " + probe.kind + " probe takes " + std::to_string(n) + " coordinate" +
                                (n == 1 ? "" : "s") + " (" + axes[def.dimension == 3][probe.kind == "height"] +
                                ") in " + std::to_string(def.dimension) + "D, got " + json_text(position));
        }
        const auto seen = read_item_with(
            json[i], probe_parameters(), probe,
            [&](const ParamInfo& d) { return d.type == ParamType::vector ? n : def.dimension; }, prefix, source);
        require(seen, {"name", "position"}, prefix, "a probe", source);
        def.probes.push_back(probe);
    }
}

/// Reads the keys of `object` (at `prefix`, "" for the root) into `def`.
void read_object(const Json& object, const std::string& prefix, SimulationDef& def, const Source& source,
                 const std::set<std::string>& groups, const std::vector<std::string>& valid) {
    for (const auto& [key, value] : object.items()) {
        const std::string path = prefix.empty() ? key : prefix + "." + key;
        if (path == "version") continue;
        if (path == "fluid_blocks") {
            read_fluid_blocks(value, def, source);
        } else if (path == "obstacles") {
            read_obstacles(value, def, source);
        } else if (path == "probes") {
            read_probes(value, def, source);
        } else if (const ParamDecl* decl = find_parameter(path)) {
            decl->set(def, read_value(value, *decl, def.dimension, source, path));
        } else if (groups.count(path)) {
            if (!value.is_object()) {
                std::vector<std::string> children;
                for (const std::string& v : valid)
                    if (parent_of(v) == path) children.push_back(last_segment(v));
                source.fail(path, "expected an object with keys " + join(children, ", ") + ", got " + json_text(value));
            }
            read_object(value, path, def, source, groups, valid);
        } else {
            source.fail(path, unknown_key_message(path, valid), false);
        }
    }
}

/// Line and column (1-based) of byte `offset` in `text`.
std::pair<size_t, size_t> line_column(const std::string& text, size_t offset) {
    size_t line = 1, column = 1;
    for (size_t i = 0; i < offset && i < text.size(); ++i) {
        if (text[i] == '\n') {
            ++line;
            column = 1;
        } else {
            ++column;
        }
    }
    return {line, column};
}

Json parameter_json(const ParamInfo& p, const ParamValue& default_value) {
    Json j;
    j["path"] = p.path;
    j["type"] = param_type_name(p.type);
    j["unit"] = p.unit;
    if (const double* x = std::get_if<double>(&default_value)) {
        if (p.type == ParamType::integer)
            j["default"] = static_cast<long long>(std::llround(*x));
        else
            j["default"] = *x;
    } else if (const bool* b = std::get_if<bool>(&default_value)) {
        j["default"] = *b;
    } else if (const std::string* s = std::get_if<std::string>(&default_value)) {
        j["default"] = *s;
    } else {
        j["default"] = std::get<std::vector<double>>(default_value);
    }
    const bool numeric = p.type == ParamType::real || p.type == ParamType::integer || p.type == ParamType::vector;
    j["min"] = numeric ? Json(p.min) : Json(nullptr);
    j["max"] = numeric && std::isfinite(p.max) ? Json(p.max) : Json(nullptr);
    j["min_exclusive"] = p.min_exclusive;
    j["choices"] = p.choices;
    j["doc"] = p.doc;
    j["runtime"] = p.runtime;
    return j;
}

/// Value of a declaration as scene JSON: integers as integers, vectors with `dimension` components.
Json value_json(const ParamInfo& p, const ParamValue& value, int dimension) {
    if (const double* x = std::get_if<double>(&value))
        return p.type == ParamType::integer ? Json(static_cast<long long>(std::llround(*x))) : Json(*x);
    if (const bool* b = std::get_if<bool>(&value)) return Json(*b);
    if (const std::string* s = std::get_if<std::string>(&value)) return Json(*s);
    std::vector<double> v = std::get<std::vector<double>>(value);
    if (p.type == ParamType::points) {
        Json points = Json::array();
        for (size_t i = 0; i + 1 < v.size(); i += 2) points.push_back({v[i], v[i + 1]});
        return points;
    }
    v.resize(static_cast<size_t>(dimension == 3 ? 3 : 2));
    return Json(v);
}

template <class T>
Json item_json(const std::vector<ParamDeclOf<T>>& decls, const T& item, int dimension,
               const std::vector<std::string>& keys) {
    Json j = Json::object();
    for (const auto& d : decls)
        if (keys.empty() || std::find(keys.begin(), keys.end(), d.path) != keys.end())
            j[d.path] = value_json(d, d.get(item), dimension);
    return j;
}

}  // namespace

SimulationDef parse_scene(const std::string& json_text_in, const std::string& source_name,
                          const std::vector<std::string>& overrides) {
    Source source(source_name);
    Json root;
    try {
        root = Json::parse(json_text_in);
    } catch (const Json::parse_error& e) {
        const auto [line, column] = line_column(json_text_in, e.byte > 0 ? e.byte - 1 : 0);
        std::string detail = e.what();
        const size_t colon = detail.find(": ", detail.find("column"));
        if (colon != std::string::npos) detail = detail.substr(colon + 2);
        throw SceneError(source_name + ": malformed JSON at line " + std::to_string(line) + ", column " +
                         std::to_string(column) + ": " + detail);
    } catch (const Json::out_of_range& e) {
        // A number beyond the range of a double ("1e400"); the parser names it but not where it is.
        const std::string number = overflowing_number(e);
        const auto [line, column] = line_column(json_text_in, json_text_in.find(number));
        throw SceneError(source_name + ": number " + number + " at line " + std::to_string(line) + ", column " +
                         std::to_string(column) + " is out of range (a number's magnitude must be below 1.8e308)");
    }
    if (!root.is_object()) throw SceneError(source_name + ": expected a JSON object at the top, got " + json_text(root));
    if (!root.contains("version"))
        throw SceneError(source_name + ": missing \"version\" (this Rivulet reads scene version " +
                         std::to_string(kSceneVersion) + "; add \"version\": " + std::to_string(kSceneVersion) + ")");
    const Json& version = root["version"];
    if (!version.is_number_integer() || version.get<long long>() != kSceneVersion)
        throw SceneError(source_name + ": unsupported scene version " + json_text(version) +
                         " (this Rivulet reads version " + std::to_string(kSceneVersion) + ")");

    for (const std::string& text : overrides) apply_override(root, text, source);

    SimulationDef def;
    // The dimension first: it fixes the length of every vector.
    if (root.contains("dimension")) {
        const ParamDecl* decl = find_parameter("dimension");
        decl->set(def, read_value(root["dimension"], *decl, def.dimension, source, "dimension"));
    }
    const std::set<std::string> groups = parameter_groups();
    read_object(root, "", def, source, groups, top_level_paths());

    const std::vector<std::string> problems = validate_def(def);
    if (!problems.empty()) {
        std::string message;
        for (size_t i = 0; i < problems.size(); ++i) message += (i ? "\n" : "") + source_name + ": " + problems[i];
        throw SceneError(message);
    }
    return def;
}

SimulationDef load_scene(const std::string& path, const std::vector<std::string>& overrides) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw SceneError(path + ": no such scene file");
    if (fs::is_directory(path, ec)) throw SceneError(path + ": is a directory, not a scene file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw SceneError(path + ": cannot open scene file: " + std::strerror(errno));
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw SceneError(path + ": cannot read scene file: " + std::strerror(errno));
    return parse_scene(text.str(), path, overrides);
}

std::string scene_to_json(const SimulationDef& def) {
    const int dim = def.dimension == 3 ? 3 : 2;
    Json root = Json::object();
    root["version"] = kSceneVersion;
    for (const ParamDecl& p : simulation_parameters()) {
        const std::vector<std::string> segments = split(p.path, '.');
        Json* node = &root;
        for (size_t i = 0; i + 1 < segments.size(); ++i) node = &(*node)[segments[i]];
        (*node)[segments.back()] = value_json(p, p.get(def), dim);
        if (std::string(p.path) == "domain.max") {
            Json blocks = Json::array();
            for (const FluidBlockDef& b : def.fluid_blocks) blocks.push_back(item_json(fluid_block_parameters(), b, dim, {}));
            root["fluid_blocks"] = blocks;
            Json obstacles = Json::array();
            for (const ObstacleDef& o : def.obstacles) {
                const auto [required, optional] = obstacle_keys(o.shape);
                std::vector<std::string> keys = {"shape"};
                keys.insert(keys.end(), required.begin(), required.end());
                keys.insert(keys.end(), optional.begin(), optional.end());
                obstacles.push_back(item_json(obstacle_parameters(), o, dim, keys));
            }
            root["obstacles"] = obstacles;
            Json probes = Json::array();
            for (const ProbeDef& q : def.probes) {
                Json j = item_json(probe_parameters(), q, dim, {"name", "kind"});
                std::vector<double> position(q.position.begin(), q.position.end());
                position.resize(static_cast<size_t>(std::max(0, probe_coordinates(q, dim))));
                j["position"] = position;
                probes.push_back(j);
            }
            if (!probes.empty()) root["probes"] = probes;
        }
    }
    // Number lists on one line ("min": [0.0, 0.0]), as people write them.
    const std::string text = root.dump(2);
    static const std::regex number_list(R"(\[\s*(-?[0-9][-+0-9.eE]*(\s*,\s*-?[0-9][-+0-9.eE]*)*)\s*\])");
    static const std::regex spaces(R"(\s*,\s*)");
    std::string out;
    auto begin = std::sregex_iterator(text.begin(), text.end(), number_list);
    size_t last = 0;
    for (auto it = begin; it != std::sregex_iterator(); ++it) {
        out.append(text, last, static_cast<size_t>(it->position()) - last);
        out += "[" + std::regex_replace((*it)[1].str(), spaces, ", ") + "]";
        last = static_cast<size_t>(it->position() + it->length());
    }
    out.append(text, last, std::string::npos);
    return out + "\n";
}

std::string scenes_dir() { return RIVULET_SCENES_DIR; }

std::vector<SceneInfo> list_scenes(const std::string& dir) {
    std::vector<SceneInfo> scenes;
    std::error_code ec;
    for (const fs::directory_entry& entry : fs::directory_iterator(dir, ec)) {
        if (!entry.is_regular_file() || entry.path().extension() != ".json") continue;
        SceneInfo info;
        info.name = entry.path().stem().string();
        info.path = entry.path().string();
        std::ifstream in(info.path, std::ios::binary);
        std::ostringstream text;
        text << in.rdbuf();
        const Json j = Json::parse(text.str(), nullptr, false);
        if (j.is_object() && j.contains("description") && j["description"].is_string())
            info.description = j["description"].get<std::string>();
        else
            info.description = j.is_discarded() ? "(malformed JSON)" : "(no description)";
        scenes.push_back(info);
    }
    std::sort(scenes.begin(), scenes.end(), [](const SceneInfo& a, const SceneInfo& b) { return a.name < b.name; });
    return scenes;
}

std::string find_scene(const std::string& name_or_path) {
    std::error_code ec;
    if (fs::is_regular_file(name_or_path, ec)) return name_or_path;
    const bool bare = name_or_path.find('/') == std::string::npos;
    const bool has_extension = fs::path(name_or_path).extension() == ".json";
    if (bare) {
        for (const std::string& candidate : {name_or_path, name_or_path + ".json"}) {
            const fs::path p = fs::path(scenes_dir()) / candidate;
            if (fs::is_regular_file(p, ec)) return p.string();
        }
    }
    std::vector<std::string> names;
    for (const SceneInfo& s : list_scenes()) names.push_back(s.name);
    std::string message = name_or_path + ": no such scene file";
    if (bare && !has_extension && !names.empty()) {
        message += " or shipped scene (shipped: " + join(names, ", ") + ")";
        const std::string near = nearest_name(fs::path(name_or_path).stem().string(), names);
        message += "; did you mean \"" + near + "\"?";
    }
    throw SceneError(message);
}

std::string scene_name(const std::string& path) { return fs::path(path).stem().string(); }

std::string parameters_json() {
    Json root = Json::object();
    const SimulationDef def;
    Json top = Json::array();
    for (const ParamDecl& p : simulation_parameters()) top.push_back(parameter_json(p, p.get(def)));
    root["parameters"] = top;
    const FluidBlockDef block;
    Json blocks = Json::array();
    for (const auto& p : fluid_block_parameters()) blocks.push_back(parameter_json(p, p.get(block)));
    root["fluid_block_parameters"] = blocks;
    const ObstacleDef obstacle;
    Json obstacles = Json::array();
    for (const auto& p : obstacle_parameters()) obstacles.push_back(parameter_json(p, p.get(obstacle)));
    root["obstacle_parameters"] = obstacles;
    const ProbeDef probe;
    Json probes = Json::array();
    for (const auto& p : probe_parameters()) probes.push_back(parameter_json(p, p.get(probe)));
    root["probe_parameters"] = probes;
    return root.dump(2);
}

}  // namespace rivulet

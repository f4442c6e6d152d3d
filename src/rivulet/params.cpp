// The one declaration of every scene parameter (see params.h), plus value checking and whole-definition
// consistency checks. Everything here is plain data built on first use; there is no mutable global state.
#include "params.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <type_traits>

#include "boundaries/mesh_obstacle_jacobson2013.h"
#include "simulation.h"

namespace rivulet {

namespace {

/// Coordinates of domains, blocks and obstacles (m).
constexpr double kMaxCoordinate = 1000.0;

/// Shortest decimal form of `x` that reads back as the same double ("0.004", "5000000", "1e-07").
std::string number_text(double x) {
    if (std::isnan(x)) return "nan";
    if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
    char buf[64];
    if (x == std::floor(x) && std::fabs(x) < 1e15) {
        std::snprintf(buf, sizeof buf, "%.0f", x);
        return buf;
    }
    for (int precision = 1; precision <= 17; ++precision) {
        std::snprintf(buf, sizeof buf, "%.*g", precision, x);
        if (std::strtod(buf, nullptr) == x) break;
    }
    return buf;
}

/// "12,345,678".
std::string grouped(double count) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.0f", count);
    std::string digits = buf, out;
    const size_t n = digits.size();
    for (size_t i = 0; i < n; ++i) {
        out += digits[i];
        const size_t left = n - 1 - i;
        if (left > 0 && left % 3 == 0 && digits[i] != '-') out += ',';
    }
    return out;
}

std::string unit_suffix(const ParamInfo& info) {
    const std::string unit = info.unit;
    return unit.empty() || unit == "1" ? std::string() : " " + unit;
}

/// "(0, 1]", ">= 0".
std::string range_text(const ParamInfo& info) {
    if (std::isinf(info.max)) return (info.min_exclusive ? "> " : ">= ") + number_text(info.min);
    return (info.min_exclusive ? "(" : "[") + number_text(info.min) + ", " + number_text(info.max) + "]";
}

bool in_range(const ParamInfo& info, double x) {
    if (!std::isfinite(x)) return false;
    if (info.min_exclusive ? !(x > info.min) : !(x >= info.min)) return false;
    return x <= info.max;
}

std::string quoted_list(const std::vector<std::string>& names) {
    std::string out;
    for (size_t i = 0; i < names.size(); ++i) out += (i ? ", \"" : "\"") + names[i] + "\"";
    return out;
}

/// What a parameter expects, as in "expected <this>, got ...".
std::string expected_text(const ParamInfo& info, int dimension) {
    switch (info.type) {
        case ParamType::real: return "a number in " + range_text(info) + unit_suffix(info);
        case ParamType::integer: return "an integer in " + range_text(info);
        case ParamType::boolean: return "true or false";
        case ParamType::choice: return "one of " + quoted_list(info.choices);
        case ParamType::vector:
            return "a list of " + std::to_string(dimension) + " numbers (dimension = " + std::to_string(dimension) +
                   "), each in " + range_text(info) + unit_suffix(info);
        case ParamType::text: return "text";
        case ParamType::points: return "a list of [x, y] points, each coordinate in " + range_text(info) + unit_suffix(info);
    }
    return "?";
}

size_t levenshtein(const std::string& a, const std::string& b) {
    std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (size_t j = 1; j <= b.size(); ++j) {
            const size_t substitution = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, substitution});
        }
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

// ----- Declaration helpers -----------------------------------------------------------------------------
// `access` is a generic lambda returning a reference to the field, so one lambda serves get and set.

ParamInfo info(const char* path, ParamType type, const char* unit, double min, double max, bool min_exclusive,
               const char* doc, bool runtime) {
    ParamInfo i;
    i.path = path;
    i.type = type;
    i.unit = unit;
    i.min = min;
    i.max = max;
    i.min_exclusive = min_exclusive;
    i.doc = doc;
    i.runtime = runtime;
    return i;
}

template <class T, class Access>
ParamDeclOf<T> real(const char* path, const char* unit, double min, double max, bool min_exclusive, const char* doc,
                    bool runtime, Access access) {
    ParamDeclOf<T> d;
    static_cast<ParamInfo&>(d) = info(path, ParamType::real, unit, min, max, min_exclusive, doc, runtime);
    d.get = [access](const T& t) { return ParamValue{static_cast<double>(access(t))}; };
    d.set = [access](T& t, const ParamValue& v) { access(t) = std::get<double>(v); };
    return d;
}

template <class T, class Access>
ParamDeclOf<T> integer(const char* path, const char* unit, double min, double max, const char* doc, bool runtime,
                       Access access) {
    ParamDeclOf<T> d;
    static_cast<ParamInfo&>(d) = info(path, ParamType::integer, unit, min, max, false, doc, runtime);
    d.get = [access](const T& t) { return ParamValue{static_cast<double>(access(t))}; };
    d.set = [access](T& t, const ParamValue& v) {
        using Field = std::remove_reference_t<decltype(access(t))>;
        access(t) = static_cast<Field>(std::llround(std::get<double>(v)));
    };
    return d;
}

template <class T, class Access>
ParamDeclOf<T> boolean(const char* path, const char* doc, bool runtime, Access access) {
    ParamDeclOf<T> d;
    static_cast<ParamInfo&>(d) = info(path, ParamType::boolean, "", 0, 1, false, doc, runtime);
    d.get = [access](const T& t) { return ParamValue{static_cast<bool>(access(t))}; };
    d.set = [access](T& t, const ParamValue& v) { access(t) = std::get<bool>(v); };
    return d;
}

template <class T, class Access>
ParamDeclOf<T> choice(const char* path, std::vector<std::string> choices, const char* doc, bool runtime,
                      Access access) {
    ParamDeclOf<T> d;
    static_cast<ParamInfo&>(d) = info(path, ParamType::choice, "", 0, 0, false, doc, runtime);
    d.choices = std::move(choices);
    d.get = [access](const T& t) { return ParamValue{std::string(access(t))}; };
    d.set = [access](T& t, const ParamValue& v) { access(t) = std::get<std::string>(v); };
    return d;
}

template <class T, class Access>
ParamDeclOf<T> text(const char* path, const char* doc, Access access) {
    ParamDeclOf<T> d;
    static_cast<ParamInfo&>(d) = info(path, ParamType::text, "", 0, 0, false, doc, false);
    d.get = [access](const T& t) { return ParamValue{std::string(access(t))}; };
    d.set = [access](T& t, const ParamValue& v) { access(t) = std::get<std::string>(v); };
    return d;
}

/// A vector parameter; get returns all 3 stored components, set writes as many as given (2 in 2D).
template <class T, class Access>
ParamDeclOf<T> vector(const char* path, const char* unit, double min, double max, const char* doc, bool runtime,
                      Access access) {
    ParamDeclOf<T> d;
    static_cast<ParamInfo&>(d) = info(path, ParamType::vector, unit, min, max, false, doc, runtime);
    d.get = [access](const T& t) {
        const Vec3d& v = access(t);
        return ParamValue{std::vector<double>(v.begin(), v.end())};
    };
    d.set = [access](T& t, const ParamValue& v) {
        const std::vector<double>& x = std::get<std::vector<double>>(v);
        Vec3d& out = access(t);
        for (size_t i = 0; i < 3; ++i) out[i] = i < x.size() ? x[i] : 0.0;
    };
    return d;
}

/// A list of [x, y] points, as one flat list of numbers.
template <class T, class Access>
ParamDeclOf<T> points(const char* path, const char* unit, double min, double max, const char* doc, Access access) {
    ParamDeclOf<T> d;
    static_cast<ParamInfo&>(d) = info(path, ParamType::points, unit, min, max, false, doc, false);
    d.get = [access](const T& t) {
        std::vector<double> flat;
        for (const auto& q : access(t)) flat.insert(flat.end(), q.begin(), q.end());
        return ParamValue{flat};
    };
    d.set = [access](T& t, const ParamValue& v) {
        const std::vector<double>& x = std::get<std::vector<double>>(v);
        auto& out = access(t);
        out.clear();
        for (size_t i = 0; i + 1 < x.size(); i += 2) out.push_back({x[i], x[i + 1]});
    };
    return d;
}

std::vector<ParamDecl> make_simulation_parameters() {
    using D = SimulationDef;
    std::vector<ParamDecl> p;
    p.push_back(text<D>("description", "One-line description of the scene, shown by `rivulet scenes`.",
                        [](auto& d) -> auto& { return d.description; }));
    p.push_back(integer<D>("dimension", "", 2, 3, "Number of space dimensions: 2 or 3.", false,
                           [](auto& d) -> auto& { return d.dimension; }));
    p.push_back(real<D>("particle_spacing", "m", 0, 1, true,
                        "Lattice spacing of fluid and boundary particles; halving it gives 4x (2D) or 8x (3D) the "
                        "particles.",
                        false, [](auto& d) -> auto& { return d.particle_spacing; }));
    p.push_back(vector<D>("gravity", "m/s^2", -1000, 1000, "Gravitational acceleration.", true,
                          [](auto& d) -> auto& { return d.gravity; }));
    p.push_back(vector<D>("domain.min", "m", -kMaxCoordinate, kMaxCoordinate,
                          "Lower corner of the closed tank; its walls are boundary particles.", false,
                          [](auto& d) -> auto& { return d.domain.min; }));
    p.push_back(vector<D>("domain.max", "m", -kMaxCoordinate, kMaxCoordinate, "Upper corner of the closed tank.",
                          false, [](auto& d) -> auto& { return d.domain.max; }));
    p.push_back(real<D>("fluid.rest_density", "kg/m^3", 0, 1e5, true, "Rest density rho0; water is 1000.", true,
                        [](auto& d) -> auto& { return d.fluid.rest_density; }));
    p.push_back(choice<D>("fluid.kernel.name", {"cubic_spline", "wendland_c2"},
                          "Smoothing kernel: cubic_spline (Monaghan 1992) or wendland_c2 (Wendland 1995).", false,
                          [](auto& d) -> auto& { return d.fluid.kernel.name; }));
    p.push_back(real<D>("fluid.kernel.support_ratio", "1", 1.2, 4, false,
                        "Kernel support radius H divided by the particle spacing (smoothing length h = H / 2). The cubic spline "
                        "pairs particles above 2.5 in 2D and 2.3 in 3D (docs/solvers.md, Known gaps); wendland_c2 does not.",
                        false, [](auto& d) -> auto& { return d.fluid.kernel.support_ratio; }));
    p.push_back(choice<D>("fluid.eos.name", {"tait", "linear"},
                          "Equation of state: tait, p = B((rho/rho0)^gamma - 1) with B = rho0 c0^2 / gamma, or "
                          "linear, p = c0^2 (rho - rho0).",
                          true, [](auto& d) -> auto& { return d.fluid.eos.name; }));
    p.push_back(real<D>("fluid.eos.speed_of_sound", "m/s", 0, 1e4, true,
                        "Numerical speed of sound c0; c0 >= 10 v_max keeps the density error near 1%.", true,
                        [](auto& d) -> auto& { return d.fluid.eos.speed_of_sound; }));
    p.push_back(real<D>("fluid.eos.gamma", "1", 1, 10, false, "Exponent of the Tait equation of state (7 for water).",
                        true, [](auto& d) -> auto& { return d.fluid.eos.gamma; }));
    p.push_back(boolean<D>("fluid.eos.clamp_negative_pressure",
                           "Clamp negative pressure to zero (avoids the tensile instability at free surfaces).", true,
                           [](auto& d) -> auto& { return d.fluid.eos.clamp_negative_pressure; }));
    p.push_back(choice<D>("fluid.viscosity.model", {"artificial", "laminar", "none"},
                          "Viscosity: artificial (Monaghan 1992), laminar (Morris, Fox & Zhu 1997) or none.", true,
                          [](auto& d) -> auto& { return d.fluid.viscosity.model; }));
    p.push_back(real<D>("fluid.viscosity.alpha", "1", 0, 10, false,
                        "Artificial viscosity coefficient alpha (dimensionless); 0.01 to 0.1 is usual.", true,
                        [](auto& d) -> auto& { return d.fluid.viscosity.alpha; }));
    p.push_back(real<D>("fluid.viscosity.kinematic", "m^2/s", 0, 1, false,
                        "Kinematic viscosity nu of the laminar model; water is 1e-6.", true,
                        [](auto& d) -> auto& { return d.fluid.viscosity.kinematic; }));
    p.push_back(real<D>("fluid.viscosity.boundary_alpha", "1", 0, 10, false,
                        "Artificial viscosity against walls and obstacles (0 = free slip).", true,
                        [](auto& d) -> auto& { return d.fluid.viscosity.boundary_alpha; }));
    p.push_back(real<D>("fluid.viscosity.xsph", "1", 0, 1, false,
                        "XSPH velocity smoothing epsilon (Monaghan 1989); 0 turns it off.", true,
                        [](auto& d) -> auto& { return d.fluid.viscosity.xsph; }));
    p.push_back(real<D>("fluid.surface_tension", "1", 0, 100, false,
                        "Surface tension (cohesion) coefficient of Akinci et al. (2013); 0 turns it off.", true,
                        [](auto& d) -> auto& { return d.fluid.surface_tension; }));
    p.push_back(real<D>("fluid.density_diffusion", "1", 0, 1, false,
                        "WCSPH only (the other solvers ignore it): coefficient delta of the delta-SPH density "
                        "diffusion, D_i = 2 delta h c0 sum_j V_j (rho_j - rho_i - rho^H_ij) x_ji . grad W_ij / "
                        "(r^2 + 0.01 h^2) (Molteni & Colagrossi 2009), with the hydrostatic density difference "
                        "rho^H_ij = rho0 g . x_ji / c0^2 of Fourtakas et al. (2019); density then evolves by the "
                        "continuity equation from a hydrostatic start. 0.1 is the usual value (pressure_wave_2d); "
                        "0, the default, = density by kernel summation (continuity density lets splashes clump: "
                        "docs/solvers.md, WCSPH).",
                        true, [](auto& d) -> auto& { return d.fluid.density_diffusion; }));
    p.push_back(choice<D>("solver.name", solver_names(), "Pressure solver, by registered name.", true,
                          [](auto& d) -> auto& { return d.solver.name; }));
    p.push_back(real<D>("solver.cfl", "1", 0, 1, true,
                        "CFL number: dt <= cfl h / (c0 + v_max) for WCSPH, cfl h / v_max for PBF and cfl h / "
                        "max(v_max, sqrt(|g| H)) for DFSPH, IISPH and PCISPH (H: the fluid's height).",
                        true, [](auto& d) -> auto& { return d.solver.cfl; }));
    p.push_back(real<D>("solver.dt_min", "s", 0, 1, true,
                        "Shortest step allowed; a step that would be shorter stops the run as exploded.", true,
                        [](auto& d) -> auto& { return d.solver.dt_min; }));
    p.push_back(real<D>("solver.dt_max", "s", 0, 1, true, "Longest step allowed.", true,
                        [](auto& d) -> auto& { return d.solver.dt_max; }));
    p.push_back(real<D>("solver.max_density_error", "1", 0, 1, true,
                        "Iterative solvers: target average density error, as a fraction of rest density.", true,
                        [](auto& d) -> auto& { return d.solver.max_density_error; }));
    p.push_back(real<D>("solver.max_divergence_error", "1", 0, 10, true,
                        "DFSPH divergence-free solver target: mean density change rate times dt, as a fraction of rest density, per step.", true,
                        [](auto& d) -> auto& { return d.solver.max_divergence_error; }));
    p.push_back(boolean<D>("solver.cache_gradients",
                           "Iterative solvers: keep the kernel gradient of every listed fluid pair (12 bytes per pair, "
                           "~350 B per 3D particle) and W'(r)/r of every wall pair for the step instead of recomputing "
                           "them at every visit; false gives the same results with less memory (under 300 B per 3D "
                           "particle from ~160k particles) and 1.6-2.4x the time per DFSPH step.",
                           true, [](auto& d) -> auto& { return d.solver.cache_gradients; }));
    p.push_back(real<D>("solver.chebyshev_rho", "1", 0, 0.999, false,
                        "DFSPH and IISPH: estimated spectral radius of their Jacobi pressure solves, for their "
                        "Chebyshev acceleration (Wang 2015); higher accelerates more, too high stalls or diverges "
                        "(a solve whose residual grows then restarts its weights); 0 turns it off.", true,
                        [](auto& d) -> auto& { return d.solver.chebyshev_rho; }));
    p.push_back(choice<D>("solver.pressure_gradient", {"symmetric", "corrected"},
                          "DFSPH, PCISPH and IISPH (WCSPH and PBF ignore it): the kernel gradient of the pressure force. "
                          "symmetric: the kernel's own, grad W_ij; corrected: 0.5 (L_i + L_j) grad W_ij with L_i the "
                          "inverse of sum_j V_j grad W_ij (x_j - x_i)^T (Bonet & Lok 1999), exact for a linear "
                          "pressure, which brings a settled tank's pressure slope from 1.5-2% to within 0.3% of "
                          "rho0 g at support ratio 2, at 1.2-1.4x the time per step (IISPH 2.5x; docs/solvers.md, Pressure "
                          "gradient).",
                          true, [](auto& d) -> auto& { return d.solver.pressure_gradient; }));
    p.push_back(boolean<D>("solver.adaptive_dt",
                           "DFSPH, IISPH and PCISPH: a step whose pressure solve ends at solver.max_iterations short of its "
                           "tolerance halves the longest step allowed for the next steps; it grows back by 10% per "
                           "step that converges in a quarter of solver.max_iterations. false: only the CFL condition "
                           "and solver.dt_max choose the step.",
                           true, [](auto& d) -> auto& { return d.solver.adaptive_dt; }));
    p.push_back(integer<D>("solver.min_iterations", "", 0, 10000, "Iterative solvers: fewest iterations per step.",
                           true, [](auto& d) -> auto& { return d.solver.min_iterations; }));
    p.push_back(integer<D>("solver.max_iterations", "", 1, 10000, "Iterative solvers: most iterations per step.",
                           true, [](auto& d) -> auto& { return d.solver.max_iterations; }));
    p.push_back(real<D>("solver.blowup_density_error", "1", 0, 10, true,
                        "A density error above this fraction of rest density stops the run as exploded.", true,
                        [](auto& d) -> auto& { return d.solver.blowup_density_error; }));
    p.push_back(real<D>("solver.pbf.vorticity_confinement", "m/s", 0, 10, false,
                        "PBF vorticity confinement strength eps_v (Macklin & Mueller 2013): v += dt eps_v (N x omega) "
                        "puts back the rotation the position projection damps; 0 turns it off.",
                        true, [](auto& d) -> auto& { return d.solver.pbf.vorticity_confinement; }));
    p.push_back(real<D>("start_time", "s", 0, 1e6, false, "Simulated time of the initial state.", false,
                        [](auto& d) -> auto& { return d.start_time; }));
    p.push_back(real<D>("end_time", "s", 0, 1e6, false, "Simulated time at which a run stops.", false,
                        [](auto& d) -> auto& { return d.end_time; }));
    p.push_back(real<D>("output.interval", "s", 0, 1e6, true, "Simulated time between output frames.", false,
                        [](auto& d) -> auto& { return d.output.interval; }));
    p.push_back(choice<D>("output.format", {"vtk", "csv", "none"},
                          "Frame format: vtk (ParaView .vtp series), csv, or none (stats.csv only).", false,
                          [](auto& d) -> auto& { return d.output.format; }));
    p.push_back(integer<D>("max_particles", "", 1, 2e9,
                           "Refuse scenes that would make more particles (fluid + boundary) than this.", false,
                           [](auto& d) -> auto& { return d.max_particles; }));
    return p;
}

std::vector<ParamDeclOf<FluidBlockDef>> make_fluid_block_parameters() {
    using B = FluidBlockDef;
    std::vector<ParamDeclOf<B>> p;
    p.push_back(vector<B>("min", "m", -kMaxCoordinate, kMaxCoordinate, "Lower corner of the block.", false,
                          [](auto& b) -> auto& { return b.min; }));
    p.push_back(vector<B>("max", "m", -kMaxCoordinate, kMaxCoordinate, "Upper corner of the block.", false,
                          [](auto& b) -> auto& { return b.max; }));
    p.push_back(vector<B>("velocity", "m/s", -1000, 1000, "Initial velocity of the block's particles.", false,
                          [](auto& b) -> auto& { return b.velocity; }));
    p.push_back(real<B>("spacing_scale", "1", 0.25, 4, false,
                        "Lattice spacing as a multiple of particle_spacing; below 1 packs the block denser than rest "
                        "density.",
                        false, [](auto& b) -> auto& { return b.spacing_scale; }));
    return p;
}

std::vector<ParamDeclOf<ObstacleDef>> make_obstacle_parameters() {
    using O = ObstacleDef;
    std::vector<ParamDeclOf<O>> p;
    p.push_back(choice<O>("shape", {"box", "sphere", "mesh", "polygon"},
                          "Obstacle shape: box, sphere (a circle in 2D), mesh (3D: a closed surface from an OBJ or "
                          "STL file) or polygon (2D).",
                          false, [](auto& o) -> auto& { return o.shape; }));
    p.push_back(vector<O>("min", "m", -kMaxCoordinate, kMaxCoordinate, "Box: lower corner.", false,
                          [](auto& o) -> auto& { return o.min; }));
    p.push_back(vector<O>("max", "m", -kMaxCoordinate, kMaxCoordinate, "Box: upper corner.", false,
                          [](auto& o) -> auto& { return o.max; }));
    p.push_back(vector<O>("center", "m", -kMaxCoordinate, kMaxCoordinate, "Sphere: centre.", false,
                          [](auto& o) -> auto& { return o.center; }));
    p.push_back(real<O>("radius", "m", 0, kMaxCoordinate, false, "Sphere: radius.", false,
                        [](auto& o) -> auto& { return o.radius; }));
    p.push_back(text<O>("file",
                        "Mesh: an OBJ or STL file holding one closed surface (every edge on two triangles, all "
                        "counter-clockwise or all clockwise seen from outside); relative to the scene file.",
                        [](auto& o) -> auto& { return o.file; }));
    ParamDeclOf<O> scale = vector<O>("scale", "1", 0, kMaxCoordinate,
                                     "Mesh: scale factors along the file's x, y, z (file units to m).", false,
                                     [](auto& o) -> auto& { return o.scale; });
    scale.min_exclusive = true;
    p.push_back(scale);
    p.push_back(vector<O>("rotation", "deg", -360, 360,
                          "Mesh: rotation about x, then y, then z (right-handed), after scaling.", false,
                          [](auto& o) -> auto& { return o.rotation; }));
    p.push_back(vector<O>("translation", "m", -kMaxCoordinate, kMaxCoordinate, "Mesh: translation, after rotating.",
                          false, [](auto& o) -> auto& { return o.translation; }));
    p.push_back(points<O>("points", "m", -kMaxCoordinate, kMaxCoordinate,
                          "Polygon: its corners [[x, y], ...] in order (either orientation), at least 3, edges not "
                          "crossing.",
                          [](auto& o) -> auto& { return o.points; }));
    return p;
}

std::vector<ParamDeclOf<ProbeDef>> make_probe_parameters() {
    using P = ProbeDef;
    std::vector<ParamDeclOf<P>> p;
    p.push_back(text<P>("name",
                        "Column name in probes.csv: unique, printable characters other than ',' and '\"', no leading "
                        "or trailing space.",
                        [](auto& q) -> auto& { return q.name; }));
    p.push_back(choice<P>(
        "kind", {"pressure", "height"},
        "pressure: p(x) = sum_j p_j V_j W(x - x_j) / sum_j V_j W(x - x_j) in Pa over the fluid particles within "
        "the support radius (V_j = m / rho_j), 0 Pa where none is; p_j is the pressure the solver reports "
        "(wcsph: the equation of state's; pcisph, iisph: the steady plus the correction pressure their solves "
        "applied in the last step; dfsph: that of its density and divergence solves together; pbf: "
        "-rho_j^2 lambda_j / (rho0 dt^2), the pressure equivalent of its constraint multiplier). height: "
        "the free-surface elevation y in m on the vertical line through the position, where the kernel sum "
        "sum_j V_j W(x - x_j) first falls below 0.5 going up from the floor (domain.min.y where the line is dry, "
        "domain.max.y where it is wet to the top).",
        false, [](auto& q) -> auto& { return q.kind; }));
    p.push_back(vector<P>("position", "m", -kMaxCoordinate, kMaxCoordinate,
                          "pressure: the point [x, y(, z)]; height: the horizontal position, [x] in 2D or [x, z] in "
                          "3D. Inside the domain; a point on a wall face is valid.",
                          false, [](auto& q) -> auto& { return q.position; }));
    return p;
}

/// `value` with a vector cut to the scene's dimension (definitions store 3 components).
ParamValue trimmed(ParamValue value, int dimension) {
    if (auto* v = std::get_if<std::vector<double>>(&value)) v->resize(static_cast<size_t>(dimension));
    return value;
}

std::string vec_text(const Vec3d& v, int dimension) {
    return to_string(ParamValue{std::vector<double>(v.begin(), v.begin() + dimension)});
}

template <class T>
void validate_items(const std::vector<ParamDeclOf<T>>& decls, const T& item, const std::string& prefix,
                    int dimension, std::vector<std::string>& problems) {
    for (const auto& d : decls) {
        const ParamValue value = d.type == ParamType::vector ? trimmed(d.get(item), dimension) : d.get(item);
        const std::string message = validate(d, value, dimension);
        if (!message.empty()) problems.push_back(prefix + d.path + ": " + message);
    }
}

bool below(const Vec3d& a, const Vec3d& b, int dimension) {
    for (int i = 0; i < dimension; ++i)
        if (!(a[i] < b[i])) return false;
    return true;
}

/// [min, max] lies inside [lo, hi], allowing round-off.
bool inside(const Vec3d& min, const Vec3d& max, const Vec3d& lo, const Vec3d& hi, int dimension) {
    for (int i = 0; i < dimension; ++i) {
        const double tolerance = 1e-9 * std::max(1.0, hi[i] - lo[i]);
        if (min[i] < lo[i] - tolerance || max[i] > hi[i] + tolerance) return false;
    }
    return true;
}

/// Particles of a lattice of spacing s filling extent e along one axis.
double lattice_count(double extent, double spacing) {
    if (!(extent > 0) || !(spacing > 0)) return 0.0;
    return std::floor(extent / spacing + 1e-6);
}

/// Fluid particles as a double, so that absurd scenes do not overflow.
double fluid_particles(const SimulationDef& def) {
    const int dim = def.dimension == 3 ? 3 : 2;
    double total = 0.0;
    for (const FluidBlockDef& b : def.fluid_blocks) {
        double n = 1.0;
        for (int i = 0; i < dim; ++i) n *= lattice_count(b.max[i] - b.min[i], def.particle_spacing * b.spacing_scale);
        total += n;
    }
    return total;
}

/// Rough count of wall and obstacle particles: shells as thick as the kernel support.
double boundary_particles(const SimulationDef& def) {
    const int dim = def.dimension == 3 ? 3 : 2;
    const double s = def.particle_spacing;
    if (!(s > 0)) return 0.0;
    const double layers = std::max(1.0, std::ceil(def.fluid.kernel.support_ratio));
    double inner = 1.0, outer = 1.0;
    for (int i = 0; i < dim; ++i) {
        const double n = std::max(0.0, (def.domain.max[i] - def.domain.min[i]) / s);
        inner *= n;
        outer *= n + 2.0 * layers;
    }
    double total = outer - inner;
    const double pi = 3.14159265358979323846;
    for (const ObstacleDef& o : def.obstacles) {
        if (o.shape == "mesh" || o.shape == "polygon") {
            total += layers * surface_measure(o) / (dim == 2 ? s : s * s);
        } else if (o.shape == "sphere") {
            const double r = o.radius / s;
            total += layers * (dim == 2 ? 2.0 * pi * r : 4.0 * pi * r * r);
        } else {
            double surface = 0.0;
            if (dim == 2) {
                surface = 2.0 * ((o.max[0] - o.min[0]) + (o.max[1] - o.min[1])) / s;
            } else {
                const double a = (o.max[0] - o.min[0]) / s, b = (o.max[1] - o.min[1]) / s,
                             c = (o.max[2] - o.min[2]) / s;
                surface = 2.0 * (a * b + b * c + a * c);
            }
            total += layers * std::max(0.0, surface);
        }
    }
    return total;
}

}  // namespace

const char* param_type_name(ParamType type) {
    switch (type) {
        case ParamType::real: return "number";
        case ParamType::integer: return "integer";
        case ParamType::boolean: return "boolean";
        case ParamType::choice: return "choice";
        case ParamType::vector: return "vector";
        case ParamType::text: return "text";
        case ParamType::points: return "points";
    }
    return "?";
}

std::string to_string(const ParamValue& value) {
    if (const double* x = std::get_if<double>(&value)) return number_text(*x);
    if (const bool* b = std::get_if<bool>(&value)) return *b ? "true" : "false";
    if (const std::string* s = std::get_if<std::string>(&value)) return "\"" + *s + "\"";
    const std::vector<double>& v = std::get<std::vector<double>>(value);
    std::string out = "[";
    for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + number_text(v[i]);
    return out + "]";
}

const std::vector<ParamDecl>& simulation_parameters() {
    static const std::vector<ParamDecl> parameters = make_simulation_parameters();
    return parameters;
}

const std::vector<ParamDeclOf<FluidBlockDef>>& fluid_block_parameters() {
    static const std::vector<ParamDeclOf<FluidBlockDef>> parameters = make_fluid_block_parameters();
    return parameters;
}

const std::vector<ParamDeclOf<ObstacleDef>>& obstacle_parameters() {
    static const std::vector<ParamDeclOf<ObstacleDef>> parameters = make_obstacle_parameters();
    return parameters;
}

const std::vector<ParamDeclOf<ProbeDef>>& probe_parameters() {
    static const std::vector<ParamDeclOf<ProbeDef>> parameters = make_probe_parameters();
    return parameters;
}

int probe_coordinates(const ProbeDef& probe, int dimension) {
    return probe.kind == "height" ? dimension - 1 : dimension;
}

std::string probe_name_problem(const std::string& name) {
    if (name.empty()) return "a probe needs a name (its column in probes.csv)";
    if (name == "time") return "\"time\" is probes.csv's first column; choose another name";
    for (char ch : name)
        if (ch < 0x20 || ch > 0x7e || ch == ',' || ch == '"')
            return "\"" + name + "\" would break the probes.csv header: a name takes printable characters other than "
                   "',' and '\"'";
    if (name.front() == ' ' || name.back() == ' ')
        return "\"" + name + "\" would break the probes.csv header: no leading or trailing space";
    return "";
}

const ParamDecl* find_parameter(const std::string& path) {
    for (const ParamDecl& p : simulation_parameters())
        if (path == p.path) return &p;
    return nullptr;
}

std::string validate(const ParamInfo& info, const ParamValue& value, int dimension) {
    const std::string fail = "expected " + expected_text(info, dimension) + ", got " + to_string(value);
    switch (info.type) {
        case ParamType::real: {
            const double* x = std::get_if<double>(&value);
            return x && in_range(info, *x) ? "" : fail;
        }
        case ParamType::integer: {
            const double* x = std::get_if<double>(&value);
            return x && in_range(info, *x) && *x == std::floor(*x) ? "" : fail;
        }
        case ParamType::boolean: return std::holds_alternative<bool>(value) ? "" : fail;
        case ParamType::choice: {
            const std::string* s = std::get_if<std::string>(&value);
            if (!s) return fail;
            if (std::find(info.choices.begin(), info.choices.end(), *s) != info.choices.end()) return "";
            const std::string near = nearest_name(*s, info.choices);
            return near.empty() ? fail : fail + " (did you mean \"" + near + "\"?)";
        }
        case ParamType::vector: {
            const std::vector<double>* v = std::get_if<std::vector<double>>(&value);
            if (!v || v->size() != static_cast<size_t>(dimension)) return fail;
            for (double x : *v)
                if (!in_range(info, x)) return fail;
            return "";
        }
        case ParamType::text: return std::holds_alternative<std::string>(value) ? "" : fail;
        case ParamType::points: {
            const std::vector<double>* v = std::get_if<std::vector<double>>(&value);
            if (!v || v->size() % 2 != 0) return fail;
            for (double x : *v)
                if (!in_range(info, x)) return fail;
            return "";
        }
    }
    return fail;
}

std::string set_parameter(SimulationDef& def, const std::string& path, const ParamValue& value) {
    const ParamDecl* decl = find_parameter(path);
    if (!decl) {
        std::vector<std::string> names;
        for (const ParamDecl& p : simulation_parameters()) names.emplace_back(p.path);
        return "unknown parameter \"" + path + "\" (did you mean \"" + nearest_name(path, names) + "\"?)";
    }
    const std::string message = validate(*decl, value, def.dimension);
    if (!message.empty()) return message;
    decl->set(def, value);
    return "";
}

std::string nearest_name(const std::string& path, const std::vector<std::string>& candidates) {
    std::string best;
    size_t best_distance = std::numeric_limits<size_t>::max();
    for (const std::string& c : candidates) {
        const size_t d = levenshtein(path, c);
        if (d < best_distance) {
            best_distance = d;
            best = c;
        }
    }
    return best;
}

std::vector<std::string> validate_def(const SimulationDef& def) {
    std::vector<std::string> problems;
    const int dim = def.dimension == 3 ? 3 : 2;  // an invalid dimension is reported below; check vectors as 2D
    for (const ParamDecl& p : simulation_parameters()) {
        const std::string message = validate(p, trimmed(p.get(def), dim), dim);
        if (!message.empty()) problems.push_back(std::string(p.path) + ": " + message);
    }
    const Vec3d& lo = def.domain.min;
    const Vec3d& hi = def.domain.max;
    if (!below(lo, hi, dim))
        problems.push_back("domain: min must be below max in every component, got min " + vec_text(lo, dim) +
                           " and max " + vec_text(hi, dim));
    const std::string domain_text = vec_text(lo, dim) + " to " + vec_text(hi, dim);
    for (size_t i = 0; i < def.fluid_blocks.size(); ++i) {
        const FluidBlockDef& b = def.fluid_blocks[i];
        const std::string name = "fluid_blocks." + std::to_string(i);
        validate_items(fluid_block_parameters(), b, name + ".", dim, problems);
        if (!below(b.min, b.max, dim))
            problems.push_back(name + ": min must be below max in every component, got min " + vec_text(b.min, dim) +
                               " and max " + vec_text(b.max, dim));
        else if (!inside(b.min, b.max, lo, hi, dim))
            problems.push_back(name + ": the block " + vec_text(b.min, dim) + " to " + vec_text(b.max, dim) +
                               " is not inside the domain " + domain_text);
    }
    for (size_t i = 0; i < def.obstacles.size(); ++i) {
        const ObstacleDef& o = def.obstacles[i];
        const std::string name = "obstacles." + std::to_string(i);
        validate_items(obstacle_parameters(), o, name + ".", dim, problems);
        if (o.shape == "sphere") {
            if (!(o.radius > 0))
                problems.push_back(name + ".radius: a sphere needs a radius > 0 m, got " + number_text(o.radius));
            Vec3d min = o.center, max = o.center;
            for (int k = 0; k < dim; ++k) {
                min[k] -= o.radius;
                max[k] += o.radius;
            }
            if (!inside(min, max, lo, hi, dim))
                problems.push_back(name + ": the sphere at " + vec_text(o.center, dim) + " with radius " +
                                   number_text(o.radius) + " m is not inside the domain " + domain_text);
        } else if (o.shape == "mesh" || o.shape == "polygon") {
            const std::string where = o.shape == "mesh" && !o.file.empty() ? name + " (" + o.file + ")" : name;
            const std::string problem = surface_problem(o, dim);
            Vec3d min{}, max{};
            if (!problem.empty())
                problems.push_back(where + ": " + problem);
            else if (surface_bounds(o, min, max) && !inside(min, max, lo, hi, dim)) {
                for (double* x : {&min[0], &min[1], &min[2], &max[0], &max[1], &max[2]}) {
                    char buf[32];  // 9 significant digits: transformed corners carry round-off
                    std::snprintf(buf, sizeof buf, "%.9g", *x);
                    *x = std::strtod(buf, nullptr);
                }
                problems.push_back(where + ": the " + o.shape + " (bounds " + vec_text(min, dim) + " to " +
                                   vec_text(max, dim) + ") is not inside the domain " + domain_text);
            }
        } else if (o.shape == "box") {
            if (!below(o.min, o.max, dim))
                problems.push_back(name + ": min must be below max in every component, got min " +
                                   vec_text(o.min, dim) + " and max " + vec_text(o.max, dim));
            else if (!inside(o.min, o.max, lo, hi, dim))
                problems.push_back(name + ": the box " + vec_text(o.min, dim) + " to " + vec_text(o.max, dim) +
                                   " is not inside the domain " + domain_text);
        }
    }
    for (size_t i = 0; i < def.probes.size(); ++i) {
        const ProbeDef& probe = def.probes[i];
        const std::string name = "probes." + std::to_string(i);
        const int n = probe_coordinates(probe, dim);
        for (const auto& d : probe_parameters()) {
            const int k = d.type == ParamType::vector ? n : dim;
            const std::string message = validate(d, trimmed(d.get(probe), k), k);
            if (!message.empty()) problems.push_back(name + "." + d.path + ": " + message);
        }
        const std::string bad_name = probe_name_problem(probe.name);
        if (!bad_name.empty()) problems.push_back(name + ".name: " + bad_name);
        for (size_t j = 0; j < i; ++j)
            if (!probe.name.empty() && def.probes[j].name == probe.name)
                problems.push_back(name + ".name: \"" + probe.name + "\" is already the name of probes." +
                                   std::to_string(j));
        // The horizontal axes of a height probe are x and z: its position's components 0 and 1 in 3D.
        const int axes[3] = {0, probe.kind == "height" ? 2 : 1, 2};
        Vec3d at{}, min{}, max{};
        for (int k = 0; k < n; ++k) {
            at[k] = probe.position[k];
            min[k] = lo[axes[k]];
            max[k] = hi[axes[k]];
        }
        if (n > 0 && !inside(at, at, min, max, n)) {
            std::string where = "the domain " + vec_text(min, n) + " to " + vec_text(max, n);
            if (probe.kind == "height")
                where = dim == 2 ? "the domain's x range [" + number_text(min[0]) + ", " + number_text(max[0]) + "]"
                                 : "the domain's x, z range " + vec_text(min, n) + " to " + vec_text(max, n);
            problems.push_back(name + ".position: " + vec_text(at, n) + " is outside " + where);
        }
    }
    if (!(def.end_time > def.start_time))
        problems.push_back("end_time: must be after start_time (" + number_text(def.start_time) + " s), got " +
                           number_text(def.end_time) + " s");
    if (!(def.solver.dt_min < def.solver.dt_max))
        problems.push_back("solver.dt_min: must be below solver.dt_max (" + number_text(def.solver.dt_max) +
                           " s), got " + number_text(def.solver.dt_min) + " s");
    if (def.solver.min_iterations > def.solver.max_iterations)
        problems.push_back("solver.min_iterations: must not exceed solver.max_iterations (" +
                           std::to_string(def.solver.max_iterations) + "), got " +
                           std::to_string(def.solver.min_iterations));
    if (def.particle_spacing > 0 && def.dimension >= 2 && def.dimension <= 3) {
        const double fluid = fluid_particles(def);
        const double total = fluid + boundary_particles(def);
        // A spacing so fine that the count overflows a double (inf, or inf - inf = NaN) is over any limit.
        if (!std::isfinite(total))
            problems.push_back("particle_spacing: " + number_text(def.particle_spacing) +
                               " m makes more particles than can be counted; the limit is max_particles = " +
                               grouped(static_cast<double>(def.max_particles)) + " (make particle_spacing larger)");
        else if (total > static_cast<double>(def.max_particles))
            problems.push_back("scene would make " + grouped(total) + " particles (" + grouped(fluid) +
                               " fluid, the rest walls and obstacles); the limit is max_particles = " +
                               grouped(static_cast<double>(def.max_particles)) +
                               " (raise it, or make particle_spacing larger)");
    }
    return problems;
}

size_t estimate_fluid_particles(const SimulationDef& def) {
    const double n = fluid_particles(def);
    const double cap = static_cast<double>(std::numeric_limits<size_t>::max() / 2);
    return static_cast<size_t>(std::min(n, cap));
}

}  // namespace rivulet

// The web API: rivulet::Simulation and the scene loader exposed to JavaScript with embind.
//
// One WebSimulation per Web Worker. It owns its job system (a 2-thread pool in the threads build, serial in
// the single build) and the current SimulationDef, so parameter changes and resets need no scene text from
// JavaScript. Nothing here throws into JavaScript: every call that can fail returns an error message ("" on
// success), and the per-frame calls fill a fixed header of doubles that JavaScript reads through a view.
//
//     const sim = new Module.WebSimulation();
//     let err = sim.load(sceneText, "dam_break_2d.json", "particle_spacing=0.008\n");
//     sim.advance(sim.time() + 1 / 60, 14, 10000);   // simulated target, wall budget (ms), step cap
//     sim.prepareFrame(Module.FIELD_PRESSURE);         // field + min/max + stats into the header
//     new Float32Array(memory.buffer, sim.positionsPtr(), sim.count() * sim.dimension());
#include <emscripten/bind.h>
#include <emscripten/emscripten.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "free_surface_depth.h"
#include "kernels/kernel.h"
#include "params.h"
#include "scene/scene.h"
#include "simulation.h"
#include "solvers/jacobi_bound.h"

#ifndef RIVULET_WEB_BUILD
#define RIVULET_WEB_BUILD "single"
#endif
#ifndef RIVULET_WEB_THREAD_COUNT
#define RIVULET_WEB_THREAD_COUNT 2
#endif

namespace rivulet::web {

/// Slots of the per-frame header (doubles), in the order JavaScript reads them (web/js/protocol.js).
enum HeaderSlot : int {
    kTime = 0,              ///< Simulated time (s).
    kStep,                  ///< Steps taken.
    kDt,                    ///< Last step (s).
    kParticles,             ///< Fluid particles.
    kDensityErrorAvg,       ///< Mean compression (fraction).
    kDensityErrorMax,       ///< Largest compression (fraction).
    kKineticEnergy,         ///< J (J/m in 2D).
    kPotentialEnergy,       ///< J (J/m in 2D), zero at y = 0.
    kMaxSpeed,              ///< m/s.
    kFieldMin,              ///< Smallest value of the displayed field.
    kFieldMax,              ///< Largest value of the displayed field.
    kFieldId,               ///< The field computed (a rivulet::Field as a number).
    kStepsDone,             ///< Steps taken by the last advance()/step_n() call.
    kAdvanceMs,             ///< Wall time of the last advance()/step_n() call (ms).
    kSolverIterations,      ///< Pressure iterations of the last step.
    kFailed,                ///< 1 once the run has blown up (see error()).
    kDimension,             ///< 2 or 3.
    kFieldLow,              ///< Low end of the page's auto range: the 5th percentile of the displayed field, or for a
                            ///< centred field centre - w: w the 99th percentile of |p| for the dynamic pressure
                            ///< (centre 0), of rho - rho0 over the compressed particles for the density (centre rho0).
    kFieldHigh,             ///< High end: the 99th percentile, or centre + w.
    kGeneration = 20,       ///< Written by the worker: which load/rebuild the frame belongs to.
    kFrameCount = 21,       ///< Written by the worker: particles in the frame buffer (0: buffer too small).
    kSequence = 22,         ///< Written by the worker: frame number.
    kHeaderSize = 24,
};


/// The current value of every top-level parameter as JSON: {"path": value, ...}.
nlohmann::json values_of(const SimulationDef& def) {
    nlohmann::json out = nlohmann::json::object();
    for (const ParamDecl& p : simulation_parameters()) {
        const ParamValue v = p.get(def);
        if (const double* d = std::get_if<double>(&v)) {
            out[p.path] = *d;
        } else if (const bool* b = std::get_if<bool>(&v)) {
            out[p.path] = *b;
        } else if (const std::string* s = std::get_if<std::string>(&v)) {
            out[p.path] = *s;
        } else if (const auto* vec = std::get_if<std::vector<double>>(&v)) {
            out[p.path] = std::vector<double>(vec->begin(), vec->begin() + std::min<size_t>(vec->size(), def.dimension));
        }
    }
    return out;
}

/// A simulation driven from a Web Worker.
class WebSimulation {
public:
    WebSimulation() {
#ifdef RIVULET_WEB_THREADS
        jobs_ = std::make_unique<ThreadPoolJobSystem>(RIVULET_WEB_THREAD_COUNT);
#else
        jobs_ = std::make_unique<SerialJobSystem>();
#endif
        header_.fill(0.0);
    }

    /// Parses scene JSON text (with "path=VALUE" overrides, one per line, as the CLI's --set) and builds the
    /// simulation. Returns "" or the loader's error message; on error the previous simulation is kept.
    std::string load(const std::string& scene_text, const std::string& source_name, const std::string& overrides) {
        try {
            SimulationDef def = parse_scene(scene_text, source_name, split_lines(overrides));
            build(def);
            source_name_ = source_name;
            return "";
        } catch (const std::exception& e) {
            return e.what();
        }
    }

    /// Sets one parameter ("path", VALUE as in --set). Runtime parameters go through Simulation::update;
    /// others rebuild the particles from the new definition. Returns JSON {"ok", "rebuilt", "error"}.
    std::string set(const std::string& path, const std::string& value) {
        nlohmann::json result = {{"ok", false}, {"rebuilt", false}, {"error", ""}};
        if (!sim_) {
            result["error"] = "no scene is loaded";
            return result.dump();
        }
        try {
            // Round trip through the scene text so a value is parsed and checked exactly as the CLI does.
            SimulationDef def = parse_scene(scene_to_json(def_), source_name_, {path + "=" + value});
            const ParamDecl* decl = find_parameter(path);
            if (decl && decl->runtime) {
                sim_->update(def);
                def_ = def;
            } else {
                build(def);
                result["rebuilt"] = true;
            }
            result["ok"] = true;
        } catch (const std::exception& e) {
            result["error"] = e.what();
        }
        return result.dump();
    }

    /// Rebuilds the particles from the current definition (time 0). Returns "" or an error message.
    std::string reset() {
        if (!sim_) return "no scene is loaded";
        try {
            build(def_);
            return "";
        } catch (const std::exception& e) {
            return e.what();
        }
    }

    /// Steps until time() >= until, the wall-clock budget (ms) is used up, or max_steps steps; returns the
    /// steps taken (0 after a blow-up; see error()).
    int advance(double until, double budget_ms, int max_steps) {
        if (!sim_ || failed_) return 0;
        const double start = emscripten_get_now();
        int steps = 0;
        while (sim_->time() < until && steps < max_steps) {
            if (!take_step()) break;
            ++steps;
            if (emscripten_get_now() - start >= budget_ms) break;
        }
        header_[kStepsDone] = steps;
        header_[kAdvanceMs] = emscripten_get_now() - start;
        return steps;
    }

    /// Takes exactly n steps (fewer after a blow-up); returns the steps taken.
    int step_n(int n) {
        if (!sim_ || failed_) return 0;
        const double start = emscripten_get_now();
        int steps = 0;
        while (steps < n && take_step()) ++steps;
        header_[kStepsDone] = steps;
        header_[kAdvanceMs] = emscripten_get_now() - start;
        return steps;
    }

    /// Computes `field` (a rivulet::Field number) for display, its range, and the stats, into the header.
    void prepare_frame(int field) {
        if (!sim_) return;
        const size_t n = sim_->fluid_count();
        field_.resize(n);
        const int f = std::clamp(field, 0, kFieldCount - 1);
        sim_->compute_field(static_cast<Field>(f), field_.data());
        float lo = std::numeric_limits<float>::infinity(), hi = -lo;
        for (float v : field_) {
            if (!std::isfinite(v)) continue;
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
        if (!(lo <= hi)) lo = hi = 0.0f;
        // Percentiles for the auto range, so that a few surface particles do not wash out the colours of the
        // bulk. Density is centred on rest density and the dynamic pressure on zero, symmetric, so that the
        // centre gets the colour map's middle colour.
        const bool centred = f == static_cast<int>(Field::density) || f == static_cast<int>(Field::dynamic_pressure);
        const float centre = f == static_cast<int>(Field::density) ? static_cast<float>(sim_->def().fluid.rest_density) : 0.0f;
        // The density's half-width comes from the compressed particles alone: at a free surface the kernel sum
        // reads low (a deficient neighbourhood, not an expansion), and in a small 3D scene those particles are
        // a third of the liquid. They show at the blue end.
        scratch_.clear();
        for (float v : field_) {
            if (!centred) scratch_.push_back(v);
            else if (f != static_cast<int>(Field::density) || v > centre) scratch_.push_back(std::fabs(v - centre));
        }
        float p_lo = lo, p_hi = hi;
        if (centred) {
            float half = scratch_.empty() ? std::max(std::fabs(hi - centre), std::fabs(lo - centre))
                                          : *std::max_element(scratch_.begin(), scratch_.end());
            if (scratch_.size() > 20) {
                const size_t k = scratch_.size() - 1 - scratch_.size() / 100;
                std::nth_element(scratch_.begin(), scratch_.begin() + k, scratch_.end());
                half = scratch_[k];
            }
            p_lo = centre - half;
            p_hi = centre + half;
        } else if (scratch_.size() > 20) {
            const size_t k_lo = scratch_.size() / 20, k_hi = scratch_.size() - 1 - scratch_.size() / 100;
            std::nth_element(scratch_.begin(), scratch_.begin() + k_lo, scratch_.end());
            p_lo = scratch_[k_lo];
            std::nth_element(scratch_.begin(), scratch_.begin() + k_hi, scratch_.end());
            p_hi = scratch_[k_hi];
        }
        const Stats s = sim_->stats();
        header_[kTime] = s.time;
        header_[kStep] = static_cast<double>(s.step);
        header_[kDt] = s.dt;
        header_[kParticles] = static_cast<double>(s.particles);
        header_[kDensityErrorAvg] = s.density_error_avg;
        header_[kDensityErrorMax] = s.density_error_max;
        header_[kKineticEnergy] = s.kinetic_energy;
        header_[kPotentialEnergy] = s.potential_energy;
        header_[kMaxSpeed] = s.max_speed;
        header_[kFieldMin] = lo;
        header_[kFieldMax] = hi;
        header_[kFieldId] = f;
        header_[kFieldLow] = std::isfinite(p_lo) ? p_lo : lo;
        header_[kFieldHigh] = std::isfinite(p_hi) ? p_hi : hi;
        header_[kSolverIterations] = sim_->solver_report().iterations;
        header_[kFailed] = failed_ ? 1.0 : 0.0;
        header_[kDimension] = sim_->dimension();
    }

    /// Installs the pointer force (active) or removes it. Centre and velocity in m and m/s.
    void set_pointer(bool active, double cx, double cy, double cz, double vx, double vy, double vz, double radius,
                     double strength, double drag) {
        if (!sim_) return;
        if (!active) {
            sim_->set_user_force(UserForce{});
            return;
        }
        PointerForce p;
        p.center[0] = cx, p.center[1] = cy, p.center[2] = cz;
        p.velocity[0] = vx, p.velocity[1] = vy, p.velocity[2] = vz;
        p.radius = radius;
        p.strength = strength;
        p.drag = drag;
        sim_->set_user_force(make_pointer_force(p));
    }

    bool loaded() const { return sim_ != nullptr; }                          ///< A simulation exists.
    std::string error() const { return error_; }                             ///< Why the run stopped, or "".
    int dimension() const { return sim_ ? sim_->dimension() : 0; }           ///< 2 or 3.
    double time() const { return sim_ ? sim_->time() : 0.0; }                ///< Simulated time (s).
    double step_count() const { return sim_ ? double(sim_->step_count()) : 0.0; }  ///< Steps taken.
    int count() const { return sim_ ? int(sim_->fluid_count()) : 0; }        ///< Fluid particles.
    int boundary_count() const { return sim_ ? int(sim_->boundary_count()) : 0; }  ///< Boundary particles.
    double support_radius() const { return sim_ ? sim_->support_radius() : 0.0; }  ///< H (m).
    double particle_mass() const { return sim_ ? sim_->particle_mass() : 0.0; }    ///< kg (kg/m in 2D).
    double memory_bytes() const { return sim_ ? double(sim_->memory_bytes()) : 0.0; }  ///< Core memory.
    int thread_count() const { return jobs_->thread_count(); }              ///< Job-system threads.

    // Addresses in wasm memory for typed-array views (valid until the next step, load, set or reset).
    size_t positions_ptr() const { return sim_ ? reinterpret_cast<size_t>(sim_->positions()) : 0; }
    size_t velocities_ptr() const { return sim_ ? reinterpret_cast<size_t>(sim_->velocities()) : 0; }
    size_t densities_ptr() const { return sim_ ? reinterpret_cast<size_t>(sim_->densities()) : 0; }
    size_t pressures_ptr() const { return sim_ ? reinterpret_cast<size_t>(sim_->pressures()) : 0; }
    size_t ids_ptr() const { return sim_ ? reinterpret_cast<size_t>(sim_->ids()) : 0; }
    size_t boundary_ptr() const { return sim_ ? reinterpret_cast<size_t>(sim_->boundary_positions()) : 0; }
    size_t field_ptr() const { return reinterpret_cast<size_t>(field_.data()); }
    size_t header_ptr() const { return reinterpret_cast<size_t>(header_.data()); }
    int header_size() const { return kHeaderSize; }

    /// Everything a stepper outside the core (the WebGPU backend, web/js/gpu/) needs, as JSON: sizes, the
    /// particle mass, kernel, equation of state, viscosity and solver constants of the definition in force,
    /// gravity, the domain and the position slack of the escape test; the per-particle arrays come through
    /// positionsPtr()... and boundaryModelPtr(k).
    std::string gpu_setup_json() const {
        if (!sim_) return "{}";
        const SimulationDef& d = sim_->def();
        const double H = sim_->support_radius();
        const BoundaryModel b = sim_->boundary_model();
        const int dim = sim_->dimension();
        auto vec = [&](const std::array<double, 3>& v) { return std::vector<double>(v.begin(), v.begin() + dim); };
        // The kernel's normalisation sigma = W(0) for both kernels (kernels/kernel.h).
        const KernelType type = d.fluid.kernel.name == "wendland_c2" ? KernelType::wendland_c2 : KernelType::cubic_spline;
        const double sigma = dim == 2 ? Kernel<2>(type, static_cast<float>(H)).self_value()
                                      : Kernel<3>(type, static_cast<float>(H)).self_value();
        // DFSPH's and PBF's Jacobi relaxation is lowered to jacobiProductLimit / jacobiBound where that is smaller
        // (solvers/jacobi_bound.h), as the core's solvers do.
        const double ratio = d.fluid.kernel.support_ratio;
        const double jacobi_bound = dim == 2 ? rest_lattice_jacobi_bound<2>(type, ratio) : rest_lattice_jacobi_bound<3>(type, ratio);
        return nlohmann::json{
            {"dimension", dim},
            {"count", sim_->fluid_count()},
            {"boundaryCount", sim_->boundary_count()},
            {"time", sim_->time()},
            {"step", static_cast<double>(sim_->step_count())},
            {"mass", sim_->particle_mass()},
            {"supportRadius", H},
            {"smoothingLength", 0.5 * H},
            {"spacing", d.particle_spacing},
            {"kernel", d.fluid.kernel.name},
            {"kernelSigma", sigma},
            {"restDensity", d.fluid.rest_density},
            {"eos", {{"name", d.fluid.eos.name}, {"speedOfSound", d.fluid.eos.speed_of_sound}, {"gamma", d.fluid.eos.gamma},
                     {"clampNegative", d.fluid.eos.clamp_negative_pressure}}},
            {"viscosity", {{"model", d.fluid.viscosity.model}, {"alpha", d.fluid.viscosity.alpha},
                           {"boundaryAlpha", d.fluid.viscosity.boundary_alpha}, {"kinematic", d.fluid.viscosity.kinematic},
                           {"xsph", d.fluid.viscosity.xsph}}},
            {"densityDiffusion", d.fluid.density_diffusion},
            {"surfaceTension", d.fluid.surface_tension},
            {"gravity", vec(d.gravity)},
            {"domain", {{"min", vec(d.domain.min)}, {"max", vec(d.domain.max)}}},
            {"positionSlack", b.position_slack},
            {"wallDensity", b.gain != nullptr},
            {"solver", {{"name", d.solver.name}, {"cfl", d.solver.cfl}, {"dtMin", d.solver.dt_min}, {"dtMax", d.solver.dt_max},
                        {"blowupDensityError", d.solver.blowup_density_error}, {"maxDensityError", d.solver.max_density_error},
                        {"minIterations", d.solver.min_iterations}, {"maxIterations", d.solver.max_iterations},
                        {"maxDivergenceError", d.solver.max_divergence_error}, {"chebyshevRho", d.solver.chebyshev_rho},
                        {"adaptiveDt", d.solver.adaptive_dt}, {"pressureGradient", d.solver.pressure_gradient},
                        {"vorticityConfinement", d.solver.pbf.vorticity_confinement},
                        {"jacobiBound", jacobi_bound}, {"jacobiProductLimit", kJacobiProductLimit}}},
        }
            .dump();
    }
    /// Address of one boundary-model array (0 volume, 1 rest fluid part, 2 gain, 3 hydrostatic offset;
    /// boundaryCount() floats), or 0 when the solver does not use it.
    size_t boundary_model_ptr(int k) const {
        if (!sim_) return 0;
        const BoundaryModel b = sim_->boundary_model();
        const float* p[4] = {b.volume, b.rest_fluid_part, b.gain, b.hydrostatic_offset};
        return k >= 0 && k < 4 ? reinterpret_cast<size_t>(p[k]) : 0;
    }

    /// Address of fluidCount() floats: the pressures (Pa) a projection solver's next step warm-starts from
    /// (Simulation::start_pressures; valid until the next call), for the WebGPU backend's DFSPH.
    size_t start_pressures_ptr() {
        if (!sim_) return 0;
        start_pressures_.resize(sim_->fluid_count());
        sim_->start_pressures(start_pressures_.data());
        return reinterpret_cast<size_t>(start_pressures_.data());
    }

    /// Address of a buffer of `floats` floats in the module's heap for a frame handed in from JavaScript
    /// (valid until the next call).
    size_t frame_scratch_ptr(int floats) {
        frame_scratch_.resize(static_cast<size_t>(std::max(floats, 0)));
        return reinterpret_cast<size_t>(frame_scratch_.data());
    }

    /// Turns the pressures at `values` (n floats) into dynamic pressures, p - rho0 |g| depth, for the particles
    /// at `positions` (n * dimension floats; both addresses in the module's heap): Field::dynamic_pressure for
    /// a frame that another backend stepped (the WebGPU one reads back positions and pressure).
    void dynamic_pressure_in_place(size_t positions, size_t values, int n) const {
        if (!sim_ || n <= 0) return;
        const SimulationDef& d = def_;
        float* out = reinterpret_cast<float*>(values);
        std::vector<float> depth(static_cast<size_t>(n));
        double g2 = 0.0;
        for (int k = 0; k < d.dimension; ++k) g2 += d.gravity[k] * d.gravity[k];
        const float g = static_cast<float>(std::sqrt(g2));
        if (g <= 0.0f) return;
        const float spacing = static_cast<float>(d.particle_spacing), rho0 = static_cast<float>(d.fluid.rest_density);
        if (d.dimension == 2) {
            const Vec<2>* x = reinterpret_cast<const Vec<2>*>(positions);
            free_surface_depths<2>(x, n, Vec<2>{static_cast<float>(-d.gravity[0] / g), static_cast<float>(-d.gravity[1] / g)},
                                   spacing, depth.data());
        } else {
            const Vec<3>* x = reinterpret_cast<const Vec<3>*>(positions);
            free_surface_depths<3>(x, n,
                                   Vec<3>{static_cast<float>(-d.gravity[0] / g), static_cast<float>(-d.gravity[1] / g),
                                          static_cast<float>(-d.gravity[2] / g)},
                                   spacing, depth.data());
        }
        for (int i = 0; i < n; ++i) out[i] -= rho0 * g * depth[i];
    }

    /// The definition in force as scene JSON text (loadable by the CLI: `rivulet run that.json`).
    std::string scene_json() const { return sim_ ? scene_to_json(def_) : std::string(); }
    /// Current value of every top-level parameter: {"path": value}.
    std::string values_json() const { return sim_ ? values_of(def_).dump() : std::string("{}"); }
    /// The scene's description.
    std::string description() const { return def_.description; }
    /// Domain corners as JSON: {"min": [...], "max": [...]} (3 components).
    std::string domain_json() const {
        return nlohmann::json{{"min", def_.domain.min}, {"max", def_.domain.max}}.dump();
    }
    /// Spacing of the current definition (m).
    double particle_spacing() const { return def_.particle_spacing; }
    /// Current solver name.
    std::string solver() const { return def_.solver.name; }

private:
    static std::vector<std::string> split_lines(const std::string& text) {
        std::vector<std::string> out;
        std::istringstream in(text);
        std::string line;
        while (std::getline(in, line)) {
            if (!line.empty() && line.back() == '\r') line.pop_back();
            if (!line.empty()) out.push_back(line);
        }
        return out;
    }

    void build(const SimulationDef& def) {
        // Construct first so a SetupError leaves the old simulation in place.
        auto sim = std::make_unique<Simulation>(def, jobs_.get());
        sim_.reset();  // free the old particles before keeping the new ones
        sim_ = std::move(sim);
        def_ = def;
        failed_ = false;
        error_.clear();
        field_.assign(sim_->fluid_count(), 0.0f);
        header_.fill(0.0);
        prepare_frame(static_cast<int>(header_[kFieldId]));
    }

    bool take_step() {
        const StepResult r = sim_->step();
        if (r.ok) return true;
        failed_ = true;
        error_ = r.message;
        header_[kFailed] = 1.0;
        return false;
    }

    std::unique_ptr<JobSystem> jobs_;
    std::unique_ptr<Simulation> sim_;
    SimulationDef def_;
    std::string source_name_ = "scene";
    std::vector<float> field_;
    std::vector<float> scratch_;  // percentile work space
    std::vector<float> frame_scratch_;  // a frame handed in from JavaScript (frameScratchPtr)
    std::vector<float> start_pressures_;  // startPressuresPtr's copy
    std::array<double, kHeaderSize> header_{};
    bool failed_ = false;
    std::string error_;
};

/// Every top-level parameter declaration as JSON (from the core's declarations; solver.name lists the
/// registered solvers).
std::string parameters() { return parameters_json(); }

/// Registered solvers as JSON [{"name", "description"}].
std::string solvers() {
    nlohmann::json out = nlohmann::json::array();
    for (const std::string& name : solver_names()) out.push_back({{"name", name}, {"description", solver_description(name)}});
    return out.dump();
}

/// Names and indices of the header slots: {"time": 0, ...} (the worker reads the layout from here).
std::string header_layout() {
    return nlohmann::json{{"time", kTime},
                          {"step", kStep},
                          {"dt", kDt},
                          {"particles", kParticles},
                          {"densityErrorAvg", kDensityErrorAvg},
                          {"densityErrorMax", kDensityErrorMax},
                          {"kineticEnergy", kKineticEnergy},
                          {"potentialEnergy", kPotentialEnergy},
                          {"maxSpeed", kMaxSpeed},
                          {"fieldMin", kFieldMin},
                          {"fieldMax", kFieldMax},
                          {"fieldId", kFieldId},
                          {"stepsDone", kStepsDone},
                          {"advanceMs", kAdvanceMs},
                          {"solverIterations", kSolverIterations},
                          {"failed", kFailed},
                          {"dimension", kDimension},
                          {"fieldLow", kFieldLow},
                          {"fieldHigh", kFieldHigh},
                          {"generation", kGeneration},
                          {"frameCount", kFrameCount},
                          {"sequence", kSequence},
                          {"size", kHeaderSize}}
        .dump();
}

/// "threads" or "single".
std::string build_variant() { return RIVULET_WEB_BUILD; }

/// Library version.
std::string library_version() { return version(); }

}  // namespace rivulet::web

EMSCRIPTEN_BINDINGS(rivulet_web) {
    using namespace emscripten;
    using rivulet::web::WebSimulation;
    class_<WebSimulation>("WebSimulation")
        .constructor<>()
        .function("load", &WebSimulation::load)
        .function("set", &WebSimulation::set)
        .function("reset", &WebSimulation::reset)
        .function("advance", &WebSimulation::advance)
        .function("stepN", &WebSimulation::step_n)
        .function("prepareFrame", &WebSimulation::prepare_frame)
        .function("setPointer", &WebSimulation::set_pointer)
        .function("loaded", &WebSimulation::loaded)
        .function("error", &WebSimulation::error)
        .function("dimension", &WebSimulation::dimension)
        .function("time", &WebSimulation::time)
        .function("stepCount", &WebSimulation::step_count)
        .function("count", &WebSimulation::count)
        .function("boundaryCount", &WebSimulation::boundary_count)
        .function("supportRadius", &WebSimulation::support_radius)
        .function("particleMass", &WebSimulation::particle_mass)
        .function("memoryBytes", &WebSimulation::memory_bytes)
        .function("threadCount", &WebSimulation::thread_count)
        .function("positionsPtr", &WebSimulation::positions_ptr)
        .function("velocitiesPtr", &WebSimulation::velocities_ptr)
        .function("densitiesPtr", &WebSimulation::densities_ptr)
        .function("pressuresPtr", &WebSimulation::pressures_ptr)
        .function("idsPtr", &WebSimulation::ids_ptr)
        .function("boundaryPtr", &WebSimulation::boundary_ptr)
        .function("fieldPtr", &WebSimulation::field_ptr)
        .function("headerPtr", &WebSimulation::header_ptr)
        .function("headerSize", &WebSimulation::header_size)
        .function("gpuSetupJson", &WebSimulation::gpu_setup_json)
        .function("boundaryModelPtr", &WebSimulation::boundary_model_ptr)
        .function("dynamicPressureInPlace", &WebSimulation::dynamic_pressure_in_place)
        .function("frameScratchPtr", &WebSimulation::frame_scratch_ptr)
        .function("startPressuresPtr", &WebSimulation::start_pressures_ptr)
        .function("sceneJson", &WebSimulation::scene_json)
        .function("valuesJson", &WebSimulation::values_json)
        .function("description", &WebSimulation::description)
        .function("domainJson", &WebSimulation::domain_json)
        .function("particleSpacing", &WebSimulation::particle_spacing)
        .function("solver", &WebSimulation::solver);
    function("parametersJson", &rivulet::web::parameters);
    function("solversJson", &rivulet::web::solvers);
    function("headerLayoutJson", &rivulet::web::header_layout);
    function("buildVariant", &rivulet::web::build_variant);
    function("version", &rivulet::web::library_version);
}

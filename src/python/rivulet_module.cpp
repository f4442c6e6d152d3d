// The `rivulet` Python module: rivulet::Simulation, the scene loader and the parameter declarations for
// Python 3 and NumPy, through pybind11. The normal CMake build puts it in build/python/.
//
//     import rivulet
//     sim = rivulet.Simulation("dam_break_2d", overrides={"particle_spacing": 0.004}, threads=1)
//     sim.advance_to(0.2)                        # steps with the GIL released
//     x = sim.positions                          # (N, 2) float32 (m), a copy
//     print(sim.time, sim.stats()["kinetic_energy"])
//     sim.update({"fluid.viscosity.alpha": 0.05})
//     sim.set_user_force(lambda t, x, v, ids: 0.5 * (0.3 - x))   # extra accelerations (m/s^2)
//
// Scenes go through the loader of `rivulet run` (find_scene, load_scene, parse_scene with "path=VALUE"
// overrides), so the keys, the checks and the messages are the same. Fluid arrays are copies: the core
// re-sorts its particles every step into buffers it swaps, so a view would go stale. Boundary positions never
// change and are a read-only view that keeps the simulation alive. docs/python.md describes the whole API.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "params.h"
#include "scene/scene.h"
#include "simulation.h"

namespace py = pybind11;

namespace rivulet::python {

/// A step that blew up; raised in Python as rivulet.BlowUpError (a RuntimeError).
class BlowUp : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Bad input found by the binding itself; raised in Python as ValueError.
class BadInput : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};


/// A Python value (or a whole scene dict) as JSON text; NumPy scalars and arrays, anywhere in it, through tolist().
std::string json_value(py::handle value) {
    const py::cpp_function numpy_to_list([](py::object o) -> py::object {
        if (py::hasattr(o, "tolist")) return o.attr("tolist")();
        throw py::type_error("cannot write " + py::repr(o).cast<std::string>() + " as scene JSON");
    });
    py::object v = py::reinterpret_borrow<py::object>(value);
    if (py::hasattr(v, "tolist")) v = v.attr("tolist")();
    return py::module_::import("json").attr("dumps")(v, py::arg("default") = numpy_to_list).cast<std::string>();
}

/// Overrides as the CLI's --set strings: a dict {dotted.path: value} or a list of "path=VALUE" strings.
std::vector<std::string> override_texts(py::handle overrides) {
    std::vector<std::string> out;
    if (overrides.is_none()) return out;
    if (py::isinstance<py::dict>(overrides)) {
        for (auto [key, value] : py::reinterpret_borrow<py::dict>(overrides)) {
            if (!py::isinstance<py::str>(key))
                throw py::type_error("overrides: keys are dotted parameter paths (str), got " +
                                     py::repr(key).cast<std::string>());
            out.push_back(key.cast<std::string>() + "=" + json_value(value));
        }
        return out;
    }
    if (!py::isinstance<py::str>(overrides) && py::isinstance<py::iterable>(overrides)) {
        for (py::handle item : overrides) {
            if (!py::isinstance<py::str>(item))
                throw py::type_error("overrides: expected \"path=VALUE\" strings, got " + py::repr(item).cast<std::string>());
            out.push_back(item.cast<std::string>());
        }
        return out;
    }
    throw py::type_error("overrides: expected a dict {\"dotted.path\": value} or a list of \"path=VALUE\" strings, got " +
                         py::repr(overrides).cast<std::string>());
}

/// JSON text as Python data (dicts, lists, numbers, strings).
py::object from_json(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

/// A (count, dimension) or (count,) float32 copy of core data.
template <class T>
py::array_t<T> copy_array(const T* data, size_t count, int columns) {
    std::vector<py::ssize_t> shape = {static_cast<py::ssize_t>(count)};
    if (columns > 1) shape.push_back(columns);
    py::array_t<T> a(shape);
    if (count) std::memcpy(a.mutable_data(), data, count * static_cast<size_t>(columns) * sizeof(T));
    return a;
}

/// A simulation with its job system, driven from Python.
class PySimulation {
public:
    /// Loads `scene` (shipped name, path or dict) with `overrides` and builds the simulation on a job system of
    /// `threads` (1 serial, 0 every hardware thread). Raises ValueError with the loader's message.
    PySimulation(py::handle scene, py::handle overrides, int threads) {
        const std::vector<std::string> sets = override_texts(overrides);
        SimulationDef def;
        if (py::isinstance<py::dict>(scene)) {
            source_ = "scene dict";
            def = parse_scene(json_value(scene), source_, sets);
        } else if (py::isinstance<py::str>(scene) || py::hasattr(scene, "__fspath__")) {
            source_ = find_scene(py::module_::import("os").attr("fspath")(scene).cast<std::string>());
            def = load_scene(source_, sets);
        } else {
            throw py::type_error("scene: expected a shipped scene name, a path or a dict of scene JSON, got " +
                                 py::repr(scene).cast<std::string>());
        }
        if (threads < 0) throw BadInput("threads: expected 0 (every hardware thread) or more, got " + std::to_string(threads));
        if (threads == 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
        if (threads == 1) jobs_ = std::make_unique<SerialJobSystem>();
        else jobs_ = std::make_unique<ThreadPoolJobSystem>(threads);
        try {
            py::gil_scoped_release release;
            sim_ = std::make_unique<Simulation>(def, jobs_.get());
        } catch (const SetupError& e) {
            throw BadInput(source_ + ": " + e.what());
        }
    }

    /// One adaptive step; returns its dt (s).
    double step() {
        bool taken = false;
        return run_steps([&] { taken = true; return sim_->step(); }, [&] { return taken; }).dt;
    }

    /// One step that ends at t at the latest (Simulation::step_toward); returns its dt (0 when arrived).
    double step_toward(double t) {
        bool taken = false;
        return run_steps([&] { taken = true; return sim_->step_toward(t); }, [&] { return taken; }).dt;
    }

    /// Steps until time reaches t, as Simulation::advance_to; returns the steps taken.
    uint64_t advance_to(double t) {
        const uint64_t s0 = sim_->step_count();
        run_steps([this, t] { return sim_->step_toward(t); }, [this, t] { return sim_->arrived(t); });
        return sim_->step_count() - s0;
    }

    /// Applies runtime parameters given as overrides (dict or "path=VALUE" list) through Simulation::update.
    void update(py::handle overrides) {
        check_idle();
        const std::vector<std::string> sets = override_texts(overrides);
        // Through the scene text, so that a value is parsed and checked exactly as the CLI's --set.
        SimulationDef def = parse_scene(scene_to_json(sim_->def()), source_, sets);
        for (const std::string& text : sets) {
            const std::string key = text.substr(0, text.find('='));
            const ParamDecl* decl = find_parameter(key);
            if (!decl || !decl->runtime)
                throw BadInput(source_ + ": " + key + " cannot change while the simulation runs (rivulet.parameters() "
                               "marks the runtime ones); give it in the overrides of a new Simulation");
        }
        try {
            sim_->update(def);
        } catch (const SetupError& e) {
            throw BadInput(source_ + ": " + e.what());
        }
    }

    /// Installs a Python callable f(time, positions, velocities, ids) -> (N, dimension) accelerations or None.
    void set_user_force(py::object f) {
        check_idle();
        if (f.is_none()) {
            clear_user_force();
            return;
        }
        if (!PyCallable_Check(f.ptr())) throw py::type_error("set_user_force: expected a callable or None, got " +
                                                             py::repr(f).cast<std::string>());
        hook_ = std::move(f);
        // The core calls the hook on the stepping thread, once per step, with the GIL released.
        sim_->set_user_force([this](const UserForceArgs& a) { call_hook(a); });
    }

    /// Installs the core's pointer force (make_pointer_force).
    void set_pointer_force(const std::vector<double>& center, double radius, double strength,
                           const std::vector<double>& velocity, double drag) {
        check_idle();
        const size_t d = static_cast<size_t>(sim_->dimension());
        if (center.size() != d) throw BadInput("set_pointer_force: center: expected " + std::to_string(d) + " numbers");
        if (!velocity.empty() && velocity.size() != d)
            throw BadInput("set_pointer_force: velocity: expected " + std::to_string(d) + " numbers");
        if (!(radius > 0)) throw BadInput("set_pointer_force: radius: expected a number > 0 m");
        PointerForce p;
        for (size_t k = 0; k < d; ++k) {
            p.center[k] = center[k];
            p.velocity[k] = velocity.empty() ? 0.0 : velocity[k];
        }
        p.radius = radius;
        p.strength = strength;
        p.drag = drag;
        hook_ = py::none();
        sim_->set_user_force(make_pointer_force(p));
    }

    /// Removes the user force.
    void clear_user_force() {
        check_idle();
        sim_->set_user_force(UserForce{});
        hook_ = py::none();
    }

    /// Fluid positions (m), (N, dimension), a copy.
    py::array_t<float> positions() const { return vectors(idle().positions()); }
    /// Fluid velocities (m/s), (N, dimension), a copy.
    py::array_t<float> velocities() const { return vectors(idle().velocities()); }
    /// Fluid densities (kg/m^3), (N,), a copy.
    py::array_t<float> densities() const { return copy_array(idle().densities(), sim_->fluid_count(), 1); }
    /// Fluid pressures (Pa), (N,), a copy.
    py::array_t<float> pressures() const { return copy_array(idle().pressures(), sim_->fluid_count(), 1); }
    /// Stable particle ids, (N,), a copy.
    py::array_t<uint32_t> ids() const { return copy_array(idle().ids(), sim_->fluid_count(), 1); }

    /// A read-only view of the boundary positions that keeps `self` alive (the core never moves them).
    static py::array boundary_positions(py::object self) {
        const PySimulation& s = self.cast<const PySimulation&>();
        const Simulation& sim = s.idle();
        const size_t n = sim.boundary_count();
        const py::ssize_t d = sim.dimension();
        if (n == 0) return copy_array<float>(nullptr, 0, static_cast<int>(d));
        py::array a(py::dtype::of<float>(), {static_cast<py::ssize_t>(n), d},
                    {d * static_cast<py::ssize_t>(sizeof(float)), static_cast<py::ssize_t>(sizeof(float))},
                    sim.boundary_positions(), self);
        a.attr("setflags")(py::arg("write") = false);
        return a;
    }

    /// A per-particle field by name (Simulation::compute_field).
    py::array_t<float> field(const std::string& name) const {
        const Simulation& sim = idle();
        for (size_t k = 0; k < std::size(kFieldNames); ++k) {
            if (name != kFieldNames[k]) continue;
            py::array_t<float> a(static_cast<py::ssize_t>(sim.fluid_count()));
            sim.compute_field(static_cast<Field>(k), a.mutable_data());
            return a;
        }
        std::string valid;
        for (const char* n : kFieldNames) valid += (valid.empty() ? "\"" : ", \"") + std::string(n) + "\"";
        throw BadInput("field: unknown field \"" + name + "\"; valid: " + valid);
    }

    /// Stats as a dict: the stats.csv columns in their order, then momentum.
    py::dict stats() const {
        const Simulation& sim = idle();
        const Stats s = sim.stats();
        const SolverReport r = sim.solver_report();
        py::dict d;
        d["time"] = s.time;
        d["step"] = s.step;
        d["dt"] = s.dt;
        d["particles"] = s.particles;
        d["density_error_avg"] = s.density_error_avg;
        d["density_error_max"] = s.density_error_max;
        d["kinetic_energy"] = s.kinetic_energy;
        d["potential_energy"] = s.potential_energy;
        d["max_speed"] = s.max_speed;
        d["solver_iterations"] = r.iterations;
        d["divergence_iterations"] = r.divergence_iterations;
        d["momentum"] = std::vector<double>(s.momentum, s.momentum + sim.dimension());
        return d;
    }

    /// The pressure solver's report of the last step as a dict.
    py::dict solver_report() const {
        const SolverReport r = idle().solver_report();
        py::dict d;
        d["iterations"] = r.iterations;
        d["divergence_iterations"] = r.divergence_iterations;
        d["density_error"] = r.density_error;
        return d;
    }

    /// {probe name: value} in the scene's order (Pa or m).
    py::dict probe_values() const {
        const Simulation& sim = idle();
        const std::vector<double> values = sim.probe_values();
        py::dict d;
        for (size_t k = 0; k < values.size(); ++k) d[py::str(sim.def().probes[k].name)] = values[k];
        return d;
    }

    /// The definition in force as scene JSON data.
    py::object scene() const { return from_json(scene_to_json(idle().def())); }
    /// The core simulation (raises while another thread steps it).
    const Simulation& sim() const { return idle(); }
    /// The scene file, or "scene dict".
    const std::string& source() const { return source_; }
    /// Why the run blew up, or "".
    const std::string& error() const { return error_; }

private:
    /// Runs `one` (a step) until `done`, with the GIL released during each step; stops at a blow-up, an
    /// exception from the Python user force or a pending signal (Ctrl-C), which it raises.
    template <class Step, class Done>
    StepResult run_steps(Step one, Done done) {
        check_idle();
        struct Busy {
            bool& flag;
            explicit Busy(bool& f) : flag(f) { flag = true; }
            ~Busy() { flag = false; }
        } busy(busy_);
        StepResult r;
        while (!done()) {
            {
                py::gil_scoped_release release;
                r = one();
            }
            if (hook_error_) {
                py::error_already_set e = std::move(*hook_error_);
                hook_error_.reset();
                throw e;
            }
            if (!r.ok) {
                error_ = r.message;
                throw BlowUp("the simulation " + r.message);
            }
            if (PyErr_CheckSignals() != 0) throw py::error_already_set();
        }
        return r;
    }

    void call_hook(const UserForceArgs& a) {
        py::gil_scoped_acquire gil;
        if (hook_error_ || hook_.is_none()) return;
        const int d = a.dimension;
        try {
            py::object result = hook_(a.time, copy_array(a.positions, a.count, d), copy_array(a.velocities, a.count, d),
                                      copy_array(sim_->ids(), a.count, 1));
            if (result.is_none()) return;
            auto acc = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(result);
            if (!acc) PyErr_Clear();  // replaced by the message below
            if (!acc || acc.ndim() != 2 || acc.shape(0) != static_cast<py::ssize_t>(a.count) || acc.shape(1) != d)
                throw py::value_error("user force: expected None or an array of shape (" + std::to_string(a.count) +
                                      ", " + std::to_string(d) + ") of accelerations (m/s^2), got " +
                                      py::repr(result).cast<std::string>().substr(0, 200));
            const float* src = acc.data();
            for (size_t k = 0; k < a.count * static_cast<size_t>(d); ++k) a.accelerations[k] += src[k];
        } catch (py::error_already_set& e) {
            hook_error_.emplace(std::move(e));
        } catch (const std::exception& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
            hook_error_.emplace();
        } catch (...) {
            PyErr_SetString(PyExc_RuntimeError, "user force: unknown C++ exception");
            hook_error_.emplace();
        }
    }

    py::array_t<float> vectors(const float* data) const {
        return copy_array(data, sim_->fluid_count(), sim_->dimension());
    }

    void check_idle() const {
        if (busy_) throw std::runtime_error("the simulation is stepping: inside the user force use its arguments");
    }
    const Simulation& idle() const {
        check_idle();
        return *sim_;
    }

    // Declared before sim_: the job system must outlive the simulation.
    std::unique_ptr<JobSystem> jobs_;
    std::unique_ptr<Simulation> sim_;
    std::string source_;
    std::string error_;
    py::object hook_ = py::none();
    std::optional<py::error_already_set> hook_error_;
    bool busy_ = false;
};

}  // namespace rivulet::python

PYBIND11_MODULE(rivulet, m) {
    using namespace rivulet;
    using rivulet::python::PySimulation;
    m.doc() = "Rivulet SPH liquid simulator: scenes, simulations and parameter declarations (docs/python.md).";
    m.attr("__version__") = version();

    py::register_exception<python::BlowUp>(m, "BlowUpError", PyExc_RuntimeError);
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const SceneError& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        } catch (const SetupError& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        } catch (const python::BadInput& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        }
    });

    py::class_<PySimulation>(m, "Simulation", R"(A running SPH simulation in 2D or 3D.

Simulation(scene, overrides=None, threads=1)

scene: a shipped scene name ("dam_break_2d"), a path to a scene file, or a dict of scene JSON.
overrides: {dotted.path: value} (or a list of "path=VALUE" strings), as `rivulet run --set`.
threads: 1 = serial and bit-for-bit deterministic, 0 = every hardware thread, n = a pool of n.
Bad scenes and overrides raise ValueError with the loader's message.)")
        .def(py::init<py::handle, py::handle, int>(), py::arg("scene"), py::arg("overrides") = py::none(),
             py::arg("threads") = 1)
        .def("step", &PySimulation::step, "Advances by one adaptive time step; returns it (s). Raises BlowUpError.")
        .def("step_toward", &PySimulation::step_toward, py::arg("t"),
             "One step that ends at t (s) at the latest, the last two before t evened out; returns it (s).")
        .def("advance_to", &PySimulation::advance_to, py::arg("t"),
             "Steps until time reaches t (s), the last step landing on it; returns the steps taken. Raises "
             "BlowUpError (the state is then the last good one).")
        .def("arrived", [](const PySimulation& s, double t) { return s.sim().arrived(t); }, py::arg("t"),
             "True when time is within solver.dt_min of t or past it.")
        .def("update", &PySimulation::update, py::arg("overrides"),
             "Changes runtime parameters ({dotted.path: value}) without resampling the particles.")
        .def("set_user_force", &PySimulation::set_user_force, py::arg("f"),
             "Installs f(time, positions, velocities, ids) -> (N, dimension) extra accelerations (m/s^2) or "
             "None, called once per step; None removes it. An exception in f ends the step without f's "
             "accelerations and is raised by step()/advance_to().")
        .def("set_pointer_force", &PySimulation::set_pointer_force, py::arg("center"), py::arg("radius") = 0.05,
             py::arg("strength") = 50.0, py::arg("velocity") = std::vector<double>{}, py::arg("drag") = 10.0,
             "Installs the core's pointer force: a radial push (strength > 0, m/s^2) or pull around center (m) "
             "within radius (m), dragging particles towards velocity (m/s) at rate drag (1/s).")
        .def("clear_user_force", &PySimulation::clear_user_force, "Removes the user force.")
        .def("field", &PySimulation::field, py::arg("name"),
             "A per-particle field, (N,) float32: density (kg/m^3), pressure (Pa), speed (m/s), divergence "
             "(1/s), neighbor_count or dynamic_pressure (Pa: p - rho0 |g| depth below the local free surface).")
        .def("stats", &PySimulation::stats,
             "Whole-fluid diagnostics: the stats.csv columns (solver iterations of the last step) and momentum.")
        .def("solver_report", &PySimulation::solver_report,
             "The pressure solver's report of the last step: iterations, divergence_iterations, density_error.")
        .def("probe_values", &PySimulation::probe_values, "{probe name: value} now: Pa (pressure) or m (height).")
        .def_property_readonly("time", [](const PySimulation& s) { return s.sim().time(); }, "Simulated time (s).")
        .def_property_readonly("step_count", [](const PySimulation& s) { return s.sim().step_count(); }, "Steps taken.")
        .def_property_readonly("last_dt", [](const PySimulation& s) { return s.sim().last_dt(); }, "Last step (s).")
        .def_property_readonly("dimension", [](const PySimulation& s) { return s.sim().dimension(); }, "2 or 3.")
        .def_property_readonly("fluid_count", [](const PySimulation& s) { return s.sim().fluid_count(); },
                               "Fluid particles.")
        .def_property_readonly("boundary_count", [](const PySimulation& s) { return s.sim().boundary_count(); },
                               "Boundary (wall and obstacle) particles.")
        .def_property_readonly("particle_mass", [](const PySimulation& s) { return s.sim().particle_mass(); },
                               "Mass of one fluid particle (kg, or kg/m in 2D).")
        .def_property_readonly("support_radius", [](const PySimulation& s) { return s.sim().support_radius(); },
                               "Kernel support radius H (m).")
        .def_property_readonly("memory_bytes", [](const PySimulation& s) { return s.sim().memory_bytes(); },
                               "Bytes held by the core for particles, neighbour search and solver state.")
        .def_property_readonly("positions", &PySimulation::positions,
                               "Fluid positions (m), (N, dimension) float32, a copy; the order changes as the core "
                               "re-sorts, ids gives each row's particle.")
        .def_property_readonly("velocities", &PySimulation::velocities, "Fluid velocities (m/s), (N, dimension) float32, a copy.")
        .def_property_readonly("densities", &PySimulation::densities, "Fluid densities (kg/m^3), (N,) float32, a copy.")
        .def_property_readonly("pressures", &PySimulation::pressures, "Fluid pressures (Pa), (N,) float32, a copy.")
        .def_property_readonly("ids", &PySimulation::ids, "Stable particle ids, (N,) uint32, a copy.")
        .def_property_readonly("boundary_positions", &PySimulation::boundary_positions,
                               "Boundary particle positions (m), (B, dimension) float32: a read-only view valid "
                               "as long as the array lives (it keeps the simulation alive).")
        .def_property_readonly("scene", &PySimulation::scene,
                               "The definition in force as scene JSON data (a dict that Simulation() accepts).")
        .def_property_readonly("source", &PySimulation::source, "The scene file, or \"scene dict\".")
        .def_property_readonly("error", &PySimulation::error, "Why the run blew up, or \"\".")
        .def("__repr__", [](const PySimulation& s) {
            const Simulation& sim = s.sim();
            return "<rivulet.Simulation " + scene_name(s.source()) + ": " + std::to_string(sim.dimension()) + "D, " +
                   std::to_string(sim.fluid_count()) + " particles, t = " + py::repr(py::float_(sim.time())).cast<std::string>() +
                   " s>";
        });

    m.def("solver_names", &solver_names, "Names of the registered pressure solvers.");
    m.def("solver_description", &solver_description, py::arg("name"),
          "One-line description of a registered solver, or \"\".");
    m.def("parameters", [] { return python::from_json(parameters_json()); },
          "Every parameter declaration, as `rivulet params --json`: {\"parameters\": [...], \"fluid_block_parameters\": "
          "[...], \"obstacle_parameters\": [...], \"probe_parameters\": [...]}, each entry with path, type, unit, "
          "default, min, max, min_exclusive, choices, doc and runtime.");
    m.def("scenes", [] {
        py::list out;
        for (const SceneInfo& s : list_scenes()) {
            py::dict d;
            d["name"] = s.name;
            d["description"] = s.description;
            d["path"] = s.path;
            out.append(d);
        }
        return out;
    }, "The shipped scenes: [{name, description, path}].");
    m.def("load_scene", [](py::handle scene, py::handle overrides) {
        const std::vector<std::string> sets = python::override_texts(overrides);
        SimulationDef def = py::isinstance<py::dict>(scene)
                                ? parse_scene(python::json_value(scene), "scene dict", sets)
                                : load_scene(find_scene(py::module_::import("os").attr("fspath")(scene).cast<std::string>()), sets);
        return python::from_json(scene_to_json(def));
    }, py::arg("scene"), py::arg("overrides") = py::none(),
          "The checked scene with its overrides applied, as scene JSON data with every key (a dict).");
}

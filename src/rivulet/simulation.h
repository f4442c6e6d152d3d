// The public face of the core: one Simulation object per running liquid. No global state; create as many
// as you like in one process. The core does no file I/O: scene files and writers live in src/scene and
// src/io.
//
//     rivulet::SimulationDef def;                       // defaults
//     def.domain.max = {0.584, 0.4, 0};
//     def.fluid_blocks.push_back({{0, 0, 0}, {0.146, 0.292, 0}});
//     rivulet::ThreadPoolJobSystem pool(2);
//     rivulet::Simulation sim(def, &pool);              // throws rivulet::SetupError on a bad def
//     while (sim.time() < 0.5) {
//         rivulet::StepResult r = sim.step();
//         if (!r.ok) { std::fprintf(stderr, "%s\n", r.message.c_str()); break; }
//     }
//     rivulet::Stats s = sim.stats();                   // energies, density error, max speed
//     const float* x = sim.positions();                 // fluid_count() * dimension() floats
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "parallel/job_system.h"
#include "simulation_def.h"

namespace rivulet {

/// Thrown by the Simulation constructor and update() when a definition is invalid.
class SetupError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Outcome of one step.
struct StepResult {
    bool ok = true;          ///< false: the run blew up; the state is the last good one.
    std::string message;     ///< Why it blew up, with the simulated time.
    double dt = 0.0;         ///< Step taken (s); 0 when not ok.
};

/// What the pressure solver reported for the last step.
struct SolverReport {
    int iterations = 0;             ///< Pressure iterations (0 for WCSPH).
    int divergence_iterations = 0;  ///< Iterations of the divergence-free / steady-pressure solve (DFSPH, PCISPH; 0 for the others).
    double density_error = 0.0;     ///< Average compression the solver reached (fraction).
};

/// Whole-fluid diagnostics, computed on demand (double-precision sums).
struct Stats {
    double time = 0.0;               ///< Simulated time (s).
    uint64_t step = 0;               ///< Steps taken.
    double dt = 0.0;                 ///< Last step (s).
    size_t particles = 0;            ///< Fluid particles.
    double density_error_avg = 0.0;  ///< Mean of max(0, rho/rho0 - 1) over fluid particles.
    double density_error_max = 0.0;  ///< Largest max(0, rho/rho0 - 1).
    double kinetic_energy = 0.0;     ///< Sum of m |v|^2 / 2 (J, or J/m in 2D).
    double potential_energy = 0.0;   ///< Sum of -m g.x, zero at the origin (J, or J/m in 2D).
    double max_speed = 0.0;          ///< Largest |v| (m/s).
    double momentum[3] = {0, 0, 0};  ///< Sum of m v (kg m/s, per metre in 2D).
};

/// A named block of what a simulation carries from one step to the next (Simulation::save_state): raw bytes
/// in the machine's byte order.
struct StateBlock {
    std::string name;                 ///< "time", "fluid.x", "dfsph.kappa", ...
    std::vector<unsigned char> bytes; ///< Its value or array.
};

/// Per-particle fields that can be computed for display or output.
enum class Field {
    density,          ///< rho (kg/m^3).
    pressure,         ///< p (Pa).
    speed,            ///< |v| (m/s).
    divergence,       ///< SPH velocity divergence (1/s).
    neighbor_count,   ///< Fluid + boundary neighbours within the support radius (count).
    dynamic_pressure, ///< p - rho0 |g| depth below the local free surface (Pa): pressure waves without the hydrostatic part.
};

/// Number of Field values.
constexpr int kFieldCount = 6;
/// The name of each Field, in Field order (the web page's and the Python module's field names).
constexpr const char* kFieldNames[kFieldCount] = {"density",    "pressure",       "speed",
                                                  "divergence", "neighbor_count", "dynamic_pressure"};

/// Arguments of the user-force hook, called once per step after all other forces.
struct UserForceArgs {
    int dimension = 2;            ///< 2 or 3.
    size_t count = 0;             ///< Fluid particles.
    const float* positions = nullptr;   ///< count * dimension (m).
    const float* velocities = nullptr;  ///< count * dimension (m/s).
    float* accelerations = nullptr;     ///< count * dimension (m/s^2); add to these.
    double time = 0.0;            ///< Simulated time (s).
};

/// The user-force hook: adds accelerations (the browser's mouse push and pull uses it).
using UserForce = std::function<void(const UserForceArgs&)>;

/// The boundary model's per-particle arrays, boundary_count() floats each in boundary_positions() order, for
/// a stepper outside the core (the browser's WebGPU backend). Null where the solver does not use them.
struct BoundaryModel {
    const float* volume = nullptr;              ///< Akinci et al. (2012) volume V_b (m^D).
    const float* rest_fluid_part = nullptr;     ///< m sum W_bv over the virtual rest fluid (kg/m^D); walls' own density only.
    const float* gain = nullptr;                ///< s_b of rho_b = rho0 + s_b (sum m W_bj - rest part) + offset.
    const float* hydrostatic_offset = nullptr;  ///< Density offset of the wall at rest (kg/m^D).
    double position_slack = 0.0;                ///< A step fails once a fluid particle is this far outside the domain (m).
};

/// A radial push (strength > 0) or pull (strength < 0) around a point, for interactive tools.
struct PointerForce {
    double center[3] = {0, 0, 0};   ///< Centre (m).
    double velocity[3] = {0, 0, 0}; ///< Pointer velocity (m/s); particles are dragged towards it.
    double radius = 0.05;           ///< Radius of influence (m).
    double strength = 50.0;         ///< Acceleration at the centre (m/s^2); negative pulls inwards.
    double drag = 10.0;             ///< Rate (1/s) at which particles take on the pointer velocity.
};

/// Returns a UserForce that applies `force` (copied) with a smooth fall-off to zero at its radius.
UserForce make_pointer_force(const PointerForce& force);

class SimulationImpl;
class Communicator;

/// A running SPH simulation in 2D or 3D.
class Simulation {
public:
    /// Builds the particles from `def`. `jobs` runs parallel loops (serial when null); it must outlive
    /// the simulation. Throws SetupError naming the problem when `def` is invalid. With `comm` of several
    /// ranks (parallel/communicator.h) this object is one rank's part of a distributed run: every call
    /// below is then collective (all ranks make it, in the same order), the per-particle arrays hold this
    /// rank's particles and stats() is over all of them; `comm` must outlive the simulation.
    explicit Simulation(const SimulationDef& def, JobSystem* jobs = nullptr, Communicator* comm = nullptr);
    ~Simulation();
    Simulation(Simulation&&) noexcept;
    Simulation& operator=(Simulation&&) noexcept;

    /// Advances by one adaptive time step.
    StepResult step();
    /// Steps until time() reaches t (or a blow-up), the last step landing on t.
    StepResult advance_to(double t);
    /// Advances by one adaptive time step that ends at t at the latest: within two steps of t the steps
    /// even out and the second lands on it (landing_dt). Does nothing when t is less than solver.dt_min
    /// ahead; arrived() then holds.
    StepResult step_toward(double t);
    /// True when time() is within solver.dt_min of t or past it: step_toward(t) has arrived.
    bool arrived(double t) const;

    /// Applies runtime-changeable parameters of `def` (fluid, solver, gravity) without resampling
    /// particles; geometry fields are ignored. Throws SetupError if invalid.
    void update(const SimulationDef& def);
    /// The definition in force.
    const SimulationDef& def() const;
    /// Installs (or with an empty function removes) the user-force hook.
    void set_user_force(UserForce force);

    int dimension() const;                 ///< 2 or 3.
    double time() const;                   ///< Simulated time (s).
    uint64_t step_count() const;           ///< Steps taken.
    double last_dt() const;                ///< Last step (s).
    double particle_mass() const;          ///< Mass of one fluid particle (kg, or kg/m in 2D).
    double support_radius() const;         ///< Kernel support radius H (m).
    size_t fluid_count() const;            ///< Fluid particles (this rank's in a distributed run).
    size_t total_fluid_count() const;      ///< Fluid particles of all ranks.
    double migration_seconds() const;      ///< Wall time this rank spent migrating particles (s; 0 in one process).
    size_t boundary_count() const;         ///< Boundary (wall and obstacle) particles.
    size_t memory_bytes() const;           ///< Bytes held for particles, neighbour search and solver state.

    /// Fluid positions, fluid_count() * dimension() floats (m). Order changes when particles are re-sorted;
    /// ids() gives each particle's stable id.
    const float* positions() const;
    const float* velocities() const;       ///< Fluid velocities (m/s), same layout.
    const float* densities() const;        ///< Fluid densities (kg/m^3) from the last step.
    const float* pressures() const;        ///< Fluid pressures (Pa) from the last step.
    /// Writes the fluid pressures (Pa, fluid_count() floats) that a projection solver's next step warm-starts
    /// from into out: before the first step the hydrostatic start of the blocks that stand on the floor
    /// between walls (0 elsewhere), later pressures(). For a stepper outside the core (the WebGPU backend).
    void start_pressures(float* out) const;
    const uint32_t* ids() const;           ///< Stable particle ids, 0..fluid_count()-1.
    const float* boundary_positions() const;  ///< boundary_count() * dimension() floats (m).
    BoundaryModel boundary_model() const;     ///< The walls' volumes and density model (see BoundaryModel).

    /// Computes a per-particle field into out (fluid_count() floats).
    void compute_field(Field field, float* out) const;
    /// Whole-fluid diagnostics for the current state.
    Stats stats() const;
    /// What the pressure solver reported for the last step.
    SolverReport solver_report() const;
    /// Everything the simulation carries from one step to the next, as named blocks: time, step count, last
    /// dt, every per-particle array in the present particle order (positions, velocities, densities,
    /// pressures, ids and the solver's warm starts) and the solver's report and scalars (warm-start scales,
    /// step-length limits). A simulation built from the same definition and given them by load_state()
    /// continues bit for bit as this one would. Over several ranks: collective; rank 0 gets the whole run's
    /// state, the per-particle arrays in particle id order (the blocks of one process at that count), and
    /// the other ranks an empty list.
    std::vector<StateBlock> save_state() const;
    /// Restores the blocks of save_state() into a simulation built from the same definition. Throws
    /// SetupError naming the first block that is missing, not expected or of another size; nothing is
    /// changed then. Over several ranks: collective, every rank given the whole run's blocks (saved by any
    /// number of ranks); the particles are partitioned anew, so the run continues to round-off.
    void load_state(const std::vector<StateBlock>& blocks);

    /// The present value of each probe of def().probes, in order: Pa for a pressure probe, m (the free
    /// surface's y) for a height probe (src/rivulet/probes.h; O(N) per probe). Over several ranks: of every
    /// rank's particles, the same values on every rank.
    std::vector<double> probe_values() const;

private:
    std::unique_ptr<JobSystem> owned_jobs_;  // serial job system when none was injected
    std::unique_ptr<SimulationImpl> impl_;
};

/// Names of the registered pressure solvers ("wcsph", ...).
std::vector<std::string> solver_names();
/// One-line description of a registered solver, or "" if unknown.
std::string solver_description(const std::string& name);

/// Library version string ("0.1.0").
const char* version();

}  // namespace rivulet

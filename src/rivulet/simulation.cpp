#include "simulation.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "parallel/communicator.h"
#include "parallel/halo.h"
#include "params.h"
#include "probes.h"
#include "solvers/hydrostatic_start.h"
#include "solvers/pressure_solver.h"
#include "world.h"
#include "world_internal.h"

namespace rivulet {

/// Dimension-independent face of a World<D> and its solver.
class SimulationImpl {
public:
    virtual ~SimulationImpl() = default;
    virtual StepResult step(double dt_cap) = 0;
    virtual void update(const SimulationDef& def) = 0;
    virtual const SimulationDef& def() const = 0;
    virtual void set_user_force(UserForce f) = 0;
    virtual double time() const = 0;
    virtual uint64_t steps() const = 0;
    virtual double dt() const = 0;
    virtual double mass() const = 0;
    virtual double support_radius() const = 0;
    virtual size_t fluid_count() const = 0;
    virtual size_t total_fluid_count() const = 0;
    virtual Communicator* comm() const = 0;
    virtual double migration_seconds() const = 0;
    virtual size_t boundary_count() const = 0;
    virtual size_t memory_bytes() const = 0;
    virtual const float* positions() const = 0;
    virtual const float* velocities() const = 0;
    virtual const float* densities() const = 0;
    virtual const float* pressures() const = 0;
    virtual void start_pressures(float* out) = 0;
    virtual const uint32_t* ids() const = 0;
    virtual const float* boundary_positions() const = 0;
    virtual BoundaryModel boundary_model() const = 0;
    virtual void compute_field(Field f, float* out) const = 0;
    virtual Stats stats() const = 0;
    virtual SolverReport report() const = 0;
    virtual std::vector<double> probe_values() const = 0;
    /// Lists the world's and the solver's carried state.
    virtual void carried_state(CarriedState& s) = 0;
    /// After the carried state was overwritten.
    virtual void carried_state_loaded() = 0;
    /// Before a whole run's state is loaded on one rank of several (World::hold_all_particles).
    virtual void hold_all_particles(size_t count) = 0;
    /// After it was: the particles are partitioned anew over the ranks, with their ghosts.
    virtual void all_particles_loaded() = 0;

    StepResult failure;  ///< Set once a step has failed; later steps return it.
};

namespace {

void check_def(const SimulationDef& def) {
    std::vector<std::string> problems = validate_def(def);
    if (!find_solver(def.solver.name)) {
        std::string valid;
        for (const std::string& n : solver_names()) valid += (valid.empty() ? "" : ", ") + n;
        problems.push_back("unknown solver.name \"" + def.solver.name + "\"; valid: " + valid);
    }
    if (!problems.empty()) {
        std::string msg;
        for (const std::string& p : problems) msg += (msg.empty() ? "" : "\n") + p;
        throw SetupError(msg);
    }
}

// What a run over several ranks cannot do yet, as a SetupError naming the key.
void check_distributed(const SimulationDef& def, const Communicator* comm) {
    if (!comm || comm->size() <= 1) return;
    const std::string ranks =
        " (this run has " + std::to_string(comm->size()) +
        " ranks; dfsph, iisph, pbf, pcisph and wcsph are)";
    if (def.solver.name != "wcsph" && def.solver.name != "dfsph" && def.solver.name != "iisph" && def.solver.name != "pcisph" &&
        def.solver.name != "pbf")
        throw SetupError("solver.name \"" + def.solver.name + "\" is not yet distributed: under mpirun -np N > 1 use "
                         "--set solver.name=dfsph, iisph, pbf, pcisph or wcsph" + ranks);
}

template <int D>
std::unique_ptr<PressureSolver<D>> make_solver(const SolverEntry& e, World<D>& w);
template <>
std::unique_ptr<PressureSolver<2>> make_solver<2>(const SolverEntry& e, World<2>& w) { return e.make2(w); }
template <>
std::unique_ptr<PressureSolver<3>> make_solver<3>(const SolverEntry& e, World<3>& w) { return e.make3(w); }

template <int D>
class SimulationImplD final : public SimulationImpl {
public:
    SimulationImplD(const SimulationDef& def, JobSystem& jobs, Communicator* comm) : world_(def, jobs, comm) {
        solver_ = make_solver<D>(*find_solver(def.solver.name), world_);
    }
    StepResult step(double dt_cap) override { return solver_->step(world_, dt_cap); }
    void update(const SimulationDef& def) override {
        const std::string old_solver = world_.def.solver.name;
        world_.configure(def);
        if (def.solver.name != old_solver) {
            solver_.reset();
            world_.clear_attributes();
            world_.use_wall_density(false);  // the new solver turns it on if its walls need it
            solver_ = make_solver<D>(*find_solver(def.solver.name), world_);
        }
    }
    const SimulationDef& def() const override { return world_.def; }
    void set_user_force(UserForce f) override { world_.user_force = std::move(f); }
    double time() const override { return world_.time; }
    uint64_t steps() const override { return world_.steps; }
    double dt() const override { return world_.dt; }
    double mass() const override { return world_.c.mass; }
    double support_radius() const override { return world_.c.H; }
    size_t fluid_count() const override { return world_.owned_count(); }
    size_t total_fluid_count() const override {
        return world_.comm ? static_cast<size_t>(global_sum(*world_.comm, static_cast<double>(world_.owned_count())))
                           : world_.owned_count();
    }
    Communicator* comm() const override { return world_.comm; }
    double migration_seconds() const override { return world_.halo() ? world_.halo()->counters().migration_seconds : 0.0; }
    size_t boundary_count() const override { return world_.boundary.size(); }
    size_t memory_bytes() const override { return world_.memory_bytes() + solver_->memory_bytes(); }
    const float* positions() const override { return reinterpret_cast<const float*>(world_.fluid.x.data()); }
    const float* velocities() const override { return reinterpret_cast<const float*>(world_.fluid.v.data()); }
    const float* densities() const override { return world_.fluid.rho.data(); }
    const float* pressures() const override { return world_.fluid.p.data(); }
    void start_pressures(float* out) override {
        if (world_.steps == 0) {
            hydrostatic_start_pressures(world_, out);
        } else {
            std::copy(world_.fluid.p.begin(), world_.fluid.p.begin() + static_cast<std::ptrdiff_t>(world_.owned_count()), out);
        }
    }
    const uint32_t* ids() const override { return world_.fluid.id.data(); }
    const float* boundary_positions() const override { return reinterpret_cast<const float*>(world_.boundary.x.data()); }
    BoundaryModel boundary_model() const override {
        const auto& b = world_.boundary;
        auto ptr = [&](const std::vector<float>& a) { return a.size() == b.size() ? a.data() : nullptr; };
        BoundaryModel m;
        m.volume = ptr(b.volume);
        m.rest_fluid_part = ptr(b.rest_fluid_part);
        m.gain = ptr(b.gain);
        m.hydrostatic_offset = ptr(b.hydrostatic_offset);
        m.position_slack = boundary_layers(world_.def.fluid.kernel.support_ratio) * static_cast<double>(world_.c.spacing);
        return m;
    }
    void compute_field(Field f, float* out) const override { world_.compute_field(f, out); }
    Stats stats() const override { return world_.stats(); }
    SolverReport report() const override { return solver_->report(); }
    std::vector<double> probe_values() const override { return sample_probes(world_); }
    void carried_state(CarriedState& s) override {
        world_.carried_state(s);
        solver_->carried_state(s);
    }
    void carried_state_loaded() override { world_.carried_state_loaded(); }
    void hold_all_particles(size_t count) override { world_.hold_all_particles(count); }
    void all_particles_loaded() override {
        world_.carried_state_loaded();
        world_.sort_particles();
    }

private:
    World<D> world_;
    std::unique_ptr<PressureSolver<D>> solver_;
};

}  // namespace

Simulation::Simulation(const SimulationDef& def, JobSystem* jobs, Communicator* comm) {
    check_def(def);
    check_distributed(def, comm);
    if (!jobs) {
        owned_jobs_ = std::make_unique<SerialJobSystem>();
        jobs = owned_jobs_.get();
    }
    if (def.dimension == 2) impl_ = std::make_unique<SimulationImplD<2>>(def, *jobs, comm);
    else impl_ = std::make_unique<SimulationImplD<3>>(def, *jobs, comm);
}

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

StepResult Simulation::step() {
    if (!impl_->failure.ok) return impl_->failure;
    StepResult r = impl_->step(std::numeric_limits<double>::infinity());  // a free step (dt_max holds anyway)
    if (!r.ok) impl_->failure = r;
    return r;
}

StepResult Simulation::advance_to(double t) {
    StepResult r;
    while (!arrived(t)) {
        r = step_toward(t);
        if (!r.ok) return r;
    }
    return r;
}

StepResult Simulation::step_toward(double t) {
    if (!impl_->failure.ok) return impl_->failure;
    // Land on t: cap the step at what remains; a remainder below dt_min is treated as arrived.
    if (arrived(t)) return StepResult{};
    StepResult r = impl_->step(t - impl_->time());
    if (!r.ok) impl_->failure = r;
    return r;
}

bool Simulation::arrived(double t) const { return t - impl_->time() < impl_->def().solver.dt_min; }

void Simulation::update(const SimulationDef& def) {
    SimulationDef merged = def;
    // Geometry cannot change without rebuilding; validate the definition as it will be used.
    const SimulationDef& cur = impl_->def();
    merged.dimension = cur.dimension;
    merged.particle_spacing = cur.particle_spacing;
    merged.domain = cur.domain;
    merged.fluid_blocks = cur.fluid_blocks;
    merged.obstacles = cur.obstacles;
    merged.fluid.kernel.support_ratio = cur.fluid.kernel.support_ratio;
    check_def(merged);
    check_distributed(merged, impl_->comm());
    impl_->update(merged);
}

const SimulationDef& Simulation::def() const { return impl_->def(); }
void Simulation::set_user_force(UserForce force) { impl_->set_user_force(std::move(force)); }
int Simulation::dimension() const { return impl_->def().dimension; }
double Simulation::time() const { return impl_->time(); }
uint64_t Simulation::step_count() const { return impl_->steps(); }
double Simulation::last_dt() const { return impl_->dt(); }
double Simulation::particle_mass() const { return impl_->mass(); }
double Simulation::support_radius() const { return impl_->support_radius(); }
size_t Simulation::fluid_count() const { return impl_->fluid_count(); }
size_t Simulation::total_fluid_count() const { return impl_->total_fluid_count(); }
double Simulation::migration_seconds() const { return impl_->migration_seconds(); }
size_t Simulation::boundary_count() const { return impl_->boundary_count(); }
size_t Simulation::memory_bytes() const { return impl_->memory_bytes(); }
const float* Simulation::positions() const { return impl_->positions(); }
const float* Simulation::velocities() const { return impl_->velocities(); }
const float* Simulation::densities() const { return impl_->densities(); }
const float* Simulation::pressures() const { return impl_->pressures(); }
void Simulation::start_pressures(float* out) const { impl_->start_pressures(out); }
const uint32_t* Simulation::ids() const { return impl_->ids(); }
const float* Simulation::boundary_positions() const { return impl_->boundary_positions(); }
BoundaryModel Simulation::boundary_model() const { return impl_->boundary_model(); }
void Simulation::compute_field(Field field, float* out) const { impl_->compute_field(field, out); }
Stats Simulation::stats() const { return impl_->stats(); }
SolverReport Simulation::solver_report() const { return impl_->report(); }
std::vector<double> Simulation::probe_values() const { return impl_->probe_values(); }

namespace {

/// Throws SetupError naming the first of `fields` that `blocks` lack or hold at another size (per-particle
/// arrays at `count` particles when count > 0), or the first block that no field is.
void check_blocks(const std::vector<CarriedField>& fields, const std::vector<StateBlock>& blocks, size_t count,
                  const std::string& solver) {
    for (const CarriedField& f : fields) {
        const StateBlock* source = nullptr;
        for (const StateBlock& b : blocks)
            if (b.name == f.name) source = &b;
        if (!source) throw SetupError("the saved state has no \"" + f.name + "\" (solver " + solver + ")");
        const size_t expected = f.element > 0 && count > 0 ? f.element * count : f.bytes;
        if (source->bytes.size() != expected)
            throw SetupError("the saved state's \"" + f.name + "\" has " + std::to_string(source->bytes.size()) +
                             " bytes, expected " + std::to_string(expected));
    }
    for (const StateBlock& b : blocks) {
        bool known = false;
        for (const CarriedField& f : fields) known = known || f.name == b.name;
        if (!known) throw SetupError("the saved state has \"" + b.name + "\", which solver " + solver + " does not carry");
    }
}

/// The block named `name` (check_blocks found it).
const StateBlock& block(const std::vector<StateBlock>& blocks, const std::string& name) {
    for (const StateBlock& b : blocks)
        if (b.name == name) return b;
    throw SetupError("the saved state has no \"" + name + "\"");
}

}  // namespace

std::vector<StateBlock> Simulation::save_state() const {
    // Listing the fields takes their addresses without changing them; the bytes are only read here.
    CarriedState carried;
    const_cast<SimulationImpl&>(*impl_).carried_state(carried);
    std::vector<StateBlock> blocks;
    blocks.reserve(carried.fields().size());
    Communicator* comm = impl_->comm();
    if (!comm) {
        for (const CarriedField& f : carried.fields()) {
            const unsigned char* b = static_cast<const unsigned char*>(f.data);
            blocks.push_back({f.name, std::vector<unsigned char>(b, b + f.bytes)});
        }
        return blocks;
    }
    // Over several ranks: each rank's owned entries of every per-particle array go to rank 0, which joins
    // them in rank order and then orders them by particle id, the order whatever the partition; the
    // scalars (the same on every rank: they follow from global reductions) are rank 0's.
    const size_t owned = impl_->fluid_count();
    size_t record = 0;  // bytes per particle over all arrays
    std::vector<char> mine;
    for (const CarriedField& f : carried.fields()) {
        if (f.element == 0) continue;
        record += f.element;
        const char* b = static_cast<const char*>(f.data);
        mine.insert(mine.end(), b, b + owned * f.element);
    }
    const std::vector<std::vector<char>> parts = comm->gather(mine);
    if (comm->rank() != 0) return {};
    size_t total = 0;
    for (const std::vector<char>& part : parts) total += part.size() / record;
    for (const CarriedField& f : carried.fields()) {
        if (f.element == 0) {
            const unsigned char* b = static_cast<const unsigned char*>(f.data);
            blocks.push_back({f.name, std::vector<unsigned char>(b, b + f.bytes)});
            continue;
        }
        blocks.push_back({f.name, {}});
        blocks.back().bytes.reserve(total * f.element);
    }
    for (const std::vector<char>& part : parts) {
        const size_t n = part.size() / record;
        size_t at = 0, k = 0;  // offset of the array in this part, its block
        for (const CarriedField& f : carried.fields()) {
            if (f.element > 0) {
                const unsigned char* b = reinterpret_cast<const unsigned char*>(part.data()) + at;
                blocks[k].bytes.insert(blocks[k].bytes.end(), b, b + n * f.element);
                at += n * f.element;
            }
            ++k;
        }
    }
    const StateBlock& ids = block(blocks, "fluid.id");
    std::vector<uint32_t> id(total);
    std::memcpy(id.data(), ids.bytes.data(), total * sizeof(uint32_t));
    std::vector<size_t> order(total);
    for (size_t i = 0; i < total; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return id[a] < id[b]; });
    size_t k = 0;
    for (const CarriedField& f : carried.fields()) {
        StateBlock& out = blocks[k++];
        if (f.element == 0) continue;
        std::vector<unsigned char> sorted(out.bytes.size());
        for (size_t i = 0; i < total; ++i)
            std::memcpy(&sorted[i * f.element], &out.bytes[order[i] * f.element], f.element);
        out.bytes = std::move(sorted);
    }
    return blocks;
}

void Simulation::load_state(const std::vector<StateBlock>& blocks) {
    CarriedState carried;
    impl_->carried_state(carried);
    Communicator* comm = impl_->comm();
    // Check every block before changing anything.
    if (!comm) {
        check_blocks(carried.fields(), blocks, 0, def().solver.name);
        for (const CarriedField& f : carried.fields()) std::memcpy(f.data, block(blocks, f.name).bytes.data(), f.bytes);
        impl_->carried_state_loaded();
        return;
    }
    // Over several ranks every rank is given the whole run's state (any number of ranks may have saved it):
    // it holds all particles, as after building the scene, and the next sort partitions them.
    const size_t total = impl_->total_fluid_count();
    check_blocks(carried.fields(), blocks, total, def().solver.name);
    impl_->hold_all_particles(total);
    CarriedState resized;
    impl_->carried_state(resized);
    for (const CarriedField& f : resized.fields()) std::memcpy(f.data, block(blocks, f.name).bytes.data(), f.bytes);
    impl_->all_particles_loaded();
}

UserForce make_pointer_force(const PointerForce& force) {
    return [force](const UserForceArgs& args) {
        const int D = args.dimension;
        const double R = force.radius;
        for (size_t i = 0; i < args.count; ++i) {
            const float* x = args.positions + i * D;
            double d[3] = {0, 0, 0}, r2 = 0.0;
            for (int a = 0; a < D; ++a) {
                d[a] = x[a] - force.center[a];
                r2 += d[a] * d[a];
            }
            if (r2 >= R * R) continue;
            const double r = std::sqrt(r2);
            const double fall = (1.0 - r / R) * (1.0 - r / R);  // smooth to zero at the radius
            const float* v = args.velocities + i * D;
            float* acc = args.accelerations + i * D;
            for (int a = 0; a < D; ++a) {
                const double dir = r > 1e-12 ? d[a] / r : 0.0;
                acc[a] += static_cast<float>(fall * (force.strength * dir + force.drag * (force.velocity[a] - v[a])));
            }
        }
    };
}

const char* version() { return RIVULET_VERSION; }

}  // namespace rivulet

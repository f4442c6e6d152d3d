// World<D>: the particle state of one simulation (structure of arrays, float32, in cell order) and the
// building blocks every pressure solver shares; internal to the library, whose public API is simulation.h.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "carried_state.h"
#include "eos/equation_of_state.h"
#include "kernels/kernel.h"
#include "kernels/kernel_table.h"
#include "math/simd.h"
#include "math/vec.h"
#include "neighbors/list_buffer.h"
#include "neighbors/range_scan.h"
#include "neighbors/uniform_grid.h"
#include "parallel/job_system.h"
#include "simulation.h"
#include "simulation_def.h"

namespace rivulet {

/// Which viscosity model is active.
enum class ViscosityModel { none, artificial, laminar };

/// Fluid particle attributes, structure of arrays in cell order.
template <int D>
struct FluidParticles {
    std::vector<Vec<D>> x;      ///< Position (m).
    std::vector<Vec<D>> v;      ///< Velocity (m/s).
    std::vector<Vec<D>> a;      ///< Acceleration of the current step (m/s^2).
    std::vector<float> rho;     ///< Density (kg/m^3).
    std::vector<float> p;       ///< Pressure (Pa).
    std::vector<uint32_t> id;   ///< Stable id.
    size_t size() const { return x.size(); }
};

/// Largest gain s_b of a boundary particle's density response (see BoundaryParticles::gain).
constexpr float kMaxBoundaryGain = 4.0f;

/// Static boundary particles (walls and obstacles), sorted into their own grid once. The last four arrays
/// are for the walls' own density and pressure, for a solver whose walls push with a pressure of their own
/// (WCSPH): empty unless World::use_wall_density() is on.
template <int D>
struct BoundaryParticles {
    std::vector<Vec<D>> x;       ///< Position (m).
    std::vector<float> volume;   ///< Akinci et al. (2012) volume V_b = 1 / sum_k W_bk (m^D).
    UniformGrid<D> grid;         ///< Cell ranges into x and volume.
    SoaPositions<D> soa;         ///< x as one array per axis, for the vectorised neighbour test.
    /// m sum_v W_bv over the virtual rest-lattice fluid: the fluid part of rho_b when the fluid is at rest.
    std::vector<float> rest_fluid_part;
    /// Gain s_b = min(rho0 / rest_fluid_part, kMaxBoundaryGain): rho_b responds to the fluid's compression as
    /// if the boundary particle were surrounded by fluid.
    std::vector<float> gain;
    /// Constant density offset (kg/m^3) equal to the hydrostatic pressure rise from the adjacent rest fluid
    /// to the boundary particle, rho0 g . (x_b - x_fluid) / c0^2 (never negative): with it the wall at rest
    /// holds the fluid at its hydrostatic pressure, as the pressure extrapolation of Adami et al. (2012)
    /// does, while the wall force stays the gradient of an energy.
    std::vector<float> hydrostatic_offset;
    /// s_b p_b / rho_b^2 (m^5/(kg s^2) in 3D): the boundary particle's own term of the pressure force, from
    /// its density rho_b = rho0 + s_b (sum_j m W_bj - rest_fluid_part) + hydrostatic_offset (kg/m^3) and its
    /// pressure p_b = max(EoS(rho_b), 0) where rho_b > rho0, else 0 (World::compute_boundary_density(),
    /// which keeps neither rho_b nor p_b).
    std::vector<float> pressure_term;
    size_t size() const { return x.size(); }
};

/// Physical constants derived from a SimulationDef.
template <int D>
struct Constants {
    Kernel<D> kernel;            ///< Smoothing kernel.
    KernelTable<D> kernel_table; ///< The kernel tabulated in r^2, for the neighbour passes.
    EquationOfState eos;         ///< Equation of state.
    ViscosityModel viscosity = ViscosityModel::artificial;
    float rest_density = 1000.0f;
    float mass = 0.0f;           ///< Fluid particle mass (kg, kg/m in 2D).
    float spacing = 0.01f;       ///< Particle spacing (m).
    float h = 0.01f;             ///< Smoothing length = support radius / 2 (m).
    float H = 0.02f;             ///< Support radius (m).
    float alpha = 0.0f;          ///< Artificial viscosity coefficient.
    float boundary_alpha = 0.0f; ///< Artificial viscosity against boundary particles.
    float nu = 0.0f;             ///< Laminar kinematic viscosity (m^2/s).
    float xsph = 0.0f;           ///< XSPH epsilon.
    float surface_tension = 0.0f;///< Akinci 2013 coefficient.
    Vec<D> gravity{};            ///< m/s^2.
    Vec<D> lower{}, upper{};     ///< Domain box (m).
};

class PressureSolverBase;
class Communicator;
template <int D>
class Halo;

/// Chunk size of all particle loops; fixed so that reductions do not depend on the thread count.
constexpr size_t kGrain = 512;

/// The state and shared building blocks of one simulation in D dimensions. Every attribute is one
/// std::vector in cell order, re-sorted every step by sort_particles(); a solver that keeps per-particle
/// state across steps registers it with add_attribute() so that it is re-sorted with the rest. Each
/// building block is one parallel pass unless noted.
template <int D>
class World {
public:
    // --- construction, configuration, attributes (world.cpp) ---
    /// Builds the fluid and boundary particles of def, sorts them into cells and computes their density and
    /// pressure. With a communicator of several ranks the world holds this rank's subdomain and its halo
    /// (parallel/halo.h); null or one rank: the whole fluid.
    World(const SimulationDef& def, JobSystem& jobs, Communicator* comm = nullptr);
    ~World();
    World(const World&) = delete;
    World& operator=(const World&) = delete;
    /// Re-derives constants from def (kernel, EoS, viscosity, mass, boundary volumes).
    void configure(const SimulationDef& def);
    /// Registers a per-particle float attribute that is kept in cell order and carried from step to step
    /// (saved by name in checkpoints: "dfsph.kappa"); returns its index.
    size_t add_attribute(const std::string& name, float initial = 0.0f);
    /// A registered attribute.
    std::vector<float>& attribute(size_t index) { return extra_[index]; }
    /// Drops every registered attribute (before a new solver registers its own).
    void clear_attributes() {
        extra_.clear();
        extra_names_.clear();
    }
    /// Lists what the world carries from one step to the next: time, step count, last dt and every fluid
    /// array in the present particle order, registered attributes included (the boundary is rebuilt from
    /// def). The per-step scratch (neighbour lists, XSPH and surface-tension terms) is not listed.
    void carried_state(CarriedState& s);
    /// Called after the carried state was overwritten (Simulation::load_state): the neighbour lists no
    /// longer match the positions.
    void carried_state_loaded() { list_valid_ = false; }

    // --- distributed runs: owned particles and ghosts (parallel/halo.h) ---
    /// Fluid particles this rank owns: the first owned_count() entries of every fluid array. The ghosts
    /// (copies of other ranks' particles within one support radius of this rank's subdomain) follow them;
    /// in one process there are none. Integration, checks and statistics cover the owned particles.
    size_t owned_count() const { return fluid.size() - ghost_count_; }
    /// Before a whole run's state is loaded on one rank of several: every per-particle array gets `count`
    /// entries, none of them ghosts, and the next sort_particles() partitions them anew.
    void hold_all_particles(size_t count);
    /// Marks the last n fluid particles as ghosts (the halo, after appending them).
    void set_ghost_count(size_t n) { ghost_count_ = n; }
    /// Calls f(array) for every per-particle std::vector carried from step to step (fluid x, v, a, rho,
    /// p, id and the registered attributes), in a fixed order: what a migrating particle takes along.
    template <class F>
    void for_each_particle_array(F&& f) {
        f(fluid.x);
        f(fluid.v);
        f(fluid.a);
        f(fluid.rho);
        f(fluid.p);
        f(fluid.id);
        for (auto& attr : extra_) f(attr);
    }
    /// The old index of each particle in the order made by the last sort_particles().
    const std::vector<uint32_t>& sort_order() const { return order_; }
    /// The halo of a distributed run (null in one process).
    Halo<D>* halo() const { return halo_.get(); }

    // --- cell order (world_sort.cpp) ---
    /// Counting-sorts fluid particles into grid cells (keys in parallel, counting serial) and reorders every
    /// attribute (in parallel).
    void sort_particles();

    // --- density and pressure (world_density.cpp) ---
    /// rho_i = sum_j m_j W_ij + sum_b rho0 V_b W_ib (self included), for fluid particles. Lists every
    /// particle's fluid and boundary neighbours for the later passes of the step; with
    /// `cache_gradient_factors`, also the kernel gradients, so that those passes get
    /// grad_i W_ij = (x_i - x_j) F (F = W'(r) / r) without a square root or a spline evaluation: kept per
    /// fluid pair as three floats (one array per axis, 12 B per pair) and per boundary pair as F (4 B), with
    /// solver.cache_gradients (the default), else recomputed exactly at each visit. The iterative solvers,
    /// which sweep the lists 10 to 50 times per step, ask for it.
    void compute_density(bool cache_gradient_factors = false);
    /// The boundary particles' terms of the pressure force, BoundaryParticles::pressure_term (for WCSPH's
    /// walls), from their densities rho_b and the equation of state; fastest right after
    /// compute_density(). Turns use_wall_density() on if it is off.
    void compute_boundary_density();
    /// p_i from the equation of state, for fluid particles.
    void apply_eos();

    // --- boundary particles: volumes and rest densities (world_boundary.cpp) ---
    /// Allocates and fills (on) or frees (off) the boundary particles' density arrays (rest_fluid_part,
    /// gain, hydrostatic_offset, pressure_term: 16 B per boundary particle) that compute_boundary_density()
    /// uses. A solver whose walls push with their own pressure turns it on when it is made (it rebuilds the
    /// virtual rest-lattice band once); configure() then refreshes the arrays with the boundary volumes.
    /// Off at construction.
    void use_wall_density(bool on);

    // --- accelerations (world_forces.cpp) ---
    /// a_i = gravity + viscosity (+ boundary viscosity); fills xsph_dv when XSPH is on; then the user force.
    /// With `viscosity_from_gradients` (lists built by compute_density(true)) the artificial viscosity of
    /// fluid pairs is made from the pairs' gradients as the sweeps get them instead of from F = W'(r)/r
    /// remade per pair: the same terms, other rounding (a solver opts in once its validation cases pass).
    void compute_non_pressure_accelerations(bool viscosity_from_gradients = false);
    /// a_i += symmetric pressure force (Monaghan) from fluid and boundary particles. Boundary particles carry
    /// their own density and pressure (compute_boundary_density), so walls take part in an
    /// energy-conserving pair force (a dynamic boundary after Crespo et al. 2007, with Akinci et al. 2012
    /// volumes as masses rho0 V_b, and a density that responds to the fluid's compression like fluid).
    void add_pressure_accelerations();

    // --- time step: limits and integration (world_time_step.cpp) ---
    /// Largest |v| (m/s) and |a| (m/s^2) over fluid particles.
    void max_speed_and_acceleration(float& vmax, float& amax) const;
    /// Time-step limit from the viscous and force conditions (s); the solver adds its CFL condition.
    double common_dt_limit(float amax) const;
    /// Symplectic Euler: v += dt a; x += dt (v + xsph correction). Returns false when a new position fails
    /// check_positions() (which then names the particle).
    bool kick_drift(float dt);
    /// Reverses kick_drift(dt) (to round-off), used when a step turns out bad after integration.
    void undo_kick_drift(float dt);

    // --- diagnostics (world_diagnostics.cpp) ---
    /// Checks accelerations are finite; returns "" or a cause.
    std::string check_accelerations() const;
    /// Returns "" if all positions are finite and inside the domain (with one support radius of slack),
    /// else a cause.
    std::string check_positions() const;
    /// Whole-fluid diagnostics.
    Stats stats() const;
    /// Per-particle display field.
    void compute_field(Field field, float* out) const;
    /// Bytes held for particles, neighbour search and solver state.
    size_t memory_bytes() const;

    // --- neighbours: grid queries and the lists compute_density() builds (world_neighbors_inl.h) ---
    /// Calls f(j, xij, r2) for every fluid neighbour j of position xi (i itself included when xi is a
    /// particle), with xij = xi - x_j and r2 = |xij|^2 < H^2.
    template <class F>
    void for_each_fluid_neighbor(const Vec<D>& xi, F&& f) const;
    /// Calls f(b, xib, r2) for every boundary neighbour b of position xi.
    template <class F>
    void for_each_boundary_neighbor(const Vec<D>& xi, F&& f) const;
    /// Calls f(j, xij, r2) for the fluid neighbours j of fluid particle i (i itself included), in the order
    /// for_each_fluid_neighbor visits them, from the neighbour list compute_density() built; falls back to
    /// the grid query when there is no valid list (positions changed since). Same calls, same order, so
    /// the same sums to the bit; a pass then reads ~27 (3D) instead of ~216 grid candidates per particle.
    template <class F>
    void for_each_listed_fluid_neighbor(size_t i, F&& f) const;
    /// Calls f(b, xib, r2) for the boundary neighbours b of fluid particle i, in the order
    /// for_each_boundary_neighbor visits them, from the list compute_density() built (grid query without one).
    template <class F>
    void for_each_listed_boundary_neighbor(size_t i, F&& f) const;
    /// True when the listed pairs come with the exact F = W'(r) / r (compute_density(true), lists still
    /// valid): kept per pair, or recomputed from the offset at each visit with solver.cache_gradients = false
    /// (the same values).
    bool gradient_factors_cached() const { return list_valid_ && exact_factors_; }
    /// True when the listed fluid pairs' gradients are kept per pair (solver.cache_gradients; valid lists).
    bool gradients_kept() const { return list_valid_ && factors_stored_; }
    /// Calls f(j, grad_i W_ij) for the listed fluid neighbours j of fluid particle i, i itself included with a
    /// zero gradient (cached factors only).
    template <class F>
    void for_each_listed_fluid_gradient(size_t i, F&& f) const;
    /// Calls f(j, g) for the listed fluid neighbours of fluid particle i four at a time (cached factors
    /// only), for vectorised sweeps: j points at four neighbour indices and g[d] holds component d of their
    /// four gradients grad_i W_ij = (x_i - x_j) F. i itself is among them (zero gradient), and a last group
    /// of fewer than four is padded with zero-gradient lanes whose index is valid. With the factors kept
    /// (solver.cache_gradients) the gradients are read as made by compute_density() (three loads per
    /// group, no gather of x_j; the lists are padded to whole groups there), else made from the offsets and
    /// factors as for_each_listed_fluid_pair4's.
    template <class F>
    void for_each_listed_fluid_gradient4(size_t i, F&& f) const;
    /// for_each_listed_fluid_gradient4 where the gradients are kept (solver.cache_gradients): for a pass
    /// that chooses its path once, not per particle. Whole groups only: compute_density() pads each
    /// particle's kept list to a multiple of four with entries (i, zero gradient), which add exact zeros
    /// (the same sums as a masked last group of fewer than four, to the bit).
    template <class F>
    void for_each_kept_fluid_gradient4(size_t i, F&& f) const;
    /// for_each_kept_fluid_gradient4 for the particles b, ..., e - 1 of one kGrain chunk in order (as
    /// parallel_for's ranges with grain kGrain come): f(i, each) per particle, where each(g4) calls
    /// g4(j, g) for i's groups as for_each_kept_fluid_gradient4(i, g4) does. The chunk's buffers are looked
    /// up once and each particle's entries begin where the last one's (padded) end: fewer instructions per
    /// particle than a lookup per particle.
    template <class F>
    void for_each_kept_fluid_gradient4_in(size_t b, size_t e, F&& f) const;
    /// Calls f(j, x_i - x_j, F_ij) for the listed fluid neighbours j of fluid particle i, i itself included
    /// (x_ii = 0, F_ii = 0) (cached factors only).
    template <class F>
    void for_each_listed_fluid_pair(size_t i, F&& f) const;
    /// Calls f(b, grad_i W_ib) for the boundary neighbours b of fluid particle i (cached factors only).
    template <class F>
    void for_each_listed_boundary_gradient(size_t i, F&& f) const;
    /// Calls f(j, dx, F) for the listed fluid neighbours of fluid particle i four at a time (cached factors
    /// only), for vectorised sweeps (math/simd.h): j points at four neighbour indices, dx[d] holds their four
    /// x_i - x_j components and F their four F = W'(r)/r, so grad_i W = dx F lane by lane. i itself is
    /// among them (dx = 0, F = 0), and a last group of fewer than four is padded with F = 0 lanes whose
    /// index is valid: sums of gradient terms need no test. (Where the lists are padded to whole groups,
    /// with solver.cache_gradients, the padding entries are i itself: dx = 0, F = 0.)
    template <class F>
    void for_each_listed_fluid_pair4(size_t i, F&& f) const;
    /// The same for the boundary neighbours of fluid particle i (indices into the boundary arrays).
    template <class F>
    void for_each_listed_boundary_pair4(size_t i, F&& f) const;
    /// Number of listed fluid (self included) and boundary neighbours of fluid particle i (valid lists only;
    /// the padding of the kept lists is not counted).
    uint32_t listed_fluid_count(size_t i) const { return list_end_[i] - fluid_list_begin(i); }
    /// See listed_fluid_count.
    uint32_t listed_boundary_count(size_t i) const { return boundary_list_end_[i] - boundary_list_begin(i); }
    /// True while the fluid neighbour lists match the positions (from compute_density() until particles
    /// move through sort_particles(), kick_drift() or undo_kick_drift()). A solver that moves particles
    /// itself calls sort_particles() or compute_density() before the force passes, as every solver does.
    bool neighbor_lists_valid() const { return list_valid_; }

    SimulationDef def;              ///< Definition in force.
    Constants<D> c;                 ///< Derived constants.
    FluidParticles<D> fluid;        ///< Fluid state.
    BoundaryParticles<D> boundary;  ///< Walls and obstacles.
    UniformGrid<D> grid;            ///< Fluid grid (same geometry as boundary.grid).
    JobSystem* jobs;                ///< Parallel loops.
    UserForce user_force;           ///< Optional user-force hook.
    std::vector<Vec<D>> xsph_dv;    ///< XSPH velocity correction (allocated only when XSPH is on).
    std::vector<Vec<D>> surface_normals; ///< Akinci et al. (2013) normals (allocated only when surface tension is on).
    double time = 0.0;              ///< Simulated time (s).
    uint64_t steps = 0;             ///< Steps taken.
    double dt = 0.0;                ///< Last step (s).
    Communicator* comm = nullptr;   ///< The ranks of a distributed run (null in one process).

private:
    /// f(j, x_i - x_j, r^2) for the points xs of grid g within the support radius of xi.
    template <class Grid, class F>
    void for_each_within_support(const Grid& g, const Vec<D>* xs, const Vec<D>& xi, F&& f) const;
    // --- list visitors (world_neighbors_inl.h) ---
    // Calls f(j, x_i - x_j, r2) for every listed pair of fluid particle i (all within H: the lists are only
    // used while the positions they were built from hold).
    template <class F>
    void visit_listed(const uint32_t* index, uint32_t b, uint32_t e, size_t i, const Vec<D>* xs, F& f) const;
    // Calls f(j, x_i - x_j, F_ij) for every listed pair of fluid particle i, the particle itself included
    // (x_ii = 0 and F_ii = 0: a zero gradient; a test to skip it would cost a branch per pair and a
    // mispredict per particle in every sweep).
    template <class F>
    void visit_factors(const uint32_t* index, const float* factor, uint32_t b, uint32_t e, size_t i, const Vec<D>* xs,
                       F&& f) const;
    // F = W'(r)/r of offset xij as compute_density(true) makes it (0 at r = 0), when it was not kept.
    float exact_factor(const Vec<D>& xij) const;
    // Four listed pairs at a time for the vectorised sweeps: f(j, dx, F) with j pointing at four neighbour
    // indices, dx their offsets x_i - x_j per axis and F their factors (kept, or recomputed from dx). A last
    // group of fewer than four is padded with copies of its first entry with F = 0 (a zero gradient; the
    // index stays valid for the array it indexes). Entries [b, e) of index (and factor).
    template <class F>
    void visit_pairs4(const uint32_t* index, const float* factor, uint32_t b, uint32_t e, size_t i, const Vec<D>* xs,
                      F&& f) const;
    // visit_pairs4 with the factors kept (stored) or recomputed from the offsets.
    template <bool stored, class F>
    void visit_pairs4_as(const uint32_t* index, const float* factor, uint32_t b, uint32_t e, size_t i, const Vec<D>* xs,
                         F&& f) const;
    // The lane mask of the first `count` (1 to 4) of four lanes, and in j the four indices at index with
    // those past `count` replaced by index[0] (a valid index for the same array). Reads index[0, 4).
    static i32x4 tail_lanes(const uint32_t* index, uint32_t count, uint32_t (&j)[4]);
    // Where fluid particle i's list entries begin in its chunk's buffers: the previous particle's end, rounded
    // up to a whole group of four where the lists are padded (list_pad_ = 3), or a chunk start.
    uint32_t fluid_list_begin(size_t i) const {
        return i % kGrain == 0 ? 0u : (list_end_[i - 1] + list_pad_) & ~list_pad_;
    }
    // The end of fluid particle i's entries with its padding (its true end where the lists are not padded).
    uint32_t padded_list_end(size_t i) const { return (list_end_[i] + list_pad_) & ~list_pad_; }
    uint32_t boundary_list_begin(size_t i) const { return i % kGrain == 0 ? 0u : boundary_list_end_[i - 1]; }

    // --- parts of the passes, described where they are defined ---
    void build_particles();  // world.cpp
    // world_boundary.cpp
    void sample_boundary(std::vector<Vec<D>>& kept, std::vector<Vec<D>>& solid) const;
    void build_virtual_band(std::vector<Vec<D>>& virtual_fluid, std::vector<char>& is_solid, UniformGrid<D>& vgrid) const;
    void compute_boundary_volumes();
    void compute_wall_rest_parts(const std::vector<Vec<D>>& virtual_fluid, const std::vector<char>& virtual_is_solid,
                                 const UniformGrid<D>& virtual_grid);
    // world_density.cpp, world_forces.cpp
    float listed_pairs_spline(const SoaPositions<D>& p, const uint32_t* index, uint32_t k0, uint32_t k1, const Vec<D>& xi,
                              const float* weights, float* factor, ListBuffer<float>* grad) const;
    void compute_artificial_viscosity_cached(bool from_gradients);

    bool wall_density_ = false;  // see use_wall_density()
    size_t ghost_count_ = 0;     // see owned_count()
    std::unique_ptr<Halo<D>> halo_;  // made when comm has several ranks
    std::vector<std::vector<float>> extra_;
    std::vector<std::string> extra_names_;  // the name of each attribute (add_attribute)
    // Fluid neighbour lists: one buffer of neighbour indices per kGrain chunk (filled in parallel without
    // atomics, capacity kept from step to step) and, per particle, the end of its entries in its chunk's
    // buffer (its begin is the previous particle's end, or 0 at a chunk start).
    std::vector<ListBuffer<uint32_t>> list_chunks_;
    // (list_end_ holds the true ends: counts and the pair-by-pair visitors never see the padding.)
    std::vector<uint32_t> list_end_;
    // 3 where each particle's fluid list is padded to a multiple of four entries (from a chunk start) with
    // entries (i, zero gradient), 0 where it is not. Padded where the gradients are kept (factors_stored_),
    // so that the sweeps run whole groups of four only, without the masked last group (a lane mask and a
    // select per axis per particle and sweep); the memory mode (solver.cache_gradients = false) keeps its
    // 4 B per pair.
    uint32_t list_pad_ = 0;
    std::vector<ListBuffer<uint32_t>> boundary_list_chunks_;  // the same for boundary neighbours
    std::vector<uint32_t> boundary_list_end_;
    SoaPositions<D> fluid_soa_;  // fluid.x per axis, refreshed by compute_density()
    std::vector<uint8_t> boundary_wet_;  // 1 where compute_density() found a fluid particle within H
    std::vector<ListBuffer<float>> boundary_list_f_;  // F = W'(r)/r per boundary list entry (when kept)
    // grad_i W_ij = (x_i - x_j) F per fluid list entry, one buffer per axis and chunk (when kept): the
    // sweeps then load four gradients per axis instead of gathering four x_j and multiplying. The fluid
    // pairs' F itself is not kept: the one pass that needs it (artificial viscosity, once per step) uses
    // these gradients (compute_non_pressure_accelerations(true), DFSPH) or makes F from the offset as
    // solver.cache_gradients = false does, to the same bits.
    std::vector<ListBuffer<float>> list_g_[D];
    bool exact_factors_ = false;   // the lists come with the exact F (kept or recomputed)
    bool factors_stored_ = false;  // ... kept in list_g_ / boundary_list_f_ (solver.cache_gradients)
    bool list_valid_ = false;
    std::vector<uint32_t> order_;  // old index of each particle in cell order (sort_particles)
    // The one scratch array, an entry per particle: the cell keys of sort_particles() (in the entries'
    // first bytes), then each attribute it gathers (swapped with the Vec<D> ones, copied back for the 4-B
    // ones), and p/rho^2 in add_pressure_accelerations(). 12 B per 3D particle instead of 24 for a key,
    // vector, float and id scratch array each.
    std::vector<Vec<D>> scratch_;
};

}  // namespace rivulet

#include "world_neighbors_inl.h"

namespace rivulet {

// After world_neighbors_inl.h: GCC inlines member definitions that follow an extern template declaration
// differently (other code in the solvers' hot loops).
extern template class World<2>;
extern template class World<3>;

}  // namespace rivulet

// The halo of a distributed run: each rank owns the fluid particles inside its subdomain (an RCB box,
// parallel/rcb_berger1987.h) and holds, after them, ghost copies of the other ranks' particles within one
// support radius H of it: every neighbour its own particles have. The World calls the hooks at the start
// and end of its passes, so a solver's step is the same code in one process and on many ranks:
//
//   sort_particles()            before: ghosts dropped, particles that left the subdomain migrate to their
//                               new owner with all their per-particle state (World::for_each_particle_array),
//                               rebalance when the counts drift apart, ghosts received (x, v, rho, p, ...);
//                               after: the ghost lists follow the new cell order
//   compute_density()           after: the ghosts' densities from their owners (p then follows from the EoS)
//   compute_boundary_density()  after: the walls' pressure terms near the subdomain from the ranks whose
//                               subdomain holds each wall particle (only they see all its fluid neighbours)
//
// An iterative solver whose passes read neighbours' iterated values (DFSPH's kappa increments and predicted
// velocities) refreshes the ghosts' copies of them after each pass that changes them, with
// exchange_ghosts(w.halo(), values): a no-op in one process, where World::halo() is null. Per-wall-particle
// values that only the rank holding the wall particle sees whole (IISPH's extrapolated wall pressures) come
// from there the same way, with exchange_boundary_ghosts(w.halo(), values).
//
// Boundary particles are static and built from the scene on every rank, so each rank holds all of them and
// computes its own subdomain's; the exchange lists are made once per partition.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "parallel/communicator.h"
#include "parallel/rcb_berger1987.h"

namespace rivulet {

template <int D>
class World;

/// A rank's share of the particles is rebalanced (a new RCB partition) when the largest rank's count
/// exceeds the mean by this factor (docs/scaling.md).
constexpr double kRebalanceImbalance = 1.10;

/// What the halo did and sent, for measurements.
struct HaloCounters {
    uint64_t migrated = 0;     ///< Particles this rank sent to a new owner.
    uint64_t ghosts = 0;       ///< Ghosts this rank received, summed over steps.
    uint64_t rebalances = 0;   ///< New partitions after the first.
    double seconds = 0.0;      ///< Wall time in the hooks (s), packing and communication.
    double migration_seconds = 0.0;  ///< Of that, wall time moving particles to new owners (s).
};

/// Migration and ghost exchange of one rank's World<D>.
template <int D>
class Halo {
public:
    /// A halo over `comm`'s ranks; the first sort_particles() partitions the fluid.
    explicit Halo(Communicator& comm) : comm_(comm) {}
    /// Drops the ghosts, migrates, rebalances if needed and appends the new ghosts.
    void before_sort(World<D>& w);
    /// Maps the exchange lists through the new order.
    void after_sort(World<D>& w);
    /// The ghosts' densities.
    void after_density(World<D>& w);
    /// The boundary particles' pressure terms near this subdomain.
    void after_boundary_density(World<D>& w);
    /// Overwrites the ghosts' entries of a per-particle array of `stride`-byte values (indexed like the fluid
    /// arrays) with their owners' present values; collective.
    void exchange_ghost_values(void* values, size_t stride);
    /// Overwrites the entries of a per-boundary-particle array of `stride`-byte values for the wall particles
    /// within reach of this subdomain that another rank's subdomain holds with that rank's values; collective.
    void exchange_boundary_values(void* values, size_t stride);
    /// Makes the next before_sort() partition anew, as the first one does: every rank then holds all
    /// particles (a state loaded whole, Simulation::load_state).
    void restart() { partitioned_ = false; }
    /// The partition in force.
    const RcbPartition<D>& partition() const { return rcb_; }
    /// Counters since the start.
    const HaloCounters& counters() const { return counters_; }

private:
    void migrate(World<D>& w);
    void repartition(World<D>& w);
    void send_ghosts(World<D>& w);
    float reach(const World<D>& w) const;

    Communicator& comm_;
    bool partitioned_ = false;
    RcbPartition<D> rcb_;
    HaloCounters counters_;
    std::vector<std::vector<uint32_t>> send_;  // per rank: local indices of the owned particles sent as ghosts
    std::vector<std::vector<uint32_t>> recv_;  // per rank: local indices of the ghosts received from it
    std::vector<std::vector<uint32_t>> send_boundary_, recv_boundary_;  // boundary indices, per rank
};

/// The ghosts' entries of `values` from their owners: Halo::exchange_ghost_values, or nothing without a halo
/// (one process).
template <int D, class T>
void exchange_ghosts(Halo<D>* halo, std::vector<T>& values) {
    if (halo) halo->exchange_ghost_values(values.data(), sizeof(T));
}

/// The entries of a per-boundary-particle array for the wall particles near this subdomain that other ranks
/// hold, from those ranks: Halo::exchange_boundary_values, or nothing without a halo (one process).
template <int D, class T>
void exchange_boundary_ghosts(Halo<D>* halo, std::vector<T>& values) {
    if (halo) halo->exchange_boundary_values(values.data(), sizeof(T));
}

}  // namespace rivulet

// Recursive coordinate bisection: Berger & Bokhari (1987), "A partitioning strategy for nonuniform problems
// on multiprocessors", IEEE Trans. Computers C-36(5), 570-580. The ranks [r0, r1) of a box are split in two
// halves by a plane normal to the box's longest extent (of the particles in it), placed so that the two
// sides hold as many particles as they have ranks; each side is split again until one rank is left. The
// subdomains are boxes that tile all of space (the outer ones reach to infinity).
//
// The cut is found on all ranks together from global counts of the particles below each of kRcbCandidates
// candidate planes, refined kRcbRounds times within the bracket that holds the target: integer counts
// summed in rank order, so the same particles give the same cuts whatever the timing.
//
//     rivulet::RcbPartition<3> part = rivulet::rcb_partition<3>(comm, x.data(), x.size());
//     int owner = part.owner(x_i);
#pragma once
#include <cstddef>
#include <vector>

#include "math/vec.h"
#include "parallel/communicator.h"

namespace rivulet {

/// Candidate planes per refinement round of a cut.
constexpr int kRcbCandidates = 32;
/// Refinement rounds of a cut: the plane lands within extent / 32^5 (3e-8 of the extent) of the target.
constexpr int kRcbRounds = 5;

/// An axis-aligned box (m); infinite on the outer sides.
template <int D>
struct Box {
    Vec<D> lower, upper;  ///< Corners.
    /// Squared distance (m^2) from x to the box (0 inside).
    float distance_squared(const Vec<D>& x) const {
        float d2 = 0.0f;
        for (int a = 0; a < D; ++a) {
            const float d = x[a] < lower[a] ? lower[a] - x[a] : x[a] > upper[a] ? x[a] - upper[a] : 0.0f;
            d2 += d * d;
        }
        return d2;
    }
};

/// The subdomains of an RCB partition and the tree of cuts that finds the owner of a point.
template <int D>
struct RcbPartition {
    /// One cut of the tree: ranks [r0, mid) below `cut` on `axis`, [mid, r1) at or above it.
    struct Node {
        int axis = 0;
        float cut = 0.0f;
        int mid = 0;
        int below = -1, above = -1;  ///< Child nodes (-1: a leaf, the rank mid - 1 or mid).
    };
    std::vector<Node> nodes;  ///< nodes[0] is the root (none with one rank).
    std::vector<Box<D>> box;  ///< Each rank's subdomain.

    /// The rank whose subdomain holds x.
    int owner(const Vec<D>& x) const {
        if (nodes.empty()) return 0;
        int k = 0;
        for (;;) {
            const Node& n = nodes[static_cast<size_t>(k)];
            const bool lower = x[n.axis] < n.cut;
            const int next = lower ? n.below : n.above;
            if (next < 0) return lower ? n.mid - 1 : n.mid;
            k = next;
        }
    }
};

/// Partitions the particles that all ranks hold together (each its n positions x) into comm.size()
/// subdomains of about equal counts. Collective.
template <int D>
RcbPartition<D> rcb_partition(Communicator& comm, const Vec<D>* x, size_t n);

}  // namespace rivulet

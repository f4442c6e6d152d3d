#include "parallel/rcb_berger1987.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rivulet {

namespace {

template <int D>
struct Builder {
    Communicator& comm;
    const Vec<D>* x;
    RcbPartition<D>& out;

    // Splits the ranks [r0, r1) of box `b` holding the local particles `idx`; returns the node's index
    // (-1 for a single rank, whose box is b).
    int split(int r0, int r1, const Box<D>& b, const std::vector<uint32_t>& idx) {
        if (r1 - r0 == 1) {
            out.box[static_cast<size_t>(r0)] = b;
            return -1;
        }
        // The particles' extent in the box, over all ranks.
        double ext[2 * D];
        for (int a = 0; a < D; ++a) {
            ext[a] = std::numeric_limits<double>::infinity();
            ext[D + a] = std::numeric_limits<double>::infinity();  // -max, so that one min serves both
        }
        for (uint32_t i : idx)
            for (int a = 0; a < D; ++a) {
                ext[a] = std::min(ext[a], static_cast<double>(x[i][a]));
                ext[D + a] = std::min(ext[D + a], -static_cast<double>(x[i][a]));
            }
        const std::vector<double> all = comm.all_gather(ext, 2 * D);
        double lo[D], hi[D];
        for (int a = 0; a < D; ++a) {
            lo[a] = hi[a] = 0.0;
            double l = std::numeric_limits<double>::infinity(), h = l;
            for (size_t r = 0; r < all.size(); r += 2 * D) {
                l = std::min(l, all[r + a]);
                h = std::min(h, all[r + D + a]);
            }
            if (std::isfinite(l)) {
                lo[a] = l;
                hi[a] = -h;
            }
        }
        int axis = 0;
        for (int a = 1; a < D; ++a)
            if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
        const int mid = r0 + (r1 - r0) / 2;
        // The global count in the box, and the count the lower side should get.
        double local = static_cast<double>(idx.size());
        const double total = global_sum(comm, local);
        const double target = std::round(total * (mid - r0) / (r1 - r0));
        // Refine a bracket [a0, a1] that holds the plane with `target` particles below it.
        double a0 = lo[axis], a1 = hi[axis];
        for (int round = 0; round < kRcbRounds && a1 > a0; ++round) {
            // below[k]: the particles below candidate plane k, a0 + (k + 1) width; below[kRcbCandidates]:
            // those below a0, which the lower side holds as well.
            double below[kRcbCandidates + 1];
            std::fill(below, below + kRcbCandidates + 1, 0.0);
            const double width = (a1 - a0) / kRcbCandidates;
            for (uint32_t i : idx) {
                const double v = x[i][axis];
                if (v >= a1) continue;
                if (v < a0) {
                    below[kRcbCandidates] += 1.0;
                    continue;
                }
                const int k = std::min(static_cast<int>((v - a0) / width), kRcbCandidates - 1);
                below[k] += 1.0;
            }
            for (int k = 1; k < kRcbCandidates; ++k) below[k] += below[k - 1];
            const std::vector<double> counts = comm.all_gather(below, kRcbCandidates + 1);
            double sum[kRcbCandidates + 1];
            std::fill(sum, sum + kRcbCandidates + 1, 0.0);
            for (size_t r = 0; r < counts.size(); r += kRcbCandidates + 1)
                for (int k = 0; k <= kRcbCandidates; ++k) sum[k] += counts[r + k];
            int k = 0;
            while (k < kRcbCandidates - 1 && sum[kRcbCandidates] + sum[k] < target) ++k;
            a1 = a0 + (k + 1) * width;
            a0 = a0 + k * width;
        }
        const float cut = std::min(std::max(static_cast<float>(a1), b.lower[axis]), b.upper[axis]);
        const size_t self = out.nodes.size();
        out.nodes.push_back({});
        out.nodes[self].axis = axis;
        out.nodes[self].cut = cut;
        out.nodes[self].mid = mid;
        std::vector<uint32_t> below_idx, above_idx;
        for (uint32_t i : idx) (x[i][axis] < cut ? below_idx : above_idx).push_back(i);
        Box<D> bb = b, ba = b;
        bb.upper[axis] = cut;
        ba.lower[axis] = cut;
        const int nb = split(r0, mid, bb, below_idx);
        const int na = split(mid, r1, ba, above_idx);
        out.nodes[self].below = nb;
        out.nodes[self].above = na;
        return static_cast<int>(self);
    }
};

}  // namespace

template <int D>
RcbPartition<D> rcb_partition(Communicator& comm, const Vec<D>* x, size_t n) {
    RcbPartition<D> part;
    part.box.resize(static_cast<size_t>(comm.size()));
    Box<D> all;
    const float inf = std::numeric_limits<float>::infinity();
    all.lower = Vec<D>::splat(-inf);
    all.upper = Vec<D>::splat(inf);
    std::vector<uint32_t> idx(n);
    for (size_t i = 0; i < n; ++i) idx[i] = static_cast<uint32_t>(i);
    Builder<D> b{comm, x, part};
    b.split(0, comm.size(), all, idx);
    return part;
}

template RcbPartition<2> rcb_partition<2>(Communicator&, const Vec<2>*, size_t);
template RcbPartition<3> rcb_partition<3>(Communicator&, const Vec<3>*, size_t);

}  // namespace rivulet

// World<D>: the density pass (which also builds the neighbour lists), the boundary particles' density and
// pressure, and the equation of state.
#include "world.h"

#include "parallel/halo.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

namespace rivulet {

template <int D>
void World<D>::compute_boundary_density() {
    if (!wall_density_) use_wall_density(true);
    const KernelTable<D>& T = c.kernel_table;
    const float m = c.mass, H2 = c.H * c.H;
    // The vectorised test on the per-axis positions when compute_density() has refreshed them for the
    // current positions (the usual order of a step), else the plain grid query.
    const bool soa_current = list_valid_;
    // p_b = max(EoS(rho_b), 0) where rho_b > rho0, else 0, and the pressure pass's s_b p_b / rho_b^2.
    auto store = [&](size_t b, float rho) {
        const float p = rho > c.rest_density ? std::max(0.0f, c.eos.pressure(rho)) : 0.0f;
        boundary.pressure_term[b] = p > 0.0f ? boundary.gain[b] * p / (rho * rho) : 0.0f;
    };
    parallel_for(*jobs, boundary.size(), kGrain, [&](size_t b0, size_t b1) {
        for (size_t b = b0; b < b1; ++b) {
            float sum = 0.0f;
            const Vec<D> xb = boundary.x[b];
            if (soa_current) {
                // No fluid particle listed this wall particle: none is within H (the test is symmetric to
                // the bit), so its sum is 0 without a grid query. Most wall particles of a tank are dry.
                if (!boundary_wet_[b]) {
                    store(b, c.rest_density - boundary.gain[b] * boundary.rest_fluid_part[b] + boundary.hydrostatic_offset[b]);
                    continue;
                }
                grid.for_each_range(xb, [&](uint32_t rb, uint32_t re) {
                    scan_range(fluid_soa_, rb, re, xb, H2, [&](uint32_t, float r2) { sum += T.value(r2); });
                });
            } else {
                for_each_fluid_neighbor(xb, [&](uint32_t, const Vec<D>&, float r2) { sum += T.value(r2); });
            }
            store(b, c.rest_density + boundary.gain[b] * (m * sum - boundary.rest_fluid_part[b]) +
                         boundary.hydrostatic_offset[b]);
        }
    });
    if (halo_) halo_->after_boundary_density(*this);
}

// The kernel part of the density pass for the pairs (i, index[k]), k in [k0, k1), four at a time:
// returns sum_k weight_k W(r_k) summed pair by pair in k order (weight = 1 without `weights`), and where
// asked stores F = W'(r)/r at factor[k - k0], or the gradient (x_i - x_j) F (0 for the particle itself)
// per axis at grad[a].tail()[k - k0]; the stores are four lanes wide (the buffers hold 3 entries of room
// past k1), with zero gradients in the lanes past k1 (the padding of the kept lists, list_pad_). The
// offsets are made from the per-axis positions as the distance test made them, so r, W and F are the
// values the test's lanes would have given, to the bit.
template <int D>
float World<D>::listed_pairs_spline(const SoaPositions<D>& p, const uint32_t* index, uint32_t k0, uint32_t k1,
                                    const Vec<D>& xi, const float* weights, float* factor, ListBuffer<float>* grad) const {
    // Local copies of the kernel and the array pointers: the float stores below could otherwise alias them,
    // and the compiler would reload (and re-splat) the kernel's constants and the pointers for every group.
    const Kernel<D> W = c.kernel;
    const f32x4 r_min = splat4(1e-12f * c.H), zero = splat4(0.0f);
    f32x4 centre[D];
    const float* xs[D];
    float* g[D] = {};
    for (int a = 0; a < D; ++a) {
        centre[a] = splat4(xi[a]);
        xs[a] = p.axis[a].data();
        if (grad) g[a] = grad[a].tail();
    }
    float sum = 0.0f;
    const i32x4 all = i32x4{-1, -1, -1, -1};
    for (uint32_t k = k0; k < k1; k += 4) {
        // Lanes past k1 in the last group (the list keeps 3 entries of room): a valid index, and W = 0
        // below, so that the four-lane sum adds +0, which leaves it unchanged (no branch per lane or per
        // tail length). The full groups read their indices in place, unmasked.
        uint32_t tail[4];
        const uint32_t* j = index + k;
        i32x4 lanes = all;
        if (k1 - k < 4) {
            lanes = tail_lanes(index + k, k1 - k, tail);
            j = tail;
        }
        f32x4 d[D];
        for (int a = 0; a < D; ++a) d[a] = centre[a] - gather4(xs[a], j);
        f32x4 r2 = d[0] * d[0];
        for (int a = 1; a < D; ++a) r2 += d[a] * d[a];
        const f32x4 r = sqrt4(r2);
        f32x4 f;
        f32x4 w = W.value_and_factor4(r, f);
        if (weights) w *= gather4(weights, j);
        w = select4(lanes, w, zero);
        for (int l = 0; l < 4; ++l) sum += w[l];  // pair by pair in list order
        if (factor) store4(factor + (k - k0), f);  // boundary pairs: r > 0, walls are apart from fluid
        if (grad) {
            f = select4((r > r_min) & lanes, f, zero);  // the particle itself and the lanes past k1: no gradient
            for (int a = 0; a < D; ++a) store4(g[a] + (k - k0), d[a] * f);
        }
    }
    return sum;
}

template <int D>
void World<D>::compute_density(bool cache_gradient_factors) {
    const float m = c.mass, rho0 = c.rest_density;
    // The same pass records every particle's fluid neighbours for the force passes of this step.
    const size_t n = fluid.size();
    list_chunks_.resize(chunk_count(n, kGrain));
    list_end_.resize(n);
    boundary_list_chunks_.resize(chunk_count(n, kGrain));
    boundary_list_end_.resize(n);
    exact_factors_ = cache_gradient_factors;
    const bool store = cache_gradient_factors && def.solver.cache_gradients;
    if (factors_stored_ && !store) {  // switched off: give the memory back
        for (auto& l : boundary_list_f_) l = ListBuffer<float>();
        for (auto& axis : list_g_) std::vector<ListBuffer<float>>().swap(axis);
    }
    factors_stored_ = store;
    list_pad_ = store ? 3u : 0u;
    if (cache_gradient_factors) {  // one (possibly empty) factor buffer per chunk, for the visitors' pointers
        boundary_list_f_.resize(chunk_count(n, kGrain));
    }
    if (store)
        for (auto& axis : list_g_) axis.resize(chunk_count(n, kGrain));
    fluid_soa_.resize(n);
    parallel_for(*jobs, n, 4 * kGrain, [&](size_t b, size_t e) { fluid_soa_.copy(fluid.x.data(), b, e); });
    boundary_wet_.assign(boundary.size(), 0);
    uint8_t* wet = boundary_wet_.data();
    const float H2 = c.H * c.H;
    // Fluid neighbours (self included) of a particle inside a rest lattice: the support's volume over the
    // spacing^D (33.5 in 3D, 12.6 in 2D at support ratio 2).
    const double ratio = c.H / c.spacing;
    const size_t rest_count = static_cast<size_t>(D == 3 ? 4.18879 * ratio * ratio * ratio : 3.14159 * ratio * ratio);
    parallel_for(*jobs, n, kGrain, [&](size_t b, size_t e) {
        // Filled through local buffers: the chunk buffers' sizes sit next to each other, and two threads
        // appending to neighbouring chunks would share their cache line on every append.
        const size_t chunk = b / kGrain;
        ListBuffer<uint32_t> list, blist;
        ListBuffer<float> blf, lg[D];
        std::swap(list, list_chunks_[chunk]);
        std::swap(blist, boundary_list_chunks_[chunk]);
        list.clear();
        blist.clear();
        // A first fill starts at 3/4 of the rest lattice's count (a no-op once the capacity has settled).
        list.reserve_total((e - b) * rest_count * 3 / 4);
        if (store) {
            std::swap(blf, boundary_list_f_[chunk]);
            blf.clear();
            for (int a = 0; a < D; ++a) {
                std::swap(lg[a], list_g_[a][chunk]);
                lg[a].clear();
                lg[a].reserve_total((e - b) * rest_count * 3 / 4);
            }
        }
        // W and F = W'(r) / r: from the r^2 tables (no square root) for WCSPH, from the spline itself when the
        // gradient factors are cached for a projection solver: the tables' 1e-6 differences tip the projection
        // solvers' validation cases over their bounds (docs/benchmarks.md, speed work). The spline is
        // evaluated for the four candidates of a group with a hit at once (Kernel::value_and_factor4: no
        // branch per pair, whose two pieces the pairs take about equally often); the sums are made hit by
        // hit, in the candidates' order.
        const KernelTable<D>& T = c.kernel_table;
        // The candidate ranges of both grids, gathered once per cell (the particles come in cell order).
        NeighborRanges<D> fluid_ranges, boundary_ranges;
        for (size_t i = b; i < e; ++i) {
            const Vec<D> xi = fluid.x[i];
            grid.neighbor_ranges(xi, fluid_ranges);
            boundary.grid.neighbor_ranges(xi, boundary_ranges);
            float fluid_sum = 0.0f, boundary_sum = 0.0f;
            if (cache_gradient_factors) {
                // Two phases: the distance test lists the hits (indices only, list_hits: no branch per
                // group), then the spline, F and the gradients are made for the listed pairs four at a time
                // (every lane a hit; about half of the candidate groups have one) and the sums pair by pair
                // in list order, which is the candidates' order.
                const uint32_t k0 = static_cast<uint32_t>(list.size());
                list.reserve_more(fluid_ranges.candidates + (store ? 4 : 3));  // 4: the padding's store below
                list.resize_to(list.size() + list_hits(fluid_soa_, fluid_ranges, xi, H2, list.tail()));
                const uint32_t k1 = static_cast<uint32_t>(list.size());
                if (store)
                    for (int a = 0; a < D; ++a) lg[a].reserve_more(k1 - lg[a].size() + 3);
                fluid_sum = listed_pairs_spline(fluid_soa_, list.data(), k0, k1, xi, nullptr, nullptr, store ? lg : nullptr);
                list_end_[i] = k1;
                if (store) {
                    // Padded to a whole group of four (list_pad_; k0 is a multiple of four from the chunk
                    // start) with entries (i, zero gradient): the spline's last group stored the zeros, one
                    // four-lane store here the indices, without a branch on the count. The sweeps then run
                    // whole groups only; list_end_ keeps k1.
                    const uint32_t k1p = (k1 + 3u) & ~3u;
                    const i32x4 self = splat4i(static_cast<int32_t>(i));
                    std::memcpy(list.tail(), &self, sizeof self);
                    list.resize_to(k1p);
                    for (int a = 0; a < D; ++a) lg[a].resize_to(k1p);
                }
                const uint32_t b0 = static_cast<uint32_t>(blist.size());
                blist.reserve_more(boundary_ranges.candidates + 3);
                blist.resize_to(blist.size() + list_hits(boundary.soa, boundary_ranges, xi, H2, blist.tail()));
                const uint32_t b1 = static_cast<uint32_t>(blist.size());
                const uint32_t* bindex = blist.data();
                for (uint32_t k = b0; k < b1; ++k)
                    __atomic_store_n(wet + bindex[k], uint8_t{1}, __ATOMIC_RELAXED);  // other threads store the same 1
                if (store) blf.reserve_more(b1 - blf.size() + 3);
                boundary_sum = listed_pairs_spline(boundary.soa, bindex, b0, b1, xi, boundary.volume.data(),
                                                   store ? blf.tail() : nullptr, nullptr);
                if (store) blf.resize_to(b1);
            } else {
                // WCSPH: the table per hit, in one phase (two are no faster here: docs/benchmarks.md).
                list.reserve_more(fluid_ranges.candidates);
                scan_ranges(fluid_soa_, fluid_ranges, xi, H2, [&](uint32_t j, float r2) {
                    fluid_sum += T.value(r2);
                    list.append(j);
                });
                list_end_[i] = static_cast<uint32_t>(list.size());
                blist.reserve_more(boundary_ranges.candidates);
                scan_ranges(boundary.soa, boundary_ranges, xi, H2, [&](uint32_t k, float r2) {
                    boundary_sum += boundary.volume[k] * T.value(r2);
                    blist.append(k);
                    __atomic_store_n(wet + k, uint8_t{1}, __ATOMIC_RELAXED);  // other threads store the same 1
                });
            }
            boundary_list_end_[i] = static_cast<uint32_t>(blist.size());
            fluid.rho[i] = m * fluid_sum + rho0 * boundary_sum;
        }
        list.reserve_more(3);  // room past the last entry for the sweeps' four-lane loads
        blist.reserve_more(3);
        std::swap(list, list_chunks_[chunk]);
        std::swap(blist, boundary_list_chunks_[chunk]);
        if (store) {
            std::swap(blf, boundary_list_f_[chunk]);
            for (int a = 0; a < D; ++a) std::swap(lg[a], list_g_[a][chunk]);
        }
    });
    list_valid_ = true;
    if (halo_) halo_->after_density(*this);
}

template <int D>
void World<D>::apply_eos() {
    parallel_for(*jobs, fluid.size(), 4 * kGrain, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) fluid.p[i] = c.eos.pressure(fluid.rho[i]);
    });
}


template class World<2>;
template class World<3>;

}  // namespace rivulet

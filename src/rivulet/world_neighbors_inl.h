// World<D>'s neighbour visitors: the grid queries and the passes over the lists compute_density() builds.
// Included by world.h after the class declaration; include world.h instead.
#pragma once
#include <cmath>
#include <cstring>

namespace rivulet {

template <int D>
template <class F>
inline void World<D>::for_each_fluid_neighbor(const Vec<D>& xi, F&& f) const {
    for_each_within_support(grid, fluid.x.data(), xi, f);
}

template <int D>
template <class F>
inline void World<D>::for_each_boundary_neighbor(const Vec<D>& xi, F&& f) const {
    for_each_within_support(boundary.grid, boundary.x.data(), xi, f);
}

template <int D>
template <class Grid, class F>
inline void World<D>::for_each_within_support(const Grid& g, const Vec<D>* xs, const Vec<D>& xi, F&& f) const {
    const float H2 = c.H * c.H;
    g.for_each_range(xi, [&](uint32_t b, uint32_t e) {
        for (uint32_t j = b; j < e; ++j) {
            const Vec<D> xij = xi - xs[j];
            const float r2 = length_squared(xij);
            if (r2 < H2) f(j, xij, r2);
        }
    });
}

template <int D>
template <class F>
inline void World<D>::for_each_listed_fluid_neighbor(size_t i, F&& f) const {
    if (!list_valid_) {
        for_each_fluid_neighbor(fluid.x[i], f);
        return;
    }
    visit_listed(list_chunks_[i / kGrain].data(), fluid_list_begin(i), list_end_[i], i, fluid.x.data(), f);
}

template <int D>
template <class F>
inline void World<D>::for_each_listed_boundary_neighbor(size_t i, F&& f) const {
    if (!list_valid_) {
        for_each_boundary_neighbor(fluid.x[i], f);
        return;
    }
    visit_listed(boundary_list_chunks_[i / kGrain].data(), boundary_list_begin(i), boundary_list_end_[i], i,
                 boundary.x.data(), f);
}

template <int D>
template <class F>
inline void World<D>::for_each_listed_fluid_gradient(size_t i, F&& f) const {
    if (factors_stored_) {  // the gradients kept per pair: the same products x_ij F, made once
        const size_t chunk = i / kGrain;
        const uint32_t* index = list_chunks_[chunk].data();
        const float* g[D];
        for (int d = 0; d < D; ++d) g[d] = list_g_[d][chunk].data();
        for (uint32_t k = fluid_list_begin(i), e = list_end_[i]; k < e; ++k) {
            Vec<D> gk;
            for (int d = 0; d < D; ++d) gk[d] = g[d][k];
            f(index[k], gk);
        }
        return;
    }
    visit_factors(list_chunks_[i / kGrain].data(), nullptr, fluid_list_begin(i), list_end_[i], i, fluid.x.data(),
                  [&](uint32_t j, const Vec<D>& xij, float fk) { f(j, xij * fk); });
}

template <int D>
template <class F>
inline void World<D>::for_each_listed_fluid_gradient4(size_t i, F&& f) const {
    if (!factors_stored_) {
        for_each_listed_fluid_pair4(i, [&](const uint32_t* j, const f32x4 (&dx)[D], f32x4 fk) {
            f32x4 g[D];
            for (int d = 0; d < D; ++d) g[d] = dx[d] * fk;
            f(j, static_cast<const f32x4(&)[D]>(g));
        });
        return;
    }
    for_each_kept_fluid_gradient4(i, f);
}

template <int D>
template <class F>
inline void World<D>::for_each_kept_fluid_gradient4(size_t i, F&& f) const {
    const size_t chunk = i / kGrain;
    const uint32_t* index = list_chunks_[chunk].data();
    const float* gs[D];
    for (int d = 0; d < D; ++d) gs[d] = list_g_[d][chunk].data();
    const uint32_t e = padded_list_end(i);
    f32x4 g[D];
    for (uint32_t k = fluid_list_begin(i); k < e; k += 4) {
        for (int d = 0; d < D; ++d) g[d] = load4(gs[d] + k);
        f(index + k, static_cast<const f32x4(&)[D]>(g));
    }
}

template <int D>
template <class F>
inline void World<D>::for_each_kept_fluid_gradient4_in(size_t b, size_t e, F&& f) const {
    if (b >= e) return;
    const size_t chunk = b / kGrain;
    const uint32_t* index = list_chunks_[chunk].data();
    const float* gs[D];
    for (int d = 0; d < D; ++d) gs[d] = list_g_[d][chunk].data();
    uint32_t k = fluid_list_begin(b);
    for (size_t i = b; i < e; ++i) {
        const uint32_t ke = padded_list_end(i);  // the kept lists are padded to whole groups
        auto each = [&](auto&& g4) {
            f32x4 g[D];
            for (uint32_t kk = k; kk < ke; kk += 4) {
                for (int d = 0; d < D; ++d) g[d] = load4(gs[d] + kk);
                g4(index + kk, static_cast<const f32x4(&)[D]>(g));
            }
        };
        f(i, each);
        k = ke;
    }
}

template <int D>
template <class F>
inline void World<D>::for_each_listed_fluid_pair(size_t i, F&& f) const {
    visit_factors(list_chunks_[i / kGrain].data(), nullptr, fluid_list_begin(i), list_end_[i], i, fluid.x.data(), f);
}

template <int D>
template <class F>
inline void World<D>::for_each_listed_boundary_gradient(size_t i, F&& f) const {
    visit_factors(boundary_list_chunks_[i / kGrain].data(), factors_stored_ ? boundary_list_f_[i / kGrain].data() : nullptr,
                  boundary_list_begin(i), boundary_list_end_[i], i, boundary.x.data(),
                  [&](uint32_t b, const Vec<D>& xib, float fk) { f(b, xib * fk); });
}

template <int D>
template <class F>
inline void World<D>::for_each_listed_fluid_pair4(size_t i, F&& f) const {
    visit_pairs4(list_chunks_[i / kGrain].data(), nullptr, fluid_list_begin(i), padded_list_end(i), i, fluid.x.data(), f);
}

template <int D>
template <class F>
inline void World<D>::for_each_listed_boundary_pair4(size_t i, F&& f) const {
    visit_pairs4(boundary_list_chunks_[i / kGrain].data(), factors_stored_ ? boundary_list_f_[i / kGrain].data() : nullptr,
                 boundary_list_begin(i), boundary_list_end_[i], i, boundary.x.data(), f);
}

template <int D>
template <class F>
inline void World<D>::visit_listed(const uint32_t* index, uint32_t b, uint32_t e, size_t i, const Vec<D>* xs,
                                   F& f) const {
    const Vec<D> xi = fluid.x[i];
    for (uint32_t k = b; k < e; ++k) {
        const uint32_t j = index[k];
        const Vec<D> xij = xi - xs[j];
        f(j, xij, length_squared(xij));
    }
}

template <int D>
template <class F>
inline void World<D>::visit_factors(const uint32_t* index, const float* factor, uint32_t b, uint32_t e, size_t i,
                                    const Vec<D>* xs, F&& f) const {
    const Vec<D> xi = fluid.x[i];
    if (factor) {
        for (uint32_t k = b; k < e; ++k) f(index[k], xi - xs[index[k]], factor[k]);
    } else {
        for (uint32_t k = b; k < e; ++k) {
            const Vec<D> xij = xi - xs[index[k]];
            f(index[k], xij, exact_factor(xij));
        }
    }
}

template <int D>
inline float World<D>::exact_factor(const Vec<D>& xij) const {
    const float r = std::sqrt(length_squared(xij));
    if (r <= 1e-12f * c.H) return 0.0f;
    f32x4 f;
    c.kernel.value_and_factor4(splat4(r), f);
    return f[0];
}

template <int D>
template <class F>
inline void World<D>::visit_pairs4(const uint32_t* index, const float* factor, uint32_t b, uint32_t e, size_t i,
                                   const Vec<D>* xs, F&& f) const {
    if (factor) visit_pairs4_as<true>(index, factor, b, e, i, xs, f);
    else visit_pairs4_as<false>(index, factor, b, e, i, xs, f);
}

template <int D>
template <bool stored, class F>
inline void World<D>::visit_pairs4_as(const uint32_t* index, const float* factor, uint32_t b, uint32_t e, size_t i,
                                      const Vec<D>* xs, F&& f) const {
    f32x4 xi[D];
    for (int d = 0; d < D; ++d) xi[d] = splat4(fluid.x[i][d]);
    const f32x4 zero = splat4(0.0f), r_min = splat4(1e-12f * c.H);
    auto group = [&](const uint32_t* j, f32x4 fk, i32x4 lanes) {
        f32x4 dx[D];
        gather4<D>(xs, j, dx);
        for (int d = 0; d < D; ++d) dx[d] = xi[d] - dx[d];
        if constexpr (!stored) {
            f32x4 r2 = dx[0] * dx[0];  // summed over the axes in order, as the density pass's test
            for (int d = 1; d < D; ++d) r2 += dx[d] * dx[d];
            const f32x4 r = sqrt4(r2);
            c.kernel.value_and_factor4(r, fk);
            fk = select4((r > r_min) & lanes, fk, zero);
        }
        f(j, dx, fk);
    };
    uint32_t k = b;
    const i32x4 all = i32x4{-1, -1, -1, -1};
    for (; k + 4 <= e; k += 4) group(index + k, stored ? load4(factor + k) : zero, all);
    if (k == e) return;
    // The last group without a branch per lane (the lists keep 3 entries of room past their end):
    // indices past e replaced by the first one's, factors by 0.
    uint32_t j[4];
    const i32x4 lanes = tail_lanes(index + k, e - k, j);
    group(j, stored ? select4(lanes, load4(factor + k), zero) : zero, lanes);
}

template <int D>
inline i32x4 World<D>::tail_lanes(const uint32_t* index, uint32_t count, uint32_t (&j)[4]) {
    const i32x4 lanes = i32x4{0, 1, 2, 3} < splat4i(static_cast<int32_t>(count));
    i32x4 idx;
    std::memcpy(&idx, index, sizeof idx);
    idx = (idx & lanes) | (~lanes & splat4i(static_cast<int32_t>(index[0])));
    std::memcpy(j, &idx, sizeof j);
    return lanes;
}

}  // namespace rivulet

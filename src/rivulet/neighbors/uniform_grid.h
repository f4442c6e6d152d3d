// Uniform-grid neighbour search with cell size = kernel support radius.
//
// Every step the grid is rebuilt by a counting sort of particles by cell index (x fastest); the caller
// then reorders all particle attributes into that order, so the particles of a cell, and of a whole row of
// three neighbouring cells, are contiguous in memory. A neighbour query is therefore 3 contiguous index
// ranges in 2D and 9 in 3D: no neighbour lists, no per-particle heap objects.
//
//     rivulet::UniformGrid<2> grid;
//     grid.init(lower_corner, upper_corner, support_radius);
//     grid.sort(positions, n, order);           // order[k] = old index of the k-th particle in cell order
//     // ... reorder every attribute by `order`, then:
//     grid.for_each_range(x_i, [&](uint32_t begin, uint32_t end) { for (j = begin..end) ... });
//     grid.for_each_range_within(x_i, H, ...);  // the same rows cut to the cells the support reaches
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "math/simd.h"
#include "math/vec.h"

namespace rivulet {

/// A uniform grid over a fixed box whose cells hold contiguous ranges of cell-sorted particles.
template <int D>
class UniformGrid {
public:
    /// Covers [lower, upper] with cubic cells of edge `cell_size` (m). Positions outside are clamped into
    /// the border cells, which keeps queries correct; callers treat them as having left the domain.
    void init(const Vec<D>& lower, const Vec<D>& upper, float cell_size) {
        origin_ = lower;
        cell_size_ = cell_size;
        inv_cell_ = 1.0f / cell_size;
        size_t cells = 1;
        for (int a = 0; a < D; ++a) {
            dims_[a] = std::max(1, static_cast<int>(std::ceil((upper[a] - lower[a]) * inv_cell_)));
            cells *= static_cast<size_t>(dims_[a]);
        }
        cell_start_.assign(cells + 1, 0);
        // Above the float rounding of a cell coordinate (about 1.2e-7 of it, and they are below max dims)
        // taken twice, for the query point's and a particle's.
        int most = 1;
        for (int a = 0; a < D; ++a) most = std::max(most, dims_[a]);
        slack_ = 1e-6f * static_cast<float>(most + 1);
    }

    /// Number of cells.
    size_t cell_count() const { return cell_start_.size() - 1; }
    /// Cells along an axis.
    int dim(int axis) const { return dims_[axis]; }
    /// Cell edge length (m).
    float cell_size() const { return cell_size_; }
    /// Bytes held by the grid.
    size_t memory_bytes() const { return cell_start_.capacity() * sizeof(uint32_t); }

    /// Integer cell coordinate of x along an axis, clamped to the grid.
    int coord(const Vec<D>& x, int axis) const {
        // Truncation instead of floor (a libm call without SSE4.1): they differ only on (-1, 0), which the
        // clamp maps to 0 either way. The upper clamp first keeps the conversion in range.
        const float u = std::min((x[axis] - origin_[axis]) * inv_cell_, static_cast<float>(dims_[axis]));
        const int c = static_cast<int>(u);
        return std::min(std::max(c, 0), dims_[axis] - 1);
    }
    /// Linear cell index of x (x fastest, then y, then z).
    uint32_t cell_of(const Vec<D>& x) const {
        uint32_t idx = static_cast<uint32_t>(coord(x, D - 1));
        for (int a = D - 2; a >= 0; --a) idx = idx * static_cast<uint32_t>(dims_[a]) + static_cast<uint32_t>(coord(x, a));
        return idx;
    }

    /// True if sorted particle i (position x) lies in the cell sort() put it in.
    bool holds(size_t i, const Vec<D>& x) const {
        const uint32_t c = cell_of(x);
        return cell_start_[c] <= i && i < cell_start_[c + 1];
    }

    /// Counting sort of n particles by cell. Fills `order` with the old index of each particle in cell
    /// order (stable: particles keep their relative order within a cell) and the cell ranges. `keys` is
    /// scratch space of n entries.
    void sort(const Vec<D>* x, size_t n, std::vector<uint32_t>& order, std::vector<uint32_t>& keys) {
        keys.resize(n);
        for (size_t i = 0; i < n; ++i) keys[i] = cell_of(x[i]);
        sort_by_keys(keys, order);
    }
    /// The counting sort of sort() for cell keys computed beforehand (keys[i] = cell_of(x_i), e.g. in
    /// parallel): fills `order` and the cell ranges.
    void sort_by_keys(const std::vector<uint32_t>& keys, std::vector<uint32_t>& order) {
        sort_by_keys(keys.size(), [&](size_t i) { return keys[i]; }, order);
    }
    /// The same for n keys read as key(i) (e.g. from scratch memory of another type).
    template <class Key>
    void sort_by_keys(size_t n, Key&& key, std::vector<uint32_t>& order) {
        order.resize(n);
        std::fill(cell_start_.begin(), cell_start_.end(), 0u);
        for (size_t i = 0; i < n; ++i) ++cell_start_[key(i) + 1];
        for (size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
        // Scatter using cell_start_ as running cursors, then shift the cursors back into starts.
        for (size_t i = 0; i < n; ++i) order[cell_start_[key(i)]++] = static_cast<uint32_t>(i);
        for (size_t c = cell_start_.size() - 1; c > 0; --c) cell_start_[c] = cell_start_[c - 1];
        cell_start_[0] = 0;
    }

    /// Calls f(begin, end) for each contiguous range of sorted particles in the 3^D cells around x.
    template <class F>
    void for_each_range(const Vec<D>& x, F&& f) const {
        int c[D];
        for (int a = 0; a < D; ++a) c[a] = coord(x, a);
        const int x0 = std::max(c[0] - 1, 0);
        const int x1 = std::min(c[0] + 1, dims_[0] - 1);
        if constexpr (D == 2) {
            for (int y = std::max(c[1] - 1, 0); y <= std::min(c[1] + 1, dims_[1] - 1); ++y) {
                const size_t row = static_cast<size_t>(y) * dims_[0];
                const uint32_t b = cell_start_[row + x0], e = cell_start_[row + x1 + 1];
                if (b < e) f(b, e);
            }
        } else {
            for (int z = std::max(c[2] - 1, 0); z <= std::min(c[2] + 1, dims_[2] - 1); ++z) {
                for (int y = std::max(c[1] - 1, 0); y <= std::min(c[1] + 1, dims_[1] - 1); ++y) {
                    const size_t row = (static_cast<size_t>(z) * dims_[1] + y) * dims_[0];
                    const uint32_t b = cell_start_[row + x0], e = cell_start_[row + x1 + 1];
                    if (b < e) f(b, e);
                }
            }
        }
    }

    /// Calls f(begin, end) for the ranges of sorted particles around x that can hold one within `radius`
    /// (m, at most the cell size; an infinite radius leaves every row whole) of x: for_each_range's rows, in
    /// the same order, each cut to the cells along x that the ball reaches, and left out where the ball does
    /// not reach the row. A particle left out is farther from x than radius (1 + 5e-6), a margin over the
    /// float rounding of the cell coordinates and of a caller's test |x - x_j|^2 < radius^2: such a test
    /// finds the same particles, in the same order, as over for_each_range's ranges, as long as the
    /// particles lie in the cells sort() put them in.
    template <class F>
    void for_each_range_within(const Vec<D>& x, float radius, F&& f) const {
        RowWindows w;
        row_windows(x, radius, w);
        for_each_range_in(w, f);
    }

    /// The cells of a point and, per row of the 3^D block around it (first[z offset + 1][y offset + 1]),
    /// the first and one-past cells along x that for_each_range_within visits (3D: three planes; 2D: one).
    struct RowWindows {
        int c[D];                             ///< The point's cell coordinates.
        int32_t first[D == 3 ? 3 : 1][4];     ///< First cell along x of each row.
        int32_t past[D == 3 ? 3 : 1][4];      ///< One past the last cell along x of each row.
    };
    /// The cut of for_each_range_within(x, radius, f), to visit with for_each_range_in() on this grid or
    /// on another of the same geometry (the fluid and the boundary grid share one).
    void row_windows(const Vec<D>& x, float radius, RowWindows& w) const {
        float u[D];  // x in cell units, as coord() makes it
        for (int a = 0; a < D; ++a) {
            u[a] = std::min((x[a] - origin_[a]) * inv_cell_, static_cast<float>(dims_[a]));
            w.c[a] = std::min(std::max(static_cast<int>(u[a]), 0), dims_[a] - 1);
        }
        // Squared distances (cell units, less the slack) from x to the bands of the rows below and above
        // along axis a: lower bounds of the particles' offsets along a in those rows.
        float below2[D] = {}, above2[D] = {};
        for (int a = 1; a < D; ++a) {
            const float lo = std::max(u[a] - static_cast<float>(w.c[a]) - slack_, 0.0f);
            const float hi = std::max(static_cast<float>(w.c[a] + 1) - u[a] - slack_, 0.0f);
            below2[a] = lo * lo;
            above2[a] = hi * hi;
        }
        const float reach = radius * inv_cell_;
        const f32x4 r2 = splat4(reach * reach * (1.0f + 1e-5f)), zero = splat4(0.0f);
        // Squared distances from x to the faces of its cell along x, less the slack: the cell on either side
        // is in reach of a row where that distance is below the ball's half-width there, i.e. where its
        // square is below w2 = r2 - d2 (no square root). Past the border cells there is no cell to add
        // (they hold the particles beyond the grid, and x's own cell is always visited where w2 > 0).
        const float left = std::max(u[0] - static_cast<float>(w.c[0]) - slack_, 0.0f);
        const float right = std::max(static_cast<float>(w.c[0] + 1) - u[0] - slack_, 0.0f);
        const f32x4 left2 = splat4(w.c[0] > 0 ? left * left : std::numeric_limits<float>::infinity());
        const f32x4 right2 = splat4(w.c[0] + 1 < dims_[0] ? right * right : std::numeric_limits<float>::infinity());
        const i32x4 own = splat4i(w.c[0]), own_past = splat4i(w.c[0] + 1);
        const f32x4 y2 = f32x4{below2[1], 0.0f, above2[1], 0.0f};  // lanes: rows y = c - 1, c, c + 1 (and unused)
        // The rows y = c - 1, c, c + 1 at squared offset dz2 along z, four lanes at a time; none where
        // d2 >= r2 (the row out of reach; NaN positions too: w2 is NaN).
        for (int k = 0; k < (D == 3 ? 3 : 1); ++k) {
            const float dz2 = D == 3 ? (k == 0 ? below2[D - 1] : k == 2 ? above2[D - 1] : 0.0f) : 0.0f;
            const f32x4 w2 = r2 - (y2 + splat4(dz2));
            const i32x4 f = own + (left2 < w2);         // a true comparison is -1: one cell lower
            i32x4 p = own_past - (right2 < w2);          // ... one cell higher
            const i32x4 reached = w2 > zero;
            p = (p & reached) | (f & ~reached);
            std::memcpy(w.first[k], &f, sizeof f);
            std::memcpy(w.past[k], &p, sizeof p);
        }
    }
    /// Calls f(begin, end) for the ranges of for_each_range_within with the cut `w` (row_windows()).
    template <class F>
    void for_each_range_in(const RowWindows& w, F&& f) const {
        const int y0 = std::max(w.c[1] - 1, 0), y1 = std::min(w.c[1] + 1, dims_[1] - 1);
        auto rows = [&](size_t plane, const int32_t* first, const int32_t* past) {
            for (int y = y0; y <= y1; ++y) {
                const size_t row = (plane + static_cast<size_t>(y)) * dims_[0];
                const int k = y - w.c[1] + 1;
                const uint32_t b = cell_start_[row + first[k]], e = cell_start_[row + past[k]];
                if (b < e) f(b, e);
            }
        };
        if constexpr (D == 2) {
            rows(0, w.first[0], w.past[0]);
        } else {
            for (int z = std::max(w.c[2] - 1, 0); z <= std::min(w.c[2] + 1, dims_[2] - 1); ++z) {
                const int k = z - w.c[2] + 1;
                rows(static_cast<size_t>(z) * dims_[1], w.first[k], w.past[k]);
            }
        }
    }

private:
    Vec<D> origin_{};
    float cell_size_ = 1.0f;
    float inv_cell_ = 1.0f;
    int dims_[D] = {};
    float slack_ = 0.0f;  // margin (cell units) of for_each_range_within's cuts
    std::vector<uint32_t> cell_start_;  // cell c holds sorted particles [cell_start_[c], cell_start_[c+1])
};

}  // namespace rivulet

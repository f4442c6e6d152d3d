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
//     // or, in a pass over the particles in cell order, the ranges gathered once per cell:
//     rivulet::NeighborRanges<2> ranges;
//     for (i ...) { grid.neighbor_ranges(x_i, ranges); ranges.for_each([&](uint32_t begin, uint32_t end) { ... }); }
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "math/vec.h"

namespace rivulet {

/// The contiguous ranges of cell-sorted particles in the 3^D cells around one cell, as
/// UniformGrid::neighbor_ranges() gathers them (at most one per row of three cells).
template <int D>
struct NeighborRanges {
    /// Rows of three cells in a neighbourhood, in each of the grid's two groups (UniformGrid::set_groups).
    static constexpr int kMaxRanges = 2 * (D == 3 ? 9 : 3);
    uint32_t cell = ~0u;  ///< The cell whose neighbourhood they cover (~0u: none yet).
    int count = 0;        ///< Number of ranges.
    uint32_t candidates = 0;  ///< Particles in all the ranges together.
    uint32_t begin[kMaxRanges];  ///< First particle of each range.
    uint32_t end[kMaxRanges];    ///< One past the last particle of each range.
    /// Calls f(begin, end) for each range, in the grid's order (the order of for_each_range).
    template <class F>
    void for_each(F&& f) const {
        for (int k = 0; k < count; ++k) f(begin[k], end[k]);
    }
};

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
        cells_ = cells;
        cell_start_.assign(groups_ * cells + 1, 0);
    }

    /// Sorts particles in `groups` (1 or 2) groups: keys cell_of(x) for the first group, cell_count() +
    /// cell_of(x) for the second, which then follows the first in the sorted order, and queries visit both
    /// (a distributed run's owned particles, then its ghosts). One group by default.
    void set_groups(int groups) {
        groups_ = static_cast<size_t>(groups);
        cell_start_.assign(groups_ * cells_ + 1, 0);
    }

    /// Number of cells.
    size_t cell_count() const { return cells_; }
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
                if (groups_ > 1) second_group(row + x0, row + x1 + 1, f);
            }
        } else {
            for (int z = std::max(c[2] - 1, 0); z <= std::min(c[2] + 1, dims_[2] - 1); ++z) {
                for (int y = std::max(c[1] - 1, 0); y <= std::min(c[1] + 1, dims_[1] - 1); ++y) {
                    const size_t row = (static_cast<size_t>(z) * dims_[1] + y) * dims_[0];
                    const uint32_t b = cell_start_[row + x0], e = cell_start_[row + x1 + 1];
                    if (b < e) f(b, e);
                    if (groups_ > 1) second_group(row + x0, row + x1 + 1, f);
                }
            }
        }
    }

    /// Fills `r` with the ranges for_each_range(x) visits, for x's cell, unless r holds them already (the
    /// same cell as its last fill): the particles of a cell share their neighbourhood, and in cell order
    /// they come one after another, so a pass over the particles walks the 3^(D-1) rows once per cell
    /// instead of once per particle. Ranges that touch (the end of one is the begin of the next: the cells
    /// between them are empty) are merged into one, which holds the same particles in the same order.
    void neighbor_ranges(const Vec<D>& x, NeighborRanges<D>& r) const {
        const uint32_t cell = cell_of(x);
        if (cell == r.cell) return;
        r.cell = cell;
        r.count = 0;
        r.candidates = 0;
        for_each_range(x, [&](uint32_t b, uint32_t e) {
            r.candidates += e - b;
            if (r.count > 0 && r.end[r.count - 1] == b) {
                r.end[r.count - 1] = e;
            } else {
                r.begin[r.count] = b;
                r.end[r.count] = e;
                ++r.count;
            }
        });
    }

private:
    // The second group's range of the cells [c0, c1) of one row.
    template <class F>
    void second_group(size_t c0, size_t c1, F& f) const {
        const uint32_t b = cell_start_[cells_ + c0], e = cell_start_[cells_ + c1];
        if (b < e) f(b, e);
    }

    Vec<D> origin_{};
    size_t cells_ = 0;   // cells of one group
    size_t groups_ = 1;  // see set_groups
    float cell_size_ = 1.0f;
    float inv_cell_ = 1.0f;
    int dims_[D] = {};
    // cell c of group g holds sorted particles [cell_start_[g cells_ + c], cell_start_[g cells_ + c + 1])
    std::vector<uint32_t> cell_start_;
};

}  // namespace rivulet

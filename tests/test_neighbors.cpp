// Uniform-grid neighbour search against brute force, 2D and 3D, random and degenerate inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <vector>

#include "neighbors/uniform_grid.h"

using namespace rivulet;

namespace {

template <int D>
void check_against_brute_force(std::vector<Vec<D>> x, float H, const Vec<D>& lower, const Vec<D>& upper) {
    UniformGrid<D> grid;
    grid.init(lower, upper, H);
    std::vector<uint32_t> order, keys;
    grid.sort(x.data(), x.size(), order, keys);
    // The sort is a permutation.
    std::vector<uint32_t> check = order;
    std::sort(check.begin(), check.end());
    for (size_t k = 0; k < check.size(); ++k) ASSERT_EQ(check[k], k);
    std::vector<Vec<D>> sorted(x.size());
    for (size_t k = 0; k < x.size(); ++k) sorted[k] = x[order[k]];
    // Sorted particles are in non-decreasing cell order.
    for (size_t k = 1; k < sorted.size(); ++k) ASSERT_LE(grid.cell_of(sorted[k - 1]), grid.cell_of(sorted[k]));
    for (size_t i = 0; i < sorted.size(); ++i) {
        std::set<uint32_t> found, expected;
        std::vector<uint32_t> in_order, cut_in_order;
        grid.for_each_range(sorted[i], [&](uint32_t b, uint32_t e) {
            for (uint32_t j = b; j < e; ++j)
                if (length_squared(sorted[i] - sorted[j]) < H * H) {
                    EXPECT_TRUE(found.insert(j).second) << "neighbour reported twice";
                    in_order.push_back(j);
                }
        });
        // The rows cut to the support: the same neighbours in the same order.
        grid.for_each_range_within(sorted[i], H, [&](uint32_t b, uint32_t e) {
            for (uint32_t j = b; j < e; ++j)
                if (length_squared(sorted[i] - sorted[j]) < H * H) cut_in_order.push_back(j);
        });
        ASSERT_EQ(cut_in_order, in_order) << "particle " << i;
        for (uint32_t j = 0; j < sorted.size(); ++j)
            if (length_squared(sorted[i] - sorted[j]) < H * H) expected.insert(j);
        ASSERT_EQ(found, expected) << "particle " << i;
    }
}

template <int D>
Vec<D> splat(float s) { return Vec<D>::splat(s); }

// for_each_range_within(q, radius) against brute force for query points q that need not be particles: the
// particles within radius of q (test |q - x_j|^2 < radius^2), each once, in for_each_range's order.
template <int D>
void check_cut_against_brute_force(std::vector<Vec<D>> x, const std::vector<Vec<D>>& queries, float cell, float radius,
                                   const Vec<D>& lower, const Vec<D>& upper) {
    UniformGrid<D> grid;
    grid.init(lower, upper, cell);
    std::vector<uint32_t> order, keys;
    grid.sort(x.data(), x.size(), order, keys);
    std::vector<Vec<D>> sorted(x.size());
    for (size_t k = 0; k < x.size(); ++k) sorted[k] = x[order[k]];
    const float r2 = radius * radius;
    for (size_t q = 0; q < queries.size(); ++q) {
        const Vec<D> xq = queries[q];
        std::vector<uint32_t> cut, full, brute;
        grid.for_each_range_within(xq, radius, [&](uint32_t b, uint32_t e) {
            for (uint32_t j = b; j < e; ++j)
                if (length_squared(xq - sorted[j]) < r2) cut.push_back(j);
        });
        grid.for_each_range(xq, [&](uint32_t b, uint32_t e) {
            for (uint32_t j = b; j < e; ++j)
                if (length_squared(xq - sorted[j]) < r2) full.push_back(j);
        });
        for (uint32_t j = 0; j < sorted.size(); ++j)
            if (length_squared(xq - sorted[j]) < r2) brute.push_back(j);
        ASSERT_EQ(cut, full) << "query " << q;
        std::vector<uint32_t> cut_set = cut;
        std::sort(cut_set.begin(), cut_set.end());
        ASSERT_EQ(cut_set, brute) << "query " << q;
        // An infinite radius leaves the rows whole.
        std::vector<uint32_t> whole;
        grid.for_each_range_within(xq, std::numeric_limits<float>::infinity(), [&](uint32_t b, uint32_t e) {
            for (uint32_t j = b; j < e; ++j)
                if (length_squared(xq - sorted[j]) < r2) whole.push_back(j);
        });
        ASSERT_EQ(whole, full) << "query " << q;
    }
}

// Points near the cell faces of a grid of cell size `cell` from 0: a face coordinate k cell plus an offset
// of up to a few ulps or up to 1e-4 cell, either side, on random axes; the rest uniform in [lo, hi).
template <int D>
std::vector<Vec<D>> near_faces(std::mt19937& rng, size_t n, float cell, float lo, float hi) {
    std::uniform_real_distribution<float> u(lo, hi), side(-1.0f, 1.0f);
    std::uniform_int_distribution<int> coin(0, 2), face(static_cast<int>(lo / cell), static_cast<int>(hi / cell));
    std::vector<Vec<D>> x(n);
    for (auto& p : x)
        for (int a = 0; a < D; ++a) {
            const int kind = coin(rng);
            const float f = static_cast<float>(face(rng)) * cell;
            p[a] = kind == 0 ? u(rng) : kind == 1 ? std::nextafter(f, side(rng) < 0 ? -1e9f : 1e9f) : f + side(rng) * 1e-4f * cell;
        }
    return x;
}

}  // namespace

TEST(NeighborSearch, Random2D) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<Vec<2>> x(2000);
    for (auto& p : x) p = Vec<2>{{u(rng), u(rng)}};
    check_against_brute_force<2>(x, 0.05f, splat<2>(0.0f), splat<2>(1.0f));
}

TEST(NeighborSearch, Random3D) {
    std::mt19937 rng(2);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<Vec<3>> x(3000);
    for (auto& p : x) p = Vec<3>{{u(rng), u(rng), u(rng)}};
    check_against_brute_force<3>(x, 0.1f, splat<3>(0.0f), splat<3>(1.0f));
}

TEST(NeighborSearch, AllInOneCell) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.50f, 0.52f);
    std::vector<Vec<3>> x(300);
    for (auto& p : x) p = Vec<3>{{u(rng), u(rng), u(rng)}};
    check_against_brute_force<3>(x, 0.1f, splat<3>(0.0f), splat<3>(1.0f));
    std::vector<Vec<2>> y(300);
    for (auto& p : y) p = Vec<2>{{u(rng), u(rng)}};
    check_against_brute_force<2>(y, 0.1f, splat<2>(0.0f), splat<2>(1.0f));
}

TEST(NeighborSearch, ParticlesOnCellBorders) {
    // A lattice whose spacing divides the cell size: many particles sit exactly on cell faces, and many
    // pairs sit exactly at distance H (which must not count: W(H) = 0).
    std::vector<Vec<2>> x;
    for (int j = 0; j <= 20; ++j)
        for (int i = 0; i <= 20; ++i) x.push_back(Vec<2>{{i * 0.05f, j * 0.05f}});
    check_against_brute_force<2>(x, 0.1f, splat<2>(0.0f), splat<2>(1.0f));
    std::vector<Vec<3>> y;
    for (int k = 0; k <= 8; ++k)
        for (int j = 0; j <= 8; ++j)
            for (int i = 0; i <= 8; ++i) y.push_back(Vec<3>{{i * 0.125f, j * 0.125f, k * 0.125f}});
    check_against_brute_force<3>(y, 0.25f, splat<3>(0.0f), splat<3>(1.0f));
}

TEST(NeighborSearch, OutsideGridIsClampedNotLost) {
    // Particles beyond the grid land in border cells; queries still find every true neighbour.
    std::vector<Vec<2>> x = {Vec<2>{{-0.3f, 0.5f}}, Vec<2>{{-0.29f, 0.5f}}, Vec<2>{{1.4f, 1.4f}}, Vec<2>{{0.5f, 0.5f}}};
    check_against_brute_force<2>(x, 0.1f, splat<2>(0.0f), splat<2>(1.0f));
}

TEST(NeighborSearch, EmptyDomain) {
    UniformGrid<3> grid;
    grid.init(splat<3>(0.0f), splat<3>(1.0f), 0.1f);
    std::vector<uint32_t> order, keys;
    grid.sort(nullptr, 0, order, keys);
    EXPECT_TRUE(order.empty());
    int calls = 0;
    grid.for_each_range(splat<3>(0.5f), [&](uint32_t, uint32_t) { ++calls; });
    EXPECT_EQ(calls, 0);
}

TEST(NeighborSearch, CutRowsFindExactlyTheBruteForceNeighbours) {
    // for_each_range_within's cut rows (radius = the cell size, and a smaller one) against brute force:
    // particles and queries random or within ulps of cell faces, some outside the grid (clamped cells),
    // and query points at exactly the radius from a particle along an axis and along a diagonal.
    std::mt19937 rng(7);
    const float cell = 0.1f;
    for (float radius : {cell, 0.6f * cell}) {
        std::vector<Vec<2>> x2 = near_faces<2>(rng, 1500, cell, -0.05f, 1.05f);
        std::vector<Vec<2>> q2 = near_faces<2>(rng, 600, cell, -0.15f, 1.15f);
        for (size_t k = 0; k < 50; ++k) {
            q2.push_back(x2[k] + Vec<2>{{radius, 0.0f}});
            q2.push_back(x2[k] + Vec<2>{{radius * 0.70710678f, radius * 0.70710678f}});
        }
        check_cut_against_brute_force<2>(x2, q2, cell, radius, splat<2>(0.0f), splat<2>(1.0f));
        std::vector<Vec<3>> x3 = near_faces<3>(rng, 3000, cell, -0.05f, 1.05f);
        std::vector<Vec<3>> q3 = near_faces<3>(rng, 600, cell, -0.15f, 1.15f);
        for (size_t k = 0; k < 50; ++k) {
            q3.push_back(x3[k] + Vec<3>{{0.0f, radius, 0.0f}});
            q3.push_back(x3[k] + Vec<3>{{radius * 0.57735027f, -radius * 0.57735027f, radius * 0.57735027f}});
        }
        check_cut_against_brute_force<3>(x3, q3, cell, radius, splat<3>(0.0f), splat<3>(1.0f));
    }
}

TEST(NeighborSearch, CutRowsAwayFromTheOrigin) {
    // A grid far from the origin (coordinates near 100 m, cells of 2 cm): the cut's margin covers the
    // coarser float rounding of the cell coordinates there.
    std::mt19937 rng(8);
    const float cell = 0.02f;
    const Vec<3> lower = splat<3>(100.0f), upper = splat<3>(100.4f);
    std::uniform_real_distribution<float> u(100.0f, 100.4f);
    std::vector<Vec<3>> x(3000), q(800);
    for (auto& p : x) p = Vec<3>{{u(rng), u(rng), u(rng)}};
    for (auto& p : q) p = Vec<3>{{u(rng), u(rng), u(rng)}};
    for (size_t k = 0; k < 200; ++k) {  // queries on cell faces
        const int f = static_cast<int>(k % 20);
        q[k][k % 3] = 100.0f + static_cast<float>(f) * cell;
    }
    check_cut_against_brute_force<3>(x, q, cell, cell, lower, upper);
}

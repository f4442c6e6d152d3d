// The corrected kernel gradient of J. Bonet & T.-S. L. Lok (1999), "Variational and momentum preservation
// aspects of Smooth Particle Hydrodynamic formulations", Computer Methods in Applied Mechanics and
// Engineering 180, 97-115: L_i grad W_ij with
//     L_i = M_i^-1,  M_i = sum_j V_j grad W_ij (x_j - x_i)^T + sum_b V_b grad W_ib (x_b - x_i)^T
// (fluid neighbours j with V_j = m / rho_j, wall particles b with their volumes), so that
// sum_j V_j (p_j - p_i) L_i grad W_ij is the gradient of any linear p. The projection solvers use it for
// their pressure force with solver.pressure_gradient = "corrected", in the pair form
// 0.5 (L_i + L_j) grad W_ij, whose pair forces stay equal and opposite; their density rate keeps the
// kernel's own gradient, the rate of the summation density they constrain (docs/solvers.md, Pressure
// gradient, has the measurements behind both choices and behind the blend below).
//
//     GradientCorrection<D> corr;
//     corr.build(world, list);                      // after NeighborList::build, every step
//     Vec<D> f = corr.apply(i, sum_of_pair_terms);  // L_i v
//     corr.apply4(j, g, lj_g);                      // L_j g for four neighbours j (their gradients g)
//     Vec<D> t = corr.pair_form(i, own, theirs, wall);  // sum_j c_ij 0.5 (L_i + L_j) grad W_ij + L_i wall
#pragma once
#include <cstdint>
#include <vector>

#include "math/simd.h"
#include "math/vec.h"
#include "parallel/halo.h"
#include "solvers/neighbor_list.h"
#include "world.h"

namespace rivulet {

/// L_i is blended from I to M_i^-1 as det M_i rises from kCorrectionBlendLow to kCorrectionBlendHigh:
/// I + w (M_i^-1 - I), w = (det M_i - low) / (high - low) clamped to [0, 1]. A particle whose support the
/// fluid and the walls do not fill (a free surface, a splash) keeps the kernel's gradient, whose M_i^-1
/// would amplify the force from its filled side and gain energy; inside a settled liquid det M_i is near 1 and
/// the correction is whole. The blend keeps L_i continuous as a particle's support fills.
/// Measurements: docs/solvers.md, Pressure gradient.
inline constexpr double kCorrectionBlendLow = 0.6;
inline constexpr double kCorrectionBlendHigh = 0.9;

/// The correction matrices L_i of every fluid particle (owned and ghosts) for one step.
template <int D>
class GradientCorrection {
public:
    /// Computes L_i for the owned particles from the lists' positions and densities, and the ghosts' from
    /// their owners (collective under MPI).
    void build(World<D>& w, const NeighborList<D>& list) {
        const size_t n = w.owned_count();
        for (auto& part : parts_) part.resize(w.fluid.size());
        const float m = w.c.mass;
        constexpr int K = D * (D + 1) / 2;  // the upper triangle, row by row
        parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
            // M_i = -sum_j V_j grad W_ij x_ij^T (grad W_ij = x_ij F_ij: symmetric), four pairs at a time from
            // the kept gradients and the gathered positions; the walls' from their x_ib and F_ib.
            list.for_fluid4_in(b, e, [&](size_t i, auto&& each) {
                f32x4 acc[K] = {};
                f32x4 xi[D];
                for (int d = 0; d < D; ++d) xi[d] = splat4(w.fluid.x[i][d]);
                each([&](const uint32_t* j, const f32x4 (&g)[D]) {
                    f32x4 xj[D];
                    gather4<D>(w.fluid.x.data(), j, xj);
                    const f32x4 v = splat4(-m) / gather4(w.fluid.rho.data(), j);
                    int k = 0;
                    for (int a = 0; a < D; ++a) {
                        const f32x4 vg = v * g[a];
                        for (int c = a; c < D; ++c) acc[k++] += vg * (xi[c] - xj[c]);
                    }
                });
                w.for_each_listed_boundary_pair4(i, [&](const uint32_t* k4, const f32x4 (&dx)[D], f32x4 f) {
                    const f32x4 v = -gather4(w.boundary.volume.data(), k4) * f;
                    int k = 0;
                    for (int a = 0; a < D; ++a) {
                        const f32x4 vd = v * dx[a];
                        for (int c = a; c < D; ++c) acc[k++] += vd * dx[c];
                    }
                });
                double M[D][D] = {};
                int k = 0;
                for (int a = 0; a < D; ++a)
                    for (int c = a; c < D; ++c) M[a][c] = sum4(acc[k++]);
                store(i, M);
            });
        });
        for (auto& part : parts_) exchange_ghosts(w.halo(), part);
    }

    /// L_i v.
    Vec<D> apply(size_t i, const Vec<D>& v) const {
        float L[D][D];
        unpack(i, L);
        Vec<D> r{};
        for (int a = 0; a < D; ++a)
            for (int c = 0; c < D; ++c) r[a] += L[a][c] * v[c];
        return r;
    }

    /// A pressure term in the corrected pair form, sum_j c_ij 0.5 (L_i + L_j) grad W_ij + L_i wall, from
    /// own = sum_j c_ij grad W_ij and theirs = sum_j c_ij L_j grad W_ij: L_i (0.5 own + wall) + 0.5 theirs.
    Vec<D> pair_form(size_t i, const Vec<D>& own, const Vec<D>& theirs, const Vec<D>& wall = {}) const {
        return apply(i, own * 0.5f + wall) + theirs * 0.5f;
    }

    /// out = L_j g lane by lane, for the four particles j[0..3] and their four gradients g (per axis).
    void apply4(const uint32_t* j, const f32x4 (&g)[D], f32x4 (&out)[D]) const {
        if constexpr (D == 2) {
            f32x4 c[3];  // L_xx, L_yy, L_xy
            gather4<3>(parts_[0].data(), j, c);
            out[0] = c[0] * g[0] + c[2] * g[1];
            out[1] = c[2] * g[0] + c[1] * g[1];
        } else {
            f32x4 d[3], o[3];  // diagonal, then L_xy, L_xz, L_yz
            gather4<3>(parts_[0].data(), j, d);
            gather4<3>(parts_[1].data(), j, o);
            out[0] = d[0] * g[0] + o[0] * g[1] + o[1] * g[2];
            out[1] = o[0] * g[0] + d[1] * g[1] + o[2] * g[2];
            out[2] = o[1] * g[0] + o[2] * g[1] + d[2] * g[2];
        }
    }

    /// Bytes held.
    size_t memory_bytes() const {
        size_t bytes = 0;
        for (const auto& part : parts_) bytes += part.capacity() * sizeof(Padded<Vec<3>>);
        return bytes;
    }

private:
    // Inverts the symmetric M (upper triangle filled), blends it with I (kCorrectionBlendLow/High) and stores
    // it at i.
    void store(size_t i, const double (&M)[D][D]) {
        double L[D][D] = {};
        double det;
        if constexpr (D == 2) {
            det = M[0][0] * M[1][1] - M[0][1] * M[0][1];
            L[0][0] = M[1][1] / det;
            L[1][1] = M[0][0] / det;
            L[0][1] = -M[0][1] / det;
        } else {
            const double a = M[0][0], b = M[0][1], c = M[0][2], d = M[1][1], e = M[1][2], f = M[2][2];
            const double A = d * f - e * e, B = c * e - b * f, C = b * e - c * d;
            det = a * A + b * B + c * C;
            L[0][0] = A / det;
            L[0][1] = B / det;
            L[0][2] = C / det;
            L[1][1] = (a * f - c * c) / det;
            L[1][2] = (b * c - a * e) / det;
            L[2][2] = (a * d - b * b) / det;
        }
        const double w = det >= kCorrectionBlendHigh ? 1.0
                         : det > kCorrectionBlendLow ? (det - kCorrectionBlendLow) / (kCorrectionBlendHigh - kCorrectionBlendLow)
                                                     : 0.0;
        for (int r = 0; r < D; ++r)
            for (int c = r; c < D; ++c) {
                const double identity = r == c ? 1.0 : 0.0;
                L[r][c] = w > 0.0 ? identity + w * (L[r][c] - identity) : identity;  // det M ~ 0: L is not finite
            }
        if constexpr (D == 2) {
            parts_[0][i].v = Vec<3>{float(L[0][0]), float(L[1][1]), float(L[0][1])};
        } else {
            parts_[0][i].v = Vec<3>{float(L[0][0]), float(L[1][1]), float(L[2][2])};
            parts_[1][i].v = Vec<3>{float(L[0][1]), float(L[0][2]), float(L[1][2])};
        }
    }

    void unpack(size_t i, float (&L)[D][D]) const {
        const Vec<3> p = parts_[0][i].v;
        if constexpr (D == 2) {
            L[0][0] = p[0];
            L[1][1] = p[1];
            L[0][1] = L[1][0] = p[2];
        } else {
            const Vec<3> o = parts_[1][i].v;
            L[0][0] = p[0];
            L[1][1] = p[1];
            L[2][2] = p[2];
            L[0][1] = L[1][0] = o[0];
            L[0][2] = L[2][0] = o[1];
            L[1][2] = L[2][1] = o[2];
        }
    }

    // 2D: (L_xx, L_yy, L_xy); 3D: the diagonal, then (L_xy, L_xz, L_yz). 16 B entries for gather4's transpose.
    std::vector<Padded<Vec<3>>> parts_[D == 2 ? 1 : 2];
};

}  // namespace rivulet

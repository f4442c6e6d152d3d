// Pressure boundaries for the pressure-projection solvers (PCISPH, IISPH): boundary particles carry a
// pressure of their own, extrapolated from the fluid around them, instead of mirroring each fluid
// particle's pressure.
//   S. Band, C. Gissler, M. Ihmsen, J. Cornelis, A. Peer and M. Teschner (2018), "Pressure boundaries for
//   implicit incompressible SPH", ACM Transactions on Graphics 37(2), 14: boundary samples get physically
//   meaningful pressures that are part of the pressure solve (recomputed from the fluid unknowns in every
//   iteration).
// The extrapolation is the simpler Shepard form of S. Adami, X. Y. Hu and N. A. Adams (2012), "A generalized
// wall boundary condition for smoothed particle hydrodynamics", J. Comput. Phys. 231(21), 7057-7075, eq. 27
// for static walls:
//   p_b = max(0, (sum_f p_f W_bf + rho0 g . sum_f (x_b - x_f) W_bf) / sum_f W_bf),
// the sums over the fluid particles f within the support of b. The pressure force on fluid particle i is
// then the symmetric pair force with the boundary particle's own pressure,
//   a_i -= sum_b psi_b (p_i + p_b) / rho_i^2 grad W_ib,   psi_b = rho0 V_b (Akinci et al. 2012),
// which for p_b = p_i is the mirrored-pressure force. Why: the symmetric SPH force on a layer depends on
// the pressures of the layers above and below it; with p_b = p_i the floor layer must carry twice the
// pressure step of one layer, with p_b = p_f + rho0 g dy it carries one (docs/solvers.md, Known gaps).
//
//     PressureBoundary<D> pb;
//     pb.build(world);            // once per step, after the neighbour lists (World::compute_density)
//     pb.update(world.fluid.p, world.halo());   // whenever the fluid pressures changed (every iteration)
//     pb.pressure(b);             // p_b (Pa) of a boundary neighbour b of some fluid particle
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "parallel/halo.h"
#include "world.h"

namespace rivulet {

/// Boundary particle pressures extrapolated from the fluid (Band et al. 2018; Adami et al. 2012 form).
template <int D>
class PressureBoundary {
public:
    /// Lists the (fluid, boundary) pairs of the world's current neighbour lists with their kernel weights
    /// and precomputes, per boundary particle that has fluid neighbours, sum_f W_bf and the hydrostatic
    /// part rho0 g . sum_f (x_b - x_f) W_bf. Serial (the pairs are few: only fluid next to walls), in fluid
    /// order, so the sums do not depend on the thread count.
    void build(const World<D>& w) {
        const size_t nb = w.boundary.size();
        weight_sum_.assign(nb, 0.0f);
        head_.assign(nb, 0.0f);
        numerator_.assign(nb, 0.0f);
        pressure_.assign(nb, 0.0f);
        pair_fluid_.clear();
        pair_boundary_.clear();
        pair_weight_.clear();
        active_.clear();
        const Kernel<D>& W = w.c.kernel;
        const float rho0 = w.c.rest_density;
        const Vec<D> g = w.c.gravity;
        for (size_t i = 0; i < w.fluid.size(); ++i) {
            w.for_each_listed_boundary_neighbor(i, [&](uint32_t b, const Vec<D>& xib, float r2) {
                const float wk = W.value(std::sqrt(r2));
                if (wk <= 0.0f) return;
                if (weight_sum_[b] == 0.0f) active_.push_back(b);
                weight_sum_[b] += wk;
                head_[b] -= rho0 * dot(g, xib) * wk;  // x_b - x_f = -xib
                pair_fluid_.push_back(static_cast<uint32_t>(i));
                pair_boundary_.push_back(b);
                pair_weight_.push_back(wk);
            });
        }
    }

    /// p_b from the fluid pressures p (Pa, in the world's fluid order, ghosts' entries current). In a
    /// distributed run (`halo`) a wall particle's sums are whole only on the rank whose subdomain holds it
    /// (its fluid neighbours are that rank's particles and ghosts): the wall particles near this subdomain
    /// that other ranks hold get their p_b from there (exchange_boundary_ghosts).
    void update(const std::vector<float>& p, Halo<D>* halo = nullptr) {
        for (uint32_t b : active_) numerator_[b] = head_[b];
        for (size_t k = 0; k < pair_fluid_.size(); ++k) numerator_[pair_boundary_[k]] += pair_weight_[k] * p[pair_fluid_[k]];
        for (uint32_t b : active_) pressure_[b] = std::max(0.0f, numerator_[b] / weight_sum_[b]);
        exchange_boundary_ghosts(halo, pressure_);
    }

    /// Pressure (Pa) of boundary particle b (0 for one without fluid neighbours).
    float pressure(uint32_t b) const { return pressure_[b]; }

    /// Bytes held.
    size_t memory_bytes() const {
        return (weight_sum_.capacity() + head_.capacity() + numerator_.capacity() + pressure_.capacity() +
                pair_weight_.capacity()) * sizeof(float) +
               (pair_fluid_.capacity() + pair_boundary_.capacity() + active_.capacity()) * sizeof(uint32_t);
    }

private:
    std::vector<float> weight_sum_, head_, numerator_, pressure_;  // per boundary particle
    std::vector<uint32_t> pair_fluid_, pair_boundary_;             // listed (fluid, boundary) pairs
    std::vector<float> pair_weight_;                               // W_bf of each pair
    std::vector<uint32_t> active_;                                 // boundary particles with fluid neighbours
};

}  // namespace rivulet

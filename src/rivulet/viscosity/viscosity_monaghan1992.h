// Artificial viscosity: Monaghan (1992), "Smoothed particle hydrodynamics", Annu. Rev. Astron.
// Astrophys. 30, eq. (4.1)-(4.2), the linear (alpha) term only:
//   Pi_ij = -alpha c h mu_ij / rho_bar_ij  when v_ij . x_ij < 0, else 0,
//   mu_ij = v_ij . x_ij / (|x_ij|^2 + eps h^2), eps = 0.01,
//   a_i  -= sum_j m_j Pi_ij grad W_ij.
// It only acts on approaching pairs and conserves linear and angular momentum.
#pragma once
#include "math/vec.h"

namespace rivulet {

/// Pi_ij of Monaghan's artificial viscosity (m^5 / (kg s^2)), for pair offset xij = x_i - x_j, relative
/// velocity vij = v_i - v_j, smoothing length h, coefficient alpha, sound speed c and mean density.
template <int D>
inline float artificial_viscosity_pi(const Vec<D>& xij, const Vec<D>& vij, float r2, float h, float alpha,
                                     float c, float rho_mean) {
    const float vx = dot(vij, xij);
    if (vx >= 0.0f) return 0.0f;
    const float mu = h * vx / (r2 + 0.01f * h * h);
    return -alpha * c * mu / rho_mean;
}

}  // namespace rivulet

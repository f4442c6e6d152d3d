// Laminar viscosity: Morris, Fox & Zhu (1997), "Modeling low Reynolds number incompressible flows using
// SPH", J. Comput. Phys. 136, eq. (8):
//   a_i += sum_j m_j (mu_i + mu_j) / (rho_i rho_j) * (x_ij . grad W_ij) / (|x_ij|^2 + 0.01 h^2) * v_ij
// with dynamic viscosity mu = rho nu, so (mu_i + mu_j)/(rho_i rho_j) = nu (rho_i + rho_j)/(rho_i rho_j).
#pragma once
#include "math/vec.h"

namespace rivulet {

/// Acceleration on i from j for kinematic viscosity nu (m^2/s); mj in kg (kg/m in 2D).
template <int D>
inline Vec<D> laminar_viscosity_morris1997(const Vec<D>& xij, const Vec<D>& vij, const Vec<D>& grad_w, float r2,
                                           float h, float nu, float mj, float rho_i, float rho_j) {
    const float s = mj * nu * (rho_i + rho_j) / (rho_i * rho_j) * dot(xij, grad_w) / (r2 + 0.01f * h * h);
    return vij * s;
}

}  // namespace rivulet

// XSPH velocity smoothing: Monaghan (1989), "On the problem of penetration in particle methods",
// J. Comput. Phys. 82. Particles are moved with v_i + eps sum_j (m_j / rho_bar_ij) (v_j - v_i) W_ij,
// which keeps the flow orderly without changing the momentum equation.
#pragma once
#include "math/vec.h"

namespace rivulet {

/// Contribution of neighbour j to particle i's XSPH velocity correction (m/s), before multiplying by eps.
template <int D>
inline Vec<D> xsph_term(const Vec<D>& vji, float w, float mj, float rho_i, float rho_j) {
    return vji * (2.0f * mj * w / (rho_i + rho_j));
}

}  // namespace rivulet

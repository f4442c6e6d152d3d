// The stability bound of the projection solvers' relaxed Jacobi iterations, from the rest lattice.
//
//     JacobiRelaxation<3> relaxation;                   // a solver keeps one
//     const float omega = relaxation(0.5f, KernelType::cubic_spline, 2.75);   // IISPH's 0.5 -> 0.34
//
// A relaxed Jacobi iteration x <- x + omega D^-1 (b - A x) converges only while omega lambda_max < 2, with
// lambda_max the largest eigenvalue of D^-1 A. For the projection solvers' pressure systems (the divergence
// of the symmetric pressure gradient, D G, with its diagonal sum_j |grad W_ij|^2 + |sum_j grad W_ij|^2) on a
// rest lattice the eigenvectors are plane waves, and for the wave vector k
//
//     lambda(k) = |sum_j sin(k . x_j) grad W_j|^2 / sum_j |grad W_j|^2   (sum over the lattice sites x_j != 0)
//
// The wave's gradients add up coherently over more neighbours as the support grows, so lambda_max grows
// with it: for the cubic spline 2.15 (2D) and 2.82 (3D) at support ratio 2, 3.20 and 5.82 at 2.75. A
// solver's own relaxation is lowered to kJacobiProductLimit / lambda_max where it would exceed that
// (docs/solvers.md, Relaxation and support).
#pragma once

#include <algorithm>

#include "kernels/kernel.h"

namespace rivulet {

/// lambda_max of D^-1 (D G) on the square rest lattice of unit spacing, for a kernel of the given type with
/// support radius `support_ratio` spacings (dimensionless): the largest lambda(k) above over the wave vectors
/// of the lattice's Brillouin zone (a scan refined around its maximum).
template <int D>
double rest_lattice_jacobi_bound(KernelType type, double support_ratio);

/// The largest omega lambda_max a solver's relaxation is given: 1% inside the limit 2. DFSPH's 0.7 in 3D at
/// support ratio 2 runs at 0.7 x 2.816 = 1.971, inside it.
inline constexpr double kJacobiProductLimit = 1.98;

/// A solver's relaxation `omega` for a kernel at `support_ratio`, lowered to kJacobiProductLimit / lambda_max
/// where omega lambda_max would exceed it. lambda_max is computed again only when the kernel type or the
/// support ratio changes (a solver keeps one of these and asks it every step).
template <int D>
class JacobiRelaxation {
public:
    /// min(omega, kJacobiProductLimit / lambda_max) in float, as the solvers use it.
    float operator()(float omega, KernelType type, double support_ratio) {
        if (type != type_ || support_ratio != ratio_) {
            type_ = type;
            ratio_ = support_ratio;
            bound_ = rest_lattice_jacobi_bound<D>(type, support_ratio);
        }
        return bound_ > 0.0 ? std::min(omega, static_cast<float>(kJacobiProductLimit / bound_)) : omega;
    }

private:
    KernelType type_ = KernelType::cubic_spline;
    double ratio_ = -1.0;
    double bound_ = 0.0;
};

}  // namespace rivulet

// Surface tension after N. Akinci, G. Akinci & M. Teschner (2013), "Versatile surface tension and adhesion
// for SPH fluids", ACM Transactions on Graphics 32(6), 182 (SIGGRAPH Asia): cohesion between particle
// pairs plus a curvature force that minimises the surface area, both from the same coefficient gamma
// (`fluid.surface_tension`). Solver-independent: World::compute_non_pressure_accelerations calls it when the
// coefficient is positive.
#pragma once
#include <vector>

#include "math/vec.h"

namespace rivulet {

template <int D>
class World;

/// Akinci et al. (2013) cohesion kernel C(r) with support radius H (eq. 2; 1/m^3 in 3D, 1/m^2 in 2D). The
/// 2D normalisation is chosen so that the integral of C over the plane equals the 3D kernel's integral over
/// space.
template <int D>
float cohesion_kernel_akinci2013(float r, float H);

/// Adds the surface-tension acceleration of every owned fluid particle to world.fluid.a (distributed: the
/// ghosts' normals come from their owners):
///     n_i = H sum_j (m / rho_j) grad W_ij                                   (eq. 4, the "surface normal")
///     a_i -= gamma sum_j K_ij [ m C(|x_ij|) x_ij / |x_ij| + (n_i - n_j) ],  K_ij = 2 rho0 / (rho_i + rho_j)
/// (eqs. 1, 5, 6; forces per unit mass). Needs world.fluid.rho of the current positions (the ghosts' too).
/// `normals` is scratch space, resized to the particle count.
template <int D>
void add_surface_tension_akinci2013(World<D>& world, std::vector<Vec<D>>& normals);

}  // namespace rivulet

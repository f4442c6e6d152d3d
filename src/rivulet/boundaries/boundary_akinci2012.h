// Boundary handling after Akinci, Ihmsen, Akinci, Solenthaler & Teschner (2012), "Versatile rigid-fluid
// coupling for incompressible SPH", ACM TOG 31(4). Walls and obstacles are sampled with static particles;
// each gets the volume V_b = 1 / sum_k W(x_b - x_k) over its boundary neighbours (self included), so an
// irregular or dense sampling contributes the right amount: a fluid particle sees density
// rho0 V_b W_ib and a pressure force from each boundary neighbour.
//
// Sampling is the library's job: the closed domain box gets `layers` layers of particles outside each
// wall (enough to fill the kernel support), obstacles get a shell of the same thickness inside their
// surface. The fluid stays outside obstacles by half a spacing, as it stays off the walls.
#pragma once
#include <vector>

#include "math/vec.h"
#include "simulation_def.h"

namespace rivulet {

/// Particles filling `layers` layers outside every wall of the box [lower, upper], spaced about
/// `spacing` (spacing along each wall is adjusted so the wall length is a whole number of spacings).
template <int D>
std::vector<Vec<D>> sample_box_walls(const Vec<D>& lower, const Vec<D>& upper, float spacing, int layers);

/// Particles in a shell `layers` spacings thick just inside an obstacle's surface.
template <int D>
std::vector<Vec<D>> sample_obstacle(const ObstacleDef& obstacle, float spacing, int layers);

/// Signed distance from x to the obstacle's surface (negative inside), in metres.
template <int D>
float obstacle_signed_distance(const ObstacleDef& obstacle, const Vec<D>& x);

}  // namespace rivulet

// Boundary handling after Akinci, Ihmsen, Akinci, Solenthaler & Teschner (2012), "Versatile rigid-fluid
// coupling for incompressible SPH", ACM TOG 31(4). Walls and obstacles are sampled with static particles;
// each gets the volume V_b = 1 / sum_k W(x_b - x_k) over its boundary neighbours (self included), so an
// irregular or dense sampling contributes the right amount: a fluid particle sees density
// rho0 V_b W_ib and a pressure force from each boundary neighbour.
//
// Sampling is the library's job: the closed domain box gets `layers` layers of particles outside each
// wall (enough to fill the kernel support), obstacles get a shell of the same thickness inside their
// surface (meshes and polygons: mesh_obstacle_jacobson2013.h). The fluid stays outside obstacles by half a spacing, as it stays off the walls.
#pragma once
#include <vector>

#include "boundaries/mesh_obstacle_jacobson2013.h"
#include "math/vec.h"
#include "simulation_def.h"

namespace rivulet {

/// Particles filling `layers` layers outside every wall of the box [lower, upper], spaced about
/// `spacing` (spacing along each wall is adjusted so the wall length is a whole number of spacings).
template <int D>
std::vector<Vec<D>> sample_box_walls(const Vec<D>& lower, const Vec<D>& upper, float spacing, int layers);

/// An obstacle ready for repeated queries (a mesh or polygon is transformed and oriented once).
template <int D>
class ObstacleShape {
public:
    /// Prepares `obstacle`, which must be valid (validate_def); it must outlive the shape.
    explicit ObstacleShape(const ObstacleDef& obstacle);

    /// Signed distance from x to the obstacle's surface (negative inside), in metres.
    float signed_distance(const Vec<D>& x) const;

    /// Particles in a shell `layers` spacings thick just inside the obstacle's surface.
    std::vector<Vec<D>> sample(float spacing, int layers) const;

private:
    const ObstacleDef* def_;
    SurfaceObstacle<D> surface_;  // mesh and polygon only
};

/// The prepared shapes of every obstacle of a definition.
template <int D>
std::vector<ObstacleShape<D>> obstacle_shapes(const std::vector<ObstacleDef>& obstacles);

}  // namespace rivulet

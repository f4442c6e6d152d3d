// Mesh (3D) and polygon (2D) obstacles: a closed surface given as triangles or as a polygon's edges.
// Inside or outside from the generalized winding number of Jacobson, Kavan & Sorkine-Hornung (2013),
// "Robust inside-outside segmentation using generalized winding numbers", ACM TOG 32(4): the sum of the
// solid angles the triangles subtend (Van Oosterom & Strackee 1983) over 4 pi, 1 inside and 0 outside a
// closed surface; in 2D the same with the angles the edges subtend. Distance: the nearest face (closest
// point on a triangle as in Ericson 2004, Real-Time Collision Detection, 5.1.5).
//
// Sampling: each layer k = 0, 1, ... at depth (k + 1/2) spacing is the surface moved inwards along the face
// normals, each face covered by a square lattice of the spacing in its plane (one lattice per plane, so
// coplanar faces share it, at half-spacing offsets as the fluid's); a candidate is kept where it really lies
// at that depth (not past another face) and no kept particle is within 0.95 spacing (greedy Poisson-disk
// selection, Cook 1986), which removes the doubles where faces meet. A lattice filling the solid at the
// spacing then fills what the moved faces do not reach (behind concave edges). Every step runs in a fixed
// order: the same particles every run.
#pragma once
#include <string>
#include <vector>

#include "math/vec.h"
#include "simulation_def.h"

namespace rivulet {

/// A mesh or polygon obstacle's surface in world coordinates, oriented outwards, ready for queries.
template <int D>
struct SurfaceObstacle {
    std::vector<Vec<D>> corners;  ///< D corners per face: triangles (3D) or edges (2D), counter-clockwise seen from outside.
    std::vector<Vec<D>> normals;  ///< Outward unit normal of each face.
    Vec<D> lower;                 ///< Lower corner of the bounding box (m).
    Vec<D> upper;                 ///< Upper corner of the bounding box (m).
};

/// A mesh obstacle's vertices in world coordinates: scaled, rotated about x, then y, then z, translated.
std::vector<Vec3d> mesh_world_vertices(const ObstacleDef& obstacle);

/// Bounding box of a mesh or polygon obstacle in world coordinates; false when it has no corners.
bool surface_bounds(const ObstacleDef& obstacle, Vec3d& lower, Vec3d& upper);

/// Area (3D, m^2) or perimeter (2D, m) of a mesh or polygon obstacle's surface.
double surface_measure(const ObstacleDef& obstacle);

/// What is wrong with a mesh or polygon obstacle's geometry in a scene of `dimension` ("" when valid): the
/// wrong dimension, a polygon with too few points, zero-length edges, no area or crossing edges, a mesh
/// without triangles, with degenerate (zero-area) triangles, open or non-manifold edges, inconsistently
/// oriented triangles or no volume.
std::string surface_problem(const ObstacleDef& obstacle, int dimension);

/// The world-space surface of a valid mesh (D = 3) or polygon (D = 2) obstacle.
template <int D>
SurfaceObstacle<D> make_surface_obstacle(const ObstacleDef& obstacle);

/// Signed distance from x to the surface (negative inside), in metres.
template <int D>
float surface_signed_distance(const SurfaceObstacle<D>& surface, const Vec<D>& x);

/// Particles about `spacing` apart in a shell `layers` spacings thick inside the surface (see above).
template <int D>
std::vector<Vec<D>> sample_surface_obstacle(const SurfaceObstacle<D>& surface, float spacing, int layers);

}  // namespace rivulet

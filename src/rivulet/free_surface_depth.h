// Depth below the free surface, per particle: the hydrostatic part rho0 |g| depth that the dynamic-pressure
// view (Field::dynamic_pressure) takes off the pressure.
//
//   std::vector<float> depth(n);
//   free_surface_depths<2>(x, n, Vec<2>{0.0f, 1.0f}, spacing, depth.data());
//   // p_dynamic_i = p_i - rho0 |g| depth[i]
#pragma once
#include <cstddef>

#include "math/vec.h"

namespace rivulet {

/// Fills depth[i] (m) for the n points x: the points are binned into columns one `spacing` wide across `up`
/// (a unit vector against gravity); in each column, ordered by height along `up`, a gap of more than
/// kSurfaceRunGap spacings starts a new run (a drop above the liquid is a run of its own, and so is the
/// liquid under it); a point's depth is the height of its run's top point plus spacing / 2 (the surface
/// lies half a spacing above the top particle) minus its own height.
template <int D>
void free_surface_depths(const Vec<D>* x, size_t n, const Vec<D>& up, float spacing, float* depth);

/// Largest gap between consecutive points of one column, in spacings, that still counts as the same liquid.
constexpr float kSurfaceRunGap = 2.0f;

}  // namespace rivulet

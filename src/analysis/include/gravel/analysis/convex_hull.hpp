// analysis: the convex hull of points (CGAL's convex_hull_3, the only CGAL in this module, behind plain
// types) and the volume of the hull of equal spheres about them, by Steiner's formula.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "gravel/core/vec3.hpp"

namespace gravel::analysis {

/// The convex hull of a point set K and the quantities of Steiner's formula for K + ball(r):
/// V(r) = volume + area r + edge_term r^2 + (4/3) pi r^3, where edge_term = sum over the hull's edges of
/// length x (angle between the outward normals of its two faces) / 2. Lower dimensions are included: one
/// point (all zero), a segment of length L (edge_term = pi L), a flat polygon (area twice its area, its
/// rim's edges at angle pi).
struct ConvexHull {
  double volume = 0.0;                // m^3
  double area = 0.0;                  // m^2
  double edge_term = 0.0;             // m
  std::vector<std::size_t> vertices;  // indices of the input points on the hull, ascending

  /// The volume of the hull inflated by r: for spheres of radius r about the points, the volume of the
  /// convex hull of the spheres themselves (exact).
  [[nodiscard]] double inflated_volume(double r) const;
};

/// Exact predicates (CGAL's Epick kernel): lattice points on the hull's faces are handled. Empty input:
/// an empty hull. The vertices are always the same, but CGAL triangulates flat faces with many points
/// (a lattice's) differently from call to call on the same input, so the sums may differ in the last bits
/// (measured: 1104.9722000490947 to ...954 on one 64-point hull).
[[nodiscard]] ConvexHull convex_hull(std::span<const Vec3> points);

}  // namespace gravel::analysis

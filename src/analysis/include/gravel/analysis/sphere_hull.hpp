// analysis: the convex hull of a set of spheres (convex_hull.hpp on their centres, inflated by Steiner's
// formula), computable from parts: the hull of a union is the hull of its parts' hull vertices, so each
// rank reduces its own spheres to those on their hull and only those are gathered.
#pragma once

#include <vector>

#include "gravel/core/vec3.hpp"

namespace gravel::analysis {

struct Spheres {
  std::vector<Vec3> centres;  // m
  std::vector<double> radii;  // m
  void add(const Vec3& centre, double radius) { centres.push_back(centre), radii.push_back(radius); }
};

/// Those spheres of `s` whose centres are vertices of the convex hull of all its centres (a few: all).
[[nodiscard]] Spheres on_hull(const Spheres& s);

/// The volume of the convex hull of the spheres: the hull of their centres, taken in position order (so
/// that its rounding does not depend on the input's order), inflated by the mean radius of the spheres on
/// it (Steiner's formula; exact for spheres of one radius) [m^3]. Zero for no spheres.
[[nodiscard]] double hull_volume(const Spheres& s);

}  // namespace gravel::analysis

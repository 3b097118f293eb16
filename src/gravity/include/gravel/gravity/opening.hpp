// gravity: the one opening criterion (PHYSICS.md §4.1), used by the gravity walk and by the export of tree
// data to other ranks. Nothing else decides whether a cell's multipoles may stand in for its particles.
#pragma once

#include <cmath>

#include "gravel/tree/box.hpp"
#include "gravel/tree/cell.hpp"

namespace gravel::gravity {

/// pkdgrav's opening radius: r_open = max(b_max, 2 b_max / (sqrt(3) theta)), b_max being the largest
/// distance of a cell particle from the cell's centre of mass.
[[nodiscard]] inline double opening_radius(double b_max, double theta) {
  return std::max(b_max, 2.0 * b_max / (std::sqrt(3.0) * theta));
}

/// Whether `cell`'s multipole expansion may be used for every particle in `box` (whose particles have radii
/// up to `box_max_radius`): the cell's opening sphere (centre of mass, `r_open`) misses the box, and no
/// pair of spheres can overlap (the spline softening, 2h = R_i + R_j, is then exactly Newtonian for every
/// pair).
[[nodiscard]] inline bool accept(const tree::Cell& cell, double r_open, const tree::Box& box,
                                 double box_max_radius) {
  const double d2 = box.distance_squared(cell.com);
  if (d2 <= r_open * r_open) return false;
  const double reach = cell.b_max + cell.max_radius + box_max_radius;
  return d2 > reach * reach;
}

}  // namespace gravel::gravity

// Test support: checks of sphere packings that do not use the code under test — the exact volume of a
// sphere's part inside a ball, and the smallest surface gap by a sweep over x-sorted spheres (not the
// handoff module's cell grid).
#pragma once

#include <algorithm>
#include <cstddef>
#include <limits>
#include <numeric>
#include <vector>

#include "gravel/particles/particle_set.hpp"

namespace gravel::test {

inline constexpr double kPi = 3.14159265358979323846;

inline double ball_volume(double r) {
  return 4.0 / 3.0 * kPi * r * r * r;
}

/// Volume of the intersection of a sphere of radius r with a ball of radius R, centres D apart (the lens of
/// two caps when the surfaces cross).
inline double sphere_in_ball(double r, double R, double D) {
  if (D >= R + r) return 0.0;
  if (D <= R - r) return ball_volume(r);
  if (D <= r - R) return ball_volume(R);
  return kPi * (R + r - D) * (R + r - D) *
         (D * D + 2 * D * r - 3 * r * r + 2 * D * R + 6 * r * R - 3 * R * R) / (12 * D);
}

/// Smallest surface gap over the pairs whose centres are closer than 3 r_max (the pairs handoff::min_gap
/// looks at), by sorting on x and testing every pair closer than that in x; +infinity if there is none.
inline double sweep_min_gap(const particles::ParticleSet& s) {
  std::vector<std::size_t> order(s.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return s.position[a].x() < s.position[b].x(); });
  const double reach = 3.0 * *std::max_element(s.radius.begin(), s.radius.end());
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < order.size(); ++a)
    for (std::size_t b = a + 1; b < order.size(); ++b) {
      const std::size_t i = order[a], j = order[b];
      if (s.position[j].x() - s.position[i].x() >= reach) break;
      const double dist = (s.position[i] - s.position[j]).norm();
      if (dist < reach) best = std::min(best, dist - (s.radius[i] + s.radius[j]));
    }
  return best;
}

}  // namespace gravel::test

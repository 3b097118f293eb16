#include "gravel/analysis/sphere_hull.hpp"

#include <algorithm>
#include <numeric>
#include <tuple>

#include "gravel/analysis/convex_hull.hpp"

namespace gravel::analysis {
namespace {

/// Below this many spheres a part is passed on whole: the hull would not shrink it much.
constexpr std::size_t kFew = 16;

Spheres subset(const Spheres& s, const std::vector<std::size_t>& rows) {
  Spheres out;
  for (const std::size_t i : rows) out.add(s.centres[i], s.radii[i]);
  return out;
}

/// The rows of `s` by position (x, then y, then z, then radius).
std::vector<std::size_t> position_order(const Spheres& s) {
  std::vector<std::size_t> order(s.centres.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) {
    const Vec3 &x = s.centres[i], &y = s.centres[j];
    return std::tie(x[0], x[1], x[2], s.radii[i]) < std::tie(y[0], y[1], y[2], s.radii[j]);
  });
  return order;
}

}  // namespace

Spheres on_hull(const Spheres& s) {
  if (s.centres.size() <= kFew) return s;
  return subset(s, convex_hull(s.centres).vertices);
}

double hull_volume(const Spheres& s) {
  if (s.centres.empty()) return 0.0;
  const Spheres sorted = subset(s, position_order(s));
  const ConvexHull hull = convex_hull(sorted.centres);
  double r = 0.0;
  for (const std::size_t k : hull.vertices) r += sorted.radii[k];
  r /= static_cast<double>(hull.vertices.size());
  return hull.inflated_volume(r);
}

}  // namespace gravel::analysis

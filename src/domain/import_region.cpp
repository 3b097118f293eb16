#include "gravel/domain/import_region.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"

namespace gravel::domain {
namespace {

/// Relative growth of each sphere in Reach::spheres boxes: covers the round-off of the caller's
/// |x_i - x_j| <= R_i + R_j + skin (a few ulps of R_i), which the slack on R_j + skin alone would not
/// when R_i is much larger than R_j.
constexpr double kSphereGrowth = 1e-12;

/// Reach threshold of a candidate of this radius.
double threshold(const ImportRegion& region, double radius) {
  return region.reach == Reach::spheres ? region.margin + radius : region.margin;
}

/// Gap between the box side [lo, hi] and the interval [a, b] along one axis (0 if they overlap; a point is
/// the interval [x, x]). Rounding is monotonic, so a point of [a, b] is never computed closer than [a, b].
double gap(double lo, double hi, double a, double b) {
  return std::max({lo - b, a - hi, 0.0});
}

bool within(double d2, double t) {
  return d2 <= t * t * (1.0 + kReachSlack);
}

}  // namespace

ImportRegion import_region(const particles::ParticleSet& local, double margin, Reach reach) {
  if (!(margin >= 0.0))
    throw Error("ghost margin must be a non-negative length in m, got " + format_double(margin) + ".");
  ImportRegion region;
  region.margin = margin;
  region.reach = reach;
  constexpr double inf = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < local.size(); ++i) {
    const Vec3& x = local.position[i];
    if (reach == Reach::centres) {
      region.lo = region.lo.cwiseMin(x);
      region.hi = region.hi.cwiseMax(x);
      continue;
    }
    const double r = local.radius[i] * (1.0 + kSphereGrowth);
    for (int a = 0; a < 3; ++a) {
      region.lo[a] = std::min(region.lo[a], std::nextafter(x[a] - r, -inf));
      region.hi[a] = std::max(region.hi[a], std::nextafter(x[a] + r, inf));
    }
  }
  return region;
}

bool needs(const ImportRegion& region, const Vec3& x, double radius) {
  if (region.empty()) return false;
  double d2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double d = gap(region.lo[a], region.hi[a], x[a], x[a]);
    d2 += d * d;
  }
  return within(d2, threshold(region, radius));
}

bool may_need(const ImportRegion& region, const Vec3& box_lo, const Vec3& box_hi, double max_radius) {
  if (region.empty() || !(box_lo.array() <= box_hi.array()).all()) return false;
  double d2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double d = gap(region.lo[a], region.hi[a], box_lo[a], box_hi[a]);
    d2 += d * d;
  }
  return within(d2, threshold(region, max_radius));
}

}  // namespace gravel::domain

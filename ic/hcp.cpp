#include "gravel/ic/hcp.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "common.hpp"
#include "gravel/core/constants.hpp"
#include "gravel/core/strings.hpp"

namespace gravel::ic {

particles::ParticleSet hcp_fill(const HcpLattice& lattice, const Vec3& lo, const Vec3& hi,
                                const std::function<bool(const Vec3& centre, double radius)>& keep) {
  detail::require(lattice.radius > 0.0 && std::isfinite(lattice.radius), "radius", "> 0", lattice.radius);
  detail::require(lattice.separation >= 0.0 && lattice.separation < 1.0, "separation", "in [0, 1)",
                  lattice.separation);
  detail::require(lattice.density >= 0.0 && std::isfinite(lattice.density), "density", ">= 0",
                  lattice.density);
  for (int a = 0; a < 3; ++a)
    if (!(lo[a] <= hi[a]) || !std::isfinite(lo[a]) || !std::isfinite(hi[a]) ||
        !std::isfinite(lattice.origin[a]))
      throw std::invalid_argument("hcp_fill: the region's box must have finite lo <= hi, got axis " +
                                  std::to_string(a) + " from " + format_double(lo[a]) + " to " +
                                  format_double(hi[a]));
  const double d = 2.0 * lattice.radius * (1.0 + lattice.separation);
  const double row = d * std::sqrt(3.0) / 2.0;          // between rows of a layer
  const double layer = d * std::sqrt(2.0 / 3.0);        // between layers
  const double b_shift_y = d / (2.0 * std::sqrt(3.0));  // odd layers sit over the triangles' centroids
  const Vec3 from = lo - lattice.origin, to = hi - lattice.origin;
  // Index ranges one wider than needed on each side (row and layer shifts); the exact test is below.
  const auto k_lo = static_cast<std::int64_t>(std::floor(from.z() / layer)) - 1;
  const auto k_hi = static_cast<std::int64_t>(std::ceil(to.z() / layer)) + 1;
  const auto j_lo = static_cast<std::int64_t>(std::floor(from.y() / row)) - 1;
  const auto j_hi = static_cast<std::int64_t>(std::ceil(to.y() / row)) + 1;
  const auto i_lo = static_cast<std::int64_t>(std::floor(from.x() / d)) - 2;
  const auto i_hi = static_cast<std::int64_t>(std::ceil(to.x() / d)) + 1;
  const double sites = static_cast<double>(k_hi - k_lo + 1) * static_cast<double>(j_hi - j_lo + 1) *
                       static_cast<double>(i_hi - i_lo + 1);
  if (sites >= 2147483648.0)
    throw std::invalid_argument("hcp_fill: the box holds 2^31 lattice sites or more");

  std::vector<Vec3> centre;
  for (std::int64_t k = k_lo; k <= k_hi; ++k) {
    const bool odd_layer = (k % 2 + 2) % 2 == 1;
    for (std::int64_t j = j_lo; j <= j_hi; ++j) {
      const bool odd_row = (j % 2 + 2) % 2 == 1;
      const double x0 = 0.5 * d * ((odd_row ? 1 : 0) + (odd_layer ? 1 : 0));
      const double y = static_cast<double>(j) * row + (odd_layer ? b_shift_y : 0.0);
      for (std::int64_t i = i_lo; i <= i_hi; ++i) {
        const Vec3 c =
            lattice.origin + Vec3(x0 + static_cast<double>(i) * d, y, static_cast<double>(k) * layer);
        if ((c.array() < lo.array()).any() || (c.array() > hi.array()).any()) continue;
        if (keep(c, lattice.radius)) centre.push_back(c);
      }
    }
  }
  particles::ParticleSet set = detail::make_set(whole(centre.size()));
  const double mass = lattice.density * 4.0 / 3.0 * constants::pi * std::pow(lattice.radius, 3);
  for (std::size_t m = 0; m < centre.size(); ++m) {
    set.position[m] = centre[m];
    set.radius[m] = lattice.radius;
    set.mass[m] = mass;
  }
  return set;
}

particles::ParticleSet hcp_box(const HcpLattice& lattice, const Vec3& lo, const Vec3& hi) {
  HcpLattice anchored = lattice;
  const Vec3 inset = Vec3::Constant(lattice.radius);
  if (((hi - lo).array() < 2.0 * lattice.radius).any())
    return hcp_fill(anchored, lo, lo, [](const Vec3&, double) {
      return false;  // thinner than one sphere: nothing fits (hcp_fill still checks the lattice)
    });
  anchored.origin = lo + inset;
  return hcp_fill(anchored, lo + inset, hi - inset, [](const Vec3&, double) { return true; });
}

particles::ParticleSet hcp_ball(const HcpLattice& lattice, double ball_radius, Containment containment) {
  detail::require(ball_radius > 0.0 && std::isfinite(ball_radius), "ball_radius", "> 0", ball_radius);
  const Vec3 reach = Vec3::Constant(ball_radius);
  const Vec3 centre = lattice.origin;
  return hcp_fill(lattice, centre - reach, centre + reach, [&](const Vec3& c, double r) {
    const double distance = (c - centre).norm();
    return containment == Containment::centre ? distance <= ball_radius : distance + r <= ball_radius;
  });
}

}  // namespace gravel::ic

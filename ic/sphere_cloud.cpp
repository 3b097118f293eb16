#include "gravel/ic/sphere_cloud.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "common.hpp"
#include "gravel/core/constants.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/ic/random_packing.hpp"

namespace gravel::ic {
namespace {

// The packing's cube is this much wider than the cloud, so the cloud holds no periodic copy of a sphere.
constexpr double kCubeMargin = 1.1;

}  // namespace

particles::ParticleSet sphere_cloud(const config::SphereCloud& p, std::uint64_t seed, Range range) {
  detail::require(p.n >= 1, "n", ">= 1", static_cast<double>(p.n));
  detail::require(p.radius > 0.0 && std::isfinite(p.radius), "radius", "> 0", p.radius);
  detail::require(p.density > 0.0 && std::isfinite(p.density), "density", "> 0", p.density);
  detail::require(p.packing_fraction > 0.0 && p.packing_fraction <= 0.6, "packing_fraction", "in (0, 0.6]",
                  p.packing_fraction);
  detail::require(p.velocity_dispersion >= 0.0 && std::isfinite(p.velocity_dispersion), "velocity_dispersion",
                  ">= 0", p.velocity_dispersion);
  if (p.spin_period) detail::require(*p.spin_period > 0.0, "spin_period", "> 0", *p.spin_period);
  const auto n = static_cast<std::uint64_t>(p.n);
  detail::check_range(range, n, "sphere_cloud");

  // A ball of radius R_c = r (n / phi)^(1/3) holds n spheres at the packing fraction phi; the cube around
  // it, kCubeMargin wider, holds (6 / pi) kCubeMargin^3 times as many.
  const double cloud = p.radius * std::cbrt(static_cast<double>(p.n) / p.packing_fraction);
  const double cube = 2.0 * kCubeMargin * cloud;
  const double in_cube =
      p.packing_fraction * cube * cube * cube / (4.0 / 3.0 * constants::pi * std::pow(p.radius, 3));
  RandomPacking rp;
  rp.n = std::max<std::int64_t>(static_cast<std::int64_t>(std::ceil(in_cube)), 64);
  rp.radii = RadiiEqual{p.radius};
  rp.packing_fraction = p.packing_fraction;
  rp.density = p.density;
  const PeriodicPacking packing = random_close_packing(rp, seed);
  if (!packing.reached_target)
    throw ConfigError("initial.packing_fraction = " + format_double(p.packing_fraction) +
                      " was not reached by the random packing; use a smaller one.");

  // The n spheres nearest to the cube's centre (ties by index, so the choice is deterministic).
  const particles::ParticleSet& all = packing.particles;
  const Vec3 centre = Vec3::Constant(0.5 * packing.box);
  std::vector<double> distance(all.size());
  for (std::size_t i = 0; i < all.size(); ++i) distance[i] = (all.position[i] - centre).norm();
  std::vector<std::size_t> order(all.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (order.size() < n) throw ConfigError("initial.n: the packing holds too few spheres (internal error).");
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n), order.end(),
                    [&](std::size_t a, std::size_t b) {
                      return distance[a] < distance[b] || (distance[a] == distance[b] && a < b);
                    });

  particles::ParticleSet set = detail::make_set(range);
  const double omega = p.spin_period ? 2.0 * constants::pi / *p.spin_period : 0.0;
  std::uint64_t state = seed ^ 0xa54ff53a5f1d36f1ULL;
  const std::uint64_t velocity_seed = splitmix64(state);  // streams of their own, apart from the packing's
  for (std::size_t k = 0; k < set.size(); ++k) {
    const std::size_t source = order[set.id[k]];
    const Vec3 r = all.position[source] - centre;
    set.position[k] = r;
    set.radius[k] = all.radius[source];
    set.mass[k] = all.mass[source];
    Vec3 v = Vec3::Zero();
    if (p.velocity_dispersion > 0.0) {
      Rng rng = Rng::stream(velocity_seed, set.id[k]);
      const double x = rng.normal(), y = rng.normal(), z = rng.normal();
      v = p.velocity_dispersion * Vec3(x, y, z);
    }
    if (p.spin_period) v += Vec3(-omega * r.y(), omega * r.x(), 0.0);  // omega z-hat x r
    set.velocity[k] = v;
  }
  return set;
}

}  // namespace gravel::ic

#include "gravel/ic/dense_cluster.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "gravel/core/rng.hpp"
#include "gravel/ic/random_packing.hpp"

namespace gravel::ic {

particles::ParticleSet dense_cluster(const DenseCluster& c, std::uint64_t seed, Range range) {
  RandomPacking rp;
  rp.n = std::min<std::int64_t>(c.n, c.cell);
  rp.radii = RadiiEqual{c.radius};
  rp.packing_fraction = c.packing_fraction;
  rp.density = c.density;
  const PeriodicPacking packing = random_close_packing(rp, seed);
  const double ball = c.radius * std::cbrt(static_cast<double>(c.n) / packing.packing_fraction);
  particles::ParticleSet all =
      carve_ball(packing, ball, Containment::centre, Vec3::Constant(0.5 * packing.box));
  const std::uint64_t end = std::min<std::uint64_t>(range.end(), all.size());
  std::vector<std::size_t> keep;
  for (std::uint64_t i = range.first; i < end; ++i) keep.push_back(i);
  all.permute(std::span<const std::size_t>(keep));
  for (std::size_t k = 0; k < all.size(); ++k) {
    Rng rng = Rng::stream(seed ^ 0x7e1ec17ull, all.id[k]);
    const double speed = c.max_speed * rng.uniform();
    const double z = rng.uniform(-1.0, 1.0), phi = 2.0 * std::numbers::pi * rng.uniform();
    const double s = std::sqrt(1.0 - z * z);
    all.velocity[k] = speed * Vec3(s * std::cos(phi), s * std::sin(phi), z);
  }
  return all;
}

}  // namespace gravel::ic

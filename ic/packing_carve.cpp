#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "gravel/core/strings.hpp"
#include "gravel/ic/packing.hpp"

namespace gravel::ic {

particles::ParticleSet carve(const PeriodicPacking& packing, const Vec3& lo, const Vec3& hi,
                             const std::function<bool(const Vec3& centre, double radius)>& keep) {
  const double box = packing.box;
  if (!(box > 0.0)) throw std::invalid_argument("carve: the packing has no box");
  // Tile t holds the copies x + t box of the spheres, x in [0, box): tiles floor(lo / box)..floor(hi / box).
  std::array<std::int64_t, 3> first{}, count{};
  double tiles = 1.0;
  for (int a = 0; a < 3; ++a) {
    if (!(lo[a] <= hi[a]) || !std::isfinite(lo[a]) || !std::isfinite(hi[a]))
      throw std::invalid_argument("carve: the region's box must have lo <= hi, got axis " +
                                  std::to_string(a) + " from " + format_double(lo[a]) + " to " +
                                  format_double(hi[a]));
    const double t_lo = std::floor(lo[a] / box), t_hi = std::floor(hi[a] / box);
    tiles *= t_hi - t_lo + 1.0;
    if (tiles >= 2147483648.0) throw std::invalid_argument("carve: the region spans 2^31 tiles or more");
    first[a] = static_cast<std::int64_t>(t_lo);
    count[a] = static_cast<std::int64_t>(t_hi - t_lo) + 1;
  }
  const particles::ParticleSet& p = packing.particles;
  std::vector<std::size_t> source;
  std::vector<Vec3> centre;
  for (std::int64_t tz = first[2]; tz < first[2] + count[2]; ++tz)
    for (std::int64_t ty = first[1]; ty < first[1] + count[1]; ++ty)
      for (std::int64_t tx = first[0]; tx < first[0] + count[0]; ++tx) {
        const Vec3 shift =
            box * Vec3(static_cast<double>(tx), static_cast<double>(ty), static_cast<double>(tz));
        for (std::size_t i = 0; i < p.size(); ++i) {
          const Vec3 c = p.position[i] + shift;
          if ((c.array() < lo.array()).any() || (c.array() > hi.array()).any()) continue;
          if (!keep(c, p.radius[i])) continue;
          source.push_back(i);
          centre.push_back(c);
        }
      }
  particles::ParticleSet out;
  out.resize(source.size());
  for (std::size_t k = 0; k < source.size(); ++k) {
    out.id[k] = k;
    out.position[k] = centre[k];
    out.radius[k] = p.radius[source[k]];
    out.mass[k] = p.mass[source[k]];
  }
  return out;
}

particles::ParticleSet carve_ball(const PeriodicPacking& packing, double radius, Containment containment,
                                  const Vec3& centre) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw std::invalid_argument("carve_ball: the radius must be > 0, got " + format_double(radius));
  const Vec3 reach = Vec3::Constant(radius);
  particles::ParticleSet out = carve(packing, centre - reach, centre + reach, [&](const Vec3& c, double r) {
    const double d = (c - centre).norm();
    return containment == Containment::centre ? d <= radius : d + r <= radius;
  });
  for (Vec3& x : out.position) x -= centre;
  return out;
}

}  // namespace gravel::ic

// handoff: one packing carved at one sphere size into many shapes.
#include "gravel/handoff/packing.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "gravel/core/constants.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/ic/hcp.hpp"
#include "gravel/ic/random_packing.hpp"

namespace gravel::handoff {
namespace {

constexpr double pi = constants::pi;
constexpr double hcp_fraction = 0.74048048969306104;  // pi / (3 sqrt 2)

/// Keeps the spheres of `set` whose centre the shape contains; ids renumbered 0..m-1 in the order kept.
void keep_inside(const Shape& shape, particles::ParticleSet& set) {
  std::vector<std::uint8_t> inside(set.size());
  shape.contains(set.position, inside);
  for (auto& flag : inside) flag = flag ? 0 : 1;  // now "remove"
  set.erase_if(inside);
  for (std::size_t k = 0; k < set.size(); ++k) set.id[k] = k;
}

}  // namespace

Packing Packing::hcp(double separation) {
  if (!(separation >= 0.0 && separation < 1.0))
    throw ConfigError("handoff.aggregate.hcp_separation: must be in [0, 1), got " +
                      format_double(separation));
  Packing p;
  p.kind_ = AggregateKind::hcp;
  p.separation_ = separation;
  p.bulk_fraction_ = hcp_fraction / std::pow(1.0 + separation, 3);
  p.mean_sphere_volume_ = 4.0 / 3.0 * pi;
  return p;
}

Packing Packing::random(const ic::RandomPacking& params, std::uint64_t seed) {
  Packing p;
  p.kind_ = AggregateKind::random;
  p.periodic_ = ic::random_close_packing(params, seed);
  p.bulk_fraction_ = p.periodic_.packing_fraction;
  double volume = 0.0;
  for (const double r : p.periodic_.particles.radius) volume += 4.0 / 3.0 * pi * r * r * r;
  p.mean_sphere_volume_ = volume / static_cast<double>(p.periodic_.particles.size());
  return p;
}

Packing Packing::settled(const SettleParams& params, std::uint64_t seed) {
  Packing p;
  p.kind_ = AggregateKind::settled;
  p.settled_ = settle_ball(params, seed);
  const SettleReport& r = p.settled_.report;
  // A ball that did not come to rest, or whose interior is looser than a random loose packing, would
  // carve an aggregate that is not a settled pile: refuse it.
  if (!r.settled || !(r.interior_packing_fraction >= 0.55 && r.interior_packing_fraction < 0.7))
    throw PhysicsError("handoff.aggregate.kind = \"settled\": the ball of " + std::to_string(params.n) +
                       " spheres " + (r.settled ? "came to rest" : "did not come to rest") + " after " +
                       std::to_string(r.steps) + " steps with an interior packing fraction of " +
                       format_sig(r.interior_packing_fraction, 4) +
                       " (a settled packing has 0.55-0.64); use kind = \"random\", or fewer spheres");
  p.bulk_fraction_ = r.interior_packing_fraction;
  p.mean_sphere_volume_ = 4.0 / 3.0 * pi;
  p.reach_ = r.interior_radius;
  return p;
}

particles::ParticleSet Packing::carve(const Shape& shape, double length, const Vec3& centre,
                                      const Vec3& offset) const {
  particles::ParticleSet set;
  if (kind_ == AggregateKind::hcp) {
    ic::HcpLattice lattice;
    lattice.radius = length;
    lattice.separation = separation_;
    const double d = 2.0 * length * (1.0 + separation_);
    // A lattice period is d along x, two rows along y, two layers along z.
    const Vec3 period(d, d * std::sqrt(3.0), 2.0 * d * std::sqrt(2.0 / 3.0));
    lattice.origin = centre + offset.cwiseProduct(period);
    set = ic::hcp_fill(lattice, shape.lo(), shape.hi(), [](const Vec3&, double) { return true; });
  } else if (kind_ == AggregateKind::random) {
    // The periodic packing in its own units is mapped by x = centre + length (x_p - offset box).
    const Vec3 anchor = offset * periodic_.box;
    const Vec3 lo = (shape.lo() - centre) / length + anchor, hi = (shape.hi() - centre) / length + anchor;
    set = ic::carve(periodic_, lo, hi, [](const Vec3&, double) { return true; });
    for (std::size_t k = 0; k < set.size(); ++k) {
      set.position[k] = centre + length * (set.position[k] - anchor);
      set.radius[k] *= length;
    }
  } else {
    const particles::ParticleSet& ball = settled_.particles;
    const Vec3 lo = shape.lo(), hi = shape.hi();
    set.reserve(ball.size());
    for (std::size_t k = 0; k < ball.size(); ++k) {
      const Vec3 x = centre + length * ball.position[k];
      if ((x.array() < lo.array()).any() || (x.array() > hi.array()).any()) continue;
      set.append(ball, k);
      set.position.back() = x;
      set.radius.back() = length * ball.radius[k];
    }
  }
  for (double& m : set.mass) m = 0.0;
  keep_inside(shape, set);
  return set;
}

}  // namespace gravel::handoff

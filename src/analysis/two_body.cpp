#include "gravel/analysis/two_body.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gravel::analysis {

TwoBodyOrbit two_body_orbit(double m1, const Vec3& x1, const Vec3& v1, double m2, const Vec3& x2,
                            const Vec3& v2, double G) {
  const Vec3 r = x2 - x1, v = v2 - v1;
  const double mu = G * (m1 + m2);
  const double h2 = r.cross(v).squaredNorm();
  TwoBodyOrbit o;
  o.specific_energy = 0.5 * v.squaredNorm() - mu / r.norm();
  o.energy = o.specific_energy * m1 * m2 / (m1 + m2);
  o.bound = o.specific_energy < 0.0;
  o.semi_major_axis =
      o.specific_energy != 0.0 ? -mu / (2.0 * o.specific_energy) : std::numeric_limits<double>::infinity();
  // A radial orbit (h = 0, also for coincident centres, where the energy is -inf) has e = 1, pericentre 0.
  o.eccentricity = h2 > 0.0 ? std::sqrt(std::max(0.0, 1.0 + 2.0 * o.specific_energy * h2 / (mu * mu))) : 1.0;
  o.pericentre = h2 / (mu * (1.0 + o.eccentricity));
  o.speed_at_infinity = o.bound ? 0.0 : std::sqrt(2.0 * o.specific_energy);
  return o;
}

TwoBodyOrbit two_body_orbit(const Aggregate& a, const Aggregate& b, double G) {
  return two_body_orbit(a.mass, a.centre, a.velocity, b.mass, b.centre, b.velocity, G);
}

bool will_collide(const Aggregate& a, const Aggregate& b, double G) {
  const TwoBodyOrbit o = two_body_orbit(a, b, G);
  return o.bound && o.pericentre <= a.bounding_radius + b.bounding_radius;
}

std::vector<Aggregate> join_colliding(const particles::ParticleSet& p, std::vector<Aggregate> aggregates,
                                      double G, std::size_t* joined) {
  std::size_t joins = 0;
  for (bool changed = true; changed;) {
    changed = false;
    sort_heaviest_first(aggregates);
    std::vector<bool> gone(aggregates.size(), false);
    for (std::size_t i = 0; i < aggregates.size(); ++i) {
      if (gone[i]) continue;
      for (std::size_t j = i + 1; j < aggregates.size(); ++j) {
        if (gone[j] || !will_collide(aggregates[i], aggregates[j], G)) continue;
        std::vector<std::size_t> members = std::move(aggregates[i].members);
        members.insert(members.end(), aggregates[j].members.begin(), aggregates[j].members.end());
        std::sort(members.begin(), members.end());
        aggregates[i] = describe_aggregate(p, std::move(members));
        gone[j] = true, changed = true, ++joins;
      }
    }
    std::size_t kept = 0;
    for (std::size_t k = 0; k < aggregates.size(); ++k, ++kept) {
      if (gone[k]) {
        --kept;
        continue;
      }
      if (kept != k) aggregates[kept] = std::move(aggregates[k]);  // (a self-move would empty it)
    }
    aggregates.resize(kept);
  }
  if (joined) *joined = joins;
  return aggregates;
}

}  // namespace gravel::analysis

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

Joined join_colliding(std::vector<Aggregate> aggregates, double G) {
  Joined out;
  sort_heaviest_first(aggregates);
  // parts[k]: the input aggregates (their indices) that aggregates[k] holds.
  std::vector<std::vector<std::size_t>> parts(aggregates.size());
  for (std::size_t k = 0; k < parts.size(); ++k) parts[k] = {k};
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<bool> gone(aggregates.size(), false);
    for (std::size_t i = 0; i < aggregates.size(); ++i) {
      if (gone[i]) continue;
      for (std::size_t j = i + 1; j < aggregates.size(); ++j) {
        if (gone[j] || !will_collide(aggregates[i], aggregates[j], G)) continue;
        aggregates[i] = merged(aggregates[i], aggregates[j]);
        parts[i].insert(parts[i].end(), parts[j].begin(), parts[j].end());
        gone[j] = true, changed = true, ++out.joins;
      }
    }
    std::vector<std::size_t> order;  // the survivors, heaviest first
    for (std::size_t k = 0; k < aggregates.size(); ++k)
      if (!gone[k]) order.push_back(k);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
      const Aggregate &a = aggregates[x], &b = aggregates[y];
      return a.mass != b.mass ? a.mass > b.mass : a.label < b.label;
    });
    std::vector<Aggregate> kept;
    std::vector<std::vector<std::size_t>> kept_parts;
    for (const std::size_t k : order)
      kept.push_back(std::move(aggregates[k])), kept_parts.push_back(std::move(parts[k]));
    aggregates = std::move(kept), parts = std::move(kept_parts);
  }
  const std::size_t n_input = [&] {
    std::size_t n = 0;
    for (const auto& p : parts) n += p.size();
    return n;
  }();
  out.part_of.assign(n_input, 0);
  for (std::size_t k = 0; k < parts.size(); ++k)
    for (const std::size_t i : parts[k]) out.part_of[i] = k;
  out.aggregates = std::move(aggregates);
  return out;
}

}  // namespace gravel::analysis

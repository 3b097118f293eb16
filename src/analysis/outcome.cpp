#include "gravel/analysis/outcome.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "gravel/analysis/decomposed_aggregates.hpp"
#include "gravel/analysis/sphere_hull.hpp"
#include "gravel/analysis/two_body.hpp"

namespace gravel::analysis {
namespace {

/// The hull volume of one aggregate's spheres (collective in the decomposed analysis).
using HullVolume = std::function<double(const Aggregate&)>;

/// Orbital and spin angular momentum of all particles about their centre of mass, from the aggregates'
/// records (each its own L about its centre plus that of its centre's motion); zero if it is rounding.
Vec3 total_angular_momentum(const std::vector<Aggregate>& aggregates, double mass) {
  Vec3 centre = Vec3::Zero(), velocity = Vec3::Zero();
  for (const Aggregate& a : aggregates) centre += a.mass * a.centre, velocity += a.mass * a.velocity;
  centre /= mass, velocity /= mass;
  Vec3 L = Vec3::Zero();
  double scale = 0.0;
  for (const Aggregate& a : aggregates) {
    const Vec3 d = a.centre - centre;
    L += a.angular_momentum + a.mass * d.cross(a.velocity - velocity);
    scale += a.angular_momentum_scale + a.mass * d.norm() * (a.velocity.norm() + velocity.norm());
  }
  return L.norm() > kSpinRounding * scale ? L : Vec3::Zero();
}

LargestRemnant describe_largest(const Aggregate& joined, const Aggregate& body, double hull_volume,
                                double total_mass, const Vec3& L) {
  LargestRemnant lr;
  lr.n_members = joined.n_members;
  lr.mass_fraction = joined.mass / total_mass;
  lr.body_members = body.n_members;
  lr.body_fraction = body.mass / total_mass;
  lr.spin_period = body.spin_period;
  const double norms = body.spin.norm() * L.norm();
  lr.obliquity = norms > 0.0 ? std::atan2(body.spin.cross(L).norm(), body.spin.dot(L))
                             : std::numeric_limits<double>::quiet_NaN();
  lr.semi_axes = body.semi_axes;
  lr.ellipsoid_density =
      body.mass / (4.0 / 3.0 * constants::pi * body.semi_axes[0] * body.semi_axes[1] * body.semi_axes[2]);
  lr.hull_volume = hull_volume;
  lr.hull_density = body.mass / lr.hull_volume;
  lr.porosity = 1.0 - body.volume / lr.hull_volume;
  lr.equivalent_diameter = body.equivalent_diameter;
  return lr;
}

/// Binaries among `rest` (indices into aggregates): pairs each other's most bound partner.
std::vector<Binary> find_binaries(const std::vector<Aggregate>& aggregates,
                                  const std::vector<std::size_t>& rest, double total_mass, double G) {
  const std::size_t n = rest.size();
  std::vector<std::size_t> partner(n, n);
  std::vector<double> lowest(n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const TwoBodyOrbit o = two_body_orbit(aggregates[rest[i]], aggregates[rest[j]], G);
      if (!o.bound) continue;
      if (o.energy < lowest[i]) lowest[i] = o.energy, partner[i] = j;
      if (o.energy < lowest[j]) lowest[j] = o.energy, partner[j] = i;
    }
  std::vector<Binary> out;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = partner[i];
    if (j == n || j < i || partner[j] != i) continue;  // each mutual pair once, from its heavier member
    const Aggregate &a = aggregates[rest[i]], &b = aggregates[rest[j]];
    const TwoBodyOrbit o = two_body_orbit(a, b, G);
    out.push_back({.aggregates = {rest[i], rest[j]},
                   .mass_fractions = {a.mass / total_mass, b.mass / total_mass},
                   .semi_major_axis = o.semi_major_axis,
                   .eccentricity = o.eccentricity});
  }
  return out;
}

/// Everything after the search, from the touching aggregates (heaviest first) alone, but for the hull.
Outcome outcome_of(std::vector<Aggregate> touching, const OutcomeOptions& options, const HullVolume& hull) {
  Outcome out;
  out.options = options;
  for (const Aggregate& a : touching) out.n_particles += a.n_members, out.total_mass += a.mass;
  if (out.n_particles == 0) return out;
  out.angular_momentum = total_angular_momentum(touching, out.total_mass);
  std::size_t body = 0;  // the heaviest touching aggregate in the largest remnant
  if (options.join_bound) {
    Joined joined = join_colliding(touching, options.G);
    out.n_joined = joined.joins;
    while (joined.part_of[body] != 0) ++body;
    out.aggregates = std::move(joined.aggregates);
  } else {
    out.aggregates = touching;
  }
  const std::vector<Aggregate>& aggregates = out.aggregates;
  const Aggregate& lr = aggregates.front();
  out.largest =
      describe_largest(lr, touching[body], hull(touching[body]), out.total_mass, out.angular_momentum);
  out.second_fraction = aggregates.size() > 1 ? aggregates[1].mass / out.total_mass : 0.0;
  std::vector<std::size_t> rest;  // neither the largest remnant nor its satellite
  for (std::size_t k = 1; k < aggregates.size(); ++k) {
    const TwoBodyOrbit o = two_body_orbit(lr, aggregates[k], options.G);
    if (o.bound) {
      out.satellites.push_back({.aggregate = k,
                                .mass_fraction = aggregates[k].mass / out.total_mass,
                                .semi_major_axis = o.semi_major_axis,
                                .eccentricity = o.eccentricity,
                                .pericentre = o.pericentre});
      continue;
    }
    rest.push_back(k);
    out.escapers.push_back(
        {.aggregate = k, .mass = aggregates[k].mass, .speed_at_infinity = o.speed_at_infinity});
    out.escaping_fraction += aggregates[k].mass / out.total_mass;
  }
  out.binaries = find_binaries(aggregates, rest, out.total_mass, options.G);
  return out;
}

}  // namespace

Outcome analyse_outcome(const particles::ParticleSet& all, const OutcomeOptions& options) {
  const HullVolume hull = [&](const Aggregate& body) {
    Spheres s;
    for (const std::size_t i : body.members) s.add(all.position[i], all.radius[i]);
    return hull_volume(on_hull(s));
  };
  return outcome_of(find_aggregates(all, options.gap), options, hull);
}

Outcome analyse_outcome(const particles::ParticleSet& local, const parallel::Communicator& comm,
                        const OutcomeOptions& options) {
  DecomposedAggregates found = find_aggregates(local, options.gap, comm);
  const HullVolume hull = [&](const Aggregate& body) {
    Spheres mine;
    for (std::size_t i = 0; i < found.local.size(); ++i)
      if (found.label[i] == body.label) mine.add(found.local.position[i], found.local.radius[i]);
    const Spheres part = on_hull(mine);
    std::vector<double> rows;
    for (std::size_t k = 0; k < part.centres.size(); ++k) {
      const Vec3& x = part.centres[k];
      rows.insert(rows.end(), {x.x(), x.y(), x.z(), part.radii[k]});
    }
    const std::vector<double> all = comm.all_gather_v<double>(rows);
    Spheres spheres;
    for (std::size_t k = 0; k + 3 < all.size(); k += 4)
      spheres.add(Vec3(all[k], all[k + 1], all[k + 2]), all[k + 3]);
    return hull_volume(spheres);
  };
  return outcome_of(std::move(found.aggregates), options, hull);
}

}  // namespace gravel::analysis

#include "gravel/analysis/outcome.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <tuple>

#include "gravel/analysis/convex_hull.hpp"
#include "gravel/analysis/two_body.hpp"
#include "gravel/parallel/gather_by_id.hpp"

namespace gravel::analysis {
namespace {

constexpr std::size_t kWidth = 11;  // mass, radius, position, velocity, spin

/// Every rank's particles, on every rank, in id order.
particles::ParticleSet gather_all(const particles::ParticleSet& local, const parallel::Communicator& comm) {
  const bool spins = comm.any(local.has(particles::Field::spin));
  std::vector<double> rows;
  rows.reserve(kWidth * local.size());
  for (std::size_t i = 0; i < local.size(); ++i) {
    const Vec3 w = local.has(particles::Field::spin) ? local.spin[i] : Vec3::Zero();
    const Vec3 &x = local.position[i], &v = local.velocity[i];
    rows.insert(rows.end(), {local.mass[i], local.radius[i], x.x(), x.y(), x.z(), v.x(), v.y(), v.z(), w.x(),
                             w.y(), w.z()});
  }
  const parallel::RowsById all = parallel::all_gather_by_id(local.id, rows, kWidth, comm);
  particles::ParticleSet p;
  if (spins) p.require(particles::Field::spin);
  p.resize(all.size());
  for (std::size_t k = 0; k < all.size(); ++k) {
    const double* r = all.row(k);
    p.id[k] = all.ids[k];
    p.mass[k] = r[0], p.radius[k] = r[1];
    p.position[k] = Vec3(r[2], r[3], r[4]);
    p.velocity[k] = Vec3(r[5], r[6], r[7]);
    if (spins) p.spin[k] = Vec3(r[8], r[9], r[10]);
  }
  return p;
}

/// Orbital and spin angular momentum of all particles about their centre of mass, and their mass.
Vec3 total_angular_momentum(const particles::ParticleSet& p, double mass) {
  Vec3 centre = Vec3::Zero(), velocity = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i)
    centre += p.mass[i] * p.position[i], velocity += p.mass[i] * p.velocity[i];
  centre /= mass, velocity /= mass;
  Vec3 L = Vec3::Zero();
  const bool spins = p.has(particles::Field::spin);
  for (std::size_t i = 0; i < p.size(); ++i) {
    L += p.mass[i] * (p.position[i] - centre).cross(p.velocity[i] - velocity);
    if (spins) L += 0.4 * p.mass[i] * p.radius[i] * p.radius[i] * p.spin[i];
  }
  return L;
}

/// The heaviest of the touching aggregates `fof` (heaviest first) inside `joined`: a join unites whole
/// aggregates, so one member tells.
const Aggregate& body_of(const Aggregate& joined, const std::vector<Aggregate>& fof) {
  for (const Aggregate& a : fof)
    if (std::binary_search(joined.members.begin(), joined.members.end(), a.members.front())) return a;
  return joined;
}

LargestRemnant describe_largest(const particles::ParticleSet& p, const Aggregate& joined,
                                const Aggregate& body, double total_mass, const Vec3& L) {
  LargestRemnant lr;
  lr.n_members = joined.members.size();
  lr.mass_fraction = joined.mass / total_mass;
  lr.body_members = body.members.size();
  lr.body_fraction = body.mass / total_mass;
  lr.spin_period = body.spin_period;
  const double norms = body.spin.norm() * L.norm();
  lr.obliquity = norms > 0.0 ? std::atan2(body.spin.cross(L).norm(), body.spin.dot(L))
                             : std::numeric_limits<double>::quiet_NaN();
  lr.semi_axes = body.semi_axes;
  lr.ellipsoid_density =
      body.mass / (4.0 / 3.0 * constants::pi * body.semi_axes[0] * body.semi_axes[1] * body.semi_axes[2]);
  // The hull of the centres in a fixed order (by position), so that its rounding does not depend on the
  // rows' order, which the rank count and the input file decide.
  std::vector<std::size_t> order(body.members.begin(), body.members.end());
  std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) {
    const Vec3 &x = p.position[i], &y = p.position[j];
    return std::tie(x[0], x[1], x[2], i) < std::tie(y[0], y[1], y[2], j);
  });
  std::vector<Vec3> centres;
  double spheres = 0.0;
  for (const std::size_t i : order) {
    centres.push_back(p.position[i]);
    spheres += 4.0 / 3.0 * constants::pi * p.radius[i] * p.radius[i] * p.radius[i];
  }
  const ConvexHull hull = convex_hull(centres);
  double r = 0.0;
  for (const std::size_t k : hull.vertices) r += p.radius[order[k]];
  r /= static_cast<double>(hull.vertices.size());
  lr.hull_volume = hull.inflated_volume(r);
  lr.hull_density = body.mass / lr.hull_volume;
  lr.porosity = 1.0 - spheres / lr.hull_volume;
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

}  // namespace

Outcome analyse_outcome(const particles::ParticleSet& all, const OutcomeOptions& options) {
  Outcome out;
  out.options = options;
  out.n_particles = all.size();
  if (all.empty()) return out;
  for (const double m : all.mass) out.total_mass += m;
  out.angular_momentum = total_angular_momentum(all, out.total_mass);
  out.aggregates = find_aggregates(all, options.gap);
  std::vector<Aggregate> touching;
  if (options.join_bound) {
    touching = out.aggregates;
    out.aggregates = join_colliding(all, std::move(out.aggregates), options.G, &out.n_joined);
  }
  const std::vector<Aggregate>& aggregates = out.aggregates;
  const Aggregate& lr = aggregates.front();
  const Aggregate& body = options.join_bound ? body_of(lr, touching) : lr;
  out.largest = describe_largest(all, lr, body, out.total_mass, out.angular_momentum);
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

Outcome analyse_outcome(const particles::ParticleSet& local, const parallel::Communicator& comm,
                        const OutcomeOptions& options) {
  return analyse_outcome(gather_all(local, comm), options);
}

}  // namespace gravel::analysis

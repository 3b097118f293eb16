#include "gravel/analysis/aggregates.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "gravel/core/constants.hpp"

namespace gravel::analysis {
RowGroups::RowGroups(std::size_t n) : parent_(n) {
  std::iota(parent_.begin(), parent_.end(), std::size_t{0});
}

std::size_t RowGroups::root(std::size_t i) {
  while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
  return i;
}

void RowGroups::join(std::size_t a, std::size_t b) {
  a = root(a), b = root(b);
  if (a != b) parent_[std::max(a, b)] = std::min(a, b);
}

namespace {

bool linked(const particles::ParticleSet& p, std::size_t i, std::size_t j, double gap) {
  const double reach = p.radius[i] + p.radius[j] + gap * std::min(p.radius[i], p.radius[j]);
  return (p.position[i] - p.position[j]).squaredNorm() <= reach * reach;
}

/// Finishes an aggregate from its mass, inertia, angular momentum and volume: spin, period, axes, diameter.
void derive(Aggregate& a) {
  const bool turning = a.angular_momentum.norm() > kSpinRounding * a.angular_momentum_scale;
  a.spin = turning ? Vec3(a.inertia.ldlt().solve(a.angular_momentum)) : Vec3::Zero();
  const double rate = a.spin.norm();
  a.spin_period = rate > 0.0 ? 2.0 * constants::pi / rate : std::numeric_limits<double>::infinity();
  // Principal moments I1 <= I2 <= I3 of a uniform ellipsoid: I1 = M (b^2 + c^2) / 5, ... so that
  // a^2 = 5 (I2 + I3 - I1) / (2 M) and so on.
  const Vec3 moments = Eigen::SelfAdjointEigenSolver<Mat3>(a.inertia).eigenvalues();  // ascending
  const double f = 5.0 / (2.0 * a.mass);
  a.semi_axes = Vec3(std::sqrt(std::max(0.0, f * (moments[1] + moments[2] - moments[0]))),
                     std::sqrt(std::max(0.0, f * (moments[0] + moments[2] - moments[1]))),
                     std::sqrt(std::max(0.0, f * (moments[0] + moments[1] - moments[2]))));
  a.equivalent_diameter = 2.0 * std::cbrt(3.0 * a.volume / (4.0 * constants::pi));
}

}  // namespace

/// Spheres up to twice the median radius go into a hash grid whose cells hold any linked pair of them in
/// neighbouring cells; the larger ones (merged bodies) are tested against every sphere, which is cheap
/// while they are few.
void link_touching(const particles::ParticleSet& p, double gap, RowGroups& groups) {
  const std::size_t n = p.size();
  if (n == 0) return;
  std::vector<double> radii(p.radius.begin(), p.radius.end());
  std::nth_element(radii.begin(), radii.begin() + static_cast<std::ptrdiff_t>(n / 2), radii.end());
  const double small = 2.0 * radii[n / 2];
  const double cell = 2.0 * small * (1.0 + gap);
  std::vector<std::size_t> big;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> grid;
  const auto coordinate = [&](double v) { return static_cast<std::int64_t>(std::floor(v / cell)); };
  const auto key = [](std::int64_t x, std::int64_t y, std::int64_t z) {
    constexpr std::uint64_t mask = (1ULL << 21) - 1;
    return (static_cast<std::uint64_t>(x) & mask) << 42 | (static_cast<std::uint64_t>(y) & mask) << 21 |
           (static_cast<std::uint64_t>(z) & mask);
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (p.radius[i] > small) {
      big.push_back(i);
      continue;
    }
    const Vec3& x = p.position[i];
    grid[key(coordinate(x.x()), coordinate(x.y()), coordinate(x.z()))].push_back(i);
  }
  for (const auto& [k, members] : grid) {
    const Vec3& x0 = p.position[members.front()];
    const std::int64_t cx = coordinate(x0.x()), cy = coordinate(x0.y()), cz = coordinate(x0.z());
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find(key(cx + dx, cy + dy, cz + dz));
          if (it == grid.end()) continue;
          for (const std::size_t i : members)
            for (const std::size_t j : it->second)
              if (i < j && linked(p, i, j, gap)) groups.join(i, j);
        }
  }
  for (const std::size_t i : big)
    for (std::size_t j = 0; j < n; ++j)
      if (j != i && linked(p, i, j, gap)) groups.join(i, j);
}

void CentreSums::add(const particles::ParticleSet& p, std::size_t i) {
  count += 1.0;
  mass += p.mass[i];
  volume += 4.0 / 3.0 * constants::pi * p.radius[i] * p.radius[i] * p.radius[i];
  moment += p.mass[i] * p.position[i];
  momentum += p.mass[i] * p.velocity[i];
}

CentreSums& CentreSums::operator+=(const CentreSums& o) {
  count += o.count, mass += o.mass, volume += o.volume;
  moment += o.moment, momentum += o.momentum;
  return *this;
}

void SpreadSums::add(const particles::ParticleSet& p, std::size_t i, const Vec3& centre,
                     const Vec3& velocity) {
  const Vec3 r = p.position[i] - centre, u = p.velocity[i] - velocity;
  const double own = 0.4 * p.mass[i] * p.radius[i] * p.radius[i];
  inertia += p.mass[i] * (r.squaredNorm() * Mat3::Identity() - r * r.transpose()) + own * Mat3::Identity();
  angular_momentum += p.mass[i] * r.cross(u);
  angular_momentum_scale += p.mass[i] * r.norm() * (p.velocity[i].norm() + velocity.norm());
  if (p.has(particles::Field::spin)) {
    angular_momentum += own * p.spin[i];
    angular_momentum_scale += own * p.spin[i].norm();
  }
  bounding_radius = std::max(bounding_radius, r.norm() + p.radius[i]);
}

SpreadSums& SpreadSums::operator+=(const SpreadSums& o) {
  inertia += o.inertia, angular_momentum += o.angular_momentum;
  angular_momentum_scale += o.angular_momentum_scale;
  bounding_radius = std::max(bounding_radius, o.bounding_radius);
  return *this;
}

Vec3 centre_of(const CentreSums& c) {
  return c.moment / c.mass;
}

Vec3 velocity_of(const CentreSums& c) {
  return c.momentum / c.mass;
}

Aggregate make_aggregate(std::uint64_t label, const CentreSums& c, const SpreadSums& s) {
  Aggregate a;
  a.label = label;
  a.n_members = static_cast<std::size_t>(c.count);
  a.mass = c.mass;
  a.centre = centre_of(c);
  a.velocity = velocity_of(c);
  a.inertia = s.inertia;
  a.angular_momentum = s.angular_momentum;
  a.angular_momentum_scale = s.angular_momentum_scale;
  a.volume = c.volume;
  a.bounding_radius = s.bounding_radius;
  derive(a);
  return a;
}

Aggregate describe_aggregate(const particles::ParticleSet& p, std::vector<std::size_t> members) {
  CentreSums c;
  std::uint64_t label = std::numeric_limits<std::uint64_t>::max();
  for (const std::size_t i : members) c.add(p, i), label = std::min(label, p.id[i]);
  SpreadSums s;
  const Vec3 centre = centre_of(c), velocity = velocity_of(c);
  for (const std::size_t i : members) s.add(p, i, centre, velocity);
  Aggregate a = make_aggregate(label, c, s);
  a.members = std::move(members);
  return a;
}

Aggregate merged(const Aggregate& a, const Aggregate& b) {
  Aggregate m;
  m.label = std::min(a.label, b.label);
  m.n_members = a.n_members + b.n_members;
  m.mass = a.mass + b.mass;
  m.centre = (a.mass * a.centre + b.mass * b.centre) / m.mass;
  m.velocity = (a.mass * a.velocity + b.mass * b.velocity) / m.mass;
  m.volume = a.volume + b.volume;
  for (const Aggregate* part : {&a, &b}) {
    const Vec3 d = part->centre - m.centre, u = part->velocity - m.velocity;
    m.inertia += part->inertia + part->mass * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
    m.angular_momentum += part->angular_momentum + part->mass * d.cross(u);
    m.angular_momentum_scale +=
        part->angular_momentum_scale + part->mass * d.norm() * (part->velocity.norm() + m.velocity.norm());
    m.bounding_radius = std::max(m.bounding_radius, d.norm() + part->bounding_radius);
  }
  derive(m);
  return m;
}

void sort_heaviest_first(std::vector<Aggregate>& aggregates) {
  std::sort(aggregates.begin(), aggregates.end(), [](const Aggregate& x, const Aggregate& y) {
    if (x.mass != y.mass) return x.mass > y.mass;
    return x.label < y.label;
  });
}

std::vector<Aggregate> find_aggregates(const particles::ParticleSet& p, double gap) {
  const std::size_t n = p.size();
  if (n == 0) return {};
  RowGroups groups(n);
  link_touching(p, gap, groups);
  std::vector<std::vector<std::size_t>> members(n);
  for (std::size_t i = 0; i < n; ++i) members[groups.root(i)].push_back(i);  // ascending rows
  std::vector<Aggregate> out;
  for (auto& m : members)
    if (!m.empty()) out.push_back(describe_aggregate(p, std::move(m)));
  sort_heaviest_first(out);
  return out;
}

std::vector<double> cumulative_sizes(const std::vector<Aggregate>& aggregates) {
  std::vector<double> d;
  d.reserve(aggregates.size());
  for (const Aggregate& a : aggregates) d.push_back(a.equivalent_diameter);
  std::sort(d.begin(), d.end(), std::greater<>());
  return d;
}

}  // namespace gravel::analysis

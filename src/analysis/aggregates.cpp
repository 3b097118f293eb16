#include "gravel/analysis/aggregates.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "gravel/core/constants.hpp"

namespace gravel::analysis {
namespace {

/// Union-find over rows.
class Groups {
 public:
  explicit Groups(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), std::size_t{0}); }
  std::size_t root(std::size_t i) {
    while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
    return i;
  }
  void join(std::size_t a, std::size_t b) {
    a = root(a), b = root(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::size_t> parent_;
};

bool linked(const particles::ParticleSet& p, std::size_t i, std::size_t j, double gap) {
  const double reach = p.radius[i] + p.radius[j] + gap * std::min(p.radius[i], p.radius[j]);
  return (p.position[i] - p.position[j]).squaredNorm() <= reach * reach;
}

/// Links every pair within reach. Spheres up to twice the median radius go into a hash grid whose cells
/// hold any linked pair of them in neighbouring cells; the larger ones (merged bodies) are tested against
/// every sphere, which is cheap while they are few.
void link_touching(const particles::ParticleSet& p, double gap, Groups& groups) {
  const std::size_t n = p.size();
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

}  // namespace

Aggregate describe_aggregate(const particles::ParticleSet& p, std::vector<std::size_t> members) {
  Aggregate a;
  a.members = std::move(members);
  const bool spins = p.has(particles::Field::spin);
  double volume = 0.0;
  for (const std::size_t i : a.members) {
    a.mass += p.mass[i];
    a.centre += p.mass[i] * p.position[i];
    a.velocity += p.mass[i] * p.velocity[i];
    volume += p.radius[i] * p.radius[i] * p.radius[i];
  }
  a.centre /= a.mass;
  a.velocity /= a.mass;
  for (const std::size_t i : a.members) {
    const Vec3 r = p.position[i] - a.centre, u = p.velocity[i] - a.velocity;
    const double own = 0.4 * p.mass[i] * p.radius[i] * p.radius[i];
    a.inertia +=
        p.mass[i] * (r.squaredNorm() * Mat3::Identity() - r * r.transpose()) + own * Mat3::Identity();
    a.angular_momentum += p.mass[i] * r.cross(u) + (spins ? Vec3(own * p.spin[i]) : Vec3::Zero());
  }
  a.spin = a.inertia.ldlt().solve(a.angular_momentum);
  const double rate = a.spin.norm();
  a.spin_period = rate > 0.0 ? 2.0 * constants::pi / rate : std::numeric_limits<double>::infinity();
  // Principal moments I1 <= I2 <= I3 of a uniform ellipsoid: I1 = M (b^2 + c^2) / 5, ... so that
  // a^2 = 5 (I2 + I3 - I1) / (2 M) and so on.
  const Vec3 moments = Eigen::SelfAdjointEigenSolver<Mat3>(a.inertia).eigenvalues();  // ascending
  const double f = 5.0 / (2.0 * a.mass);
  a.semi_axes = Vec3(std::sqrt(std::max(0.0, f * (moments[1] + moments[2] - moments[0]))),
                     std::sqrt(std::max(0.0, f * (moments[0] + moments[2] - moments[1]))),
                     std::sqrt(std::max(0.0, f * (moments[0] + moments[1] - moments[2]))));
  a.equivalent_diameter = 2.0 * std::cbrt(volume);
  for (const std::size_t i : a.members)
    a.bounding_radius = std::max(a.bounding_radius, (p.position[i] - a.centre).norm() + p.radius[i]);
  return a;
}

void sort_heaviest_first(std::vector<Aggregate>& aggregates) {
  std::sort(aggregates.begin(), aggregates.end(), [](const Aggregate& x, const Aggregate& y) {
    if (x.mass != y.mass) return x.mass > y.mass;
    return x.members.front() < y.members.front();
  });
}

std::vector<Aggregate> find_aggregates(const particles::ParticleSet& p, double gap) {
  const std::size_t n = p.size();
  if (n == 0) return {};
  Groups groups(n);
  link_touching(p, gap, groups);
  std::vector<std::vector<std::size_t>> members(n);
  for (std::size_t i = 0; i < n; ++i) members[groups.root(i)].push_back(i);  // ascending rows
  std::vector<Aggregate> out;
  for (auto& m : members)
    if (!m.empty()) out.push_back(describe_aggregate(p, std::move(m)));
  sort_heaviest_first(out);  // the roots ascend, so this is the order a stable sort by mass gave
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

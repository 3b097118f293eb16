// handoff: core/ejecta split — friends-of-friends on a k-d tree (nanoflann), then the boundness iteration
// with the connectivity rule of PHYSICS.md §5.2.
//
// nanoflann rather than tree::Tree: the project's tree wants a ParticleSet and reorders it, and it has ball
// queries but no k nearest neighbours (which the remap needs); nanoflann is a header-only Debian dependency
// (libnanoflann-dev) that indexes the SPH arrays in place.
#include "gravel/handoff/split.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "gravel/core/compensated_sum.hpp"
#include "gravel/core/constants.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/core/timer.hpp"
#include "point_kdtree.hpp"

namespace gravel::handoff {
namespace {

using detail::KdTree;
using detail::PointCloud;

using Edge = std::array<std::uint32_t, 2>;

/// The same squared distance everywhere (search filter and brute-force tests alike).
double distance_squared(const Vec3& a, const Vec3& b) {
  const double dx = a.x() - b.x(), dy = a.y() - b.y(), dz = a.z() - b.z();
  return dx * dx + dy * dy + dz * dz;
}

/// Union-find whose root is always the smallest index of its set, so labels are canonical.
class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0u); }
  std::uint32_t find(std::uint32_t i) {
    while (parent_[i] != i) {
      parent_[i] = parent_[parent_[i]];  // path halving
      i = parent_[i];
    }
    return i;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a < b)
      parent_[b] = a;
    else
      parent_[a] = b;
  }

 private:
  std::vector<std::uint32_t> parent_;
};

/// Every friend pair (i < j) once, sorted. lengths: one or positions.size() entries, all > 0.
std::vector<Edge> friend_links(std::span<const Vec3> positions, std::span<const double> lengths) {
  const std::size_t n = positions.size();
  if (n == 0) return {};
  const auto length = [&](std::size_t i) { return lengths.size() == 1 ? lengths[0] : lengths[i]; };
  PointCloud cloud{positions};
  const KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));

  // Fixed chunks filled in parallel and concatenated in order: the result does not depend on the threads.
  constexpr std::size_t kChunk = 2048;
  const std::size_t n_chunks = (n + kChunk - 1) / kChunk;
  std::vector<std::vector<Edge>> chunks(n_chunks);
#pragma omp parallel for schedule(dynamic)
  for (std::size_t c = 0; c < n_chunks; ++c) {
    std::vector<std::pair<std::uint32_t, double>> found;
    auto& out = chunks[c];
    for (std::size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) {
      const double li = length(i);
      // Each pair is recorded from the query of its member with the longer length (ties: the lower index),
      // whose ball [slightly enlarged against rounding in the tree] holds the other.
      const double query[3] = {positions[i].x(), positions[i].y(), positions[i].z()};
      found.clear();
      tree.radiusSearch(query, li * li * (1.0 + 1e-9), found, nanoflann::SearchParams(32, 0.0f, false));
      const std::size_t first = out.size();
      for (const auto& [j, unused] : found) {
        if (j == i) continue;
        const double lj = length(j);
        if (lj > li || (lj == li && j < i)) continue;
        if (distance_squared(positions[i], positions[j]) < li * li) {
          out.push_back(i < j ? Edge{static_cast<std::uint32_t>(i), j}
                              : Edge{j, static_cast<std::uint32_t>(i)});
        }
      }
      std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end());
    }
  }
  std::vector<Edge> edges;
  std::size_t total = 0;
  for (const auto& c : chunks) total += c.size();
  edges.reserve(total);
  for (auto& c : chunks) edges.insert(edges.end(), c.begin(), c.end());
  std::sort(edges.begin(), edges.end());
  return edges;
}

std::vector<std::uint32_t> labels_from(std::size_t n, std::span<const Edge> edges) {
  DisjointSets sets(n);
  for (const Edge& e : edges) sets.unite(e[0], e[1]);
  std::vector<std::uint32_t> label(n);
  for (std::size_t i = 0; i < n; ++i) label[i] = sets.find(static_cast<std::uint32_t>(i));
  return label;
}

void check_lengths(std::size_t n, std::span<const double> lengths) {
  if (!(lengths.size() == 1 || lengths.size() == n))
    throw std::invalid_argument("friends_of_friends: " + std::to_string(lengths.size()) +
                                " linking lengths for " + std::to_string(n) + " points");
  for (double l : lengths)
    if (!(l > 0.0 && std::isfinite(l)))
      throw std::invalid_argument("friends_of_friends: linking lengths must be finite and > 0, got " +
                                  std::to_string(l));
  if (n > std::numeric_limits<std::uint32_t>::max())
    throw std::invalid_argument("friends_of_friends: too many points for 32-bit indices");
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

void check(const SplitParams& p) {
  const auto fail = [](const char* key, const std::string& what) {
    throw ConfigError(std::string("handoff.split.") + key + " must be " + what);
  };
  if (!(p.linking_factor > 0.0 && std::isfinite(p.linking_factor)))
    fail("linking_factor", "finite and > 0, got " + format_double(p.linking_factor));
  if (p.max_iterations < 1) fail("max_iterations", ">= 1, got " + std::to_string(p.max_iterations));
  if (!(p.density_fraction >= 0.0))
    fail("density_fraction", ">= 0, got " + format_double(p.density_fraction));
  if (!(p.reference_density >= 0.0))
    fail("reference_density", ">= 0, got " + format_double(p.reference_density));
  if (!(p.max_damage >= 0.0)) fail("max_damage", ">= 0, got " + format_double(p.max_damage));
}

/// Mass, centre of mass and velocity of a set, as compensated sums (independent of the order of terms).
struct MassSums {
  CompensatedSum m, mx[3], mv[3];
  void add(double mass, const Vec3& x, const Vec3& v) {
    m.add(mass);
    for (int d = 0; d < 3; ++d) {
      mx[d].add(mass * x[d]);
      mv[d].add(mass * v[d]);
    }
  }
  [[nodiscard]] double mass() const { return m.value(); }
  [[nodiscard]] Vec3 first(const CompensatedSum (&s)[3]) const {
    return {s[0].value(), s[1].value(), s[2].value()};
  }
};

}  // namespace

std::vector<std::uint32_t> friends_of_friends(std::span<const Vec3> positions,
                                              std::span<const double> linking_length) {
  check_lengths(positions.size(), linking_length);
  const auto edges = friend_links(positions, linking_length);
  return labels_from(positions.size(), edges);
}

double median_spacing(const particles::SphState& state) {
  std::vector<double> d(state.size());
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = std::cbrt(state.mass[i] / state.density[i]);
  return median(std::move(d));
}

bool two_body_bound(double mass, const Vec3& position, const Vec3& velocity, double body_mass,
                    const Vec3& body_position, const Vec3& body_velocity) noexcept {
  const double r = (position - body_position).norm();
  if (r == 0.0) return true;
  return (velocity - body_velocity).squaredNorm() < 2.0 * constants::G * (body_mass + mass) / r;
}

SplitResult split_core(const particles::SphState& state, const SplitParams& params) {
  check(params);
  const Stopwatch total_clock;
  const std::size_t n = state.size();
  SplitResult out;
  out.is_core.assign(n, 0);
  out.spacing = median_spacing(state);

  // 1. Candidates.
  const double rho0 = params.reference_density > 0.0 ? params.reference_density : median(state.density);
  const bool use_damage = params.max_damage < 1.0 && state.has_damage();
  std::vector<std::uint32_t> candidate;  // original index of candidate c, ascending
  candidate.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (params.density_fraction > 0.0 && !(state.density[i] > params.density_fraction * rho0)) continue;
    if (use_damage && !(state.damage[i] < params.max_damage)) continue;
    candidate.push_back(static_cast<std::uint32_t>(i));
  }
  const std::size_t nc = candidate.size();
  out.n_candidates = nc;
  if (nc == 0) throw PhysicsError("handoff split: no SPH particle passes the density and damage thresholds");

  // 2. Friends-of-friends among the candidates.
  const Stopwatch fof_clock;
  std::vector<Vec3> x(nc), v(nc);
  std::vector<double> m(nc), lengths;
  for (std::size_t c = 0; c < nc; ++c) {
    x[c] = state.position[candidate[c]];
    v[c] = state.velocity[candidate[c]];
    m[c] = state.mass[candidate[c]];
  }
  if (params.scale == LinkingScale::spacing) {
    lengths.assign(1, params.linking_factor * out.spacing);
    out.linking_length = lengths[0];
  } else {
    lengths.resize(nc);
    for (std::size_t c = 0; c < nc; ++c)
      lengths[c] = params.linking_factor * state.smoothing_length[candidate[c]];
    out.linking_length = *std::max_element(lengths.begin(), lengths.end());
  }
  check_lengths(nc, lengths);
  const std::vector<Edge> edges = friend_links(x, lengths);
  const std::vector<std::uint32_t> group = labels_from(nc, edges);
  std::vector<double> group_mass(nc, 0.0);
  std::vector<std::uint32_t> group_count(nc, 0);
  for (std::size_t c = 0; c < nc; ++c) {
    group_mass[group[c]] += m[c];
    ++group_count[group[c]];
  }
  std::uint32_t seed = 0;  // the heaviest group; ties: more members, then the smallest label
  for (std::uint32_t g = 0; g < nc; ++g) {
    if (group_count[g] == 0) continue;
    ++out.n_groups;
    if (group_mass[g] > group_mass[seed] ||
        (group_mass[g] == group_mass[seed] && group_count[g] > group_count[seed]))
      seed = g;
  }
  out.n_largest_group = group_count[seed];
  std::vector<std::uint8_t> in_seed(nc);
  for (std::size_t c = 0; c < nc; ++c) in_seed[c] = group[c] == seed ? 1 : 0;
  out.fof_seconds = fof_clock.seconds();

  // 3. Boundness iteration to a fixed point of the core set.
  const Stopwatch bound_clock;
  std::vector<std::uint8_t> core = in_seed, bound(nc), next(nc);
  std::vector<std::uint32_t> seed_members(nc);
  for (int iteration = 1; iteration <= params.max_iterations; ++iteration) {
    MassSums a;
    for (std::size_t c = 0; c < nc; ++c)
      if (core[c]) a.add(m[c], x[c], v[c]);
    const double mass_a = a.mass();
    const Vec3 mx_a = a.first(a.mx), mv_a = a.first(a.mv);
    std::size_t n_bound = 0;
    for (std::size_t c = 0; c < nc; ++c) {
      if (params.rule == BoundnessRule::add_only && in_seed[c]) {
        bound[c] = 1;
      } else if (core[c]) {  // against the aggregate without itself
        const double rest = mass_a - m[c];
        bound[c] = rest <= 0.0 || two_body_bound(m[c], x[c], v[c], rest, (mx_a - m[c] * x[c]) / rest,
                                                 (mv_a - m[c] * v[c]) / rest);
      } else {
        bound[c] = two_body_bound(m[c], x[c], v[c], mass_a, mx_a / mass_a, mv_a / mass_a);
      }
      n_bound += bound[c];
    }
    out.n_bound = n_bound;
    out.iterations = iteration;
    if (n_bound == 0)
      throw PhysicsError("handoff split: no particle is bound to the largest friends-of-friends group");

    if (params.connected_only) {
      DisjointSets sets(nc);
      for (const Edge& e : edges)
        if (bound[e[0]] && bound[e[1]]) sets.unite(e[0], e[1]);
      std::fill(seed_members.begin(), seed_members.end(), 0u);
      std::vector<std::uint32_t> root(nc);
      std::vector<std::uint32_t> size(nc, 0);
      for (std::uint32_t c = 0; c < nc; ++c) {
        root[c] = sets.find(c);
        if (bound[c]) {
          ++size[root[c]];
          seed_members[root[c]] += in_seed[c];
        }
      }
      // The component holding most seed members (ties: the smallest root); if the seed is wholly unbound,
      // the largest bound component.
      std::uint32_t best = std::numeric_limits<std::uint32_t>::max();
      for (std::uint32_t c = 0; c < nc; ++c) {
        if (!bound[c] || root[c] != c) continue;
        if (best == std::numeric_limits<std::uint32_t>::max() || seed_members[c] > seed_members[best] ||
            (seed_members[c] == seed_members[best] && seed_members[c] == 0 && size[c] > size[best]))
          best = c;
      }
      for (std::size_t c = 0; c < nc; ++c) next[c] = bound[c] && root[c] == best ? 1 : 0;
    } else {
      next = bound;
    }
    if (next == core) {
      out.converged = true;
      break;
    }
    core.swap(next);
  }
  out.boundness_seconds = bound_clock.seconds();

  MassSums core_moments;
  CompensatedSum ejecta_mass;
  for (std::size_t c = 0; c < nc; ++c)
    if (core[c]) out.is_core[candidate[c]] = 1;
  for (std::size_t i = 0; i < n; ++i) {
    if (out.is_core[i]) {
      ++out.n_core;
      core_moments.add(state.mass[i], state.position[i], state.velocity[i]);
    } else {
      ejecta_mass.add(state.mass[i]);
    }
  }
  out.n_ejecta = n - out.n_core;
  out.core_mass = core_moments.mass();
  out.ejecta_mass = ejecta_mass.value();
  out.core_position = core_moments.first(core_moments.mx) / out.core_mass;
  out.core_velocity = core_moments.first(core_moments.mv) / out.core_mass;
  out.seconds = total_clock.seconds();
  return out;
}

}  // namespace gravel::handoff

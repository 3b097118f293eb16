// handoff: the spray as spheres at material density: small coherent groups merged whole, the rest thinned
// within groups if asked, the overlaps left pushed apart and shrunk to touch.
#include "gravel/handoff/spray.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "gravel/core/constants.hpp"
#include "gravel/core/error.hpp"
#include "gravel/merge/merge.hpp"
#include "point_kdtree.hpp"

namespace gravel::handoff {
namespace {

using particles::Field;

double density_of(const SprayParams& params, std::int32_t material, std::uint32_t row) {
  if (material < 0 || static_cast<std::size_t>(material) >= params.material_density.size() ||
      !(params.material_density[static_cast<std::size_t>(material)] > 0.0))
    throw ConfigError("handoff: SPH particle " + std::to_string(row) + " is of material " +
                      std::to_string(material) + ", which has no density for its spray sphere");
  return params.material_density[static_cast<std::size_t>(material)];
}

/// Splits rows[begin, end) into k clusters of neighbours by recursive bisection: along the longest side of
/// the cluster's box, at the mass fraction that gives each half its share of the k clusters. Appends the
/// clusters' [begin, end) ranges (rows is reordered in place).
void bisect(const particles::SphState& sph, std::vector<std::uint32_t>& rows, std::size_t begin,
            std::size_t end, std::size_t k, std::vector<std::pair<std::size_t, std::size_t>>& clusters) {
  if (k <= 1 || end - begin <= 1) {
    clusters.emplace_back(begin, end);
    return;
  }
  Vec3 lo = sph.position[rows[begin]], hi = lo;
  double total = 0.0;
  for (std::size_t a = begin; a < end; ++a) {
    lo = lo.cwiseMin(sph.position[rows[a]]);
    hi = hi.cwiseMax(sph.position[rows[a]]);
    total += sph.mass[rows[a]];
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  std::sort(rows.begin() + static_cast<std::ptrdiff_t>(begin),
            rows.begin() + static_cast<std::ptrdiff_t>(end), [&](std::uint32_t a, std::uint32_t b) {
              const double xa = sph.position[a][axis], xb = sph.position[b][axis];
              return xa != xb ? xa < xb : a < b;
            });
  const std::size_t k_low = k / 2;
  const double wanted = total * static_cast<double>(k_low) / static_cast<double>(k);
  // Each half keeps at least as many particles as clusters.
  const std::size_t first_cut = begin + k_low, last_cut = end - (k - k_low);
  std::size_t cut = first_cut;
  double below = 0.0;
  for (std::size_t a = begin; a < first_cut; ++a) below += sph.mass[rows[a]];
  while (cut < last_cut && below + 0.5 * sph.mass[rows[cut]] < wanted) below += sph.mass[rows[cut++]];
  bisect(sph, rows, begin, cut, k_low, clusters);
  bisect(sph, rows, cut, end, k - k_low, clusters);
}

/// True if two of the bodies overlap (all pairs: spray groups are small).
bool any_overlap(const std::vector<merge::Body>& bodies) {
  for (std::size_t a = 0; a < bodies.size(); ++a)
    for (std::size_t b = a + 1; b < bodies.size(); ++b) {
      const double reach = bodies[a].radius + bodies[b].radius;
      if ((bodies[a].position - bodies[b].position).squaredNorm() < reach * reach) return true;
    }
  return false;
}

/// Two materials' spheres closer than this times the sum of their radii are pushed apart before they are
/// shrunk to touch: shrinking alone would raise their density by up to 1 / kMinShrink^3 (1.95 here).
constexpr double kMinShrink = 0.8;

/// Overlapping pairs of spheres (each once, i < j), by a k-d tree.
std::vector<std::pair<std::uint32_t, std::uint32_t>> overlapping_pairs(const particles::ParticleSet& s) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
  if (s.size() < 2) return out;
  const double r_max = *std::max_element(s.radius.begin(), s.radius.end());
  detail::PointCloud cloud{s.position};
  const detail::KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  std::vector<std::pair<std::uint32_t, double>> found;
  for (std::uint32_t i = 0; i < s.size(); ++i) {
    const double reach = s.radius[i] + r_max;
    const double query[3] = {s.position[i].x(), s.position[i].y(), s.position[i].z()};
    found.clear();
    tree.radiusSearch(query, reach * reach, found, nanoflann::SearchParams(32, 0.0f, false));
    for (const auto& [j, unused] : found) {
      if (j <= i) continue;
      const double sum = s.radius[i] + s.radius[j];
      if ((s.position[i] - s.position[j]).squaredNorm() < sum * sum) out.emplace_back(i, j);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// Per sphere, the radius factor that makes it touch (not overlap) every sphere it overlaps, when both
/// are shrunk by their factors: min over its overlaps of distance / (R_i + R_j), a hair less; 1 if none.
std::vector<double> shrink_factors(const particles::ParticleSet& s) {
  std::vector<double> f(s.size(), 1.0);
  for (const auto& [i, j] : overlapping_pairs(s)) {
    const double q = (s.position[i] - s.position[j]).norm() / (s.radius[i] + s.radius[j]) * (1.0 - 1e-9);
    f[i] = std::min(f[i], q);
    f[j] = std::min(f[j], q);
  }
  return f;
}

/// Rounds of pushing apart before the spheres left overlapping are shrunk whatever the factor.
constexpr int kMaxPushRounds = 20;

/// Pushes i and j apart along their line of centres until they are kMinShrink (R_i + R_j) apart, if they
/// are closer: x_i -= m_j / M s u, x_j += m_i / M s u, so the centre of mass and the momentum stay; the
/// orbital angular momentum changes by m_i m_j / M s u x (v_j - v_i), which the two spins give back in
/// proportion to their moments of inertia. Returns whether it moved them.
bool push_apart(particles::ParticleSet& s, std::size_t i, std::size_t j) {
  const double sum = s.radius[i] + s.radius[j];
  Vec3 d = s.position[j] - s.position[i];
  const double distance = d.norm();
  if (distance >= kMinShrink * sum) return false;
  const Vec3 u = distance > 0.0 ? Vec3(d / distance) : Vec3::UnitX();  // coincident: any fixed direction
  const double step = kMinShrink * sum - distance;
  const double mi = s.mass[i], mj = s.mass[j], m = mi + mj;
  s.position[i] -= mj / m * step * u;
  s.position[j] += mi / m * step * u;
  const Vec3 change = mi * mj / m * step * u.cross(s.velocity[j] - s.velocity[i]);
  const double ii = 0.4 * mi * s.radius[i] * s.radius[i], ij = 0.4 * mj * s.radius[j] * s.radius[j];
  s.spin[i] -= change / (ii + ij);
  s.spin[j] -= change / (ii + ij);
  return true;
}

merge::Body particle_body(const particles::SphState& sph, std::uint32_t row, double density) {
  merge::Body b;
  b.mass = sph.mass[row];
  b.radius = std::cbrt(3.0 * b.mass / (4.0 * constants::pi * density));
  b.position = sph.position[row];
  b.velocity = sph.velocity[row];
  return b;
}

}  // namespace

Spray make_spray(const particles::SphState& sph, std::span<const SphGroup> groups,
                 const SprayParams& params) {
  Spray out;
  particles::ParticleSet& s = out.spheres;
  s.require({Field::spin, Field::color, Field::origin});
  for (std::uint32_t g = 0; g < groups.size(); ++g) {
    // The group's particles by material (ascending material, then row).
    std::vector<std::uint32_t> rows = groups[g].rows;
    std::sort(rows.begin(), rows.end(), [&](std::uint32_t a, std::uint32_t b) {
      return sph.material[a] != sph.material[b] ? sph.material[a] < sph.material[b] : a < b;
    });
    for (std::size_t begin = 0; begin < rows.size();) {
      const std::int32_t material = sph.material[rows[begin]];
      std::size_t end = begin;
      double mass = 0.0;
      while (end < rows.size() && sph.material[rows[end]] == material) mass += sph.mass[rows[end++]];
      const double density = density_of(params, material, rows[begin]);
      std::size_t k = end - begin;
      if (params.target_mass > 0.0)
        k = std::clamp<std::size_t>(static_cast<std::size_t>(std::llround(mass / params.target_mass)), 1, k);
      // A small coherent group (its particles' spheres overlap) is one small body: merged whole, never
      // heavier than the group (one merge after another would move the parts apart and break it up).
      // Larger groups (fragments that could not be resampled) and sparse ones keep their spheres,
      // thinned to clusters of neighbours if asked.
      std::vector<merge::Body> bodies;
      std::vector<std::uint32_t> first_row;
      if (end - begin > 1 && end - begin <= params.max_merged_group) {
        for (std::size_t c = begin; c < end; ++c) bodies.push_back(particle_body(sph, rows[c], density));
        if (any_overlap(bodies)) {
          for (std::size_t c = 1; c < bodies.size(); ++c)
            bodies[0] = merge::merge_pair(bodies[0], bodies[c], density);
          out.n_group_merges += bodies.size() - 1;
          bodies.resize(1);
          first_row.push_back(*std::min_element(rows.begin() + static_cast<std::ptrdiff_t>(begin),
                                                rows.begin() + static_cast<std::ptrdiff_t>(end)));
        } else {
          bodies.clear();
        }
      }
      if (bodies.empty()) {
        std::vector<std::pair<std::size_t, std::size_t>> clusters;
        bisect(sph, rows, begin, end, k, clusters);
        for (const auto& [a, b] : clusters) {
          std::sort(rows.begin() + static_cast<std::ptrdiff_t>(a),
                    rows.begin() + static_cast<std::ptrdiff_t>(b));
          merge::Body body = particle_body(sph, rows[a], density);
          for (std::size_t c = a + 1; c < b; ++c) {
            body = merge::merge_pair(body, particle_body(sph, rows[c], density), density);
            ++out.n_thinned;
          }
          bodies.push_back(body);
          first_row.push_back(rows[a]);
        }
      }
      for (std::size_t c = 0; c < bodies.size(); ++c) {
        const std::size_t i = s.size();
        s.resize(i + 1);
        s.id[i] = first_row[c];
        s.color[i] = material;
        s.origin[i] = groups[g].label();
        merge::set_body(s, i, bodies[c]);
        s.acceleration[i] = Vec3::Zero();
      }
      begin = end;
    }
    out.n_sph += groups[g].rows.size();
  }

  // The overlaps left (sparse particles closer than their spheres, thinned clusters, two groups or two
  // materials side by side) are resolved without moving mass between groups or materials: each pair
  // closer than kMinShrink times the sum of its radii is pushed apart to that distance along its line of
  // centres, by amounts inverse to the masses (the centre of mass and the momentum stay; the spins take
  // the change of the orbital angular momentum), round after round; then every sphere still overlapping is
  // shrunk to touch (its mass stays; its density rises by at most 1 / kMinShrink^3). Should pushing not
  // settle within kMaxPushRounds, the spheres of one group and material still overlapping are merged
  // (merge::resolve_overlaps) and the pushing goes on.
  merge::MergeParams merge_params;
  merge_params.material_density = params.material_density;
  merge_params.alike_only = true;
  for (int round = 0;; ++round) {
    if (round > 0 && round % kMaxPushRounds == 0) {
      const merge::MergeReport merged = merge::resolve_overlaps(s, merge_params);
      out.n_merges += merged.n_merges;
    }
    std::size_t pushed = 0;
    if (round < 3 * kMaxPushRounds)
      for (const auto& [i, j] : overlapping_pairs(s)) pushed += push_apart(s, i, j);
    out.n_pushed += pushed;
    if (pushed > 0) continue;
    const std::vector<double> factor = shrink_factors(s);
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (factor[i] >= 1.0) continue;
      s.radius[i] *= factor[i];
      s.spin[i] /= factor[i] * factor[i];  // the same spin angular momentum (2/5) m R^2 omega
      ++out.n_shrunk;
    }
    break;
  }
  // Ordered by id (resolve_overlaps keeps the input order; thinning made the spheres group by group).
  std::vector<std::size_t> order(s.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return s.id[a] < s.id[b]; });
  s.permute(std::span<const std::size_t>(order));
  return out;
}

}  // namespace gravel::handoff

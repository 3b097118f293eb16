// handoff: materials by nearest SPH particle, masses from the SPH density field, then the exact
// per-material mass and centre-of-mass correction.
#include "gravel/handoff/mass_placement.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include "gravel/core/compensated_sum.hpp"
#include "gravel/core/constants.hpp"
#include "point_kdtree.hpp"
#include "sph_kernel.hpp"

namespace gravel::handoff {
namespace {

using detail::KdTree;
using detail::PointCloud;

/// The largest relative change of a sphere's mass the centre-of-mass correction may make. The core's is a
/// few per cent; a fragment of a few spheres whose centroid is off needs more, and is moved instead (the
/// pipeline), so that no sphere is made much denser than its neighbours.
constexpr double kMaxTilt = 0.25;

/// The fragment's SPH particles of one material, in contiguous arrays, with a k-d tree over them.
struct MaterialCloud {
  std::vector<Vec3> position;
  std::vector<double> mass, volume, smoothing_length;
  CompensatedSum total;
  std::unique_ptr<PointCloud> cloud;
  std::unique_ptr<KdTree> tree;
};

/// The SPH density of the cloud at x: sum m_j W_j / sum V_j W_j over the k nearest (the Shepard mean of
/// rho_j with weights V_j W_j); the nearest particle's density if x is outside every kernel.
double density_at(const MaterialCloud& c, const Vec3& x, std::size_t k, double support,
                  std::vector<std::uint32_t>& index, std::vector<double>& distance2) {
  const double query[3] = {x.x(), x.y(), x.z()};
  const std::size_t found = c.tree->knnSearch(query, k, index.data(), distance2.data());
  double mass = 0.0, volume = 0.0;
  for (std::size_t a = 0; a < found; ++a) {
    const std::uint32_t j = index[a];
    const double w = detail::kernel(std::sqrt(distance2[a]), support * c.smoothing_length[j]);
    mass += c.mass[j] * w;
    volume += c.volume[j] * w;
  }
  if (volume > 0.0) return mass / volume;
  return c.mass[index[0]] / c.volume[index[0]];
}

}  // namespace

PlacedMasses place_masses(const particles::SphState& sph, const SphGroup& fragment, std::span<const Vec3> x,
                          std::span<const double> r, const MassParams& params) {
  const std::size_t n = x.size();
  if (n == 0 || r.size() != n || fragment.rows.empty())
    throw std::invalid_argument("place_masses: no spheres, no SPH particles, or radii of the wrong size");
  PlacedMasses out;

  // Materials of the fragment, in ascending id.
  std::map<std::int32_t, MaterialCloud> clouds;
  for (const std::uint32_t i : fragment.rows) {
    MaterialCloud& c = clouds[sph.material[i]];
    c.position.push_back(sph.position[i]);
    c.mass.push_back(sph.mass[i]);
    c.volume.push_back(sph.mass[i] / sph.density[i]);
    c.smoothing_length.push_back(sph.smoothing_length[i]);
    c.total.add(sph.mass[i]);
  }
  for (auto& [id, c] : clouds) {
    c.cloud = std::make_unique<PointCloud>(PointCloud{c.position});
    c.tree = std::make_unique<KdTree>(3, *c.cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  }

  // 1. Material: that of the nearest SPH particle of the fragment.
  out.material.assign(n, 0);
  std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
  for (const auto& [id, c] : clouds)
    for (std::size_t k = 0; k < n; ++k) {
      const double query[3] = {x[k].x(), x[k].y(), x[k].z()};
      std::uint32_t j = 0;
      double d2 = 0.0;
      c.tree->knnSearch(query, 1, &j, &d2);
      if (d2 < nearest[k]) nearest[k] = d2, out.material[k] = id;  // ties: the lower id (visited first)
    }
  // A material that no sphere got (a thin inclusion) takes the sphere nearest to its heaviest particle
  // whose own material keeps another sphere; heaviest materials first.
  std::map<std::int32_t, std::size_t> count;
  for (const std::int32_t m : out.material) ++count[m];
  std::vector<std::pair<double, std::int32_t>> by_mass;
  for (const auto& [id, c] : clouds) by_mass.emplace_back(-c.total.value(), id);
  std::sort(by_mass.begin(), by_mass.end());
  for (const auto& [unused, id] : by_mass) {
    if (count[id] > 0) continue;
    const MaterialCloud& c = clouds.at(id);
    const Vec3 heaviest =
        c.position[static_cast<std::size_t>(std::max_element(c.mass.begin(), c.mass.end()) - c.mass.begin())];
    std::size_t best = n;
    for (std::size_t k = 0; k < n; ++k)
      if (count[out.material[k]] > 1 &&
          (best == n || (x[k] - heaviest).squaredNorm() < (x[best] - heaviest).squaredNorm()))
        best = k;
    if (best == n) {
      ++out.n_lost_materials;
      continue;
    }
    --count[out.material[best]];
    out.material[best] = id;
    ++count[id];
    ++out.n_relabelled;
  }

  // 2. Weights: volume times the material's SPH density there (or volume alone).
  std::vector<double> w(n);
  {
    const std::size_t k_max = static_cast<std::size_t>(std::max(1, params.n_neighbours));
    std::vector<std::uint32_t> index(k_max);
    std::vector<double> distance2(k_max);
    for (std::size_t k = 0; k < n; ++k) {
      w[k] = 4.0 / 3.0 * constants::pi * r[k] * r[k] * r[k];
      if (params.rule == MassRule::sph_density) {
        const MaterialCloud& c = clouds.at(out.material[k]);
        w[k] *=
            density_at(c, x[k], std::min(k_max, c.position.size()), params.kernel_support, index, distance2);
      }
    }
  }

  // 3. Exact: m_k = w_k (c_mu + a . d_k), d_k = (x_k - X) / scale, with sum_{k in mu} m_k = M_mu and
  // sum m_k d_k = 0. Unknowns c (one per material with spheres) and a; in units of the fragment's mass and
  // size (the system mixes kg, kg m and kg m^2); solved twice, the second pass on the first's masses
  // removing its round-off. A material whose mass went nowhere is added to the heaviest one.
  std::vector<std::int32_t> ids;
  std::map<std::int32_t, int> column;
  for (const auto& [id, c] : clouds)
    if (count[id] > 0) column[id] = static_cast<int>(ids.size()), ids.push_back(id);
  const double mass_unit = fragment.mass;
  std::vector<double> target(ids.size());
  for (std::size_t u = 0; u < ids.size(); ++u) target[u] = clouds.at(ids[u]).total.value() / mass_unit;
  for (const auto& [id, c] : clouds)
    if (count[id] == 0)
      target[static_cast<std::size_t>(column.at(by_mass.front().second))] += c.total.value() / mass_unit;
  const Vec3 centre = fragment.position;
  double size = 0.0;
  for (std::size_t k = 0; k < n; ++k) size = std::max(size, (x[k] - centre).norm());
  if (!(size > 0.0)) size = 1.0;
  const int nm = static_cast<int>(ids.size());
  std::vector<double> m(n);
  CompensatedSum w_total;
  for (const double v : w) w_total.add(v);
  for (std::size_t k = 0; k < n; ++k) m[k] = w[k] / w_total.value();
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<CompensatedSum> wsum(ids.size());
    std::vector<std::array<CompensatedSum, 3>> ssum(ids.size());
    std::array<CompensatedSum, 9> t;
    for (std::size_t k = 0; k < n; ++k) {
      const auto u = static_cast<std::size_t>(column.at(out.material[k]));
      const Vec3 d = (x[k] - centre) / size;
      wsum[u].add(m[k]);
      for (int a = 0; a < 3; ++a) ssum[u][a].add(m[k] * d[a]);
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) t[3 * a + b].add(m[k] * d[a] * d[b]);
    }
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nm + 3, nm + 3);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nm + 3);
    for (int u = 0; u < nm; ++u) {
      const auto su = static_cast<std::size_t>(u);
      A(u, u) = wsum[su].value();
      for (int a = 0; a < 3; ++a) A(u, nm + a) = A(nm + a, u) = ssum[su][a].value();
      rhs(u) = target[su];
    }
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) A(nm + a, nm + b) = t[static_cast<std::size_t>(3 * a + b)].value();
    Eigen::VectorXd solution = A.fullPivLu().solve(rhs);
    // The linear term corrects the placement's surface error and round-off; it must not move mass across
    // the body: if it would change a sphere's mass by more than kMaxTilt, keep only the per-material factors
    // (the centre of mass is then not exact).
    const Vec3 slope(solution(nm), solution(nm + 1), solution(nm + 2));
    double worst = 0.0;
    for (std::size_t k = 0; k < n; ++k)
      worst =
          std::max(worst, std::abs(slope.dot((x[k] - centre) / size) / solution(column.at(out.material[k]))));
    if (out.limited || worst > kMaxTilt || !solution.allFinite()) {
      out.limited = true;
      for (int u = 0; u < nm; ++u) solution(u) = target[static_cast<std::size_t>(u)] / A(u, u);
      solution.tail(3).setZero();
    }
    if (pass == 0) out.max_correction = worst;
    for (std::size_t k = 0; k < n; ++k)
      m[k] *= solution(column.at(out.material[k])) + solution.tail<3>().dot((x[k] - centre) / size);
  }
  for (double& v : m) v *= mass_unit;
  out.mass = std::move(m);
  return out;
}

}  // namespace gravel::handoff

// tests: what a scientist checks on a handoff's output against its SPH input, computed here from the two
// particle sets alone (long double sums, a cell grid of our own for the overlaps, friends-of-friends of
// our own for the groups), never from the pipeline's report.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <unordered_map>
#include <vector>

#include "fof.hpp"
#include "gravel/core/vec3.hpp"
#include "gravel/handoff/ks.hpp"
#include "gravel/particles/particle_set.hpp"
#include "gravel/particles/sph_state.hpp"

namespace gravel::testing_util {

struct LongVec {
  long double v[3] = {0, 0, 0};
  void add(const Vec3& x, long double w) {
    for (int a = 0; a < 3; ++a) v[a] += w * static_cast<long double>(x[a]);
  }
  [[nodiscard]] long double norm() const { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }
  [[nodiscard]] long double distance(const LongVec& o) const {
    const long double d[3] = {v[0] - o.v[0], v[1] - o.v[1], v[2] - o.v[2]};
    return std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  }
};

/// Mass, mass per material, centre of mass, momentum, and the angular momentum about the centre of mass
/// (orbital + (2/5) m R^2 omega if spins are given), in long double.
struct LongLedger {
  long double mass = 0;
  std::map<std::int32_t, long double> material_mass;
  LongVec com, momentum, angular_momentum;
  long double rms_radius = 0;
};

inline LongLedger long_ledger(std::span<const Vec3> x, std::span<const Vec3> v, std::span<const double> m,
                              std::span<const std::int32_t> material, std::span<const double> radius = {},
                              std::span<const Vec3> spin = {}) {
  LongLedger t;
  LongVec mx, mv;
  for (std::size_t i = 0; i < x.size(); ++i) {
    t.mass += m[i];
    t.material_mass[material[i]] += m[i];
    mx.add(x[i], m[i]);
    mv.add(v[i], m[i]);
  }
  for (int a = 0; a < 3; ++a) t.com.v[a] = mx.v[a] / t.mass;
  t.momentum = mv;
  long double r2 = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    long double d[3], u[3];
    for (int a = 0; a < 3; ++a) d[a] = x[i][a] - t.com.v[a], u[a] = v[i][a] - mv.v[a] / t.mass;
    const long double mi = m[i];
    t.angular_momentum.v[0] += mi * (d[1] * u[2] - d[2] * u[1]);
    t.angular_momentum.v[1] += mi * (d[2] * u[0] - d[0] * u[2]);
    t.angular_momentum.v[2] += mi * (d[0] * u[1] - d[1] * u[0]);
    if (!spin.empty())
      for (int a = 0; a < 3; ++a) t.angular_momentum.v[a] += 0.4L * mi * radius[i] * radius[i] * spin[i][a];
    r2 += mi * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  }
  t.rms_radius = std::sqrt(r2 / t.mass);
  return t;
}

/// Overlapping pairs (|x_i - x_j| < R_i + R_j), from a hash grid of cells the largest diameter wide.
inline std::size_t count_overlapping_pairs(const particles::ParticleSet& p) {
  if (p.size() < 2) return 0;
  const double cell = 2.0 * *std::max_element(p.radius.begin(), p.radius.end());
  const auto key = [&](long x, long y, long z) {
    return (x * 73856093L) ^ (y * 19349663L) ^ (z * 83492791L);
  };
  const auto coordinate = [&](double v) { return static_cast<long>(std::floor(v / cell)); };
  std::unordered_multimap<long, std::size_t> grid;
  for (std::size_t i = 0; i < p.size(); ++i)
    grid.emplace(
        key(coordinate(p.position[i].x()), coordinate(p.position[i].y()), coordinate(p.position[i].z())), i);
  std::size_t n = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const long cx = coordinate(p.position[i].x()), cy = coordinate(p.position[i].y()),
               cz = coordinate(p.position[i].z());
    std::vector<std::size_t> seen;
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) {
          const auto [a, b] = grid.equal_range(key(cx + dx, cy + dy, cz + dz));
          for (auto it = a; it != b; ++it) {
            const std::size_t j = it->second;
            if (j <= i || std::find(seen.begin(), seen.end(), j) != seen.end()) continue;
            seen.push_back(j);
            const double reach = p.radius[i] + p.radius[j];
            n += (p.position[i] - p.position[j]).squaredNorm() < reach * reach;
          }
        }
  }
  return n;
}

/// The figures the handoff must meet, measured on (sph, out).
struct HandoffFigures {
  double mass_rel_error = 0, max_material_mass_rel_error = 0, com_shift = 0, momentum_rel_error = 0;
  double angular_momentum_com_rel_error = 0;
  double ks_speed = 0, max_material_ks = 0;
  double max_density_ratio = 0;  // the densest sphere over its material's median SPH density
  double heaviest_sphere_fraction = 0;
  std::size_t n_overlaps = 0;
  /// Friends-of-friends groups of all SPH particles at `link` against the output mass whose origin row is
  /// in each: the largest relative difference over the ten heaviest, and over the mass outside the heaviest.
  double spectrum_top10_rel_error = 0, fragments_mass_rel_error = 0;
};

inline HandoffFigures measure_handoff(const particles::SphState& sph, const particles::ParticleSet& out,
                                      double link) {
  HandoffFigures f;
  const LongLedger a = long_ledger(sph.position, sph.velocity, sph.mass, sph.material);
  const LongLedger b = long_ledger(out.position, out.velocity, out.mass, out.color, out.radius, out.spin);
  f.mass_rel_error = static_cast<double>(std::abs(b.mass - a.mass) / a.mass);
  for (const auto& [id, m] : a.material_mass) {
    const auto it = b.material_mass.find(id);
    const long double got = it == b.material_mass.end() ? 0 : it->second;
    f.max_material_mass_rel_error =
        std::max(f.max_material_mass_rel_error, static_cast<double>(std::abs(got - m) / m));
  }
  f.com_shift = static_cast<double>(a.com.distance(b.com) / a.rms_radius);
  long double p_scale = 0;
  for (std::size_t i = 0; i < sph.size(); ++i) p_scale += sph.mass[i] * sph.velocity[i].norm();
  f.momentum_rel_error =
      static_cast<double>(a.momentum.distance(b.momentum) / std::max(a.momentum.norm(), 1e-3L * p_scale));
  f.angular_momentum_com_rel_error =
      static_cast<double>(a.angular_momentum.distance(b.angular_momentum) / a.angular_momentum.norm());

  const Vec3 frame(static_cast<double>(a.momentum.v[0] / a.mass),
                   static_cast<double>(a.momentum.v[1] / a.mass),
                   static_cast<double>(a.momentum.v[2] / a.mass));
  std::map<std::int32_t, std::vector<double>> s_in, m_in, s_out, m_out, rho_in;
  std::vector<double> all_in, all_out;
  for (std::size_t i = 0; i < sph.size(); ++i) {
    all_in.push_back((sph.velocity[i] - frame).norm());
    s_in[sph.material[i]].push_back(all_in.back());
    m_in[sph.material[i]].push_back(sph.mass[i]);
    rho_in[sph.material[i]].push_back(sph.density[i]);
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    all_out.push_back((out.velocity[i] - frame).norm());
    s_out[out.color[i]].push_back(all_out.back());
    m_out[out.color[i]].push_back(out.mass[i]);
  }
  f.ks_speed = handoff::ks_distance(all_in, sph.mass, all_out, out.mass);
  for (auto& [id, speeds] : s_in) {
    if (!s_out.count(id)) {
      f.max_material_ks = 1.0;
      continue;
    }
    f.max_material_ks =
        std::max(f.max_material_ks, handoff::ks_distance(speeds, m_in[id], s_out[id], m_out[id]));
  }
  std::map<std::int32_t, double> median;
  for (auto& [id, rho] : rho_in) {
    std::nth_element(rho.begin(), rho.begin() + static_cast<std::ptrdiff_t>(rho.size() / 2), rho.end());
    median[id] = rho[rho.size() / 2];
  }
  double total = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double rho = out.mass[i] / (4.0 / 3.0 * 3.14159265358979323846 * std::pow(out.radius[i], 3));
    f.max_density_ratio = std::max(f.max_density_ratio, rho / median.at(out.color[i]));
    f.heaviest_sphere_fraction = std::max(f.heaviest_sphere_fraction, out.mass[i]);
    total += out.mass[i];
  }
  f.heaviest_sphere_fraction /= total;
  f.n_overlaps = count_overlapping_pairs(out);

  const std::vector<std::size_t> label = fof_labels(sph.position, link);
  std::unordered_map<std::size_t, double> group_in, group_out;
  for (std::size_t i = 0; i < sph.size(); ++i) group_in[label[i]] += sph.mass[i];
  for (std::size_t i = 0; i < out.size(); ++i) group_out[label[out.origin[i]]] += out.mass[i];
  std::vector<std::pair<double, std::size_t>> order;
  for (const auto& [g, m] : group_in) order.emplace_back(-m, g);
  std::sort(order.begin(), order.end());
  for (std::size_t k = 0; k < std::min<std::size_t>(10, order.size()); ++k) {
    const double m = -order[k].first;
    f.spectrum_top10_rel_error =
        std::max(f.spectrum_top10_rel_error, std::abs(group_out[order[k].second] - m) / m);
  }
  const double rest_in = static_cast<double>(a.mass) + order.front().first;
  const double rest_out = static_cast<double>(b.mass) - group_out[order.front().second];
  f.fragments_mass_rel_error = rest_in > 0 ? std::abs(rest_out - rest_in) / rest_in : 0.0;
  return f;
}

}  // namespace gravel::testing_util

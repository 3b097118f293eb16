// handoff: the output against the SPH input — ledgers about the centre of mass, per material, speeds,
// densities, the fragment spectrum.
#include "verify.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>
#include <vector>

#include "gravel/core/compensated_sum.hpp"
#include "gravel/handoff/ks.hpp"
#include "point_kdtree.hpp"

namespace gravel::handoff {
namespace {

struct Sum3 {
  std::array<CompensatedSum, 3> c;
  void add(const Vec3& v) {
    for (int a = 0; a < 3; ++a) c[a].add(v[a]);
  }
  [[nodiscard]] Vec3 value() const { return {c[0].value(), c[1].value(), c[2].value()}; }
};

/// Mass, centre of mass, momentum, angular momentum about the origin and about the centre of mass (spins
/// as (2/5) m R^2 omega), and the scales sum m |v|, sum m |x| |v|, sum m |x - X| |v - V| for relative
/// errors, and the rms radius about the centre of mass. Two passes of compensated sums.
struct Totals {
  double mass = 0.0;
  Vec3 position = Vec3::Zero(), velocity = Vec3::Zero(), momentum = Vec3::Zero();
  Vec3 angular_momentum = Vec3::Zero(), angular_momentum_com = Vec3::Zero();
  double momentum_scale = 0.0, angular_momentum_scale = 0.0, angular_momentum_com_scale = 0.0;
  double rms_radius = 0.0;
};

Totals totals(std::span<const Vec3> x, std::span<const Vec3> v, std::span<const double> m,
              std::span<const double> radius, std::span<const Vec3> spin) {
  Totals t;
  CompensatedSum mass, p_scale, l_scale;
  Sum3 mx, p, l;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const Vec3 mv = m[i] * v[i];
    mass.add(m[i]);
    mx.add(m[i] * x[i]);
    p.add(mv);
    Vec3 li = x[i].cross(mv);
    double spin_scale = 0.0;
    if (!spin.empty()) {
      const Vec3 s = 0.4 * m[i] * radius[i] * radius[i] * spin[i];
      li += s;
      spin_scale = s.norm();
    }
    l.add(li);
    p_scale.add(mv.norm());
    l_scale.add(x[i].norm() * mv.norm() + spin_scale);
  }
  t.mass = mass.value();
  t.position = mx.value() / t.mass;
  t.momentum = p.value();
  t.velocity = t.momentum / t.mass;
  t.angular_momentum = l.value();
  t.momentum_scale = p_scale.value();
  t.angular_momentum_scale = l_scale.value();
  // About the centre of mass, from the differences (no cancellation between large terms).
  Sum3 lc;
  CompensatedSum lc_scale, r2;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const Vec3 dx = x[i] - t.position, dv = v[i] - t.velocity;
    Vec3 li = m[i] * dx.cross(dv);
    double spin_scale = 0.0;
    if (!spin.empty()) {
      const Vec3 s = 0.4 * m[i] * radius[i] * radius[i] * spin[i];
      li += s;
      spin_scale = s.norm();
    }
    lc.add(li);
    lc_scale.add(m[i] * dx.norm() * dv.norm() + spin_scale);
    r2.add(m[i] * dx.squaredNorm());
  }
  t.angular_momentum_com = lc.value();
  t.angular_momentum_com_scale = lc_scale.value();
  t.rms_radius = std::sqrt(r2.value() / t.mass);
  return t;
}

double relative(const Vec3& out, const Vec3& in, double scale) {
  const double denominator = in.norm() >= 1e-3 * scale ? in.norm() : scale;
  return denominator > 0.0 ? (out - in).norm() / denominator : (out - in).norm();
}

double median(std::vector<double> values) {
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

}  // namespace

OverlapCount count_overlaps(std::span<const Vec3> x, std::span<const double> radius) {
  OverlapCount out;
  const std::size_t n = x.size();
  if (n < 2) return out;
  detail::PointCloud cloud{x};
  const detail::KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  // Each pair once, from the query of its member with the larger radius (ties: the lower index), within
  // 2.5 of that radius: every overlapping and touching pair, and the gaps of near neighbours.
  std::vector<std::pair<std::uint32_t, double>> found;
  for (std::uint32_t i = 0; i < n; ++i) {
    const double reach = 2.5 * radius[i];
    const double query[3] = {x[i].x(), x[i].y(), x[i].z()};
    found.clear();
    tree.radiusSearch(query, reach * reach, found, nanoflann::SearchParams(32, 0.0f, false));
    for (const auto& [j, unused] : found) {
      if (j == i || radius[j] > radius[i] || (radius[j] == radius[i] && j < i)) continue;
      const double gap = (x[i] - x[j]).norm() - (radius[i] + radius[j]);
      out.min_gap = std::min(out.min_gap, gap);
      if (gap < 0.0) ++out.n_overlaps;
    }
  }
  return out;
}

namespace detail {

Vec3 verify(const VerifyInput& in, PipelineReport& report) {
  const particles::SphState& sph = in.sph;
  const particles::ParticleSet& out = in.out;
  const OverlapCount overlaps = count_overlaps(out.position, out.radius);
  report.n_overlaps = overlaps.n_overlaps;
  report.min_gap = overlaps.min_gap;
  report.min_radius = *std::min_element(out.radius.begin(), out.radius.end());
  report.max_radius = *std::max_element(out.radius.begin(), out.radius.end());

  const Totals a = totals(sph.position, sph.velocity, sph.mass, {}, {});
  const Totals b = totals(out.position, out.velocity, out.mass, out.radius, out.spin);
  report.mass_rel_error = std::abs(b.mass - a.mass) / a.mass;
  report.momentum_rel_error = relative(b.momentum, a.momentum, a.momentum_scale);
  report.angular_momentum_rel_error =
      relative(b.angular_momentum, a.angular_momentum, a.angular_momentum_scale);
  report.com_shift = (b.position - a.position).norm() / a.rms_radius;
  report.angular_momentum_com_rel_error =
      relative(b.angular_momentum_com, a.angular_momentum_com, a.angular_momentum_com_scale);

  // Speeds about the SPH centre-of-mass velocity (the output's own, to round-off).
  const Vec3 frame = a.velocity;
  std::vector<double> speed_in(sph.size()), speed_out(out.size());
  for (std::size_t i = 0; i < sph.size(); ++i) speed_in[i] = (sph.velocity[i] - frame).norm();
  for (std::size_t i = 0; i < out.size(); ++i) speed_out[i] = (out.velocity[i] - frame).norm();
  report.ks_speed = ks_distance(speed_in, sph.mass, speed_out, out.mass);
  {
    std::vector<double> core_in, core_in_mass, core_out, core_out_mass;
    for (std::size_t i = 0; i < sph.size(); ++i)
      if (in.sph_is_core[i]) {
        core_in.push_back((sph.velocity[i] - in.sph_core_velocity).norm());
        core_in_mass.push_back(sph.mass[i]);
      }
    for (std::size_t i = 0; i < report.n_core; ++i) {
      core_out.push_back((out.velocity[i] - in.sph_core_velocity).norm());
      core_out_mass.push_back(out.mass[i]);
    }
    report.ks_speed_core = ks_distance(core_in, core_in_mass, core_out, core_out_mass);
  }

  // Per material.
  struct Sample {
    std::vector<double> speed, mass, density;
    CompensatedSum total;
  };
  std::map<std::int32_t, std::pair<Sample, Sample>> by_material;  // SPH, output
  for (std::size_t i = 0; i < sph.size(); ++i) {
    Sample& s = by_material[sph.material[i]].first;
    s.speed.push_back(speed_in[i]);
    s.mass.push_back(sph.mass[i]);
    s.density.push_back(sph.density[i]);
    s.total.add(sph.mass[i]);
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    Sample& s = by_material[out.color[i]].second;
    s.speed.push_back(speed_out[i]);
    s.mass.push_back(out.mass[i]);
    s.density.push_back(out.mass[i] / (4.0 / 3.0 * std::numbers::pi * std::pow(out.radius[i], 3)));
    s.total.add(out.mass[i]);
  }
  report.materials.clear();
  report.material_mass_rel_error = 0.0;
  report.max_density_ratio = 0.0;
  for (auto& [id, pair] : by_material) {
    auto& [s_in, s_out] = pair;
    MaterialReport m;
    m.id = id;
    m.n_sph = s_in.mass.size();
    m.n_out = s_out.mass.size();
    m.sph_mass = s_in.total.value();
    m.out_mass = s_out.total.value();
    m.mass_rel_error = m.sph_mass > 0.0 ? std::abs(m.out_mass - m.sph_mass) / m.sph_mass : 1.0;
    if (!s_in.density.empty()) m.median_sph_density = median(s_in.density);
    if (m.n_sph > 0 && m.n_out > 0) {
      m.ks_speed = ks_distance(s_in.speed, s_in.mass, s_out.speed, s_out.mass);
      for (const double rho : s_out.density)
        m.max_density_ratio = std::max(m.max_density_ratio, rho / m.median_sph_density);
    } else {
      m.ks_speed = 1.0;
    }
    report.material_mass_rel_error = std::max(report.material_mass_rel_error, m.mass_rel_error);
    report.max_density_ratio = std::max(report.max_density_ratio, m.max_density_ratio);
    report.materials.push_back(m);
  }

  // Fragment spectrum: the output's bodies are its spheres grouped by the group they came from.
  std::map<std::uint64_t, CompensatedSum> body_mass;
  for (std::size_t i = 0; i < out.size(); ++i) body_mass[out.origin[i]].add(out.mass[i]);
  report.sph_group_masses.clear();
  for (const auto& [label, mass] : in.sph_groups) report.sph_group_masses.push_back(mass);
  std::sort(report.sph_group_masses.begin(), report.sph_group_masses.end(), std::greater<>());
  report.body_masses.clear();
  for (const auto& [label, mass] : body_mass) report.body_masses.push_back(mass.value());
  std::sort(report.body_masses.begin(), report.body_masses.end(), std::greater<>());
  report.largest_body_mass_fraction = report.body_masses.front() / b.mass;
  report.sph_largest_group_mass_fraction = report.sph_group_masses.front() / a.mass;
  report.heaviest_sphere_mass_fraction = *std::max_element(out.mass.begin(), out.mass.end()) / b.mass;
  report.spectrum_top10_rel_error = 0.0;
  const std::size_t top = std::min<std::size_t>(10, report.sph_group_masses.size());
  for (std::size_t k = 0; k < top; ++k) {
    const double body = k < report.body_masses.size() ? report.body_masses[k] : 0.0;
    report.spectrum_top10_rel_error =
        std::max(report.spectrum_top10_rel_error,
                 std::abs(body - report.sph_group_masses[k]) / report.sph_group_masses[k]);
  }
  const double rest_in = a.mass - report.sph_group_masses.front(),
               rest_out = b.mass - report.body_masses.front();
  report.fragments_mass_rel_error =
      rest_in > 0.0 ? std::abs(rest_out - rest_in) / rest_in : std::abs(rest_out) / a.mass;
  return frame;
}

}  // namespace detail
}  // namespace gravel::handoff

// handoff: the stages of PHYSICS.md §5.3 in order, and the verification of the result against the input.
#include "gravel/handoff/pipeline.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "gravel/core/compensated_sum.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/handoff/ks.hpp"
#include "gravel/merge/merge.hpp"

namespace gravel::handoff {
namespace {

/// Mass, momentum and angular momentum about the origin (spins as (2/5) m R^2 omega), compensated, with
/// the scales sum m |v| and sum m |x| |v| for relative errors.
struct Totals {
  double mass = 0.0;
  Vec3 momentum = Vec3::Zero();
  Vec3 angular_momentum = Vec3::Zero();
  double momentum_scale = 0.0;
  double angular_momentum_scale = 0.0;
};

Totals totals(std::span<const Vec3> x, std::span<const Vec3> v, std::span<const double> m,
              std::span<const double> radius, std::span<const Vec3> spin) {
  CompensatedSum mass, p_scale, l_scale;
  std::array<CompensatedSum, 3> p, l;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mass.add(m[i]);
    const Vec3 mv = m[i] * v[i];
    Vec3 li = x[i].cross(mv);
    if (!spin.empty()) li += 0.4 * m[i] * radius[i] * radius[i] * spin[i];
    for (int k = 0; k < 3; ++k) p[k].add(mv[k]), l[k].add(li[k]);
    p_scale.add(mv.norm());
    l_scale.add(x[i].norm() * mv.norm() +
                (spin.empty() ? 0.0 : 0.4 * m[i] * radius[i] * radius[i] * spin[i].norm()));
  }
  Totals t;
  t.mass = mass.value();
  for (int k = 0; k < 3; ++k) t.momentum[k] = p[k].value(), t.angular_momentum[k] = l[k].value();
  t.momentum_scale = p_scale.value();
  t.angular_momentum_scale = l_scale.value();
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

/// Density of the ejecta spheres and of the bodies merged from them [kg/m^3]: the configured one, else the
/// grain density when the core is built of grains of a given density (every output sphere the same
/// material), else the median SPH density of the core — the solid material the SPH run modelled
/// (PHYSICS.md §5.1: the target material's density, as pkdgrav hand-offs used; §3.3: merging at a fixed
/// density). Not each particle's own SPH density: equal-volume spheres at that density reach 0.62 of the
/// particle's own spacing (m / rho)^(1/3), so they overlap their SPH neighbours however far a stream has
/// thinned out, and merging them (volume kept) runs through the whole stream (§5.1's overlap problem). At
/// the material density rho0 a sphere has radius 0.62 d0, d0 = (m / rho0)^(1/3): ejecta thinned to below
/// rho0 / 1.9 (spacing > 1.24 d0) stay apart, and a coherent clump at rho0 merges into one body of the
/// clump's own volume, not more.
double ejecta_density(const ic::SphState& sph, const SplitResult& split, const PipelineParams& params) {
  if (params.ejecta_density) return *params.ejecta_density;
  if (params.aggregate.density_rule == BulkDensityRule::grain_density) return params.aggregate.grain_density;
  std::vector<double> core_density;
  core_density.reserve(split.n_core);
  for (std::size_t i = 0; i < sph.size(); ++i)
    if (split.is_core[i]) core_density.push_back(sph.density[i]);
  return median(std::move(core_density));
}

}  // namespace

PipelineParams pipeline_params(const config::Handoff& h) {
  PipelineParams p;
  p.split.scale = h.split_scale == "smoothing_length" ? LinkingScale::smoothing_length : LinkingScale::spacing;
  p.split.linking_factor = h.linking_factor;
  p.split.rule = h.split_rule == "add_only" ? BoundnessRule::add_only : BoundnessRule::add_remove;
  p.split.connected_only = h.connected_only;
  p.split.density_fraction = h.density_fraction;
  p.split.reference_density = h.reference_density;
  p.split.max_damage = h.max_damage;
  p.alpha_multiple = h.alpha_multiple;
  p.aggregate.kind = h.aggregate_kind == "random"    ? AggregateKind::random
                     : h.aggregate_kind == "settled" ? AggregateKind::settled
                                                     : AggregateKind::hcp;
  p.aggregate.settle.mu_s = h.settle_mu_s;
  p.aggregate.settle.mu_r = h.settle_mu_r;
  p.aggregate.settle.eps_n = p.aggregate.settle.eps_t = h.settle_eps_n;
  p.aggregate.settle.max_steps = h.settle_max_steps;
  p.aggregate.settle_max_n = h.settle_max_n;
  p.aggregate.packing_fraction = h.packing_fraction;
  p.aggregate.density_rule =
      h.density_rule == "grain_density" ? BulkDensityRule::grain_density : BulkDensityRule::mass_consistent;
  p.aggregate.grain_density = h.grain_density;
  p.n_core = h.n_core.value_or(0);
  p.n_out = h.n_out.value_or(0);
  p.remap.interpolation = h.interpolation == "nearest"  ? VelocityInterpolation::nearest
                          : h.interpolation == "linear" ? VelocityInterpolation::linear
                                                        : VelocityInterpolation::shepard;
  p.remap.spin = h.spins == "curl" ? SpinEstimate::curl : SpinEstimate::none;
  p.remap.n_neighbours = static_cast<int>(h.neighbours);
  p.remap.kernel_support = h.kernel_support;
  p.ejecta_density = h.ejecta_density;
  p.seed = h.seed;
  return p;
}

io::SphReadOptions sph_read_options(const config::Handoff& h) {
  io::SphReadOptions o;
  o.format = io::sph_format_from_name(h.format).value_or(io::SphFormat::automatic);
  o.units = {h.length_unit, h.mass_unit, h.time_unit};
  if (h.columns) {
    const auto& c = *h.columns;
    const auto u = [](std::int64_t k) { return static_cast<std::size_t>(k); };
    io::SphColumnNumbers n;
    n.x = u(c.x), n.y = u(c.y), n.z = u(c.z), n.vx = u(c.vx), n.vy = u(c.vy), n.vz = u(c.vz);
    n.mass = u(c.mass), n.density = u(c.density), n.smoothing_length = u(c.smoothing_length);
    if (c.material) n.material = u(*c.material);
    if (c.damage) n.damage = u(*c.damage);
    o.columns = n;
  }
  return o;
}

OverlapCount count_overlaps(std::span<const Vec3> x, std::span<const double> radius) {
  OverlapCount out;
  const std::size_t n = x.size();
  if (n < 2) return out;
  const double r_max = *std::max_element(radius.begin(), radius.end());
  Vec3 lo = x[0], hi = x[0];
  for (const Vec3& p : x) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  // Cells of edge >= 2.5 r_max (so overlapping and touching pairs, e.g. two exactly touching spheres of the
  // largest radius, are in neighbouring cells and inside the cut below), at most ~n cells.
  const double reach = 2.5 * r_max;
  double edge = std::max(reach, 1e-300);
  const Vec3 extent = hi - lo;
  while ((std::floor(extent.x() / edge) + 1) * (std::floor(extent.y() / edge) + 1) *
             (std::floor(extent.z() / edge) + 1) > 4.0 * static_cast<double>(n))
    edge *= 1.5;
  std::array<std::int64_t, 3> dims{};
  for (int k = 0; k < 3; ++k) dims[k] = static_cast<std::int64_t>(extent[k] / edge) + 1;
  const auto cell_of = [&](const Vec3& p, int k) {
    return std::min<std::int64_t>(dims[k] - 1, static_cast<std::int64_t>((p[k] - lo[k]) / edge));
  };
  std::vector<std::pair<std::int64_t, std::uint32_t>> keyed(n);
  for (std::size_t i = 0; i < n; ++i)
    keyed[i] = {(cell_of(x[i], 2) * dims[1] + cell_of(x[i], 1)) * dims[0] + cell_of(x[i], 0),
                static_cast<std::uint32_t>(i)};
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::int64_t> keys(n);
  for (std::size_t i = 0; i < n; ++i) keys[i] = keyed[i].first;
  for (std::size_t a = 0; a < n; ++a) {
    const std::uint32_t i = keyed[a].second;
    const std::int64_t cx = cell_of(x[i], 0), cy = cell_of(x[i], 1), cz = cell_of(x[i], 2);
    for (std::int64_t dz = -1; dz <= 1; ++dz)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dx = -1; dx <= 1; ++dx) {
          const std::int64_t qx = cx + dx, qy = cy + dy, qz = cz + dz;
          if (qx < 0 || qy < 0 || qz < 0 || qx >= dims[0] || qy >= dims[1] || qz >= dims[2]) continue;
          const std::int64_t key = (qz * dims[1] + qy) * dims[0] + qx;
          auto it = std::lower_bound(keys.begin(), keys.end(), key);
          for (std::size_t b = static_cast<std::size_t>(it - keys.begin()); b < n && keys[b] == key; ++b) {
            const std::uint32_t j = keyed[b].second;
            if (j <= i) continue;  // each pair once
            const double distance = (x[i] - x[j]).norm();
            if (distance >= reach) continue;
            const double gap = distance - (radius[i] + radius[j]);
            out.min_gap = std::min(out.min_gap, gap);
            if (gap < 0.0) ++out.n_overlaps;
          }
        }
  }
  return out;
}

PipelineResult run_pipeline(const ic::SphState& sph, const PipelineParams& params) {
  Stopwatch total;
  PipelineResult result;
  PipelineReport& report = result.report;
  report.n_sph = sph.size();

  // 1. Split.
  Stopwatch clock;
  const SplitResult split = split_core(sph, params.split);
  report.n_core_sph = split.n_core;
  report.n_ejecta_sph = split.n_ejecta;
  report.split_iterations = split.iterations;
  report.split_converged = split.converged;
  report.split_s = clock.seconds();

  // 6a. Ejecta: one sphere per SPH particle, their mutual overlaps merged first, so that the count that
  // n_out asks for is known before the aggregate is built. Every ejecta sphere and every body merged from
  // them is solid material of one density (ejecta_density()), not of its SPH particle's density.
  clock.reset();
  const double density = ejecta_density(sph, split, params);
  particles::ParticleSet ejecta;
  ejecta.require(particles::Field::spin);
  ejecta.resize(split.n_ejecta);
  std::size_t e = 0;
  for (std::size_t i = 0; i < sph.size(); ++i) {
    if (split.is_core[i]) continue;
    ejecta.id[e] = e;
    ejecta.mass[e] = sph.mass[i];
    ejecta.radius[e] = std::cbrt(3.0 * sph.mass[i] / (4.0 * std::numbers::pi * density));
    ejecta.position[e] = sph.position[i];
    ejecta.velocity[e] = sph.velocity[i];
    ++e;
  }
  merge::MergeParams merge_params;
  merge_params.density = density;
  const merge::MergeReport ejecta_merged = merge::resolve_overlaps(ejecta, 0, merge_params);
  report.n_merges = ejecta_merged.n_merges;
  report.ejecta_s = clock.seconds();

  std::int64_t n_core = params.n_core;
  if (n_core <= 0) {
    n_core = params.n_out - static_cast<std::int64_t>(ejecta.size());
    if (n_core < 1)
      throw ConfigError("handoff.aggregate.n_out = " + std::to_string(params.n_out) + " must exceed the " +
                        std::to_string(ejecta.size()) + " ejecta spheres (from " +
                        std::to_string(split.n_ejecta) + " ejecta SPH particles); raise it or give n_core.");
  }

  // 2. Shape of the core.
  clock.reset();
  std::vector<Vec3> core_points;
  std::vector<double> core_spacings;
  core_points.reserve(split.n_core);
  core_spacings.reserve(split.n_core);
  CompensatedSum core_mass, core_volume;
  for (std::size_t i = 0; i < sph.size(); ++i) {
    if (!split.is_core[i]) continue;
    core_points.push_back(sph.position[i]);
    core_spacings.push_back(std::cbrt(sph.mass[i] / sph.density[i]));
    core_mass.add(sph.mass[i]);
    core_volume.add(sph.mass[i] / sph.density[i]);
  }
  ShapeParams shape_params;
  shape_params.spacing = median(core_spacings);
  shape_params.alpha_multiple = params.alpha_multiple;
  shape_params.volume = core_volume.value();
  Shape shape = Shape::build(core_points, shape_params);
  report.spacing = shape_params.spacing;
  report.sph_core_volume = shape_params.volume;
  report.alpha_radius = shape.alpha_radius();
  report.shape_volume = shape.volume();
  report.shape_s = clock.seconds();

  // 3-4. Aggregate, carved.
  clock.reset();
  AggregateParams aggregate_params = params.aggregate;
  aggregate_params.n_core = n_core;
  aggregate_params.core_mass = core_mass.value();
  Aggregate aggregate = build_aggregate(shape, aggregate_params, params.seed);
  report.packing_fraction = aggregate.report.effective_packing_fraction;
  report.particle_density = aggregate.report.particle_density;
  report.aggregate_s = clock.seconds();

  // 5. Momentum remap.
  clock.reset();
  particles::ParticleSet& out = aggregate.particles;
  const Remapped remapped =
      remap_momentum(sph, split.is_core, out.position, out.mass, out.radius, params.remap);
  out.require(particles::Field::spin);
  out.position = remapped.position;
  out.velocity = remapped.velocity;
  if (!remapped.spin.empty()) out.spin = remapped.spin;
  report.ks_speed_core = remapped.report.speed_ks;
  report.remap_fallbacks = remapped.report.n_fallback;
  report.remap_s = clock.seconds();

  // 6b. The ejecta spheres added to the core; those overlapping core spheres are absorbed by them.
  clock.reset();
  for (std::size_t k = 0; k < ejecta.size(); ++k) ejecta.id[k] = out.size() + k;
  const merge::MergeReport merged = merge::add_ejecta(out, ejecta, merge_params);
  for (std::size_t i = 0; i < out.size(); ++i) out.id[i] = i;
  report.n_core = merged.n_core;
  report.n_out = out.size();
  report.n_ejecta = report.n_out - report.n_core;
  report.n_merges += merged.n_merges;
  report.n_absorbed = merged.n_absorbed;
  report.ejecta_s += clock.seconds();

  // 7. Verify against the input.
  clock.reset();
  const OverlapCount overlaps = count_overlaps(out.position, out.radius);
  report.n_overlaps = overlaps.n_overlaps;
  report.min_gap = overlaps.min_gap;
  report.min_radius = *std::min_element(out.radius.begin(), out.radius.end());
  report.max_radius = *std::max_element(out.radius.begin(), out.radius.end());
  const Totals in = totals(sph.position, sph.velocity, sph.mass, {}, {});
  const Totals now = totals(out.position, out.velocity, out.mass, out.radius, out.spin);
  report.mass_rel_error = std::abs(now.mass - in.mass) / in.mass;
  report.momentum_rel_error = relative(now.momentum, in.momentum, in.momentum_scale);
  report.angular_momentum_rel_error =
      relative(now.angular_momentum, in.angular_momentum, in.angular_momentum_scale);
  std::vector<double> speed_in(sph.size()), speed_out(out.size());
  for (std::size_t i = 0; i < sph.size(); ++i) speed_in[i] = (sph.velocity[i] - split.core_velocity).norm();
  for (std::size_t i = 0; i < out.size(); ++i) speed_out[i] = (out.velocity[i] - split.core_velocity).norm();
  report.ks_speed = ks_distance(speed_in, sph.mass, speed_out, out.mass);
  report.verify_s = clock.seconds();

  report.total_s = total.seconds();
  result.particles = std::move(out);
  result.shape.emplace(std::move(shape));
  result.sph_is_core = split.is_core;
  result.core_velocity = split.core_velocity;
  return result;
}

}  // namespace gravel::handoff

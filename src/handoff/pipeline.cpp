// handoff: the stages in order — groups, shapes, one packing carved into every fragment at one sphere
// size, the spray, mass placement and the momentum remap per fragment — and the verification.
#include "gravel/handoff/pipeline.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "assembly.hpp"
#include "fragment.hpp"
#include "gravel/core/compensated_sum.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/handoff/groups.hpp"
#include "gravel/handoff/mass_placement.hpp"
#include "gravel/handoff/packing.hpp"
#include "gravel/handoff/spray.hpp"
#include "verify.hpp"

namespace gravel::handoff {
namespace {

using detail::Assembly;
using detail::Fragment;
using detail::median;
using particles::Field;
using particles::ParticleSet;

constexpr double kCountTolerance = 0.005;  // relative, of n_out (or n_core)
constexpr int kMaxSizings = 6;
constexpr std::int32_t kMaxMaterial = 65535;

/// Material ids in [0, kMaxMaterial], named in one sentence otherwise.
void check_materials(const particles::SphState& sph) {
  for (std::size_t i = 0; i < sph.size(); ++i)
    if (sph.material[i] < 0 || sph.material[i] > kMaxMaterial)
      throw ConfigError("handoff: SPH particle " + std::to_string(i) +
                        (sph.source.empty() ? "" : " of " + sph.source) + " has material id " +
                        std::to_string(sph.material[i]) + "; ids must be 0 to " +
                        std::to_string(kMaxMaterial));
}

}  // namespace

PipelineResult run_pipeline(const particles::SphState& sph, const PipelineParams& params) {
  Stopwatch total;
  PipelineResult result;
  PipelineReport& report = result.report;
  report.n_sph = sph.size();
  if ((params.n_core > 0) == (params.n_out > 0))
    throw ConfigError("handoff.aggregate: give exactly one of n_out and n_core");
  check_materials(sph);

  // 1. Split, groups.
  Stopwatch clock;
  const SplitResult split = split_core(sph, params.split);
  report.n_core_sph = split.n_core;
  report.n_ejecta_sph = split.n_ejecta;
  report.split_iterations = split.iterations;
  report.split_converged = split.converged;
  const Groups groups = find_groups(sph, split, params.split, params.min_fragment_sph);
  report.split_s = clock.seconds();

  // 2. Shapes.
  clock.reset();
  std::vector<Fragment> fragments(groups.fragments.size());
  const std::vector<double> material_median = detail::median_densities(sph);
  for (std::size_t f = 0; f < fragments.size(); ++f) {
    fragments[f].group = groups.fragments[f];
    detail::shape_fragment(sph, fragments[f], params, f, report);
    for (const std::uint32_t i : fragments[f].group.rows)
      fragments[f].reference_density +=
          sph.mass[i] * material_median[static_cast<std::size_t>(sph.material[i])];
    fragments[f].reference_density /= fragments[f].group.mass;
  }
  const Shape& core_shape = *fragments.front().shape;
  report.spacing = fragments.front().spacing;
  report.sph_core_volume = fragments.front().sph_volume;
  report.alpha_radius = core_shape.alpha_radius();
  report.shape_volume = core_shape.volume();
  report.shape_s = clock.seconds();

  // 3-4. One packing, carved into every shape at one sphere size; the spray; sized to n_out (or n_core).
  clock.reset();
  const bool grain = params.aggregate.density_rule == BulkDensityRule::grain_density;
  // Grain-density rule: each fragment's carve is scaled about its centre of mass so that its bulk density
  // is phi rho_grain, phi the packing's (estimated here: the settled ball's is known only once settled;
  // the masses are made exact per material anyway, so this only sets the spheres' mean density).
  const double phi_guess = params.aggregate.kind == AggregateKind::hcp ? 0.7405 : 0.6;
  for (Fragment& f : fragments)
    if (!f.spray && grain)
      f.scale = std::cbrt(f.group.mass / (phi_guess * params.aggregate.grain_density * f.shape->volume()));
  double volume = 0.0, box_volume = 0.0, resampled_mass = 0.0;  // of the (scaled) shapes
  for (const Fragment& f : fragments)
    if (!f.spray) {
      const double s3 = f.scale * f.scale * f.scale;
      volume += s3 * f.shape->volume();
      box_volume += s3 * (f.shape->hi() - f.shape->lo()).prod();
      resampled_mass += f.group.mass;
    }
  SprayParams spray_base;
  spray_base.material_density = detail::spray_densities(sph, fragments, params);
  spray_base.max_merged_group = params.min_fragment_sph > 0 ? params.min_fragment_sph - 1 : 0;
  std::vector<SphGroup> all_spray(groups.spray.begin(), groups.spray.end());
  for (const Fragment& f : fragments)
    if (f.spray) all_spray.push_back(f.group);
  const std::size_t spray_unthinned = make_spray(sph, all_spray, spray_base).spheres.size();
  // The first guess of the resampled spheres wanted; the sizing loop below corrects it with the spray
  // count it actually gets. Thinned, the spray takes about its share of the mass.
  const double wanted = static_cast<double>(params.n_out > 0 ? params.n_out : params.n_core);
  double resampled_wanted = wanted;
  if (params.n_out > 0) {
    resampled_wanted = wanted - static_cast<double>(spray_unthinned);
    if (params.thin == SprayThinning::never) {
      if (resampled_wanted < 1.0)
        throw ConfigError("handoff.aggregate.n_out = " + std::to_string(params.n_out) + " must exceed the " +
                          std::to_string(spray_unthinned) +
                          " spray spheres (handoff.spray.thin = \"never\"); raise it or let the spray be "
                          "thinned");
    } else {
      resampled_wanted =
          std::max(resampled_wanted, wanted * resampled_mass / (split.core_mass + split.ejecta_mass));
    }
  }
  // Spheres carved ~ phi V / (v length^3), v the packing's mean sphere volume in its units (radius 1 for
  // hcp and settled); the settled ball is sized with the estimate phi_guess.
  const double core_volume = std::pow(fragments.front().scale, 3) * core_shape.volume();
  const double sized_volume = params.n_core > 0 ? core_volume : volume;
  const double length_guess =
      std::cbrt(phi_guess * sized_volume / (4.0 / 3.0 * std::numbers::pi * resampled_wanted));
  const Packing packing =
      detail::make_packing(params, fragments, resampled_wanted * box_volume / volume, length_guess);
  double length =
      std::cbrt(packing.bulk_fraction() * sized_volume / (packing.mean_sphere_volume() * resampled_wanted));
  // Settled: the core must fit the ball's interior; wider fragments come from a random packing.
  const double smallest = fragments.front().scale * fragments.front().bounding_radius / packing.reach();
  std::optional<Packing> wide;
  if (params.aggregate.kind == AggregateKind::settled && fragments.size() > 1)
    wide.emplace(detail::random_packing(params, resampled_wanted * box_volume / volume));
  Assembly assembly;
  for (int sizing = 0;; ++sizing) {
    length = std::max(length, smallest);
    assembly = detail::assemble(sph, groups, fragments, packing, wide ? &*wide : nullptr, length, params,
                                spray_base, report);
    const double got = static_cast<double>(
        params.n_core > 0 ? assembly.n_core : assembly.n_resampled + assembly.spray.spheres.size());
    if (std::abs(got - wanted) <= kCountTolerance * wanted || sizing + 1 >= kMaxSizings) break;
    const double spray = params.n_core > 0 ? 0.0 : static_cast<double>(assembly.spray.spheres.size());
    const double resampled = static_cast<double>(params.n_core > 0 ? assembly.n_core : assembly.n_resampled);
    if (wanted - spray < 1.0)
      throw ConfigError("handoff.aggregate.n_out = " + std::to_string(params.n_out) + " is not above the " +
                        std::to_string(assembly.spray.spheres.size()) + " spray spheres" +
                        (params.thin == SprayThinning::never
                             ? " (handoff.spray.thin = \"never\"); raise it or let "
                               "the spray be thinned"
                             : " left after thinning; raise it"));
    const double next = std::max(smallest, length * std::cbrt(resampled / (wanted - spray)));
    if (next == length) break;
    length = next;
  }
  report.aggregate_s = clock.seconds();

  // 5. Masses and velocities per fragment, on its final spheres (the sizing checked that every fragment
  // but the core holds its centre of mass).
  clock.reset();
  for (Fragment& f : fragments) {
    if (f.spray) continue;
    const PlacedMasses placed = detail::place_fragment_masses(sph, f, params);
    report.n_limited_corrections += placed.limited;  // the core only: the others would have been made spray
    report.max_mass_correction = std::max(report.max_mass_correction, placed.max_correction);
  }
  for (const Fragment& f : fragments)
    if (!f.spray && f.wide)
      report.notes.push_back("fragment of " + std::to_string(f.group.rows.size()) +
                             " SPH particles (first row " + std::to_string(f.group.label()) +
                             ") is wider than the settled ball: carved from a random packing");
  report.n_settled = packing.n_settled();
  report.settle_s = packing.kind() == AggregateKind::settled ? packing.settle_report().seconds : 0.0;
  report.n_dropped_fragment = assembly.n_dropped_fragment;
  report.n_shifted_fragments = assembly.n_shifted;
  report.n_dropped_spray = assembly.n_dropped_spray;
  report.target_mass = assembly.target_mass;
  report.sphere_radius = length * std::cbrt(packing.mean_sphere_volume() / (4.0 / 3.0 * std::numbers::pi));
  {
    double sphere_volume = 0.0;
    for (const double r : fragments.front().spheres.radius)
      sphere_volume += 4.0 / 3.0 * std::numbers::pi * r * r * r;
    report.packing_fraction = sphere_volume / (std::pow(fragments.front().scale, 3) * core_shape.volume());
  }
  for (Fragment& f : fragments)
    if (!f.spray) detail::remap_fragment(sph, f, params, report);
  report.remap_s = clock.seconds();

  // The output: fragments in order (the core first), then the spray.
  Spray& spray = assembly.spray;
  ParticleSet& out = result.particles;
  out.require({Field::spin, Field::color, Field::origin});
  for (Fragment& f : fragments) {
    if (f.spray) continue;
    f.spheres.require(Field::origin);
    std::fill(f.spheres.origin.begin(), f.spheres.origin.end(), f.group.label());
    for (std::size_t k = 0; k < f.spheres.size(); ++k) out.append(f.spheres, k);
    if (f.group.is_core) {
      report.n_core = f.spheres.size();
    } else {
      ++report.n_fragments;
      report.n_fragment_sph += f.group.rows.size();
      report.n_fragment += f.spheres.size();
    }
  }
  for (std::size_t k = 0; k < spray.spheres.size(); ++k) out.append(spray.spheres, k);
  for (std::size_t i = 0; i < out.size(); ++i) out.id[i] = i, out.acceleration[i] = Vec3::Zero();
  report.n_spray_sph = spray.n_sph;
  report.n_spray = spray.spheres.size();
  report.n_thinned = spray.n_thinned;
  report.n_merges = spray.n_group_merges + spray.n_merges;
  report.n_pushed = spray.n_pushed;
  report.n_shrunk = spray.n_shrunk;
  report.n_fallback_fragments = 0;
  for (const Fragment& f : fragments) report.n_fallback_fragments += f.spray;
  report.n_out = out.size();
  report.n_ejecta = report.n_fragment + report.n_spray;
  {
    double spray_mass = 0.0, total_mass = 0.0;
    for (const double m : out.mass) total_mass += m;
    for (const double m : spray.spheres.mass) spray_mass += m;
    const double particle_share = static_cast<double>(report.n_spray) / static_cast<double>(report.n_out);
    if (particle_share > 2.0 * spray_mass / total_mass && particle_share > 0.25)
      report.notes.push_back(
          "the spray takes " + format_sig(100.0 * particle_share) + " % of the particles for " +
          format_sig(100.0 * spray_mass / total_mass) +
          " % of the mass: its isolated particles cannot be thinned (only groups are); the "
          "core has " +
          std::to_string(report.n_core) + " spheres, raise n_out for more");
  }

  // 6. Verify against the input.
  clock.reset();
  std::vector<std::pair<std::uint64_t, double>> sph_groups;
  for (const SphGroup& g : groups.fragments) sph_groups.emplace_back(g.label(), g.mass);
  for (const SphGroup& g : groups.spray) sph_groups.emplace_back(g.label(), g.mass);
  const detail::VerifyInput verify_input{sph, out, sph_groups, split.is_core, split.core_velocity};
  result.frame_velocity = detail::verify(verify_input, report);
  report.verify_s = clock.seconds();

  report.total_s = total.seconds();
  result.shape = std::move(fragments.front().shape);
  result.sph_is_core = split.is_core;
  return result;
}

}  // namespace gravel::handoff

// handoff: a fragment's shape, the densities of its materials, and its spheres' masses and velocities.
#include "fragment.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "gravel/core/compensated_sum.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/handoff/remap.hpp"

namespace gravel::handoff::detail {
namespace {

using particles::Field;
using particles::ParticleSet;

constexpr double kMaxShapeVolume = 2.0;  // a fragment's shape over its SPH volume sum m / rho

/// The fragment's SPH particles as a state of their own (rows in the fragment's order).
particles::SphState fragment_state(const particles::SphState& sph, const SphGroup& g) {
  particles::SphState out;
  out.resize(g.rows.size(), false);
  for (std::size_t a = 0; a < g.rows.size(); ++a) {
    const std::uint32_t i = g.rows[a];
    out.position[a] = sph.position[i];
    out.velocity[a] = sph.velocity[i];
    out.mass[a] = sph.mass[i];
    out.density[a] = sph.density[i];
    out.smoothing_length[a] = sph.smoothing_length[i];
    out.material[a] = sph.material[i];
  }
  return out;
}

}  // namespace

double median(std::vector<double> values) {
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

/// Density [kg/m^3] of the spray spheres by material id: the configured one, the grain density under
/// the grain-density rule, else the median SPH density of the material's particles in fragments (its
/// coherent, uncompressed-by-expansion state), or of all its particles if it is only spray.
std::vector<double> spray_densities(const particles::SphState& sph, const std::vector<Fragment>& fragments,
                                    const PipelineParams& params) {
  std::vector<double> all = median_densities(sph);
  if (params.spray_density || params.aggregate.density_rule == BulkDensityRule::grain_density) {
    std::fill(all.begin(), all.end(),
              params.spray_density ? *params.spray_density : params.aggregate.grain_density);
    return all;
  }
  std::vector<std::uint8_t> in_fragment(sph.size(), 0);
  for (const Fragment& f : fragments)
    for (const std::uint32_t i : f.group.rows) in_fragment[i] = 1;
  std::vector<double> coherent = median_densities(sph, in_fragment);
  for (std::size_t m = 0; m < coherent.size(); ++m)
    if (!(coherent[m] > 0.0)) coherent[m] = all[m];
  return coherent;
}

std::vector<double> median_densities(const particles::SphState& sph, std::span<const std::uint8_t> selected) {
  std::int32_t top = 0;
  for (const std::int32_t m : sph.material) top = std::max(top, m);
  std::vector<std::vector<double>> by(static_cast<std::size_t>(top) + 1);
  for (std::size_t i = 0; i < sph.size(); ++i)
    if (selected.empty() || selected[i])
      by[static_cast<std::size_t>(sph.material[i])].push_back(sph.density[i]);
  std::vector<double> out(by.size(), 0.0);
  for (std::size_t m = 0; m < by.size(); ++m)
    if (!by[m].empty()) out[m] = median(std::move(by[m]));
  return out;
}

/// Builds a fragment's shape; a fragment other than the core that cannot be shaped is made spray, noted.
void shape_fragment(const particles::SphState& sph, Fragment& f, const PipelineParams& params,
                    std::size_t index, PipelineReport& report) {
  std::vector<Vec3> points;
  std::vector<double> spacings;
  CompensatedSum volume;
  points.reserve(f.group.rows.size());
  for (const std::uint32_t i : f.group.rows) {
    points.push_back(sph.position[i]);
    spacings.push_back(std::cbrt(sph.mass[i] / sph.density[i]));
    volume.add(sph.mass[i] / sph.density[i]);
  }
  f.spacing = median(std::move(spacings));
  f.sph_volume = volume.value();
  ShapeParams shape_params;
  shape_params.spacing = f.spacing;
  shape_params.alpha_multiple = params.alpha_multiple;
  shape_params.volume = f.sph_volume;
  try {
    f.shape.emplace(Shape::build(points, shape_params));
    // A few points that the one-component alpha spans with a wide alpha (a short chain) give a blob of
    // several times their volume: no shape of them.
    if (!f.group.is_core && !(f.shape->volume() < kMaxShapeVolume * f.sph_volume))
      throw PhysicsError("its shape holds " + format_sig(f.shape->volume() / f.sph_volume) +
                         " times the particles' volume sum m / rho (more than " +
                         format_sig(kMaxShapeVolume) + ")");
  } catch (const PhysicsError& e) {
    if (f.group.is_core) throw;
    f.spray = true;
    f.shape.reset();
    report.notes.push_back("fragment of " + std::to_string(f.group.rows.size()) +
                           " SPH particles (first row " + std::to_string(f.group.label()) +
                           ") cannot be shaped, made spray: " + e.what());
    return;
  }
  // Anchor: the box centre (tilings); the points' centroid (settled ball), with a radius that holds the
  // surface (the wrap lies within its offset of the points) and one spacing more.
  Vec3 centroid = Vec3::Zero();
  for (const Vec3& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  double farthest = 0.0;
  for (const Vec3& p : points) farthest = std::max(farthest, (p - centroid).norm());
  f.bounding_radius = farthest + f.shape->surface_offset() + f.spacing;
  f.centre = params.aggregate.kind == AggregateKind::settled ? centroid
                                                             : Vec3(0.5 * (f.shape->lo() + f.shape->hi()));
  Rng rng = Rng::stream(params.seed ^ 0xa66e6a7eull, index);
  f.offset = Vec3(rng.uniform(), rng.uniform(), rng.uniform());
}

/// The masses and materials of a fragment's spheres (mass_placement.hpp).
MassParams mass_params(const PipelineParams& params) {
  MassParams m;
  m.rule = params.aggregate.density_rule == BulkDensityRule::grain_density ? MassRule::uniform
                                                                           : MassRule::sph_density;
  m.n_neighbours = params.remap.n_neighbours;
  m.kernel_support = params.remap.kernel_support;
  return m;
}

PlacedMasses place_fragment_masses(const particles::SphState& sph, Fragment& f,
                                   const PipelineParams& params) {
  ParticleSet& s = f.spheres;
  s.require({Field::spin, Field::color});
  PlacedMasses placed = place_masses(sph, f.group, s.position, s.radius, mass_params(params));
  s.mass = placed.mass;
  s.color = placed.material;
  return placed;
}

/// Velocities and spins of one fragment's spheres from its SPH particles of each sphere's material, then
/// its momentum and angular momentum about its centre of mass made exact.
void remap_fragment(const particles::SphState& sph, Fragment& f, const PipelineParams& params,
                    PipelineReport& report) {
  ParticleSet& s = f.spheres;
  const particles::SphState own = fragment_state(sph, f.group);
  std::map<std::int32_t, std::vector<std::size_t>> spheres_of;
  for (std::size_t k = 0; k < s.size(); ++k) spheres_of[s.color[k]].push_back(k);
  std::vector<std::uint8_t> mask(own.size(), 0);
  for (const auto& [material, members] : spheres_of) {
    std::size_t n_sph = 0;
    for (std::size_t a = 0; a < own.size(); ++a) n_sph += mask[a] = own.material[a] == material;
    if (n_sph == 0) std::fill(mask.begin(), mask.end(), 1);  // relabelled spheres of a lost material
    std::vector<Vec3> points(members.size());
    for (std::size_t a = 0; a < members.size(); ++a) points[a] = s.position[members[a]];
    const FieldSample field = sample_velocity(own, mask, points, params.remap);
    report.remap_fallbacks += field.n_fallback;
    for (std::size_t a = 0; a < members.size(); ++a) {
      s.velocity[members[a]] = field.velocity[a];
      s.spin[members[a]] = field.spin.empty() ? Vec3::Zero() : field.spin[a];
    }
  }
  const Moments target = sph_core_moments(own, {});
  conserve_momenta(s.position, s.mass, s.radius, s.spin, s.velocity, target.momentum, target.angular_momentum,
                   target.position);
  // What an orbit cannot carry (a fragment of collinear spheres) goes into the spins, equally.
  const Moments now = sphere_moments(s.position, s.velocity, s.mass, s.radius, s.spin, target.position);
  const Vec3 residual = target.angular_momentum - now.angular_momentum;
  if (residual.norm() > 1e-13 * std::max(target.angular_momentum_scale, now.angular_momentum_scale)) {
    double inertia = 0.0;
    for (std::size_t k = 0; k < s.size(); ++k) inertia += 0.4 * s.mass[k] * s.radius[k] * s.radius[k];
    for (Vec3& w : s.spin) w += residual / inertia;
  }
}

}  // namespace gravel::handoff::detail

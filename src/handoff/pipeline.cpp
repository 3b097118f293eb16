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

#include "gravel/core/compensated_sum.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/handoff/groups.hpp"
#include "gravel/handoff/mass_placement.hpp"
#include "gravel/handoff/packing.hpp"
#include "gravel/handoff/spray.hpp"
#include "point_kdtree.hpp"
#include "verify.hpp"

namespace gravel::handoff {
namespace {

using particles::Field;
using particles::ParticleSet;

/// A fragment with fewer spheres than this (after the overlaps with others are left out) is spray: its
/// inertia tensor could be degenerate and its shape is not resolved.
constexpr std::size_t kMinFragmentSpheres = 4;
constexpr double kCountTolerance = 0.005;  // relative, of n_out (or n_core)
constexpr int kMaxSizings = 6;
constexpr std::int32_t kMaxMaterial = 65535;
constexpr double kMaxShapeVolume = 2.0;  // a fragment's shape over its SPH volume sum m / rho

double median(std::vector<double> values) {
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

/// A fragment on its way to spheres.
struct Fragment {
  SphGroup group;
  std::optional<Shape> shape;
  double spacing = 0.0;     // m: median (m / rho)^(1/3)
  double sph_volume = 0.0;  // m^3: sum m / rho
  double scale = 1.0;       // grain-density rule: the carve is scaled by this about the centre of mass
  Vec3 centre = Vec3::Zero();   // where the packing is anchored (box centre; settled: the points' centroid)
  Vec3 offset = Vec3::Zero();   // of the anchor, in lattice periods or tiles
  double bounding_radius = 0.0;  // m: the shape lies within this of `centre`
  bool spray = false;            // made spray (cannot be shaped, or too few spheres)
  ParticleSet spheres;           // the current sizing's carve, then the kept spheres
  Vec3 shift = Vec3::Zero();     // m: the kept spheres moved by this to hold the centre of mass
};

/// Material ids in [0, kMaxMaterial], named in one sentence otherwise.
void check_materials(const ic::SphState& sph) {
  for (std::size_t i = 0; i < sph.size(); ++i)
    if (sph.material[i] < 0 || sph.material[i] > kMaxMaterial)
      throw ConfigError("handoff: SPH particle " + std::to_string(i) + (sph.source.empty() ? "" : " of " + sph.source) +
                        " has material id " + std::to_string(sph.material[i]) + "; ids must be 0 to " +
                        std::to_string(kMaxMaterial));
}

/// Density [kg/m^3] of the spray spheres by material id: the configured one, the grain density under
/// the grain-density rule, else the median SPH density of the material's particles in fragments (its
/// coherent, uncompressed-by-expansion state), or of all its particles if it is only spray.
std::vector<double> spray_densities(const ic::SphState& sph, const std::vector<Fragment>& fragments,
                                    const PipelineParams& params) {
  std::int32_t top = 0;
  for (const std::int32_t m : sph.material) top = std::max(top, m);
  std::vector<double> out(static_cast<std::size_t>(top) + 1, 0.0);
  if (params.spray_density || params.aggregate.density_rule == BulkDensityRule::grain_density) {
    std::fill(out.begin(), out.end(),
              params.spray_density ? *params.spray_density : params.aggregate.grain_density);
    return out;
  }
  std::vector<std::vector<double>> coherent(out.size()), all(out.size());
  for (std::size_t i = 0; i < sph.size(); ++i) all[static_cast<std::size_t>(sph.material[i])].push_back(sph.density[i]);
  for (const Fragment& f : fragments)
    for (const std::uint32_t i : f.group.rows) coherent[static_cast<std::size_t>(sph.material[i])].push_back(sph.density[i]);
  for (std::size_t m = 0; m < out.size(); ++m) {
    if (!coherent[m].empty()) out[m] = median(std::move(coherent[m]));
    else if (!all[m].empty()) out[m] = median(std::move(all[m]));
  }
  return out;
}

/// Builds a fragment's shape; a fragment other than the core that cannot be shaped is made spray, noted.
void shape_fragment(const ic::SphState& sph, Fragment& f, const PipelineParams& params, std::size_t index,
                    PipelineReport& report) {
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
      throw PhysicsError("its shape holds " + format_double(f.shape->volume() / f.sph_volume) +
                         " times the particles' volume sum m / rho (more than " + format_double(kMaxShapeVolume) + ")");
  } catch (const PhysicsError& e) {
    if (f.group.is_core) throw;
    f.spray = true;
    f.shape.reset();
    report.notes.push_back("fragment of " + std::to_string(f.group.rows.size()) + " SPH particles (first row " +
                           std::to_string(f.group.label()) + ") cannot be shaped, made spray: " + e.what());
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
  f.centre = params.aggregate.kind == AggregateKind::settled ? centroid : Vec3(0.5 * (f.shape->lo() + f.shape->hi()));
  Rng rng = Rng::stream(params.seed ^ 0xa66e6a7eull, index);
  f.offset = Vec3(rng.uniform(), rng.uniform(), rng.uniform());
}

/// The packing the aggregate kind asks for. Settled: a ball big enough that every fragment's bounding
/// ball fits its interior at the sphere size `length_estimate` (packing units: radius 1).
Packing make_packing(const PipelineParams& params, const std::vector<Fragment>& fragments, double box_spheres,
                     double length_estimate) {
  const AggregateParams& a = params.aggregate;
  if (a.kind == AggregateKind::hcp) return Packing::hcp(a.hcp_separation);
  if (a.kind == AggregateKind::random) {
    ic::RandomPacking rp;
    rp.n = static_cast<std::int64_t>(std::min<double>(static_cast<double>(a.packing_cell), std::max(2000.0, box_spheres)));
    rp.radii = a.radii;
    rp.packing_fraction = a.packing_fraction;
    return Packing::random(rp, params.seed);
  }
  double reach = 0.0;  // interior radius needed, in sphere radii
  for (const Fragment& f : fragments)
    if (!f.spray) reach = std::max(reach, f.scale * f.bounding_radius / length_estimate);
  SettleParams settle = a.settle;
  const double outer = reach * (1.0 + a.settle_margin) + kSettleSkin;
  settle.n = std::max<std::int64_t>(500, static_cast<std::int64_t>(std::ceil(0.6 * outer * outer * outer)));
  if (settle.n > a.settle_max_n)
    throw ConfigError("handoff.aggregate.settle_max_n: a settled aggregate of this resolution needs " +
                      std::to_string(settle.n) + " settled spheres, more than settle_max_n = " +
                      std::to_string(a.settle_max_n) + "; raise it (the settling time grows as n^(4/3)) or use "
                      "kind = \"random\"");
  return Packing::settled(settle, params.seed);
}

/// Resampled spheres that overlap spheres of another set: a k-d tree over the resampled centres.
class ResampledIndex {
 public:
  explicit ResampledIndex(std::vector<Fragment>& fragments) : fragments_(fragments) {
    for (std::uint32_t f = 0; f < fragments.size(); ++f) {
      if (fragments[f].spray) continue;
      const ParticleSet& s = fragments[f].spheres;
      for (std::uint32_t k = 0; k < s.size(); ++k) {
        centre_.push_back(s.position[k]);
        owner_.push_back({f, k});
        r_max_ = std::max(r_max_, s.radius[k]);
      }
    }
    kept_.assign(centre_.size(), 1);
    cloud_ = detail::PointCloud{centre_};
    tree_.emplace(3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  }

  /// Leaves out each fragment's spheres that overlap a kept sphere of an earlier fragment; returns the count.
  std::size_t drop_across_fragments() {
    std::size_t dropped = 0;
    std::vector<std::pair<std::uint32_t, double>> found;
    for (std::uint32_t q = 0; q < centre_.size(); ++q) {
      const auto [f, k] = owner_[q];
      if (f == 0) continue;
      const double r = radius(q);
      visit(centre_[q], r + r_max_, found);
      for (const auto& [o, unused] : found)
        if (owner_[o].first < f && kept_[o] && overlaps(q, o)) {
          kept_[q] = 0;
          ++dropped;
          break;
        }
    }
    return dropped;
  }

  /// Leaves out the kept spheres that overlap one of `spheres`; returns the count.
  std::size_t drop_overlapping(const ParticleSet& spheres) {
    std::size_t dropped = 0;
    std::vector<std::pair<std::uint32_t, double>> found;
    for (std::size_t i = 0; i < spheres.size(); ++i) {
      visit(spheres.position[i], spheres.radius[i] + r_max_, found);
      for (const auto& [o, unused] : found) {
        if (!kept_[o]) continue;
        const double reach = spheres.radius[i] + radius(o);
        if ((centre_[o] - spheres.position[i]).squaredNorm() < reach * reach) kept_[o] = 0, ++dropped;
      }
    }
    return dropped;
  }

  /// Kept spheres of fragment f.
  [[nodiscard]] std::size_t kept_of(std::uint32_t f) const {
    std::size_t n = 0;
    for (std::uint32_t q = 0; q < centre_.size(); ++q) n += owner_[q].first == f && kept_[q];
    return n;
  }
  /// The kept spheres of fragment f.
  [[nodiscard]] ParticleSet kept_set(std::uint32_t f) const {
    std::vector<std::uint8_t> remove(fragments_[f].spheres.size(), 1);
    for (std::uint32_t q = 0; q < centre_.size(); ++q)
      if (owner_[q].first == f && kept_[q]) remove[owner_[q].second] = 0;
    ParticleSet s = fragments_[f].spheres;
    s.erase_if(remove);
    return s;
  }
  /// Every fragment's spheres cut down to the kept ones.
  void apply() {
    std::vector<std::vector<std::uint8_t>> remove(fragments_.size());
    for (std::uint32_t f = 0; f < fragments_.size(); ++f) remove[f].assign(fragments_[f].spheres.size(), 0);
    for (std::uint32_t q = 0; q < centre_.size(); ++q) remove[owner_[q].first][owner_[q].second] = !kept_[q];
    for (std::uint32_t f = 0; f < fragments_.size(); ++f)
      if (!fragments_[f].spray) fragments_[f].spheres.erase_if(remove[f]);
  }
  /// True if fragment f's kept spheres, moved by `shift`, overlap no kept sphere of another fragment and
  /// none of `spray`.
  [[nodiscard]] bool fits(std::uint32_t f, const Vec3& shift, const ParticleSet& spray) const {
    std::vector<std::pair<std::uint32_t, double>> found;
    for (std::uint32_t q = 0; q < centre_.size(); ++q) {
      if (owner_[q].first != f || !kept_[q]) continue;
      const Vec3 x = centre_[q] + shift;
      const double r = radius(q);
      visit(x, r + r_max_, found);
      for (const auto& [o, unused] : found) {
        if (owner_[o].first == f || !kept_[o]) continue;
        const double reach = r + radius(o);
        if ((centre_[o] - x).squaredNorm() < reach * reach) return false;
      }
      for (std::size_t i = 0; i < spray.size(); ++i) {
        const double reach = r + spray.radius[i];
        if ((spray.position[i] - x).squaredNorm() < reach * reach) return false;
      }
    }
    return true;
  }
  /// Moves fragment f's spheres in the index by `shift`.
  void translate(std::uint32_t f, const Vec3& shift) {
    for (std::uint32_t q = 0; q < centre_.size(); ++q)
      if (owner_[q].first == f) centre_[q] += shift;
    tree_.emplace(3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  }
  void forget(std::uint32_t f) {
    for (std::uint32_t q = 0; q < centre_.size(); ++q)
      if (owner_[q].first == f) kept_[q] = 0;
  }

 private:
  [[nodiscard]] double radius(std::uint32_t q) const { return fragments_[owner_[q].first].spheres.radius[owner_[q].second]; }
  [[nodiscard]] bool overlaps(std::uint32_t a, std::uint32_t b) const {
    const double reach = radius(a) + radius(b);
    return (centre_[a] - centre_[b]).squaredNorm() < reach * reach;
  }
  void visit(const Vec3& x, double reach, std::vector<std::pair<std::uint32_t, double>>& found) const {
    found.clear();
    if (centre_.empty()) return;
    const double query[3] = {x.x(), x.y(), x.z()};
    tree_->radiusSearch(query, reach * reach, found, nanoflann::SearchParams(32, 0.0f, false));
  }

  std::vector<Fragment>& fragments_;
  std::vector<Vec3> centre_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> owner_;  // (fragment, sphere)
  std::vector<std::uint8_t> kept_;
  double r_max_ = 0.0;
  detail::PointCloud cloud_;
  std::optional<detail::KdTree> tree_;
};

/// The masses and materials of a fragment's spheres (mass_placement.hpp).
MassParams mass_params(const PipelineParams& params) {
  MassParams m;
  m.rule = params.aggregate.density_rule == BulkDensityRule::grain_density ? MassRule::uniform : MassRule::sph_density;
  m.n_neighbours = params.remap.n_neighbours;
  m.kernel_support = params.remap.kernel_support;
  return m;
}

PlacedMasses place_fragment_masses(const ic::SphState& sph, Fragment& f, const PipelineParams& params) {
  ParticleSet& s = f.spheres;
  s.require({Field::spin, Field::color});
  PlacedMasses placed = place_masses(sph, f.group, s.position, s.radius, mass_params(params));
  s.mass = placed.mass;
  s.color = placed.material;
  return placed;
}

/// One sizing: every fragment carved at `length`, the overlaps between fragments and with the spray left
/// out, the spray made (thinned as asked). Fragments left with too few spheres become spray.
struct Assembly {
  Spray spray;
  std::size_t n_resampled = 0, n_core = 0;
  std::size_t n_dropped_fragment = 0, n_dropped_spray = 0;
  std::size_t n_shifted = 0;  // fragments moved to hold their centre of mass
  double target_mass = 0.0;
};

Assembly assemble(const ic::SphState& sph, const Groups& groups, std::vector<Fragment>& fragments,
                  const Packing& packing, double length, const PipelineParams& params, const SprayParams& spray_base,
                  PipelineReport& report) {
  Assembly a;
  for (Fragment& f : fragments) {
    if (f.spray) continue;
    f.shift = Vec3::Zero();
    f.spheres = packing.carve(*f.shape, length / f.scale, f.centre, f.offset);
    if (f.scale != 1.0)
      for (std::size_t k = 0; k < f.spheres.size(); ++k) {
        f.spheres.position[k] = f.group.position + f.scale * (f.spheres.position[k] - f.group.position);
        f.spheres.radius[k] *= f.scale;
      }
  }
  if (fragments.front().spheres.empty())
    throw PhysicsError("handoff: no sphere centre fell inside the core's shape (sphere radius " +
                       format_double(length) + " m)");
  ResampledIndex index(fragments);
  a.n_dropped_fragment = index.drop_across_fragments();
  const auto too_small = [&](std::uint32_t f, const char* why) {
    if (f == 0 || fragments[f].spray || index.kept_of(f) >= kMinFragmentSpheres) return false;
    fragments[f].spray = true;
    index.forget(f);
    report.notes.push_back("fragment of " + std::to_string(fragments[f].group.rows.size()) +
                           " SPH particles (first row " + std::to_string(fragments[f].group.label()) + ") has " +
                           "fewer than " + std::to_string(kMinFragmentSpheres) + " spheres " + why + ", made spray");
    return true;
  };
  for (std::uint32_t f = 0; f < fragments.size(); ++f) too_small(f, "at this resolution");

  for (;;) {
    std::vector<SphGroup> spray_groups(groups.spray.begin(), groups.spray.end());
    double resampled_mass = 0.0, spray_mass = 0.0;
    std::size_t n_resampled = 0;
    for (std::uint32_t f = 0; f < fragments.size(); ++f) {
      if (fragments[f].spray) spray_groups.push_back(fragments[f].group);
      else resampled_mass += fragments[f].group.mass, n_resampled += index.kept_of(f);
    }
    for (const SphGroup& g : spray_groups) spray_mass += g.mass;
    // Thinning: to the resampled spheres' mean mass, when asked or (automatic) when one sphere per spray
    // particle would make the spray spheres lighter on average than those (the spray would take more of
    // n_out than its share of the mass).
    SprayParams sp = spray_base;
    a.spray = make_spray(sph, spray_groups, sp);
    const double resampled_mean = resampled_mass / static_cast<double>(std::max<std::size_t>(n_resampled, 1));
    const bool thin = params.thin == SprayThinning::always ||
                      (params.thin == SprayThinning::automatic && !a.spray.spheres.empty() &&
                       spray_mass / static_cast<double>(a.spray.spheres.size()) < resampled_mean);
    a.target_mass = 0.0;
    if (thin && !spray_groups.empty()) {
      sp.target_mass = a.target_mass = resampled_mean;
      a.spray = make_spray(sph, spray_groups, sp);
    }
    a.n_dropped_spray = index.drop_overlapping(a.spray.spheres);
    bool changed = false;
    for (std::uint32_t f = 0; f < fragments.size(); ++f) changed |= too_small(f, "beside the spray");
    if (changed) continue;
    // A fragment whose spheres cannot hold its centre of mass without moving mass across it (the mass
    // placement's correction limited: a small or thin one, a few spheres whose centroid is off the SPH
    // centre of mass) is moved, as a whole, by what is left, if it then overlaps nothing; else it is spray.
    for (std::uint32_t f = 1; f < fragments.size(); ++f) {
      Fragment& frag = fragments[f];
      if (frag.spray || frag.shift != Vec3::Zero()) continue;
      const ParticleSet kept = index.kept_set(f);
      const PlacedMasses placed = place_masses(sph, frag.group, kept.position, kept.radius, mass_params(params));
      if (!placed.limited) continue;
      Vec3 centre = Vec3::Zero();
      for (std::size_t k = 0; k < kept.size(); ++k) centre += placed.mass[k] * kept.position[k];
      const Vec3 shift = frag.group.position - centre / frag.group.mass;
      if (index.fits(f, shift, a.spray.spheres)) {
        frag.shift = shift;
        index.translate(f, shift);
        ++a.n_shifted;
        continue;
      }
      frag.spray = true;
      index.forget(f);
      changed = true;
      report.notes.push_back("fragment of " + std::to_string(frag.group.rows.size()) + " SPH particles (first row " +
                             std::to_string(frag.group.label()) + "): its spheres cannot hold its centre of mass, " +
                             "made spray");
    }
    if (!changed) break;
  }
  index.apply();
  for (Fragment& f : fragments) {
    if (f.spray) continue;
    for (Vec3& x : f.spheres.position) x += f.shift;
    a.n_resampled += f.spheres.size();
  }
  a.n_core = fragments.front().spheres.size();
  return a;
}

/// The fragment's SPH particles as a state of their own (rows in the fragment's order).
ic::SphState fragment_state(const ic::SphState& sph, const SphGroup& g) {
  ic::SphState out;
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

/// Velocities and spins of one fragment's spheres from its SPH particles of each sphere's material, then
/// its momentum and angular momentum about its centre of mass made exact.
void remap_fragment(const ic::SphState& sph, Fragment& f, const PipelineParams& params, PipelineReport& report) {
  ParticleSet& s = f.spheres;
  const ic::SphState own = fragment_state(sph, f.group);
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

}  // namespace

PipelineResult run_pipeline(const ic::SphState& sph, const PipelineParams& params) {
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
  for (std::size_t f = 0; f < fragments.size(); ++f) {
    fragments[f].group = groups.fragments[f];
    shape_fragment(sph, fragments[f], params, f, report);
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
  spray_base.material_density = spray_densities(sph, fragments, params);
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
                          std::to_string(spray_unthinned) + " spray spheres (handoff.spray.thin = \"never\"); raise "
                          "it or let the spray be thinned");
    } else {
      resampled_wanted = std::max(resampled_wanted, wanted * resampled_mass / (split.core_mass + split.ejecta_mass));
    }
  }
  // Spheres carved ~ phi V / (v length^3), v the packing's mean sphere volume in its units (radius 1 for
  // hcp and settled); the settled ball is sized with the estimate phi_guess.
  const double core_volume = std::pow(fragments.front().scale, 3) * core_shape.volume();
  const double sized_volume = params.n_core > 0 ? core_volume : volume;
  const double length_guess = std::cbrt(phi_guess * sized_volume / (4.0 / 3.0 * std::numbers::pi * resampled_wanted));
  const Packing packing = make_packing(params, fragments, resampled_wanted * box_volume / volume, length_guess);
  double length =
      std::cbrt(packing.bulk_fraction() * sized_volume / (packing.mean_sphere_volume() * resampled_wanted));
  double smallest = 0.0;  // settled: the fragments must fit the ball's interior
  for (const Fragment& f : fragments)
    if (!f.spray) smallest = std::max(smallest, f.scale * f.bounding_radius / packing.reach());
  Assembly assembly;
  for (int sizing = 0;; ++sizing) {
    length = std::max(length, smallest);
    assembly = assemble(sph, groups, fragments, packing, length, params, spray_base, report);
    const double got = static_cast<double>(params.n_core > 0 ? assembly.n_core
                                                             : assembly.n_resampled + assembly.spray.spheres.size());
    if (std::abs(got - wanted) <= kCountTolerance * wanted || sizing + 1 >= kMaxSizings) break;
    const double spray = params.n_core > 0 ? 0.0 : static_cast<double>(assembly.spray.spheres.size());
    const double resampled = static_cast<double>(params.n_core > 0 ? assembly.n_core : assembly.n_resampled);
    if (wanted - spray < 1.0)
      throw ConfigError("handoff.aggregate.n_out = " + std::to_string(params.n_out) + " is not above the " +
                        std::to_string(assembly.spray.spheres.size()) + " spray spheres left after thinning; raise it");
    const double next = std::max(smallest, length * std::cbrt(resampled / (wanted - spray)));
    if (next == length) break;
    length = next;
  }
  report.aggregate_s = clock.seconds();

  // 5. Masses (the other fragments' were placed by the sizing), velocities per fragment.
  clock.reset();
  for (Fragment& f : fragments) {
    if (f.spray) continue;
    const PlacedMasses placed = place_fragment_masses(sph, f, params);
    report.n_limited_corrections += placed.limited;  // the core only: the others would have been made spray
    report.max_mass_correction = std::max(report.max_mass_correction, placed.max_correction);
  }
  report.n_dropped_fragment = assembly.n_dropped_fragment;
  report.n_shifted_fragments = assembly.n_shifted;
  report.n_dropped_spray = assembly.n_dropped_spray;
  report.target_mass = assembly.target_mass;
  report.sphere_radius = length * std::cbrt(packing.mean_sphere_volume() / (4.0 / 3.0 * std::numbers::pi));
  {
    double sphere_volume = 0.0;
    for (const double r : fragments.front().spheres.radius) sphere_volume += 4.0 / 3.0 * std::numbers::pi * r * r * r;
    report.packing_fraction = sphere_volume / (std::pow(fragments.front().scale, 3) * core_shape.volume());
  }
  for (Fragment& f : fragments)
    if (!f.spray) remap_fragment(sph, f, params, report);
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
    if (f.group.is_core) report.n_core = f.spheres.size();
    else ++report.n_fragments, report.n_fragment_sph += f.group.rows.size(), report.n_fragment += f.spheres.size();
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
      report.notes.push_back("the spray takes " + format_double(100.0 * particle_share) + " % of the particles for " +
                             format_double(100.0 * spray_mass / total_mass) +
                             " % of the mass: its isolated particles cannot be thinned (only groups are); the "
                             "core has " + std::to_string(report.n_core) + " spheres, raise n_out for more");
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

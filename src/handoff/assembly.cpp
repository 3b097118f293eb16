// handoff: one sizing — every fragment carved at one sphere size, overlaps left out, the spray made.
#include "assembly.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <utility>

#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"
#include "point_kdtree.hpp"

namespace gravel::handoff::detail {
namespace {

using particles::Field;
using particles::ParticleSet;

/// A fragment with fewer spheres than this (after the overlaps with others are left out) is spray: its
/// inertia tensor could be degenerate and its shape is not resolved.
constexpr std::size_t kMinFragmentSpheres = 4;
constexpr double kMaxMeanDensity =
    2.2;  // a fragment's mass over its spheres' volume, in its materials' median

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
  /// The volume of fragment f's kept spheres.
  [[nodiscard]] double kept_volume(std::uint32_t f) const {
    double v = 0.0;
    for (std::uint32_t q = 0; q < centre_.size(); ++q)
      if (owner_[q].first == f && kept_[q]) v += 4.0 / 3.0 * std::numbers::pi * std::pow(radius(q), 3);
    return v;
  }
  /// The kept spheres of fragment f, where they are now (moved by its shift).
  [[nodiscard]] ParticleSet kept_set(std::uint32_t f) const {
    std::vector<std::uint8_t> remove(fragments_[f].spheres.size(), 1);
    for (std::uint32_t q = 0; q < centre_.size(); ++q)
      if (owner_[q].first == f && kept_[q]) remove[owner_[q].second] = 0;
    ParticleSet s = fragments_[f].spheres;
    s.erase_if(remove);
    for (Vec3& x : s.position) x += fragments_[f].shift;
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
  [[nodiscard]] double radius(std::uint32_t q) const {
    return fragments_[owner_[q].first].spheres.radius[owner_[q].second];
  }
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

}  // namespace

/// A random close packing of the aggregate's parameters with about `box_spheres` spheres (at most
/// packing_cell), to be tiled.
Packing random_packing(const PipelineParams& params, double box_spheres) {
  const AggregateParams& a = params.aggregate;
  ic::RandomPacking rp;
  rp.n = static_cast<std::int64_t>(
      std::min<double>(static_cast<double>(a.packing_cell), std::max(2000.0, box_spheres)));
  rp.radii = a.radii;
  rp.packing_fraction = a.packing_fraction;
  return Packing::random(rp, params.seed);
}

/// The packing the aggregate kind asks for. Settled: a ball big enough that the core's bounding ball fits
/// its interior at the sphere size `length_estimate` (packing units: radius 1).
Packing make_packing(const PipelineParams& params, const std::vector<Fragment>& fragments, double box_spheres,
                     double length_estimate) {
  const AggregateParams& a = params.aggregate;
  if (a.kind == AggregateKind::hcp) return Packing::hcp(a.hcp_separation);
  if (a.kind == AggregateKind::random) return random_packing(params, box_spheres);
  // Sized for the core; a fragment too wide for the ball is carved from a random packing (fallback_packing).
  const double reach = fragments.front().scale * fragments.front().bounding_radius / length_estimate;
  SettleParams settle = a.settle;
  const double outer = reach * (1.0 + a.settle_margin) + kSettleSkin;
  settle.n = std::max<std::int64_t>(500, static_cast<std::int64_t>(std::ceil(0.6 * outer * outer * outer)));
  if (settle.n > a.settle_max_n)
    throw ConfigError("handoff.aggregate.settle_max_n: a settled aggregate of this resolution needs " +
                      std::to_string(settle.n) +
                      " settled spheres, more than settle_max_n = " + std::to_string(a.settle_max_n) +
                      "; raise it (the settling time grows as n^(4/3)) or use "
                      "kind = \"random\"");
  return Packing::settled(settle, params.seed);
}

Assembly assemble(const particles::SphState& sph, const Groups& groups, std::vector<Fragment>& fragments,
                  const Packing& packing, const Packing* wide, double length, const PipelineParams& params,
                  const SprayParams& spray_base, PipelineReport& report) {
  Assembly a;
  for (Fragment& f : fragments) {
    if (f.spray) continue;
    f.shift = Vec3::Zero();
    // A fragment wider than the settled ball's interior (a long sheet) is carved from `wide` instead.
    f.wide = wide && f.scale * f.bounding_radius > packing.reach() * length;
    const Packing& from = f.wide ? *wide : packing;
    f.spheres = from.carve(*f.shape, length / f.scale,
                           f.wide ? Vec3(0.5 * (f.shape->lo() + f.shape->hi())) : f.centre, f.offset);
    if (f.scale != 1.0)
      for (std::size_t k = 0; k < f.spheres.size(); ++k) {
        f.spheres.position[k] = f.group.position + f.scale * (f.spheres.position[k] - f.group.position);
        f.spheres.radius[k] *= f.scale;
      }
  }
  if (fragments.front().spheres.empty())
    throw PhysicsError("handoff: no sphere centre fell inside the core's shape (sphere radius " +
                       format_sig(length) + " m)");
  ResampledIndex index(fragments);
  a.n_dropped_fragment = index.drop_across_fragments();
  // A fragment with fewer than kMinFragmentSpheres spheres, or whose spheres would be on average more than
  // kMaxMeanDensity times as dense as its materials' median SPH density (a shape the packing does not
  // resolve: too few of its spheres fit), is spray.
  const auto too_small = [&](std::uint32_t f, const char* why) {
    if (f == 0 || fragments[f].spray) return false;
    const std::size_t n = index.kept_of(f);
    const double density = fragments[f].group.mass / index.kept_volume(f) / fragments[f].reference_density;
    if (n >= kMinFragmentSpheres && density <= kMaxMeanDensity) return false;
    fragments[f].spray = true;
    index.forget(f);
    report.notes.push_back(
        "fragment of " + std::to_string(fragments[f].group.rows.size()) + " SPH particles (first row " +
        std::to_string(fragments[f].group.label()) + ") has " +
        (n < kMinFragmentSpheres ? "fewer than " + std::to_string(kMinFragmentSpheres) + " spheres"
                                 : "too few spheres (they would be " + format_sig(density) +
                                       " times its materials' median density)") +
        " " + why + ", made spray");
    return true;
  };
  for (std::uint32_t f = 0; f < fragments.size(); ++f) too_small(f, "at this resolution");

  for (;;) {
    std::vector<SphGroup> spray_groups(groups.spray.begin(), groups.spray.end());
    double resampled_mass = 0.0, spray_mass = 0.0;
    std::size_t n_resampled = 0;
    for (std::uint32_t f = 0; f < fragments.size(); ++f) {
      if (fragments[f].spray)
        spray_groups.push_back(fragments[f].group);
      else
        resampled_mass += fragments[f].group.mass, n_resampled += index.kept_of(f);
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
    a.n_dropped_spray += index.drop_overlapping(a.spray.spheres);
    bool changed = false;
    for (std::uint32_t f = 0; f < fragments.size(); ++f) changed |= too_small(f, "beside the spray");
    if (changed) continue;
    // A fragment whose spheres cannot hold its centre of mass without moving mass across it (the mass
    // placement's correction limited: a small or thin one, a few spheres whose centroid is off the SPH
    // centre of mass) is moved, as a whole, by what is left, if it then overlaps nothing and its spheres
    // then hold it; else it is spray. Checked on the spheres as they are now, every round.
    for (std::uint32_t f = 1; f < fragments.size(); ++f) {
      Fragment& frag = fragments[f];
      if (frag.spray) continue;
      ParticleSet kept = index.kept_set(f);
      PlacedMasses placed = place_masses(sph, frag.group, kept.position, kept.radius, mass_params(params));
      if (!placed.limited) continue;
      if (frag.shift == Vec3::Zero()) {
        Vec3 centre = Vec3::Zero();
        for (std::size_t k = 0; k < kept.size(); ++k) centre += placed.mass[k] * kept.position[k];
        const Vec3 shift = frag.group.position - centre / frag.group.mass;
        if (index.fits(f, shift, a.spray.spheres)) {
          for (Vec3& x : kept.position) x += shift;
          if (!place_masses(sph, frag.group, kept.position, kept.radius, mass_params(params)).limited) {
            frag.shift = shift;
            index.translate(f, shift);
            continue;
          }
        }
      }
      frag.spray = true;
      index.forget(f);
      changed = true;
      report.notes.push_back("fragment of " + std::to_string(frag.group.rows.size()) +
                             " SPH particles (first row " + std::to_string(frag.group.label()) +
                             "): its spheres cannot hold its centre of mass, " + "made spray");
    }
    if (!changed) break;
  }
  index.apply();
  for (Fragment& f : fragments) {
    if (f.spray) continue;
    for (Vec3& x : f.spheres.position) x += f.shift;
    a.n_resampled += f.spheres.size();
    a.n_shifted += f.shift != Vec3::Zero();
  }
  a.n_core = fragments.front().spheres.size();
  return a;
}

}  // namespace gravel::handoff::detail

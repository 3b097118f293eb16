// merge: every overlap of a sphere set removed by merging, the spheres added one by one (PHYSICS.md §5.3.6).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "gravel/core/strings.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/merge/merge.hpp"
#include "sphere_grid.hpp"

namespace gravel::merge {

namespace {

using particles::Field;
using particles::ParticleSet;

void validate(const ParticleSet& set, const MergeParams& params) {
  if (set.size() >= std::numeric_limits<std::uint32_t>::max())
    throw std::invalid_argument("resolve_overlaps: too many particles for one rank");
  if (!(params.density >= 0.0 && std::isfinite(params.density)))
    throw std::invalid_argument("resolve_overlaps: density must be >= 0, got " +
                                std::to_string(params.density));
  for (const double rho : params.material_density)
    if (!(rho >= 0.0 && std::isfinite(rho)))
      throw std::invalid_argument("resolve_overlaps: material densities must be >= 0, got " +
                                  format_double(rho));
  for (std::size_t i = 0; i < set.size(); ++i) {
    if (!(set.mass[i] > 0.0 && std::isfinite(set.mass[i])))
      throw std::invalid_argument("resolve_overlaps: particle id " + std::to_string(set.id[i]) +
                                  " has mass " + format_double(set.mass[i]) + " (must be > 0)");
    if (!(set.radius[i] >= 0.0 && std::isfinite(set.radius[i])) || !set.position[i].allFinite())
      throw std::invalid_argument("resolve_overlaps: particle id " + std::to_string(set.id[i]) +
                                  " has a non-finite position or an invalid radius");
  }
  std::vector<std::uint64_t> ids = set.id;
  std::sort(ids.begin(), ids.end());
  const auto dup = std::adjacent_find(ids.begin(), ids.end());
  if (dup != ids.end())
    throw std::invalid_argument("resolve_overlaps: particle id " + std::to_string(*dup) + " appears twice");
}

std::vector<std::uint32_t> insertion_order(const ParticleSet& set, InsertionOrder order) {
  std::vector<std::uint32_t> idx(set.size());
  std::iota(idx.begin(), idx.end(), 0u);
  if (order == InsertionOrder::id)
    std::sort(idx.begin(), idx.end(),
              [&](std::uint32_t a, std::uint32_t b) { return set.id[a] < set.id[b]; });
  else
    std::sort(idx.begin(), idx.end(), [&](std::uint32_t a, std::uint32_t b) {
      return set.mass[a] != set.mass[b] ? set.mass[a] > set.mass[b] : set.id[a] < set.id[b];
    });
  return idx;
}

class Resolver {
 public:
  Resolver(ParticleSet& set, const MergeParams& params)
      : set_(set),
        params_(params),
        alive_(set.size(), 1),
        grid_(set.size(), detail::median_cell(set.radius), detail::lowest_corner(set.position)) {}

  /// Adds sphere i to the placed spheres, merging until it overlaps none of them.
  void place(std::uint32_t i) {
    for (;;) {
      candidates_.clear();
      grid_.for_each_candidate(set_.position[i], set_.radius[i], [&](std::uint32_t j) {
        if (overlap(i, j) && may_merge(i, j)) candidates_.push_back(j);
      });
      if (candidates_.empty()) {
        grid_.insert(i, set_.position[i], set_.radius[i]);
        return;
      }
      std::sort(candidates_.begin(), candidates_.end(),
                [&](std::uint32_t a, std::uint32_t b) { return set_.id[a] < set_.id[b]; });
      candidates_.erase(std::unique(candidates_.begin(), candidates_.end()), candidates_.end());
      // Merge with the first listed sphere i still overlaps; the product has grown and moved, so scan the
      // list again from its start, and query the grid again once nothing listed overlaps.
      for (std::size_t k = 0; k < candidates_.size(); ++k) {
        const std::uint32_t j = candidates_[k];
        if (!grid_.contains(j) || !overlap(i, j)) continue;  // (the candidates may merge)
        grid_.remove(j);
        i = merge(i, j);
        k = static_cast<std::size_t>(-1);  // rescan from the start
      }
    }
  }

  /// Drops the merged-away spheres; returns the report.
  MergeReport finish() {
    std::vector<std::size_t> keep;
    keep.reserve(set_.size());
    for (std::size_t i = 0; i < set_.size(); ++i)
      if (alive_[i]) keep.push_back(i);
    report_.n_final = keep.size();
    set_.permute(std::span<const std::size_t>(keep));
    return std::move(report_);
  }

 private:
  /// Merges i and j into the one with the lower id, which is returned.
  std::uint32_t merge(std::uint32_t i, std::uint32_t j) {
    const bool i_survives = set_.id[i] < set_.id[j];
    const std::uint32_t survivor = i_survives ? i : j, other = i_survives ? j : i;
    std::int32_t colour = 0;
    if (set_.has(Field::color)) {
      colour = set_.mass[other] > set_.mass[survivor] ? set_.color[other] : set_.color[survivor];
      report_.n_mixed += set_.color[i] != set_.color[j];
    }
    set_body(set_, survivor, merge_pair(body_of(set_, i), body_of(set_, j), density_of(colour)));
    if (set_.has(Field::color)) set_.color[survivor] = colour;
    alive_[other] = 0;
    ++report_.n_merges;
    report_.events.push_back({set_.id[survivor], set_.id[other]});
    return survivor;
  }
  [[nodiscard]] double density_of(std::int32_t colour) const {
    const auto k = static_cast<std::size_t>(colour);
    if (set_.has(Field::color) && colour >= 0 && k < params_.material_density.size() &&
        params_.material_density[k] > 0.0)
      return params_.material_density[k];
    return params_.density;
  }
  [[nodiscard]] bool may_merge(std::uint32_t i, std::uint32_t j) const {
    if (!params_.alike_only) return true;
    if (set_.has(Field::color) && set_.color[i] != set_.color[j]) return false;
    return !set_.has(Field::origin) || set_.origin[i] == set_.origin[j];
  }
  [[nodiscard]] bool overlap(std::uint32_t i, std::uint32_t j) const {
    const double reach = set_.radius[i] + set_.radius[j];
    return (set_.position[i] - set_.position[j]).squaredNorm() < reach * reach;
  }
  ParticleSet& set_;
  const MergeParams& params_;
  std::vector<std::uint8_t> alive_;
  detail::SphereGrid grid_;
  std::vector<std::uint32_t> candidates_;
  MergeReport report_;
};

}  // namespace

MergeReport resolve_overlaps(ParticleSet& set, const MergeParams& params) {
  Stopwatch clock;
  validate(set, params);
  set.require(Field::spin);
  Resolver resolver(set, params);
  for (const std::uint32_t i : insertion_order(set, params.order)) resolver.place(i);
  MergeReport report = resolver.finish();
  report.seconds = clock.seconds();
  return report;
}

}  // namespace gravel::merge

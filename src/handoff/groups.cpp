// handoff: the core and the friends-of-friends groups of the rest, sorted into fragments and spray.
#include "gravel/handoff/groups.hpp"

#include <algorithm>
#include <array>

#include "gravel/core/compensated_sum.hpp"

namespace gravel::handoff {

SphGroup make_group(const particles::SphState& sph, std::vector<std::uint32_t> rows, bool is_core) {
  SphGroup g;
  CompensatedSum mass;
  std::array<CompensatedSum, 3> mx, mv;
  for (const std::uint32_t i : rows) {
    const double m = sph.mass[i];
    mass.add(m);
    for (int a = 0; a < 3; ++a) mx[a].add(m * sph.position[i][a]), mv[a].add(m * sph.velocity[i][a]);
  }
  g.mass = mass.value();
  for (int a = 0; a < 3; ++a) g.position[a] = mx[a].value() / g.mass, g.velocity[a] = mv[a].value() / g.mass;
  g.rows = std::move(rows);
  g.is_core = is_core;
  return g;
}

std::vector<double> linking_lengths(const particles::SphState& sph, const SplitParams& params) {
  if (params.scale == LinkingScale::spacing) return {params.linking_factor * median_spacing(sph)};
  std::vector<double> lengths(sph.size());
  for (std::size_t i = 0; i < sph.size(); ++i) lengths[i] = params.linking_factor * sph.smoothing_length[i];
  return lengths;
}

Groups find_groups(const particles::SphState& sph, const SplitResult& split, const SplitParams& params,
                   std::size_t min_fragment_sph) {
  Groups out;
  std::vector<std::uint32_t> core_rows, rest;
  for (std::uint32_t i = 0; i < sph.size(); ++i) (split.is_core[i] ? core_rows : rest).push_back(i);
  out.fragments.push_back(make_group(sph, std::move(core_rows), true));

  const std::vector<double> all_lengths = linking_lengths(sph, params);
  std::vector<Vec3> x(rest.size());
  std::vector<double> lengths;
  for (std::size_t k = 0; k < rest.size(); ++k) x[k] = sph.position[rest[k]];
  if (all_lengths.size() == 1) {
    lengths = all_lengths;
  } else {
    lengths.resize(rest.size());
    for (std::size_t k = 0; k < rest.size(); ++k) lengths[k] = all_lengths[rest[k]];
  }
  const std::vector<std::uint32_t> label =
      rest.empty() ? std::vector<std::uint32_t>{} : friends_of_friends(x, lengths);
  // label[k] is the smallest k of its group, so members come in ascending row order group by group.
  std::vector<std::vector<std::uint32_t>> members(rest.size());
  for (std::size_t k = 0; k < rest.size(); ++k) members[label[k]].push_back(rest[k]);
  std::vector<SphGroup> fragments;
  for (auto& rows : members) {
    if (rows.empty()) continue;
    const bool big = rows.size() >= std::max<std::size_t>(min_fragment_sph, 1);
    (big ? fragments : out.spray).push_back(make_group(sph, std::move(rows), false));
  }
  std::sort(fragments.begin(), fragments.end(), [](const SphGroup& a, const SphGroup& b) {
    return a.mass != b.mass ? a.mass > b.mass : a.label() < b.label();
  });
  for (auto& f : fragments) out.fragments.push_back(std::move(f));
  return out;
}

}  // namespace gravel::handoff

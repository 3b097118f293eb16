// handoff: the coherent groups of an SPH end state — the core (split_core) and the friends-of-friends
// groups of the rest at the split's linking length — and which of them are fragments, resampled like the
// core, and which are spray. Knows the SPH state and the split only; no shapes, no N-body particles.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "gravel/core/vec3.hpp"
#include "gravel/handoff/split.hpp"
#include "gravel/particles/sph_state.hpp"

namespace gravel::handoff {

/// A set of SPH particles and its moments (compensated sums).
struct SphGroup {
  std::vector<std::uint32_t> rows;  // SPH rows, ascending
  double mass = 0.0;                // kg
  Vec3 position = Vec3::Zero();     // m: centre of mass
  Vec3 velocity = Vec3::Zero();     // m/s: centre-of-mass velocity
  bool is_core = false;

  /// The smallest row: a label that depends on the grouping only.
  [[nodiscard]] std::uint32_t label() const { return rows.front(); }
};

struct Groups {
  /// The core first, then every other group of at least min_fragment_sph particles, heaviest first (ties:
  /// the smaller label). These are resampled.
  std::vector<SphGroup> fragments;
  /// The other groups (isolated particles are groups of one), by label.
  std::vector<SphGroup> spray;
};

/// The moments of the SPH particles `rows` (ascending), as a group.
[[nodiscard]] SphGroup make_group(const particles::SphState& sph, std::vector<std::uint32_t> rows,
                                  bool is_core);

/// The split's friends-of-friends linking length of every SPH particle [m]: one entry (b times the median
/// spacing) or one per particle (b times its smoothing length), as split_core uses them.
[[nodiscard]] std::vector<double> linking_lengths(const particles::SphState& sph, const SplitParams& params);

/// The core of `split` and the friends-of-friends groups (linking_lengths) of the particles that are not
/// core, split into fragments and spray by size. Deterministic.
[[nodiscard]] Groups find_groups(const particles::SphState& sph, const SplitResult& split,
                                 const SplitParams& params, std::size_t min_fragment_sph);

}  // namespace gravel::handoff

// handoff (internal): the last stage of the pipeline — the output measured against the SPH input the way
// a scientist would look at it: the ledgers about the centre of mass and per material, the speed
// distributions per material, the densities, and the fragment spectrum.
#pragma once

#include <cstddef>
#include <span>
#include <utility>

#include "gravel/handoff/pipeline.hpp"

namespace gravel::handoff::detail {

struct VerifyInput {
  const particles::SphState& sph;
  const particles::ParticleSet& out;  // colour = material, origin = the label of the group it came from
  /// The SPH groups (the core, then every friends-of-friends group of the rest): label and mass.
  std::span<const std::pair<std::uint64_t, double>> sph_groups;
  std::span<const std::uint8_t> sph_is_core;
  Vec3 sph_core_velocity = Vec3::Zero();
};

/// Fills the report's verification fields (overlaps and gaps, radii, M/P/L errors, per-material figures,
/// KS distances, density ratios, spectrum); returns the frame velocity (the SPH centre-of-mass velocity).
Vec3 verify(const VerifyInput& in, PipelineReport& report);

}  // namespace gravel::handoff::detail

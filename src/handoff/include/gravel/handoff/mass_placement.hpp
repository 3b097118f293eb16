// handoff: the materials and masses of a resampled fragment's spheres, taken from its SPH particles so
// that mass sits where the SPH mass was: each sphere is of the material of its nearest SPH particle, its
// mass follows the SPH density of that material around it, and a last exact correction gives every
// material of the fragment its SPH mass and the fragment its SPH centre of mass. Knows SPH arrays and
// sphere positions; no shapes, no velocities.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "gravel/core/vec3.hpp"
#include "gravel/handoff/groups.hpp"
#include "gravel/particles/sph_state.hpp"

namespace gravel::handoff {

enum class MassRule : std::uint8_t {
  /// mass ~ sphere volume x the SPH density of its material at its centre (Shepard over its material's
  /// nearest SPH particles in the fragment): the density contrasts of the body survive.
  sph_density,
  /// mass ~ sphere volume: one density per material (the grain-density rule).
  uniform,
};

struct MassParams {
  MassRule rule = MassRule::sph_density;
  int n_neighbours = 32;        // k nearest SPH particles of the material for the density, >= 1
  double kernel_support = 2.0;  // in smoothing lengths (RemapParams::kernel_support)
};

struct PlacedMasses {
  std::vector<double> mass;            // kg, > 0
  std::vector<std::int32_t> material;  // SPH material id
  std::size_t n_relabelled = 0;        // spheres given a material none of them had by nearest particle
  /// Materials of the fragment left with no sphere (it has fewer spheres than materials): their mass is
  /// given to the fragment's heaviest material, so that material's total is off by it.
  std::size_t n_lost_materials = 0;
  /// The exact correction m_k = w_k (c_material + a . (x_k - X)): the largest relative change its linear
  /// (centre-of-mass) term makes, |a . (x_k - X)| / c, and whether it had to be limited (above 0.25: then
  /// only the per-material factors are applied, and the centre of mass is not exact).
  double max_correction = 0.0;
  bool limited = false;
};

/// Masses and materials of spheres (centres x, radii r) standing in for `fragment`: afterwards, to
/// round-off, the masses of each material sum to that material's SPH mass in the fragment and the
/// centre of mass is the fragment's. Deterministic. Throws std::invalid_argument for empty or mismatched
/// arrays.
[[nodiscard]] PlacedMasses place_masses(const particles::SphState& sph, const SphGroup& fragment,
                                        std::span<const Vec3> x, std::span<const double> r,
                                        const MassParams& params);

}  // namespace gravel::handoff

// ic: a clumpy debris cloud — many small, dense clumps scattered through a large volume. The hard case for
// tree codes (deep, unbalanced trees; most interactions between distant clumps). Benchmarks and tests.
#pragma once

#include <cstdint>

#include "gravel/ic/range.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::ic {

struct ClumpyCloud {
  std::int64_t n = 0;
  double total_mass = 1.0;       // kg
  double radius = 1.0;           // m: clump centres uniform in this sphere
  std::int64_t n_clumps = 0;     // 0: one clump per 500 particles
  double clump_radius = 0.0;     // m: Plummer scale radius of a clump (0: radius / 200)
  double particle_radius = 0.0;  // m
};

/// Particles `range`: particle i belongs to clump i mod n_clumps, placed in that clump's Plummer profile
/// (truncated at 10 scale radii), at rest. Deterministic per particle from `seed`, like the other generators.
[[nodiscard]] particles::ParticleSet clumpy_cloud(const ClumpyCloud& c, std::uint64_t seed, Range range);

}  // namespace gravel::ic

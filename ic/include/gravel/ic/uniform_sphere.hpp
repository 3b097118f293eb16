// ic: a uniform-density ball of equal particles (cold-collapse and rubble-pile tests). No MPI, no I/O.
#pragma once

#include <cstdint>

#include "gravel/config/config.hpp"
#include "gravel/ic/range.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::ic {

/// Particles `range` of a uniform sphere of `p.n` particles: positions uniform in the ball of radius
/// `p.radius` about the origin (rejection sampling from the enclosing cube), masses total_mass / n,
/// radii particle_radius, zero acceleration. At rest, or if `p.spin_period` is set in rigid rotation
/// about +z, v = omega x r with |omega| = 2 pi / spin_period. Particle i draws only from
/// Rng::stream(seed, i). Positions are as sampled: their centre of mass is near, not at, the origin (see
/// centre_of_mass.hpp). Throws ConfigError for invalid parameters, std::out_of_range if `range` is not
/// inside [0, n).
[[nodiscard]] particles::ParticleSet uniform_sphere(const config::UniformSphere& p, std::uint64_t seed,
                                                    Range range);

}  // namespace gravel::ic

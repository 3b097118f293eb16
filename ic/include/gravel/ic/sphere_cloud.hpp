// ic: a loose cloud of equal, non-overlapping spheres in a ball (settling and collision scenes). No MPI,
// no I/O.
#pragma once

#include <cstdint>

#include "gravel/config/config.hpp"
#include "gravel/ic/range.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::ic {

/// Particles `range` of a cloud of p.n spheres of radius p.radius and mass density * 4/3 pi radius^3: the
/// p.n spheres nearest to the centre of a random packing (random_close_packing, stopped at
/// p.packing_fraction) of a periodic cube wide enough to hold them once, centred on the origin. Ids 0..n-1
/// by increasing distance from the centre; no two spheres overlap. Velocities: Gaussian with
/// p.velocity_dispersion per axis (particle i draws from its own stream), plus v = omega z x r if
/// p.spin_period is set. Every rank computes the same packing, so any split gives the same bits. Throws
/// ConfigError for invalid parameters, std::out_of_range if `range` is not inside [0, n).
[[nodiscard]] particles::ParticleSet sphere_cloud(const config::SphereCloud& p, std::uint64_t seed,
                                                  Range range);

}  // namespace gravel::ic

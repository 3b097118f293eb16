// ic: two bodies on a Kepler orbit (integrator and gravity tests with a closed-form answer). No MPI.
#pragma once

#include "gravel/config/config.hpp"
#include "gravel/ic/range.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::ic {

/// Particles `range` of [0, 2): id 0 the primary, id 1 the secondary, on a bound orbit of semi-major axis
/// a and eccentricity e in the x-y plane, orbiting counter-clockwise (angular momentum along +z), with the
/// pericentre direction along +x. At pericentre (default) the secondary sits at +x of the primary at
/// separation a (1 - e), relative velocity +y with speed sqrt(G M (1 + e) / (a (1 - e))); at apocentre
/// (start_at_apocentre) it sits at -x at a (1 + e), moving along -y at sqrt(G M (1 - e) / (a (1 + e))).
/// M = m_1 + m_2; the centre of mass is at the origin and at rest (to rounding). Radii particle_radius,
/// zero acceleration. Throws ConfigError for invalid parameters, std::out_of_range for a bad `range`.
[[nodiscard]] particles::ParticleSet kepler(const config::Kepler& p, double G, Range range);

}  // namespace gravel::ic

// ic: a Plummer sphere in virial equilibrium (Aarseth, Henon & Wielen 1974). No MPI, no I/O.
#pragma once

#include <cstdint>

#include "gravel/config/config.hpp"
#include "gravel/ic/range.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::ic {

/// Fraction of an untruncated Plummer sphere's mass inside `cutoff` scale radii: c^3 / (1 + c^2)^(3/2).
[[nodiscard]] double plummer_mass_fraction(double cutoff);

/// Particles `range` of a Plummer sphere of `p.n` equal particles with scale radius a = p.scale_radius,
/// truncated at r = cutoff * a; G is the gravitational constant [m^3 kg^-1 s^-2].
///
/// The particles are exactly the part inside the cutoff of an untruncated "parent" Plummer model of mass
/// M_p = total_mass / plummer_mass_fraction(cutoff): they weigh total_mass in all, and since the parent's
/// mass outside the cutoff exerts no force inside it, the parent's velocities are in equilibrium there.
///  - radius: M(r) / M_p = r^3 / (r^2 + a^2)^(3/2) inverted at a uniform deviate in [0, M(cutoff) / M_p)
///    (the same distribution as rejecting draws beyond the cutoff, without wasting them);
///  - speed v = q v_e with v_e = sqrt(2 G M_p / sqrt(r^2 + a^2)), q drawn from g(q) = q^2 (1 - q^2)^(7/2)
///    by von Neumann rejection under the bound 0.1 (max g = 0.0922); draws that would be unbound in the
///    truncated model's own (shallower) potential are rejected too, which removes a fraction < 1e-8 of
///    the distribution for cutoff = 10 and makes every particle bound;
///  - position and velocity directions isotropic and independent.
/// Particle i draws only from Rng::stream(seed, i). Positions and velocities are as sampled (centre of
/// mass near, not at, the origin and at rest). Throws ConfigError for invalid parameters,
/// std::out_of_range if `range` is not inside [0, n).
[[nodiscard]] particles::ParticleSet plummer(const config::Plummer& p, double G, std::uint64_t seed,
                                             Range range);

}  // namespace gravel::ic

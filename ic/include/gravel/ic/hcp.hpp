// ic: the hexagonal close packing (ABAB stacking) of equal spheres, the densest packing (pi / (3 sqrt 2)),
// filling a box, a ball or any region. No MPI, no I/O.
#pragma once

#include <functional>

#include "gravel/core/vec3.hpp"
#include "gravel/ic/packing.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::ic {

/// HCP with diameter D = 2 radius (PHYSICS.md §7.2): sphere (i, j, k) at
///   origin + (1 + separation) D (i + (j mod 2) / 2 + (k mod 2) / 2,  (sqrt 3 / 2) j + (k mod 2) / (2 sqrt
///   3),
///                                sqrt(2/3) k),
/// i.e. triangular layers spaced D sqrt(2/3), odd layers over the holes of even ones. Exactly touching
/// spheres would overlap by rounding in half of all contact tests; the stretch leaves gaps of
/// 2 radius separation and costs a relative 3 separation in packing fraction.
struct HcpLattice {
  double radius = 1.0;         // m
  double separation = 1e-6;    // relative stretch of the lattice, >= 0
  Vec3 origin = Vec3::Zero();  // m: centre of sphere (0, 0, 0)
  double density = 0.0;        // kg/m^3 of the spheres' material; 0 leaves every mass 0
};

/// The lattice spheres whose centre lies in the box [lo, hi] and for which keep(centre, radius) is true.
/// Ids 0..m-1 in the order (k, j, i); radii, masses, positions set; everything else zero. Throws
/// ConfigError for an invalid lattice, std::invalid_argument unless lo <= hi and the box holds fewer than
/// 2^31 lattice sites.
[[nodiscard]] particles::ParticleSet hcp_fill(
    const HcpLattice& lattice, const Vec3& lo, const Vec3& hi,
    const std::function<bool(const Vec3& centre, double radius)>& keep);

/// The spheres entirely inside the box [lo, hi], with the lattice anchored so that sphere (0, 0, 0) touches
/// the three faces through lo (lattice.origin is ignored).
[[nodiscard]] particles::ParticleSet hcp_box(const HcpLattice& lattice, const Vec3& lo, const Vec3& hi);

/// The spheres of the ball of radius `ball_radius` about lattice.origin (so a lattice sphere sits at the
/// centre), entirely inside it or with their centre inside it.
[[nodiscard]] particles::ParticleSet hcp_ball(const HcpLattice& lattice, double ball_radius,
                                              Containment containment = Containment::whole);

}  // namespace gravel::ic

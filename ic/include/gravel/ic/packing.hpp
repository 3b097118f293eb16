// ic: a sphere packing of a periodic cube, and carving finite regions out of its periodic tiling (the
// spheres of an aggregate, an SPH body, a contact benchmark). Knows how packings are used, not how they are
// made (random_packing.hpp, hcp.hpp). No MPI, no I/O.
#pragma once

#include <cstdint>
#include <functional>

#include "gravel/core/vec3.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::ic {

/// Spheres that fill the periodic cube [0, box)^3 without overlapping any sphere or periodic image.
struct PeriodicPacking {
  particles::ParticleSet particles;  // ids 0..n-1, positions in [0, box)^3, radii; mass as requested
  double box = 0.0;                  // m: edge of the cube
  double packing_fraction = 0.0;     // sum of 4/3 pi r^3 over box^3 (spheres do not overlap, so exact)
  double min_gap = 0.0;              // m: smallest surface gap between neighbours (checked, >= 0)
  std::int64_t iterations = 0;       // of the generator
  bool reached_target = false;       // the generator reached the packing fraction asked for
};

/// Which spheres of a region a carve keeps.
enum class Containment {
  centre,  // those whose centre is inside: the region's number density is the packing's
  whole,   // those entirely inside: a surface skin about one radius thick is left empty
};

/// The spheres of the periodic tiling of `packing` (its box repeated over all space, so a region larger
/// than the box gets copies of the same spheres) whose centre lies in the box [lo, hi] and for which
/// keep(centre, radius) is true. Ids 0..m-1 in the order (tile z, y, x, packing index); positions, radii
/// and masses copied; everything else zero. Throws std::invalid_argument unless lo <= hi componentwise
/// and the box [lo, hi] spans fewer than 2^31 tiles.
[[nodiscard]] particles::ParticleSet carve(
    const PeriodicPacking& packing, const Vec3& lo, const Vec3& hi,
    const std::function<bool(const Vec3& centre, double radius)>& keep);

/// The ball of radius `radius` about `centre` (a point of the tiling), translated so that the ball is
/// centred at the origin. Throws std::invalid_argument unless radius > 0.
[[nodiscard]] particles::ParticleSet carve_ball(const PeriodicPacking& packing, double radius,
                                                Containment containment = Containment::centre,
                                                const Vec3& centre = Vec3::Zero());

}  // namespace gravel::ic

// ic: the contact benchmark's scene — equal spheres of a random close packing filling a ball, with small
// random velocities. No MPI, no I/O.
#pragma once

#include <cstdint>

#include "gravel/ic/range.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::ic {

struct DenseCluster {
  std::int64_t n = 100000;         // spheres (about: those of the packing's tiling inside the ball)
  double radius = 1.0;             // m
  double density = 2000.0;         // kg/m^3 of the spheres
  double packing_fraction = 0.64;  // asked of the random close packing: it jams first, at ~0.637
  double max_speed = 0.1;          // m/s: speeds uniform in [0, max_speed], directions isotropic
  std::int64_t cell = 20000;       // spheres of the periodic packing that is tiled (fewer: faster to make)
};

/// The ball of radius radius (n / packing_fraction)^(1/3) about the origin cut from a random close packing
/// (its periodic tiling, so that large n need not be generated; ids 0..m-1 in carve order), velocities
/// from Rng::stream per id. Only the ids in `range` are returned (every rank generates the same ball, so
/// a range past the m spheres carved is cut short). Deterministic.
[[nodiscard]] particles::ParticleSet dense_cluster(const DenseCluster& c, std::uint64_t seed, Range range);

}  // namespace gravel::ic

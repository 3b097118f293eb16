// merge (internal): spheres that overlap at the start of a drift pushed apart to touching (pkdgrav's
// iOverlapOption "adjust position"): each pair along its line of centres, each sphere moved in inverse
// proportion to its mass, so that the centre of mass stays; velocities unchanged. Moving one pair apart
// may press it into others, so passes repeat, in row order, until none overlaps. Positions change, so
// the potential energy does (the energy ledger shows it), and the pair's orbital angular momentum
// mu r x u with it (by the factor by which r grows, for a non-radial u).
#pragma once

#include <cstddef>

#include "gravel/particles/particle_set.hpp"

namespace gravel::merge::detail {

/// Pushes every overlapping pair of `p` apart; returns the number of pushes (0: nothing overlapped).
/// Throws PhysicsError, naming a pair still overlapping, after `max_passes` passes.
std::size_t push_apart(particles::ParticleSet& p, int max_passes = 100);

}  // namespace gravel::merge::detail

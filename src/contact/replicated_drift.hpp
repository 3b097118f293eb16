// contact: the hard-sphere drift on any number of ranks. Collisions cross rank boundaries and chain within
// a step, so no rank can resolve its own part alone; every rank gathers all spheres, in id order, and
// runs the same drift with its collisions on them (merge::drift_and_collide), then keeps its own
// survivors. The outcome is then the same bits on any rank count, and the events are known on every rank.
// O(N) memory and traffic per rank and step, and the collision work is not shared out (as tree gravity's
// domain.reproducible mode).
#pragma once

#include "gravel/merge/collide.hpp"
#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::contact {

/// Drifts the local particles `p` by dt with the collisions of all ranks' spheres. A merge's product stays
/// on the rank of its lower id; an absorbed particle leaves its rank. The report (events, counts, energy)
/// is that of the whole drift and the same on every rank. Collective.
merge::CollideReport drift_everywhere(particles::ParticleSet& p, double dt,
                                      const merge::CollideParams& params, const parallel::Communicator& comm);

}  // namespace gravel::contact

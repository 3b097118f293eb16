// integrate: kick-drift-kick leapfrog (PHYSICS.md §1). Knows the particle store, never the forces.
#pragma once

#include "gravel/particles/particle_set.hpp"

namespace gravel::integrate {

/// v += a dt (and spin += spin_rate dt when spins exist). A KDK step kicks by dt/2 twice.
void kick(particles::ParticleSet& p, double dt);

/// v += slow_acceleration dt: the outer kicks of multi-rate stepping (needs Field::slow_acceleration).
void kick_slow(particles::ParticleSet& p, double dt);

/// x += v dt.
void drift(particles::ParticleSet& p, double dt);

}  // namespace gravel::integrate

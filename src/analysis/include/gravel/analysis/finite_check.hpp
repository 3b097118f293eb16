// analysis: the NaN/Inf guard. No non-finite value passes silently.
#pragma once

#include <cstdint>

#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::analysis {

/// Collective. Throws PhysicsError on every rank if any particle on any rank has a non-finite position,
/// velocity, acceleration or spin, naming the step, the time and the particle id (the lowest id at fault).
void require_finite(const particles::ParticleSet& p, const parallel::Communicator& comm, std::int64_t step,
                    double time);

}  // namespace gravel::analysis

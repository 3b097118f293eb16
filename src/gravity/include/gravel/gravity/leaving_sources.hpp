// gravity: the pull of particles that leave the run (retired escapers), taken out of what the solver left
// on the others, with the exact pair kernels of PHYSICS.md §2.10. No MPI: every rank passes the same sources.
#pragma once

#include <span>
#include <vector>

#include "gravel/config/config.hpp"
#include "gravel/core/vec3.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::gravity {

/// The particles leaving, as gravity sees them.
struct LeavingSources {
  std::vector<double> mass;    // kg
  std::vector<double> radius;  // m (the spline's support R_i + R_j)
  std::vector<Vec3> position;  // m
};

/// Subtracts from `acceleration` (one entry per particle of `p`) and, when `p` has potentials, from
/// p.potential the exact pull of `sources`, which must not be among `p`'s particles. Nothing without gravity.
void subtract_pull(const config::Gravity& gravity, const LeavingSources& sources, particles::ParticleSet& p,
                   std::span<Vec3> acceleration);

/// The sources' potential energy among themselves, sum over pairs of G m_i m_j g(r_ij) [J] (0 without
/// gravity).
[[nodiscard]] double mutual_potential_energy(const config::Gravity& gravity, const LeavingSources& sources);

}  // namespace gravel::gravity

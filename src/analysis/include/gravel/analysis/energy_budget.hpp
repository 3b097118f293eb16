// analysis: global conserved quantities of the particle set (energy, momentum, angular momentum).
#pragma once

#include "gravel/core/vec3.hpp"
#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::analysis {

/// Totals over all ranks. Sums are compensated, so they do not depend on the rank count.
struct EnergyBudget {
  double mass = 0.0;                     // kg
  double kinetic = 0.0;                  // J, translational
  double spin_kinetic = 0.0;             // J, rotational, I = 2/5 m R^2
  double potential = 0.0;                // J, 1/2 sum m_i phi_i (0 without a potential field)
  double external = 0.0;                 // J, in a uniform field g: -g . sum m x (set by the caller)
  double contact = 0.0;                  // J, held by the contact springs (set by the caller)
  double escaped = 0.0;                  // J, carried away by retired escapers (analysis::with_retired)
  Vec3 momentum = Vec3::Zero();          // kg m/s
  Vec3 angular_momentum = Vec3::Zero();  // kg m^2/s about the origin, orbital + spin
  Vec3 centre_of_mass = Vec3::Zero();    // m
  /// sum m |x| |v| (+ I |spin|): the angular momentum if every particle's were aligned. The scale against
  /// which a change of angular momentum is judged when the total itself is (nearly) zero.
  double angular_momentum_scale = 0.0;
  [[nodiscard]] double total() const {
    return kinetic + spin_kinetic + potential + external + contact + escaped;
  }
};

/// Collective. Uses `potential` when the field exists.
[[nodiscard]] EnergyBudget measure(const particles::ParticleSet& p, const parallel::Communicator& comm);

/// Angular momentum about the centre of mass (orbital part about the COM plus spins).
[[nodiscard]] Vec3 angular_momentum_about_com(const EnergyBudget& b);

}  // namespace gravel::analysis

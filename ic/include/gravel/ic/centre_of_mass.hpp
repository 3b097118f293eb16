// ic: centre of mass and the shift into its frame, computed exactly so the result does not depend on how
// the particles are split over ranks.
#pragma once

#include <array>

#include "gravel/core/vec3.hpp"
#include "gravel/ic/exact_sum.hpp"
#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::ic {

/// Sum m, sum m x, sum m v of a set of particles, each sum exact (ExactSum over the rounded per-particle
/// products m_i x_i), so any grouping of the same particles gives bit-identical results.
class MassMoments {
 public:
  void add(const particles::ParticleSet& particles) noexcept;
  void add(const MassMoments& other) noexcept;
  /// Collective: afterwards every rank holds the moments of all ranks' particles.
  void reduce(const parallel::Communicator& comm);

  [[nodiscard]] double mass() const noexcept;
  /// sum m x / sum m and sum m v / sum m; zero vectors if the mass is zero.
  [[nodiscard]] Vec3 centre_of_mass() const noexcept;
  [[nodiscard]] Vec3 centre_of_mass_velocity() const noexcept;

 private:
  ExactSum mass_;
  std::array<ExactSum, 3> momentum_position_;  // sum m x
  std::array<ExactSum, 3> momentum_;           // sum m v
};

/// Subtracts `position` from every position and `velocity` from every velocity.
void shift(particles::ParticleSet& particles, const Vec3& position, const Vec3& velocity) noexcept;

/// Moves `particles`, the whole system, into its centre-of-mass frame (origin at the centre of mass,
/// which is at rest). Afterwards the centre of mass is at the origin and at rest to rounding.
void to_centre_of_mass_frame(particles::ParticleSet& particles);

/// Collective: the same for a system split over the ranks of `comm` (each rank passes its own particles).
/// The shift is the same on every rank and, bit for bit, the same whatever the split.
void to_centre_of_mass_frame(particles::ParticleSet& particles, const parallel::Communicator& comm);

}  // namespace gravel::ic

// sim: the force pass — every force module the scene has, each adding to the accelerations.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>

#include "gravel/contact/ssdem.hpp"
#include "gravel/gravity/gravity.hpp"
#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::sim {

/// The force modules of one run. Only what the config enables is constructed.
class Forces {
 public:
  explicit Forces(gravity::Solver gravity, Vec3 uniform_gravity = Vec3::Zero())
      : gravity_(std::move(gravity)), uniform_gravity_(uniform_gravity) {}

  /// Adds the SSDEM contacts (PHYSICS.md §2); the scene has none until then.
  void enable_contacts(contact::Ssdem contacts) { contacts_.emplace(std::move(contacts)); }

  /// Fields the force modules need on every particle.
  void require_fields(particles::ParticleSet& p) const;

  /// The half kick and the drift that open a step of dt: with contacts in one pass with their
  /// prediction (Ssdem::kick_drift_predict) when their list holds the particles, else integrate::kick
  /// and drift (the same bits).
  void kick_drift(particles::ParticleSet& p, double dt);

  /// Collective, after the drift and before compute(): if the contacts need a new pair list, carries
  /// their histories through `sync` (the domain sync, which may move particles between ranks) and
  /// rebuilds it; without contacts, just calls `sync`. dt: the step being taken.
  void prepare(particles::ParticleSet& p, const parallel::Communicator& comm, double dt,
               const std::function<void()>& sync);

  /// Sets the accelerations (and spin rates) at the current positions. With `with_potential`, also the
  /// specific potential (for energy diagnostics and snapshots). dt: the step being taken (the contacts
  /// predict velocities from it), or 0 for the evaluation before the first step. Collective.
  void compute(particles::ParticleSet& p, const parallel::Communicator& comm, bool with_potential, double dt);

  [[nodiscard]] const gravity::Solver& gravity() const { return gravity_; }
  [[nodiscard]] const Vec3& uniform_gravity() const { return uniform_gravity_; }
  [[nodiscard]] contact::Ssdem* contacts() { return contacts_ ? &*contacts_ : nullptr; }
  [[nodiscard]] const contact::Ssdem* contacts() const { return contacts_ ? &*contacts_ : nullptr; }

 private:
  gravity::Solver gravity_;
  Vec3 uniform_gravity_;
  std::optional<contact::Ssdem> contacts_;
};

/// One kick-drift-kick leapfrog step of length dt (PHYSICS.md §1): half kick with the old accelerations,
/// drift, forces at the new positions, half kick. `with_potential` asks the force pass for potentials.
/// (Without a domain decomposition: for tests and benchmarks on one communicator.)
void kdk_step(particles::ParticleSet& p, Forces& forces, const parallel::Communicator& comm, double dt,
              bool with_potential);

}  // namespace gravel::sim

// sim: the force pass — the collision model sets the accelerations, gravity and a uniform field add theirs.
#pragma once

#include <memory>

#include "gravel/contact/collisions.hpp"
#include "gravel/gravity/gravity.hpp"
#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::sim {

/// The force modules of one run. Only what the config enables is constructed; without a collision
/// model, the particles pass through each other (contact::NoCollisions).
class Forces {
 public:
  explicit Forces(gravity::Solver gravity, Vec3 uniform_gravity = Vec3::Zero())
      : gravity_(std::move(gravity)),
        uniform_gravity_(uniform_gravity),
        collisions_(std::make_unique<contact::NoCollisions>()) {}

  /// Installs the collision model; returns it, for a caller that drives or inspects it directly.
  template <class Model>
  Model& set_collisions(std::unique_ptr<Model> model) {
    Model& installed = *model;
    collisions_ = std::move(model);
    return installed;
  }

  /// Fields the force modules need on every particle.
  void require_fields(particles::ParticleSet& p) const;

  /// Sorts the particles into the tree order of the next compute() and returns that tree, when gravity
  /// keeps one (gravity::sort_particles); the collision model's after_sync may search it. Null otherwise.
  [[nodiscard]] const tree::Tree* sort_particles(particles::ParticleSet& p) {
    return gravity::sort_particles(gravity_, p);
  }

  /// Collective: sets the accelerations (and spin rates) at the current positions. With `with_potential`,
  /// also the specific potential (for energy diagnostics and snapshots). dt: the step being taken (the
  /// contacts predict velocities from it), or 0 for the evaluation before the first step. After it the
  /// particles may be in another order (tree gravity sorts them into its tree order; the collision model
  /// follows by itself, ParticleSet::rows_version).
  void compute(particles::ParticleSet& p, const parallel::Communicator& comm, bool with_potential, double dt);

  /// Multi-rate stepping, the fast part: the contacts' accelerations and spin rates and the uniform field,
  /// without gravity. `gravity_follows`: compute_slow comes next at these positions (else the particles
  /// move first, and a tree prepared for gravity is dropped).
  void compute_fast(particles::ParticleSet& p, const parallel::Communicator& comm, double dt,
                    bool gravity_follows);
  /// Multi-rate stepping, the slow part: gravity's accelerations into p.slow_acceleration (and the
  /// potentials with `with_potential`). p.acceleration is left as it was. `steps_per_evaluation`: the
  /// contact steps this evaluation serves (for the balancer's cost per step, p.work).
  void compute_slow(particles::ParticleSet& p, const parallel::Communicator& comm, bool with_potential,
                    std::int64_t steps_per_evaluation);

  [[nodiscard]] const gravity::Solver& gravity() const { return gravity_; }
  [[nodiscard]] const Vec3& uniform_gravity() const { return uniform_gravity_; }
  [[nodiscard]] contact::Collisions& collisions() { return *collisions_; }
  [[nodiscard]] const contact::Collisions& collisions() const { return *collisions_; }

 private:
  /// The balancer's cost per particle and step, p.work: tree gravity's interactions (per step: divided
  /// by the steps an evaluation serves), plus the contacts' candidate pairs (Collisions::add_work);
  /// multi-rate and without gravity only (Forces::compute says why).
  void add_contact_work(particles::ParticleSet& p);

  gravity::Solver gravity_;
  Vec3 uniform_gravity_;
  std::unique_ptr<contact::Collisions> collisions_;
};

/// One kick-drift-kick step of length dt (PHYSICS.md §1), in the order of Simulation::step without the
/// domain: kick and drift, the collision model's sync hooks, forces, kick. `with_potential` asks the
/// force pass for potentials. (On one communicator: for tests and benchmarks.)
void kdk_step(particles::ParticleSet& p, Forces& forces, const parallel::Communicator& comm, double dt,
              bool with_potential);

}  // namespace gravel::sim

#include "gravel/sim/forces.hpp"

#include <algorithm>
#include <utility>

#include "gravel/integrate/leapfrog.hpp"

namespace gravel::sim {

void Forces::require_fields(particles::ParticleSet& p) const {
  if (gravity::has_potential(gravity_)) p.require(particles::Field::potential);
  p.require(collisions_->fields());
}

void Forces::compute(particles::ParticleSet& p, const parallel::Communicator& comm, bool with_potential,
                     double dt) {
  collisions_->set_forces(p, dt, comm);
  const bool potential = with_potential && p.has(particles::Field::potential);
  std::visit([&](auto& solver) { solver.add_accelerations(p, comm, potential); }, gravity_);
  // Single-rate, the balancer weighs gravity's work alone, as before: its pass is several times the
  // contacts' and each phase waits for its slowest rank, so balancing their sum would make gravity wait.
  // Without gravity the contacts are the whole cost.
  if (std::holds_alternative<gravity::NoGravity>(gravity_)) add_contact_work(p);
  if (uniform_gravity_ != Vec3::Zero())
    for (auto& a : p.acceleration) a += uniform_gravity_;
}

void Forces::compute_fast(particles::ParticleSet& p, const parallel::Communicator& comm, double dt,
                          bool gravity_follows) {
  collisions_->set_forces(p, dt, comm);
  if (uniform_gravity_ != Vec3::Zero())
    for (auto& a : p.acceleration) a += uniform_gravity_;
  if (!gravity_follows) gravity::positions_will_move(gravity_);
}

void Forces::compute_slow(particles::ParticleSet& p, const parallel::Communicator& comm, bool with_potential,
                          std::int64_t steps_per_evaluation) {
  const bool potential = with_potential && p.has(particles::Field::potential);
  // Gravity adds into p.acceleration: give it the zeroed slow column there, and swap back (a reorder by
  // the tree in between permutes both columns alike).
  std::fill(p.slow_acceleration.begin(), p.slow_acceleration.end(), Vec3::Zero());
  std::swap(p.acceleration, p.slow_acceleration);
  std::visit([&](auto& solver) { solver.add_accelerations(p, comm, potential); }, gravity_);
  std::swap(p.acceleration, p.slow_acceleration);
  // The balancer's cost per step: gravity's work spread over the steps it serves, and the contacts' (at
  // k = 10 in the demo the contacts' pass is twice gravity's share; weighed by gravity alone, one rank's
  // pair loop took 5.3 s of 20 minutes and the other's 2.7 s; weighed so, 4.6 s and 3.4 s).
  if (p.has(particles::Field::work) && steps_per_evaluation > 1)
    for (double& w : p.work) w /= static_cast<double>(steps_per_evaluation);
  add_contact_work(p);
}

void Forces::add_contact_work(particles::ParticleSet& p) {
  // Direct summation costs the same for every particle: the counts balance it (p.work stays 0).
  if (!p.has(particles::Field::work) || std::holds_alternative<gravity::DirectSum>(gravity_)) return;
  if (std::holds_alternative<gravity::NoGravity>(gravity_)) std::fill(p.work.begin(), p.work.end(), 0.0);
  collisions_->add_work(p);
}

void kdk_step(particles::ParticleSet& p, Forces& forces, const parallel::Communicator& comm, double dt,
              bool with_potential) {
  contact::Collisions& collisions = forces.collisions();
  collisions.kick_drift(p, dt, comm);
  if (collisions.sync_due(p, dt, comm)) {
    collisions.before_sync();  // no domain to sync here
    collisions.after_sync(p, dt, comm, [&] { return forces.sort_particles(p); });
  }
  forces.compute(p, comm, with_potential, dt);
  integrate::kick(p, 0.5 * dt);
}

}  // namespace gravel::sim

#include "gravel/sim/forces.hpp"

#include "gravel/integrate/leapfrog.hpp"

namespace gravel::sim {

void Forces::require_fields(particles::ParticleSet& p) const {
  if (gravity::has_potential(gravity_)) p.require(particles::Field::potential);
  if (contacts_) contact::Ssdem::require_fields(p);
}

void Forces::kick_drift(particles::ParticleSet& p, double dt) {
  if (contacts_ && contacts_->kick_drift_predict(p, 0.5 * dt, dt)) return;
  integrate::kick(p, 0.5 * dt);
  integrate::drift(p, dt);
}

void Forces::prepare(particles::ParticleSet& p, const parallel::Communicator& comm, double dt,
                     const std::function<void()>& sync) {
  if (!contacts_) {
    sync();
    return;
  }
  // Particles only change rank when the pair list is rebuilt: the ghosts and the list stay valid between.
  if (!contacts_->rebuild_due(p, dt, comm)) return;
  std::vector<contact::Entry> histories = contacts_->histories();
  sync();
  contacts_->rebuild(p, dt, std::move(histories), comm);
}

void Forces::compute(particles::ParticleSet& p, const parallel::Communicator& comm, bool with_potential,
                     double dt) {
  if (contacts_) {
    contacts_->predict(p, dt);         // from a_n, before evaluate overwrites it
    contacts_->evaluate(p, dt, comm);  // sets a and dw/dt: no pass that zeroes them first
  } else {
    for (auto& a : p.acceleration) a.setZero();
    if (p.has(particles::Field::spin_rate))
      for (auto& w : p.spin_rate) w.setZero();
  }
  const bool potential = with_potential && p.has(particles::Field::potential);
  std::visit([&](auto& solver) { solver.add_accelerations(p, comm, potential); }, gravity_);
  // Tree gravity reorders the particles into its tree order; the contacts follow their bodies.
  if (const auto* tree = std::get_if<gravity::TreeGravity>(&gravity_);
      tree && tree->reorders_particles() && contacts_)
    contacts_->particles_reordered(tree->tree().original_index());
  if (uniform_gravity_ != Vec3::Zero())
    for (auto& a : p.acceleration) a += uniform_gravity_;
}

void kdk_step(particles::ParticleSet& p, Forces& forces, const parallel::Communicator& comm, double dt,
              bool with_potential) {
  forces.kick_drift(p, dt);
  forces.prepare(p, comm, dt, [] {});
  forces.compute(p, comm, with_potential, dt);
  integrate::kick(p, 0.5 * dt);
}

}  // namespace gravel::sim

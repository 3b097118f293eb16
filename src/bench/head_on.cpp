#include "gravel/bench/head_on.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "gravel/contact/ssdem.hpp"
#include "gravel/dem/law.hpp"
#include "gravel/sim/forces.hpp"

namespace gravel::bench {
namespace {

constexpr double kStiffness = 1e4;    // N/m
constexpr double kReducedMass = 1.2;  // kg: 2 kg and 3 kg
constexpr double kApproach = 0.1;     // m/s
constexpr double kRadius = 0.5;       // m

}  // namespace

HeadOnAnalytic head_on_analytic(double eps_n) {
  const double alpha =
      dem::dashpot_factor(kStiffness, eps_n) * std::sqrt(kReducedMass) / (2.0 * kReducedMass);
  const double w0 = std::sqrt(kStiffness / kReducedMass);
  const double w1 = std::sqrt(w0 * w0 - alpha * alpha);
  const double x_max =
      alpha > 0.0 ? kApproach / w0 * std::exp(-(alpha / w1) * std::atan(w1 / alpha)) : kApproach / w0;
  return {std::numbers::pi / w1, x_max};
}

HeadOnResult head_on_collision(const HeadOnCase& c) {
  config::Ssdem law;
  law.k_n = kStiffness;
  law.eps_n = c.eps_n;
  law.steps_per_contact = c.steps_per_contact;
  parallel::Communicator self(MPI_COMM_SELF);
  particles::ParticleSet p;
  p.resize(2);
  p.id = {7, 3};  // the higher id first: the pair's order is by id, not by row
  p.mass = {2.0, 3.0};
  p.radius = {kRadius, kRadius};
  p.velocity = {Vec3(0.07, 0, 0), Vec3(-0.03, 0, 0)};  // centre of mass at rest, approach 0.1 m/s
  contact::Ssdem::require_fields(p);
  const double dt = head_on_analytic(c.eps_n).duration / c.steps_per_contact;
  // Off the x axis (y = 0.1) so that no coordinate is special; the gap closes after phase * dt.
  const double half_gap = 0.5 * c.phase * dt * kApproach;
  p.position = {Vec3(-kRadius - half_gap, 0.1, 0), Vec3(kRadius + half_gap, 0.1, 0)};
  const Vec3 momentum_before = 2.0 * p.velocity[0] + 3.0 * p.velocity[1];

  sim::Forces forces{gravity::NoGravity{}};
  contact::Collisions& contacts =
      forces.set_collisions(std::make_unique<contact::Ssdem>(law, contact::spring_scales(law, p, self)));
  contacts.after_sync(p, dt, self, {});  // the pair list, before the forces at step 0
  forces.compute(p, self, false, 0.0);
  HeadOnResult r;
  r.dt = dt;
  double t = 0.0, previous = -1.0, separated = -1.0;
  const int limit = static_cast<int>(std::ceil(10.0 * c.steps_per_contact)) + 2;
  for (int step = 0; step < limit && separated < 0.0; ++step) {
    sim::kdk_step(p, forces, self, dt, false);
    t += dt;
    ++r.steps;
    const double overlap = 2.0 * kRadius - (p.position[1] - p.position[0]).norm();
    r.max_overlap = std::max(r.max_overlap, overlap);
    if (overlap <= 0.0 && previous > 0.0) separated = t - dt + dt * previous / (previous - overlap);
    previous = overlap;
  }
  if (separated < 0.0) throw std::runtime_error("head_on_collision: the spheres did not separate");
  const Vec3 momentum_after = 2.0 * p.velocity[0] + 3.0 * p.velocity[1];
  r.eps_n = (p.velocity[1] - p.velocity[0]).x() / kApproach;
  r.duration = separated - c.phase * dt;
  r.momentum_error = (momentum_after - momentum_before).norm() / (2.0 * 0.07);
  return r;
}

}  // namespace gravel::bench

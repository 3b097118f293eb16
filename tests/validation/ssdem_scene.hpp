// Validation scenes of the SSDEM module on one rank: particles, walls and fixed spheres under uniform
// gravity, stepped with the kick-drift-kick leapfrog through sim::Forces (as ssdem_head_on_test.cpp).
#pragma once

#include <cmath>
#include <memory>

#include "gravel/contact/ssdem.hpp"
#include "gravel/sim/forces.hpp"

namespace gravel::validation {

inline constexpr double kG = 9.81;  // m/s^2

inline config::Wall floor_wall() {
  config::Wall w;  // the plane z = 0, particles above it
  return w;
}

/// One rank, no domain decomposition: the whole scene in `p`.
class Scene {
 public:
  Scene(const config::Ssdem& c, particles::ParticleSet particles, Vec3 gravity = Vec3(0, 0, -kG),
        gravity::Solver solver = gravity::NoGravity{})
      : p(std::move(particles)) {
    scales = contact::spring_scales(c, p, self);
    dt = scales.max_dt;
    forces = std::make_unique<sim::Forces>(std::move(solver), gravity);
    contacts = &forces->set_collisions(std::make_unique<contact::Ssdem>(c, scales));
    forces->require_fields(p);
    contacts->after_sync(p, dt, self, {});  // the pair list, before the forces at step 0
    forces->compute(p, self, false, 0.0);
  }

  void step() {
    sim::kdk_step(p, *forces, self, dt, false);
    t += dt;
  }
  [[nodiscard]] const contact::ContactStats& stats() const { return contacts->stats(); }

  parallel::Communicator self{MPI_COMM_SELF};
  particles::ParticleSet p;
  contact::SpringScales scales;
  std::unique_ptr<sim::Forces> forces;
  contact::Ssdem* contacts = nullptr;  // owned by forces
  double dt = 0.0;
  double t = 0.0;
};

/// One sphere of mass m and radius R at `position`.
inline particles::ParticleSet one_sphere(double m, double R, Vec3 position, Vec3 velocity = Vec3::Zero()) {
  particles::ParticleSet p;
  p.resize(1);
  p.id = {0};
  p.mass = {m};
  p.radius = {R};
  p.position = {position};
  p.velocity = {velocity};
  contact::Ssdem::require_fields(p);
  return p;
}

/// Least-squares slope of y(x).
inline double slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i];
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace gravel::validation

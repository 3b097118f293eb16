#include "gravel/integrate/leapfrog.hpp"

namespace gravel::integrate {
namespace {

/// y += a x over the doubles of two Vec3 columns (one flat loop, so that it vectorises).
void axpy(std::vector<Vec3>& y, double a, const std::vector<Vec3>& x) {
  double* __restrict out = y.data()->data();
  const double* __restrict in = x.data()->data();
  const std::size_t n = 3 * y.size();
  for (std::size_t k = 0; k < n; ++k) out[k] += a * in[k];
}

}  // namespace

void kick(particles::ParticleSet& p, double dt) {
  axpy(p.velocity, dt, p.acceleration);
  if (p.has(particles::Field::spin) && p.has(particles::Field::spin_rate)) axpy(p.spin, dt, p.spin_rate);
}

void drift(particles::ParticleSet& p, double dt) { axpy(p.position, dt, p.velocity); }

}  // namespace gravel::integrate

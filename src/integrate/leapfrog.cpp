#include "gravel/integrate/leapfrog.hpp"

#include <cstddef>

namespace gravel::integrate {
namespace {

// Below this many doubles one thread is quicker than waking the others.
constexpr std::ptrdiff_t kThreadedDoubles = 60000;

/// y += a x over the doubles of two Vec3 columns (one flat loop, so that it vectorises). Each element on
/// its own: the bits do not depend on the thread count.
void axpy(std::vector<Vec3>& y, double a, const std::vector<Vec3>& x) {
  double* __restrict out = y.data()->data();
  const double* __restrict in = x.data()->data();
  const auto n = static_cast<std::ptrdiff_t>(3 * y.size());
#pragma omp parallel for simd schedule(static) if (n > kThreadedDoubles)
  for (std::ptrdiff_t k = 0; k < n; ++k) out[k] += a * in[k];
}

}  // namespace

void kick(particles::ParticleSet& p, double dt) {
  axpy(p.velocity, dt, p.acceleration);
  if (p.has(particles::Field::spin) && p.has(particles::Field::spin_rate)) axpy(p.spin, dt, p.spin_rate);
}

void kick_slow(particles::ParticleSet& p, double dt) {
  axpy(p.velocity, dt, p.slow_acceleration);
}

void drift(particles::ParticleSet& p, double dt) {
  axpy(p.position, dt, p.velocity);
}

}  // namespace gravel::integrate

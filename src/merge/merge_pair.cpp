#include <cmath>
#include <stdexcept>
#include <string>

#include "gravel/core/constants.hpp"
#include "gravel/merge/merge.hpp"

namespace gravel::merge {

Body merge_pair(const Body& a, const Body& b, double density) {
  const double m = a.mass + b.mass;
  if (!(m > 0.0))
    throw std::invalid_argument("merge_pair: the total mass must be > 0, got " + std::to_string(m));
  const double fa = a.mass / m, fb = b.mass / m;
  Body out;
  out.mass = m;
  out.position = fa * a.position + fb * b.position;
  out.velocity = fa * a.velocity + fb * b.velocity;
  out.acceleration = fa * a.acceleration + fb * b.acceleration;
  out.radius = density > 0.0 ? std::cbrt(3.0 * m / (4.0 * constants::pi * density))
                             : std::cbrt(a.radius * a.radius * a.radius + b.radius * b.radius * b.radius);
  // Orbital angular momentum about the centre of mass: sum m_k (r_k - r) x (v_k - v) = mu dr x dv, exactly,
  // and computed from the differences so it does not cancel between large terms.
  const double mu = a.mass * fb;
  const Vec3 orbital = mu * (a.position - b.position).cross(a.velocity - b.velocity);
  const Vec3 spin_am =
      0.4 * a.mass * a.radius * a.radius * a.spin + 0.4 * b.mass * b.radius * b.radius * b.spin;
  const double inertia = 0.4 * m * out.radius * out.radius;
  out.spin = inertia > 0.0 ? Vec3((orbital + spin_am) / inertia) : Vec3::Zero();
  return out;
}

Body body_of(const particles::ParticleSet& set, std::size_t i) {
  Body b;
  b.mass = set.mass[i];
  b.radius = set.radius[i];
  b.position = set.position[i];
  b.velocity = set.velocity[i];
  b.acceleration = set.acceleration[i];
  if (set.has(particles::Field::spin)) b.spin = set.spin[i];
  return b;
}

void set_body(particles::ParticleSet& set, std::size_t i, const Body& body) {
  set.mass[i] = body.mass;
  set.radius[i] = body.radius;
  set.position[i] = body.position;
  set.velocity[i] = body.velocity;
  set.acceleration[i] = body.acceleration;
  if (set.has(particles::Field::spin)) set.spin[i] = body.spin;
}

}  // namespace gravel::merge

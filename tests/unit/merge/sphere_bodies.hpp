// merge tests: spheres as bodies, and a particle set of them (ids from 10, in order).
#pragma once

#include <vector>

#include "gravel/merge/merge.hpp"

namespace gravel::testing_support {

inline merge::Body sphere(double m, double R, Vec3 x, Vec3 v, Vec3 w = Vec3::Zero()) {
  merge::Body b;
  b.mass = m, b.radius = R, b.position = x, b.velocity = v, b.spin = w;
  return b;
}

inline particles::ParticleSet set_of(const std::vector<merge::Body>& bodies) {
  particles::ParticleSet p;
  p.require(particles::Field::spin);
  p.resize(bodies.size());
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    p.id[i] = 10 + i;
    merge::set_body(p, i, bodies[i]);
  }
  return p;
}

}  // namespace gravel::testing_support

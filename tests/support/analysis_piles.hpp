// Test scenes for analysis/: HCP piles of touching spheres, moved and set turning as a whole, and joined
// into one particle set.
#pragma once

#include <cmath>
#include <vector>

#include "gravel/core/vec3.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::test {

/// Spheres of radius r (mass m each) on a hexagonal close-packed lattice (spacing 2r (1 + 1e-9), so that
/// neighbours touch), kept where (x/a)^2 + (y/b)^2 + (z/c)^2 <= 1, shifted by `offset`. With spins.
inline particles::ParticleSet hcp_ellipsoid(double r, double m, double a, double b, double c,
                                            const Vec3& offset = Vec3::Zero()) {
  const double d = 2.0 * r * (1.0 + 1e-9);
  const double lz = d * std::sqrt(2.0 / 3.0), ly = d * std::sqrt(3.0) / 2.0;
  std::vector<Vec3> points;
  const int ni = static_cast<int>(a / d) + 2, nj = static_cast<int>(b / ly) + 2;
  const int nk = static_cast<int>(c / lz) + 2;
  for (int k = -nk; k <= nk; ++k)
    for (int j = -nj; j <= nj; ++j)
      for (int i = -ni; i <= ni; ++i) {
        const bool odd_layer = (k & 1) != 0;
        const Vec3 x(d * (i + 0.5 * (j & 1)) + (odd_layer ? 0.5 * d : 0.0),
                     ly * j + (odd_layer ? d / (2.0 * std::sqrt(3.0)) : 0.0), lz * k);
        const double q = x.x() * x.x() / (a * a) + x.y() * x.y() / (b * b) + x.z() * x.z() / (c * c);
        if (q <= 1.0) points.push_back(x + offset);
      }
  particles::ParticleSet p;
  p.require(particles::Field::spin);
  p.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    p.id[i] = i;
    p.position[i] = points[i];
    p.mass[i] = m;
    p.radius[i] = r;
  }
  return p;
}

/// Total mass, and moves the pile so that its centre of mass is at x with velocity v.
inline double place(particles::ParticleSet& p, const Vec3& x, const Vec3& v) {
  double mass = 0.0;
  Vec3 centre = Vec3::Zero(), velocity = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i)
    mass += p.mass[i], centre += p.mass[i] * p.position[i], velocity += p.mass[i] * p.velocity[i];
  centre /= mass, velocity /= mass;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.position[i] += x - centre;
    p.velocity[i] += v - velocity;
  }
  return mass;
}

/// Appends `from` to `to`, its ids continuing those of `to`.
inline void append(particles::ParticleSet& to, const particles::ParticleSet& from) {
  const std::size_t n = to.size();
  to.resize(n + from.size());
  for (std::size_t i = 0; i < from.size(); ++i) {
    to.id[n + i] = n + i;
    to.position[n + i] = from.position[i], to.velocity[n + i] = from.velocity[i];
    to.mass[n + i] = from.mass[i], to.radius[n + i] = from.radius[i], to.spin[n + i] = from.spin[i];
  }
}

}  // namespace gravel::test

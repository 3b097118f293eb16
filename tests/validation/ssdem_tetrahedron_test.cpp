// PHYSICS.md §9.4: a regular tetrahedron of four equal spheres under uniform gravity, the three at the base
// fixed (immovable spheres), the top one free. At rest each top contact carries N = m g / (3 cos theta),
// cos theta = sqrt(2/3), i.e. N = m g / sqrt(6), so its overlap is m g / (sqrt(6) k_n); the normal dashpots
// take the kinetic energy of the settling to zero.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "ssdem_scene.hpp"

using namespace gravel;
using namespace gravel::validation;

TEST(SsdemTetrahedron, TopSphereSettlesAtTheStaticOverlapOnThreeFixedSpheres) {
  const double m = 1.0, R = 0.1, k_n = 1e6;
  config::Ssdem c;
  c.k_n = k_n;
  c.eps_n = 0.5;
  // The base: three touching spheres, centres on a circle of radius 2R / sqrt(3) in the plane z = 0.
  Vec3 base[3];
  for (int k = 0; k < 3; ++k) {
    const double angle = 2.0 * M_PI * k / 3.0 + 0.3;  // turned off the axes, so nothing lines up with them
    base[k] = 2.0 * R / std::sqrt(3.0) * Vec3(std::cos(angle), std::sin(angle), 0.0);
    config::FixedSphere f;
    for (int a = 0; a < 3; ++a) f.position[a] = base[k][a];
    f.radius = R;
    c.fixed.push_back(f);
  }
  // The top sphere just touching all three (height 2R sqrt(2/3)), at rest: it sinks into the pocket.
  Scene s(c, one_sphere(m, R, Vec3(0, 0, 2.0 * R * std::sqrt(2.0 / 3.0))));
  const double expected = m * kG / (std::sqrt(6.0) * k_n);
  double largest_overlap = 0.0;
  const int n_steps = static_cast<int>(200.0 * s.scales.duration / s.dt);  // 200 contact durations
  for (int step = 0; step < n_steps; ++step) {
    s.step();
    largest_overlap = std::max(largest_overlap, s.stats().overlap.value * R);
  }
  double overlap[3], spread = 0.0;
  for (int k = 0; k < 3; ++k) overlap[k] = 2.0 * R - (s.p.position[0] - base[k]).norm();
  for (int k = 0; k < 3; ++k) spread = std::max(spread, std::abs(overlap[k] - overlap[0]) / expected);
  const double kinetic =
      0.5 * m * s.p.velocity[0].squaredNorm() + 0.2 * m * R * R * s.p.spin[0].squaredNorm();
  std::printf(
      "tetrahedron: top overlaps %.6e %.6e %.6e m, m g / (sqrt 6 k_n) = %.6e m (%+.4f %%); "
      "kinetic energy %.2e m g R after %d steps; %llu contacts; largest overlap on the way %.3g x static\n",
      overlap[0], overlap[1], overlap[2], expected, 100 * (overlap[0] / expected - 1), kinetic / (m * kG * R),
      n_steps, static_cast<unsigned long long>(s.stats().touching), largest_overlap / expected);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(overlap[k], expected, 0.01 * expected) << "contact " << k;
  EXPECT_LT(spread, 1e-6);  // the symmetric load
  EXPECT_EQ(s.stats().touching, 3u);
  EXPECT_LT(kinetic, 1e-10 * m * kG * R);
  // Sideways the top sphere stays above the centre of the base (the pocket is stable).
  EXPECT_LT(s.p.position[0].head<2>().norm(), 1e-3 * expected);
}

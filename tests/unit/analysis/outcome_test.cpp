// analysis: the outcome of constructed scenes against the orbits and shapes built into them — two HCP piles
// on a Kepler orbit (a satellite with its a, e and pericentre), on a colliding orbit (joined), on a
// hyperbolic one (escaping, with its speed at infinity), a binary leaving the largest remnant, and the
// convex hull of lattices whose volume is known (a cube, a square, a row, one sphere).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "analysis_piles.hpp"
#include "gravel/analysis/convex_hull.hpp"
#include "gravel/analysis/outcome.hpp"
#include "gravel/core/constants.hpp"

using namespace gravel;

namespace {

constexpr double kG = 1.0;  // the scenes' units: spheres of radius 1 and mass 1

/// The relative position and velocity of a Kepler orbit of semi-major axis a (negative: hyperbolic) and
/// eccentricity e at true anomaly nu, in the xy-plane, turning counterclockwise (L along +z).
std::pair<Vec3, Vec3> kepler(double mu, double a, double e, double nu) {
  const double p = a * (1.0 - e * e);
  const double r = p / (1.0 + e * std::cos(nu)), k = std::sqrt(mu / p);
  const Vec3 radial(std::cos(nu), std::sin(nu), 0.0), along(-std::sin(nu), std::cos(nu), 0.0);
  return {r * radial, k * e * std::sin(nu) * radial + k * (1.0 + e * std::cos(nu)) * along};
}

/// Two HCP balls (radii 8 and 4 sphere radii) on the relative orbit (a, e, nu) about their centre of mass at
/// rest at the origin; the masses go to m1, m2.
particles::ParticleSet two_piles(double a, double e, double nu, double& m1, double& m2) {
  particles::ParticleSet p = test::hcp_ellipsoid(1.0, 1.0, 8.0, 8.0, 8.0);
  particles::ParticleSet q = test::hcp_ellipsoid(1.0, 1.0, 4.0, 4.0, 4.0);
  m1 = test::place(p, Vec3::Zero(), Vec3::Zero());
  m2 = test::place(q, Vec3::Zero(), Vec3::Zero());
  const auto [r, v] = kepler(kG * (m1 + m2), a, e, nu);
  const double M = m1 + m2;
  test::place(p, -m2 / M * r, -m2 / M * v);
  test::place(q, m1 / M * r, m1 / M * v);
  test::append(p, q);
  return p;
}

}  // namespace

// Balls of 379 and 47 spheres, a = 60, e = 0.3 (pericentre 42, well outside contact at 12), the
// primary spinning slowly about -z: two aggregates, one satellite with the orbit set, nothing escaping,
// and the primary's obliquity 180 degrees (its spin against the orbit's angular momentum, which dominates).
TEST(Outcome, SatelliteOnAKeplerOrbit) {
  double m1 = 0.0, m2 = 0.0;
  particles::ParticleSet p = two_piles(60.0, 0.3, 2.0, m1, m2);
  const Vec3 w(0.0, 0.0, -0.01);                 // rad per time unit: L_spin ~ 1e2, L_orbit ~ 6e3
  const auto n1 = static_cast<std::size_t>(m1);  // the primary: rows [0, n1), mass 1 each
  Vec3 centre = Vec3::Zero();
  for (std::size_t i = 0; i < n1; ++i) centre += p.position[i] / m1;
  for (std::size_t i = 0; i < n1; ++i) p.velocity[i] += w.cross(p.position[i] - centre), p.spin[i] = w;
  const analysis::Outcome o = analysis::analyse_outcome(p, {.gap = 0.1, .join_bound = true, .G = kG});
  ASSERT_EQ(o.aggregates.size(), 2u);
  ASSERT_EQ(o.satellites.size(), 1u);
  const analysis::Satellite& s = o.satellites[0];
  std::printf(
      "%.0f + %.0f spheres: a %.6f x set, e %.6f (0.3), pericentre %.6f (42), mass fraction %.6f "
      "(%.6f), obliquity %.4f deg (180), spin period %.6f (%.6f)\n",
      m1, m2, s.semi_major_axis / 60.0, s.eccentricity, s.pericentre, s.mass_fraction, m2 / (m1 + m2),
      o.largest.obliquity * 180.0 / constants::pi, o.largest.spin_period, 2 * constants::pi / 0.01);
  EXPECT_NEAR(s.semi_major_axis / 60.0, 1.0, 0.01);
  EXPECT_NEAR(s.eccentricity / 0.3, 1.0, 0.01);
  EXPECT_NEAR(s.pericentre / 42.0, 1.0, 0.01);
  EXPECT_DOUBLE_EQ(s.mass_fraction, m2 / (m1 + m2));
  EXPECT_EQ(o.n_joined, 0u);
  EXPECT_TRUE(o.escapers.empty());
  EXPECT_EQ(o.escaping_fraction, 0.0);
  EXPECT_TRUE(o.binaries.empty());
  EXPECT_NEAR(o.largest.mass_fraction, m1 / (m1 + m2), 1e-12);
  EXPECT_NEAR(o.largest.obliquity * 180.0 / constants::pi, 180.0, 1e-6);
  EXPECT_NEAR(o.largest.spin_period / (2 * constants::pi / 0.01), 1.0, 0.01);
}

// The same balls bound on an orbit whose pericentre (a = 60, e = 0.95: 3) is inside contact (12): joined
// into one aggregate; with joining off, they are two, the lighter a satellite on that orbit.
TEST(Outcome, BoundPairOnACollidingOrbitIsJoined) {
  double m1 = 0.0, m2 = 0.0;
  const particles::ParticleSet p = two_piles(60.0, 0.95, 2.5, m1, m2);
  const analysis::Outcome joined = analysis::analyse_outcome(p, {.gap = 0.1, .join_bound = true, .G = kG});
  const analysis::Outcome apart = analysis::analyse_outcome(p, {.gap = 0.1, .join_bound = false, .G = kG});
  std::printf(
      "joined: %zu aggregate(s), %zu join(s), largest %.6f of the mass; not joined: %zu, "
      "satellite e %.6f (0.95)\n",
      joined.aggregates.size(), joined.n_joined, joined.largest.mass_fraction, apart.aggregates.size(),
      apart.satellites.empty() ? 0.0 : apart.satellites[0].eccentricity);
  ASSERT_EQ(joined.aggregates.size(), 1u);
  EXPECT_EQ(joined.n_joined, 1u);
  EXPECT_NEAR(joined.largest.mass_fraction, 1.0, 1e-15);
  EXPECT_TRUE(joined.satellites.empty());
  ASSERT_EQ(apart.aggregates.size(), 2u);
  ASSERT_EQ(apart.satellites.size(), 1u);
  EXPECT_NEAR(apart.satellites[0].eccentricity / 0.95, 1.0, 0.01);
  // The joined remnant's shape, spin, density and porosity are its body's, the heavier ball alone (the
  // lighter is still in flight): the same as without joining, not those of a hull spanning both.
  const analysis::LargestRemnant &lr = joined.largest, &ball = apart.largest;
  EXPECT_NEAR(lr.body_fraction, m1 / (m1 + m2), 1e-12);
  EXPECT_EQ(lr.body_members, ball.n_members);
  // The hull to rounding: CGAL triangulates a lattice's flat faces differently from call to call.
  EXPECT_NEAR(lr.porosity, ball.porosity, 1e-12);
  EXPECT_NEAR(lr.hull_density / ball.hull_density, 1.0, 1e-12);
  EXPECT_EQ(lr.semi_axes, ball.semi_axes);
  EXPECT_EQ(lr.spin_period, ball.spin_period);
}

// A hyperbolic pair (v_inf = sqrt(G M / 12) / 2, e = 1.5: pericentre 24; nu = 0.5, at 25.9): the lighter
// escapes with its mass fraction and that speed at infinity; nothing joined, no satellite.
TEST(Outcome, UnboundPairEscapesAtItsSpeedAtInfinity) {
  double m1 = 0.0, m2 = 0.0;
  particles::ParticleSet p = test::hcp_ellipsoid(1.0, 1.0, 8.0, 8.0, 8.0);
  m1 = static_cast<double>(p.size());
  m2 = static_cast<double>(test::hcp_ellipsoid(1.0, 1.0, 4.0, 4.0, 4.0).size());
  const double mu = kG * (m1 + m2), v_inf = 0.5 * std::sqrt(mu / 12.0);
  p = two_piles(-mu / (v_inf * v_inf), 1.5, 0.5, m1, m2);
  const analysis::Outcome o = analysis::analyse_outcome(p, {.gap = 0.1, .join_bound = true, .G = kG});
  ASSERT_EQ(o.aggregates.size(), 2u);
  ASSERT_EQ(o.escapers.size(), 1u);
  std::printf("escaping fraction %.9f (%.9f), v_inf %.9f x set\n", o.escaping_fraction, m2 / (m1 + m2),
              o.escapers[0].speed_at_infinity / v_inf);
  EXPECT_NEAR(o.escaping_fraction, m2 / (m1 + m2), 1e-12);
  EXPECT_NEAR(o.escapers[0].speed_at_infinity / v_inf, 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(o.escapers[0].mass, m2);
  EXPECT_TRUE(o.satellites.empty());
  EXPECT_EQ(o.n_joined, 0u);
}

// A pair of balls (4 and 3 sphere radii) in orbit about each other (a = 30, e = 0.5) whose centre of mass
// leaves a heavier ball at 20 times its escape speed there: both escape, and they are one binary with the
// orbit set.
TEST(Outcome, BinaryAmongTheEscapers) {
  particles::ParticleSet lr = test::hcp_ellipsoid(1.0, 1.0, 9.0, 9.0, 9.0);
  particles::ParticleSet b1 = test::hcp_ellipsoid(1.0, 1.0, 4.0, 4.0, 4.0);
  particles::ParticleSet b2 = test::hcp_ellipsoid(1.0, 1.0, 3.0, 3.0, 3.0);
  const double M = test::place(lr, Vec3::Zero(), Vec3::Zero());
  const double m1 = test::place(b1, Vec3::Zero(), Vec3::Zero()),
               m2 = test::place(b2, Vec3::Zero(), Vec3::Zero());
  const auto [r, v] = kepler(kG * (m1 + m2), 30.0, 0.5, 1.0);
  const Vec3 where(0.0, 0.0, 200.0);
  const Vec3 away = 20.0 * std::sqrt(2.0 * kG * (M + m1 + m2) / 200.0) * Vec3(0.0, 0.0, 1.0);
  test::place(b1, where - m2 / (m1 + m2) * r, away - m2 / (m1 + m2) * v);
  test::place(b2, where + m1 / (m1 + m2) * r, away + m1 / (m1 + m2) * v);
  test::append(lr, b1);
  test::append(lr, b2);
  const analysis::Outcome o = analysis::analyse_outcome(lr, {.gap = 0.1, .join_bound = true, .G = kG});
  ASSERT_EQ(o.aggregates.size(), 3u);
  ASSERT_EQ(o.binaries.size(), 1u);
  const analysis::Binary& b = o.binaries[0];
  std::printf("binary: a %.6f x set, e %.6f (0.5), fractions %.5f %.5f; escaping %.6f (%.6f)\n",
              b.semi_major_axis / 30.0, b.eccentricity, b.mass_fractions[0], b.mass_fractions[1],
              o.escaping_fraction, (m1 + m2) / (M + m1 + m2));
  EXPECT_NEAR(b.semi_major_axis / 30.0, 1.0, 0.01);
  EXPECT_NEAR(b.eccentricity / 0.5, 1.0, 0.01);
  EXPECT_DOUBLE_EQ(b.mass_fractions[0], m1 / (M + m1 + m2));
  EXPECT_DOUBLE_EQ(b.mass_fractions[1], m2 / (M + m1 + m2));
  EXPECT_NEAR(o.escaping_fraction, (m1 + m2) / (M + m1 + m2), 1e-12);
  EXPECT_TRUE(o.satellites.empty());
}

// A 5 x 5 x 5 simple cubic lattice of touching unit spheres: the hull of the spheres is the cube of side 8
// about the centres inflated by 1, of volume 8^3 + 6 8^2 + 3 pi 8 + 4 pi / 3 (faces, edges, corners), so
// the porosity is 1 - 125 (4 pi / 3) / that and the bulk density mass over it.
TEST(Outcome, PorosityOfACubeOfSpheres) {
  particles::ParticleSet p;
  p.require(particles::Field::spin);
  p.resize(125);
  for (std::size_t i = 0; i < 125; ++i) {
    p.id[i] = i;
    p.position[i] =
        2.0 * Vec3(static_cast<double>(i % 5), static_cast<double>(i / 5 % 5), static_cast<double>(i / 25));
    p.mass[i] = 3.0, p.radius[i] = 1.0;
  }
  const double hull = 512.0 + 6.0 * 64.0 + 3.0 * constants::pi * 8.0 + 4.0 / 3.0 * constants::pi;
  const double porosity = 1.0 - 125.0 * 4.0 / 3.0 * constants::pi / hull;
  const analysis::Outcome o = analysis::analyse_outcome(p, {});
  ASSERT_EQ(o.aggregates.size(), 1u);
  std::printf("cube of 125 spheres: hull %.9f (%.9f), porosity %.9f (%.9f)\n", o.largest.hull_volume, hull,
              o.largest.porosity, porosity);
  EXPECT_NEAR(o.largest.hull_volume / hull, 1.0, 1e-12);
  EXPECT_NEAR(o.largest.porosity, porosity, 1e-12);
  EXPECT_NEAR(o.largest.hull_density, 375.0 / hull, 1e-12 * 375.0 / hull);
}

// One sphere: its hull is itself (porosity 0, bulk density its own); the hulls of a square of centres
// (side 6: 2 36 r + pi 24 r^2 / 2 + 4 pi r^3 / 3) and of a row (length 8: pi 8 r^2 + 4 pi r^3 / 3) as Steiner
// gives them for r = 1. An HCP ball of centres within 10 radii (no exact answer: a sanity bound) is more
// porous than its lattice (1 - 0.7405) and less than 0.5.
TEST(Outcome, ConvexHullsOfLowerDimensionAndOneSphere) {
  particles::ParticleSet one;
  one.resize(1);
  one.id[0] = 0, one.mass[0] = 4.0, one.radius[0] = 2.0;
  const analysis::Outcome o = analysis::analyse_outcome(one, {});
  EXPECT_NEAR(o.largest.porosity, 0.0, 1e-15);
  EXPECT_NEAR(o.largest.hull_density, 4.0 / (4.0 / 3.0 * constants::pi * 8.0), 1e-15);
  std::vector<Vec3> square, row;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) square.emplace_back(2.0 * i, 2.0 * j, 5.0);
  for (int i = 0; i < 5; ++i) row.emplace_back(1.0 + 2.0 * i, 1.0 + 2.0 * i, 1.0 + 2.0 * i);
  const double sphere = 4.0 / 3.0 * constants::pi;
  const double v_square = analysis::convex_hull(square).inflated_volume(1.0);
  const double v_row = analysis::convex_hull(row).inflated_volume(1.0);
  const double length = 8.0 * std::sqrt(3.0);
  std::printf("square %.9f (%.9f), row %.9f (%.9f)\n", v_square, 72.0 + 12.0 * constants::pi + sphere, v_row,
              constants::pi * length + sphere);
  EXPECT_NEAR(v_square, 72.0 + 12.0 * constants::pi + sphere, 1e-9);
  EXPECT_NEAR(v_row, constants::pi * length + sphere, 1e-9);
  const analysis::Outcome ball =
      analysis::analyse_outcome(test::hcp_ellipsoid(1.0, 1.0, 10.0, 10.0, 10.0), {});
  std::printf("HCP ball of %zu spheres: porosity %.4f (lattice 0.2595)\n", ball.largest.n_members,
              ball.largest.porosity);
  EXPECT_GT(ball.largest.porosity, 0.2595);
  EXPECT_LT(ball.largest.porosity, 0.5);
}

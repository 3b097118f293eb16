// analysis: aggregates of constructed scenes against what was built into them — a rigidly spinning HCP
// ball (its spin period), a triaxial HCP ellipsoid (its axis ratios), two piles apart (two aggregates,
// their masses) and a cloud of singles (the size-frequency distribution as counted).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "analysis_piles.hpp"
#include "gravel/analysis/aggregates.hpp"
#include "gravel/core/constants.hpp"
#include "gravel/core/rng.hpp"

using namespace gravel;

using test::append;
using test::hcp_ellipsoid;

// A ball of HCP spheres turning rigidly (v = w x r about its centre, every sphere spinning at w too) with a
// period of 6 h about a tilted axis, the whole moving at 3 m/s: one aggregate, its spin period and axis.
TEST(Aggregates, SpinOfARigidlyTurningPile) {
  particles::ParticleSet p = hcp_ellipsoid(1.0, 1e4, 12.0, 12.0, 12.0);
  const double period = 6 * 3600.0;
  const Vec3 w = (2.0 * constants::pi / period) * Vec3(0.3, -0.2, 1.0).normalized();
  const Vec3 drift(3.0, 0.0, -1.0);
  for (std::size_t i = 0; i < p.size(); ++i) p.velocity[i] = w.cross(p.position[i]) + drift, p.spin[i] = w;
  const auto aggregates = analysis::find_aggregates(p, 0.1);
  ASSERT_EQ(aggregates.size(), 1u);
  const analysis::Aggregate& a = aggregates[0];
  std::printf("%zu spheres: spin period %.6g h (built 6 h), axis off by %.2e rad\n", p.size(),
              a.spin_period / 3600.0, std::acos(std::min(1.0, a.spin.normalized().dot(w.normalized()))));
  EXPECT_NEAR(a.spin_period / period, 1.0, 0.01);
  EXPECT_GT(a.spin.normalized().dot(w.normalized()), std::cos(0.01));
  EXPECT_LE((a.velocity - drift).norm(), 1e-9);
}

// The same ball without turning, at rest and moving at 3 m/s: no spin (not the period of the rounding).
TEST(Aggregates, APileThatDoesNotTurnHasNoSpin) {
  for (const Vec3& drift : {Vec3(0.0, 0.0, 0.0), Vec3(3.0, -1.0, 0.5)}) {
    particles::ParticleSet p = hcp_ellipsoid(1.0, 1e4, 12.0, 12.0, 12.0, Vec3(1e3, -2e3, 5e2));
    for (auto& v : p.velocity) v = drift;
    const auto aggregates = analysis::find_aggregates(p, 0.1);
    ASSERT_EQ(aggregates.size(), 1u);
    EXPECT_EQ(aggregates[0].spin, Vec3::Zero()) << "drift " << drift.transpose();
    EXPECT_TRUE(std::isinf(aggregates[0].spin_period));
  }
}

// An HCP ellipsoid of semi-axes 30, 21 and 15 sphere radii (ratios 0.7 and 0.5), turned by a rotation:
// the uniform ellipsoid of its inertia has those ratios within 2 %.
TEST(Aggregates, AxisRatiosOfATriaxialPile) {
  particles::ParticleSet p = hcp_ellipsoid(1.0, 1e4, 30.0, 21.0, 15.0);
  const Mat3 turn = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  for (auto& x : p.position) x = turn * x;
  const auto aggregates = analysis::find_aggregates(p, 0.1);
  ASSERT_EQ(aggregates.size(), 1u);
  const Vec3 s = aggregates[0].semi_axes;
  std::printf("%zu spheres: semi-axes %.3f %.3f %.3f, b/a %.4f (0.7), c/a %.4f (0.5)\n", p.size(), s[0], s[1],
              s[2], s[1] / s[0], s[2] / s[0]);
  EXPECT_NEAR(s[1] / s[0], 0.7, 0.02 * 0.7);
  EXPECT_NEAR(s[2] / s[0], 0.5, 0.02 * 0.5);
}

// Two piles 5 radii apart (beyond the 0.1-radius gap): two aggregates, the heavier first, each with the
// mass built into it.
TEST(Aggregates, TwoPilesApartAreTwoAggregates) {
  particles::ParticleSet p = hcp_ellipsoid(1.0, 2e4, 8.0, 8.0, 8.0);
  const std::size_t first = p.size();
  const particles::ParticleSet other =
      hcp_ellipsoid(1.0, 1e4, 6.0, 6.0, 6.0, Vec3(8.0 + 5.0 + 6.0 + 2.0, 0, 0));
  append(p, other);
  const auto aggregates = analysis::find_aggregates(p, 0.1);
  ASSERT_EQ(aggregates.size(), 2u);
  EXPECT_EQ(aggregates[0].members.size(), first);
  EXPECT_DOUBLE_EQ(aggregates[0].mass, 2e4 * static_cast<double>(first));
  EXPECT_DOUBLE_EQ(aggregates[1].mass, 1e4 * static_cast<double>(other.size()));
}

// Singles of radii 0.5-3 m scattered apart, and a large sphere among them (a merged body): every one its
// own aggregate, with the diameter it has, and the cumulative distribution that of the radii sorted.
TEST(Aggregates, CloudOfSinglesGivesTheirSizes) {
  particles::ParticleSet p;
  p.require(particles::Field::spin);
  Rng rng(11);
  const std::size_t n = 400;
  p.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    p.id[i] = i;
    p.position[i] = Vec3(20.0 * static_cast<double>(i % 20), 20.0 * static_cast<double>(i / 20), 0.0);
    p.radius[i] = i == 7 ? 9.0 : rng.uniform(0.5, 3.0);
    p.mass[i] = 2000.0 * p.radius[i] * p.radius[i] * p.radius[i];
  }
  const auto aggregates = analysis::find_aggregates(p, 0.1);
  ASSERT_EQ(aggregates.size(), n);
  std::vector<double> diameters;
  for (const double r : p.radius) diameters.push_back(2.0 * r);
  std::sort(diameters.begin(), diameters.end(), std::greater<>());
  const std::vector<double> sizes = analysis::cumulative_sizes(aggregates);
  ASSERT_EQ(sizes.size(), n);
  for (std::size_t k = 0; k < n; ++k) EXPECT_NEAR(sizes[k], diameters[k], 1e-12 * diameters[k]) << k;
  EXPECT_EQ(aggregates[0].members.size(), 1u);
  EXPECT_EQ(aggregates[0].members[0], 7u);
  EXPECT_NEAR(aggregates[0].semi_axes[0], 9.0, 1e-9);
}

#include "gravel/ic/sphere_cloud.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "gravel/config/load.hpp"
#include "gravel/core/error.hpp"
#include "gravel/ic/generate.hpp"
#include "ic_test_support.hpp"

namespace gravel::ic {
namespace {

config::SphereCloud cloud(std::int64_t n, double packing_fraction) {
  config::SphereCloud p;
  p.n = n;
  p.radius = 2.0;      // m
  p.density = 3000.0;  // kg/m^3
  p.packing_fraction = packing_fraction;
  return p;
}

TEST(SphereCloud, ExactlyNEqualSpheresThatDoNotOverlap) {
  for (const double phi : {0.1, 0.3}) {
    const config::SphereCloud p = cloud(2000, phi);
    const particles::ParticleSet s = sphere_cloud(p, 5, whole(2000));
    ASSERT_EQ(s.size(), 2000u);
    const double mass = p.density * 4.0 / 3.0 * std::numbers::pi * std::pow(p.radius, 3);
    double closest = INFINITY;
    for (std::size_t i = 0; i < s.size(); ++i) {
      EXPECT_EQ(s.id[i], i);
      EXPECT_EQ(s.radius[i], p.radius);
      EXPECT_NEAR(s.mass[i], mass, 1e-12 * mass);
      EXPECT_EQ(s.velocity[i], Vec3::Zero());
      for (std::size_t j = 0; j < i; ++j) closest = std::min(closest, (s.position[i] - s.position[j]).norm());
    }
    std::printf("packing fraction %.2f: closest centres %.6f radii apart\n", phi, closest / p.radius);
    EXPECT_GE(closest, 2.0 * p.radius);  // no two spheres overlap
  }
}

TEST(SphereCloud, FillsABallAtThePackingFraction) {
  for (const double phi : {0.1, 0.2, 0.3}) {
    const config::SphereCloud p = cloud(4000, phi);
    const particles::ParticleSet s = sphere_cloud(p, 9, whole(4000));
    // Ids go outwards: the distances never fall.
    double outer = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const double d = s.position[i].norm();
      EXPECT_GE(d, outer - 1e-12 * d);
      outer = std::max(outer, d);
    }
    // Inside 0.8 of the cloud's radius (away from the ragged edge): the packing fraction asked for.
    const double inner = 0.8 * outer;
    std::size_t count = 0;
    for (const Vec3& x : s.position) count += x.norm() < inner;
    const double measured = static_cast<double>(count) * std::pow(p.radius / inner, 3);
    const double expected_outer = p.radius * std::cbrt(static_cast<double>(p.n) / phi);
    std::printf(
        "packing fraction %.2f: inside 0.8 R %.4f (%+.2f %%); cloud radius %.4f x r (n / phi)^(1/3)\n", phi,
        measured, 100 * (measured / phi - 1), outer / expected_outer);
    EXPECT_NEAR(measured, phi, 0.04 * phi);
    EXPECT_NEAR(outer, expected_outer, 0.05 * expected_outer);
  }
}

TEST(SphereCloud, VelocitiesHaveTheDispersionAndTheRotation) {
  config::SphereCloud p = cloud(3000, 0.2);
  p.velocity_dispersion = 1.5;
  p.spin_period = 3600.0;
  const particles::ParticleSet s = sphere_cloud(p, 3, whole(3000));
  const double omega = 2.0 * std::numbers::pi / *p.spin_period;
  double sum2 = 0.0;
  Vec3 mean = Vec3::Zero();
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vec3& x = s.position[i];
    const Vec3 random = s.velocity[i] - Vec3(-omega * x.y(), omega * x.x(), 0.0);
    sum2 += random.squaredNorm();
    mean += random;
  }
  const double sigma = std::sqrt(sum2 / (3.0 * s.size()));
  mean /= static_cast<double>(s.size());
  std::printf("velocity dispersion %.4f m/s (asked %.4f), mean %.2e m/s\n", sigma, p.velocity_dispersion,
              mean.norm());
  EXPECT_NEAR(sigma, p.velocity_dispersion,
              0.03 * p.velocity_dispersion);  // 9000 draws: 0.75 % standard error
  EXPECT_LT(mean.norm(), 0.1 * p.velocity_dispersion);
}

TEST(SphereCloud, DoesNotDependOnHowTheRangeIsSplit) {
  config::SphereCloud p = cloud(999, 0.25);
  p.velocity_dispersion = 0.3;
  p.spin_period = 100.0;
  testing::expect_split_independent(999, [&](Range r) { return sphere_cloud(p, 42, r); });
}

TEST(SphereCloud, RefusesBadParameters) {
  config::SphereCloud p = cloud(100, 0.7);
  EXPECT_THROW((void)sphere_cloud(p, 1, whole(100)), ConfigError);
  p = cloud(100, 0.2);
  p.density = 0.0;
  EXPECT_THROW((void)sphere_cloud(p, 1, whole(100)), ConfigError);
  p = cloud(100, 0.2);
  EXPECT_THROW((void)sphere_cloud(p, 1, Range{50, 60}), std::out_of_range);
}

TEST(SphereCloud, ReadFromTheConfigAndGenerated) {
  const std::string text =
      "[run]\nn_steps = 1\ndt = \"1 s\"\n"
      "[initial]\nkind = \"sphere_cloud\"\nn = 500\nradius = \"10 m\"\ndensity = \"2 g/cm^3\"\n"
      "packing_fraction = 0.15\nvelocity_dispersion = \"2 cm/s\"\n";
  const config::Config c = config::parse(text, "test.toml");
  const auto* p = std::get_if<config::SphereCloud>(&c.initial);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->n, 500);
  EXPECT_DOUBLE_EQ(p->radius, 10.0);
  EXPECT_DOUBLE_EQ(p->density, 2000.0);
  EXPECT_DOUBLE_EQ(p->packing_fraction, 0.15);
  EXPECT_DOUBLE_EQ(p->velocity_dispersion, 0.02);
  EXPECT_FALSE(p->spin_period);
  EXPECT_EQ(particle_count(c.initial), 500u);
  EXPECT_TRUE(is_generated(c.initial));
  EXPECT_EQ(generate(c.initial, 6.674e-11, 1, whole(500)).size(), 500u);
  // Keys of other kinds are refused by name.
  EXPECT_THROW((void)config::parse(text + "total_mass = \"1 kg\"\n", "test.toml"), ConfigError);
  std::string dense = text;
  dense.replace(dense.find("0.15"), 4, "0.9");
  try {
    (void)config::parse(dense, "test.toml");
    ADD_FAILURE() << "packing_fraction = 0.9 accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("initial.packing_fraction"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gravel::ic

#include <gtest/gtest.h>

#include <cmath>

#include "gravel/gravity/direct_sum.hpp"
#include "gravel/gravity/softening.hpp"
#include "test_scenes.hpp"

using namespace gravel;

namespace {

config::GravityDirect params(config::Softening::Kernel kernel, double eps = 0.0, double G = 1.0) {
  config::GravityDirect p;
  p.G = G;
  p.softening.kernel = kernel;
  p.softening.plummer_length = eps;
  return p;
}

void compute(particles::ParticleSet& p, const config::GravityDirect& prm) {
  parallel::Communicator self(MPI_COMM_SELF);
  p.require(particles::Field::potential);
  for (auto& a : p.acceleration) a.setZero();
  gravity::DirectSum(prm).add_accelerations(p, self, true);
}

/// Textbook double loop in long double: the independent reference for the vectorised kernel.
struct Reference {
  std::vector<Vec3> acceleration;
  std::vector<double> potential;
};
Reference naive(const particles::ParticleSet& p, const config::GravityDirect& prm) {
  Reference ref{std::vector<Vec3>(p.size()), std::vector<double>(p.size())};
  for (std::size_t i = 0; i < p.size(); ++i) {
    long double a[3] = {0, 0, 0}, phi = 0;
    for (std::size_t j = 0; j < p.size(); ++j) {
      if (i == j) continue;
      const Vec3 d = p.position[j] - p.position[i];
      const double r = d.norm();
      const auto f = prm.softening.kernel == config::Softening::Kernel::spline
                         ? gravity::spline_factors(r, p.radius[i] + p.radius[j])
                         : gravity::plummer_factors(r, prm.softening.plummer_length);
      for (int k = 0; k < 3; ++k) a[k] += static_cast<long double>(p.mass[j]) * f.b * d[k];
      phi += static_cast<long double>(p.mass[j]) * f.g;
    }
    ref.acceleration[i] = prm.G * Vec3(double(a[0]), double(a[1]), double(a[2]));
    ref.potential[i] = prm.G * double(phi);
  }
  return ref;
}

}  // namespace

TEST(DirectSum, TwoBodiesFeelNewtonsLaw) {
  particles::ParticleSet p;
  p.resize(2);
  p.id = {0, 1};
  p.mass = {3.0e10, 5.0e10};
  p.radius = {1.0, 2.0};
  p.position = {Vec3(0, 0, 0), Vec3(0, 40.0, 0)};
  const double G = 6.674e-11;
  compute(p, params(config::Softening::Kernel::spline, 0.0, G));
  EXPECT_DOUBLE_EQ(p.acceleration[0].y(), G * 5.0e10 / 1600.0);
  EXPECT_DOUBLE_EQ(p.acceleration[1].y(), -G * 3.0e10 / 1600.0);
  EXPECT_EQ(p.acceleration[0].x(), 0.0);
  EXPECT_DOUBLE_EQ(p.potential[0], -G * 5.0e10 / 40.0);
}

// Many overlapping spheres (radius comparable to the spacing) exercise the softened branch.
TEST(DirectSum, MatchesTextbookLoopWithSplineSoftening) {
  auto p = testing_support::random_ball(700, 1.0, 1.0 / 700, 0.08);
  const auto prm = params(config::Softening::Kernel::spline);
  compute(p, prm);
  const Reference ref = naive(p, prm);
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_LE((p.acceleration[i] - ref.acceleration[i]).norm(), 1e-14 * ref.acceleration[i].norm()) << i;
    EXPECT_NEAR(p.potential[i], ref.potential[i], 1e-14 * std::abs(ref.potential[i])) << i;
  }
}

TEST(DirectSum, MatchesTextbookLoopWithPlummerSoftening) {
  auto p = testing_support::random_ball(500, 1.0, 1.0 / 500, 0.0);
  const auto prm = params(config::Softening::Kernel::plummer, 0.05);
  compute(p, prm);
  const Reference ref = naive(p, prm);
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_LE((p.acceleration[i] - ref.acceleration[i]).norm(), 1e-14 * ref.acceleration[i].norm()) << i;
    EXPECT_NEAR(p.potential[i], ref.potential[i], 1e-14 * std::abs(ref.potential[i])) << i;
  }
}

// Newton's third law: the total force vanishes (to round-off relative to the individual forces).
TEST(DirectSum, TotalForceVanishes) {
  auto p = testing_support::random_ball(1000, 1.0, 1.0, 0.05);
  for (std::size_t i = 0; i < p.size(); ++i) p.mass[i] = 1.0 + (i % 7);  // unequal masses
  compute(p, params(config::Softening::Kernel::spline));
  Vec3 total = Vec3::Zero();
  double scale = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    total += p.mass[i] * p.acceleration[i];
    scale += p.mass[i] * p.acceleration[i].norm();
  }
  EXPECT_LT(total.norm(), 1e-13 * scale);
}

// Coincident particles: finite (zero) force for spheres, no NaN for point masses.
TEST(DirectSum, CoincidentParticlesStayFinite) {
  particles::ParticleSet p;
  p.resize(3);
  p.id = {0, 1, 2};
  p.mass = {1, 1, 1};
  p.radius = {0.0, 0.0, 0.5};
  p.position = {Vec3(1, 1, 1), Vec3(1, 1, 1), Vec3(1, 1, 1)};
  compute(p, params(config::Softening::Kernel::spline));
  for (const auto& a : p.acceleration) EXPECT_TRUE(a.allFinite());
  for (double phi : p.potential) EXPECT_TRUE(std::isfinite(phi));
}

// The sampled reference: at every third particle, the same accelerations and potentials (self excluded)
// as the textbook loop, with either kernel; overlapping spheres exercise the softened self term.
TEST(DirectSum, DirectFieldAtASampleMatchesTextbookLoop) {
  for (const auto kernel : {config::Softening::Kernel::spline, config::Softening::Kernel::plummer}) {
    auto p = testing_support::random_ball(600, 1.0, 1.0 / 600, 0.08);
    const auto prm = params(kernel, 0.05, 2.0);
    std::vector<std::size_t> sample;
    for (std::size_t i = 1; i < p.size(); i += 3) sample.push_back(i);
    const auto field = gravity::direct_field(p, sample, prm, true);
    const Reference ref = naive(p, prm);
    ASSERT_EQ(field.acceleration.size(), sample.size());
    ASSERT_EQ(field.potential.size(), sample.size());
    for (std::size_t k = 0; k < sample.size(); ++k) {
      const std::size_t i = sample[k];
      EXPECT_LE((field.acceleration[k] - ref.acceleration[i]).norm(), 1e-14 * ref.acceleration[i].norm())
          << i;
      EXPECT_NEAR(field.potential[k], ref.potential[i], 1e-13 * std::abs(ref.potential[i])) << i;
    }
    EXPECT_TRUE(gravity::direct_field(p, sample, prm, false).potential.empty());
  }
}

// handoff: the SSDEM-settled aggregate of a ball, against answers known without the code: the kinetic
// energy fell below 1e-6 of its peak, no overlaps by an independent x-sorted sweep, the exact core mass,
// the requested count, a packing fraction in the band of random packings of equal spheres (PHYSICS.md
// §7.1: random loose 0.55 .. random close 0.636-0.649 by protocol), the same packing fraction for a ball
// of a quarter the size, the same bits for the same seed, and a clear error for a ball too large to
// settle. n_core = 5,000 settles 8,698 spheres. The removal of the overlaps at rest once missed pairs and
// scaled the whole ball for them, by an amount that grew with the ball and varied with n and seed (here
// 1.0005; 1.017 for a ball of 9,000, 1.067 of 18,000): hence "expansion is 1" rather than a phi band alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <vector>

#include "aggregate_checks.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/handoff/aggregate.hpp"
#include "gravel/handoff/shape.hpp"
#include "gravel/ic/exact_sum.hpp"

namespace gravel::handoff {
namespace {

using test::ball_volume;
using test::sphere_in_ball;
using test::sweep_min_gap;

constexpr double d = 1000.0;            // m: SPH spacing of the point cloud
constexpr double ball_radius = 12 * d;  // the shape: a ball of ~7200 SPH points
constexpr std::int64_t n_core = 5000;
constexpr double core_mass = 1e16;  // kg

Shape ball_shape() {
  Rng rng(21);
  std::vector<Vec3> points;
  const int n = static_cast<int>(std::ceil(2 * ball_radius / d));
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        Vec3 x = Vec3::Constant(-ball_radius) + d * Vec3(i + 0.5, j + 0.5, k + 0.5);
        for (int a = 0; a < 3; ++a) x[a] += d * rng.uniform(-0.15, 0.15);
        if (x.norm() < ball_radius) points.push_back(x);
      }
  ShapeParams params;
  params.spacing = d;
  params.volume = static_cast<double>(points.size()) * d * d * d;
  return Shape::build(points, params);
}

AggregateParams settled_params() {
  AggregateParams p;
  p.kind = AggregateKind::settled;
  p.n_core = n_core;
  p.core_mass = core_mass;
  return p;
}

class SettledAggregate : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    shape_ = new Shape(ball_shape());
    Stopwatch clock;
    first_ = new Aggregate(build_aggregate(*shape_, settled_params(), 7));
    const AggregateReport& r = first_->report;
    std::printf(
        "settled aggregate: %lld settled spheres, %lld steps (%.2f s; contacts %.2f s, gravity %.2f s), "
        "kinetic/peak %.2e, largest overlap %.3f, at rest %.4f, push sweeps %d, expansion %.6f; "
        "interior phi %.4f (at rest %.4f); "
        "carved %lld (first %lld, %d corrections) of %lld, phi_eff %.4f; total %.2f s\n",
        static_cast<long long>(r.n_settled), static_cast<long long>(r.settle.steps), r.settle.seconds,
        r.settle.contact_seconds, r.settle.gravity_seconds, r.settle.final_kinetic / r.settle.peak_kinetic,
        r.settle.largest_overlap, r.settle.rest_overlap, r.settle.push_sweeps, r.settle.expansion,
        r.bulk_packing_fraction, r.settle.rest_packing_fraction, static_cast<long long>(r.n_carved),
        static_cast<long long>(r.n_first_carve), r.n_corrections, static_cast<long long>(r.n_requested),
        r.effective_packing_fraction, clock.seconds());
  }
  static void TearDownTestSuite() {
    delete first_;
    delete shape_;
  }
  static Shape* shape_;
  static Aggregate* first_;
};
Shape* SettledAggregate::shape_ = nullptr;
Aggregate* SettledAggregate::first_ = nullptr;

TEST_F(SettledAggregate, CameToRestWithoutOverlaps) {
  const AggregateReport& r = first_->report;
  EXPECT_TRUE(r.settle.settled);
  EXPECT_TRUE(r.reached_target);
  EXPECT_LT(r.settle.final_kinetic, 1e-6 * r.settle.peak_kinetic);
  EXPECT_GT(r.settle.peak_kinetic, 0.0);  // the cloud really fell
  EXPECT_GE(r.settle.push_sweeps, 0);
  // The overlaps were pushed apart pair by pair, not removed by scaling the whole ball.
  EXPECT_EQ(r.settle.expansion, 1.0);
  EXPECT_GE(sweep_min_gap(first_->particles), 0.0);
  EXPECT_GE(r.min_gap, 0.0);
}

TEST_F(SettledAggregate, MassCountAndPackingFraction) {
  const particles::ParticleSet& s = first_->particles;
  const AggregateReport& r = first_->report;
  ic::ExactSum mass;
  for (double m : s.mass) mass.add(m);
  EXPECT_LE(std::fabs(mass.value() - core_mass) / core_mass, 1e-12);
  EXPECT_NEAR(static_cast<double>(s.size()), static_cast<double>(n_core), 0.01 * n_core);
  for (std::size_t k = 0; k < s.size(); ++k) ASSERT_EQ(s.id[k], k);
  // Equal spheres, all of one density.
  for (std::size_t k = 0; k < s.size(); ++k) ASSERT_EQ(s.radius[k], s.radius[0]);
  // phi_eff from the spheres and the exact ball (the alpha wrap is within ~1 % of it).
  const double spheres = static_cast<double>(s.size()) * ball_volume(s.radius[0]);
  EXPECT_NEAR(r.effective_packing_fraction, spheres / shape_->volume(), 1e-12);
  EXPECT_GT(r.effective_packing_fraction, 0.55);
  EXPECT_LT(r.effective_packing_fraction, 0.65);
  // Unloading the contacts (overlaps ~2 % at the centre) dilates the ball by about 1.5 x the mean overlap,
  // ~0.01 in phi; the interior must not have lost more than that against the ball at rest.
  EXPECT_GT(r.bulk_packing_fraction, r.settle.rest_packing_fraction - 0.02);
  // The interior (no carved skin): the exact sphere volume inside a ball of 0.75 R about the centre.
  const double R = 0.75 * ball_radius;
  double inside = 0.0;
  for (std::size_t k = 0; k < s.size(); ++k) inside += sphere_in_ball(s.radius[k], R, s.position[k].norm());
  const double interior = inside / ball_volume(R);
  std::printf("interior phi of the carved aggregate (r < 0.75 R): %.4f\n", interior);
  EXPECT_GT(interior, 0.55);
  EXPECT_LT(interior, 0.65);
}

// A self-gravitating pile of frictional spheres does not settle looser as it grows (its pressure rises;
// k_n rises with it, so the overlaps stay the same): a ball of 2,000 spheres has the interior phi of the
// ~8,700 settled for the aggregate, to 0.01.
TEST_F(SettledAggregate, PackingFractionDoesNotFallWithSize) {
  SettleParams small;
  small.n = 2000;
  const SettledBall ball = settle_ball(small, 7);
  ASSERT_TRUE(ball.report.settled);
  std::printf("interior phi: %lld spheres %.4f, %lld spheres %.4f\n", static_cast<long long>(small.n),
              ball.report.interior_packing_fraction, static_cast<long long>(first_->report.n_settled),
              first_->report.bulk_packing_fraction);
  EXPECT_NEAR(first_->report.bulk_packing_fraction, ball.report.interior_packing_fraction, 0.01);
}

TEST_F(SettledAggregate, SameSeedSameBits) {
  const Aggregate again = build_aggregate(*shape_, settled_params(), 7);
  const particles::ParticleSet &a = first_->particles, &b = again.particles;
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.position.data(), b.position.data(), a.size() * sizeof(Vec3)));
  EXPECT_EQ(0, std::memcmp(a.mass.data(), b.mass.data(), a.size() * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(a.radius.data(), b.radius.data(), a.size() * sizeof(double)));
}

TEST_F(SettledAggregate, TooManySpheresToSettleIsAClearError) {
  AggregateParams p = settled_params();
  p.settle_max_n = 1000;  // the ball needs about nine times that
  try {
    (void)build_aggregate(*shape_, p, 7);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("handoff.aggregate.settle_max_n"), std::string::npos) << e.what();
  }
}

// A ball stopped before it came to rest is not a settled pile: refused, not carved.
TEST_F(SettledAggregate, ABallThatDidNotComeToRestIsRefused) {
  AggregateParams p = settled_params();
  p.settle.max_steps = 20;
  try {
    (void)build_aggregate(*shape_, p, 7);
    FAIL() << "expected a PhysicsError";
  } catch (const PhysicsError& e) {
    EXPECT_NE(std::string(e.what()).find("did not come to rest after 20 steps"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace gravel::handoff

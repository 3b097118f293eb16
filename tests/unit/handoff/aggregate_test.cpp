// handoff: the carved aggregate against answers known without the code: the HCP and the requested random
// packing fractions, the exact volume of a ball, the core mass, the grain density, and overlap checks by
// an independent sweep over x-sorted spheres (not the module's cell grid).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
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

constexpr double hcp_fraction = 0.74048048969306104;  // pi / (3 sqrt 2)
constexpr double d = 1000.0;                          // m: SPH spacing of the point clouds

/// Cell centres of the cubic lattice of spacing d over [lo, hi], each jittered by up to 0.15 d per axis,
/// kept where `inside` holds: an SPH body with particle volume d^3.
template <class Inside>
std::vector<Vec3> jittered_points(const Vec3& lo, const Vec3& hi, Inside inside, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Vec3> points;
  const Vec3 n = ((hi - lo) / d).array().ceil().matrix();
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i) {
        Vec3 x = lo + d * Vec3(i + 0.5, j + 0.5, k + 0.5);
        for (int a = 0; a < 3; ++a) x[a] += d * rng.uniform(-0.15, 0.15);
        if (inside(x)) points.push_back(x);
      }
  return points;
}

/// Packing fraction inside the ball of radius R about c: the exact volume of every sphere's part inside it.
double interior_fraction(const particles::ParticleSet& s, const Vec3& c, double R) {
  double v = 0.0;
  for (std::size_t k = 0; k < s.size(); ++k) v += sphere_in_ball(s.radius[k], R, (s.position[k] - c).norm());
  return v / ball_volume(R);
}

double sphere_volumes(const particles::ParticleSet& s) {
  double v = 0.0;
  for (double r : s.radius) v += ball_volume(r);
  return v;
}

double exact_mass(const particles::ParticleSet& s) {
  ic::ExactSum m;
  for (double x : s.mass) m.add(x);
  return m.value();
}

void expect_ids_in_order(const particles::ParticleSet& s) {
  for (std::size_t k = 0; k < s.size(); ++k) ASSERT_EQ(s.id[k], k);
}

/// Two shapes shared by the tests: a ball of radius 20 d (~3.4e4 points) and a cube of edge 25 d (~1.6e4).
class Aggregates : public testing::Test {
 protected:
  static constexpr double ball_radius = 20 * d;
  static constexpr double cube_edge = 25 * d;

  static void SetUpTestSuite() {
    ShapeParams params;
    params.spacing = d;
    const auto ball_points = jittered_points(
        Vec3::Constant(-ball_radius), Vec3::Constant(ball_radius),
        [](const Vec3& x) { return x.norm() < ball_radius; }, 11);
    params.volume = static_cast<double>(ball_points.size()) * d * d * d;  // SPH volume, sum of m / rho
    ball_ = new Shape(Shape::build(ball_points, params));
    const auto cube_points = jittered_points(
        Vec3::Zero(), Vec3::Constant(cube_edge), [](const Vec3&) { return true; }, 12);
    params.volume = static_cast<double>(cube_points.size()) * d * d * d;
    cube_ = new Shape(Shape::build(cube_points, params));
    std::printf("shapes: ball %zu points, volume %+.2f %% of the exact ball; cube %zu points, %+.2f %%\n",
                ball_points.size(), 100 * (ball_->volume() / ball_volume(ball_radius) - 1),
                cube_points.size(), 100 * (cube_->volume() / std::pow(cube_edge, 3) - 1));
  }
  static void TearDownTestSuite() {
    delete ball_;
    delete cube_;
  }
  static Shape* ball_;
  static Shape* cube_;
};
Shape* Aggregates::ball_ = nullptr;
Shape* Aggregates::cube_ = nullptr;

TEST(MinGap, AgreesWithAllPairsAndKnownGaps) {
  // Two spheres of radius 1 whose centres are 2.5 apart: gap 0.5; touching: 0.
  const std::vector<Vec3> two{Vec3(0, 0, 0), Vec3(2.5, 0, 0)};
  const std::vector<double> unit{1.0, 1.0};
  EXPECT_DOUBLE_EQ(min_gap(two, unit), 0.5);
  const std::vector<Vec3> touching{Vec3(0, 0, 0), Vec3(0, 2, 0)};
  EXPECT_EQ(min_gap(touching, unit), 0.0);
  // Centres 3 r_max apart or more: no pair counted.
  const std::vector<Vec3> far{Vec3(0, 0, 0), Vec3(0, 0, 4.5)};
  EXPECT_TRUE(std::isinf(min_gap(far, unit)));
  // A random cloud (overlaps certain) against every pair.
  Rng rng(5);
  std::vector<Vec3> x(3000);
  std::vector<double> r(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = Vec3(rng.uniform(0, 40), rng.uniform(0, 30), rng.uniform(-10, 10));
    r[i] = rng.uniform(0.3, 1.0);
  }
  double all_pairs = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j)
      all_pairs = std::min(all_pairs, (x[i] - x[j]).norm() - (r[i] + r[j]));
  ASSERT_LT(all_pairs, 0.0);
  EXPECT_EQ(min_gap(x, r), all_pairs);
}

TEST(SizingRadius, GivesThePackingFractionForNEqualSpheres) {
  const double r = sizing_radius(0.6, 1000.0, 250);
  EXPECT_NEAR(250 * ball_volume(r) / 1000.0, 0.6, 1e-15);
}

TEST_F(Aggregates, HcpCarveHasTheHcpPackingFractionAndTheCount) {
  AggregateParams p;
  p.kind = AggregateKind::hcp;
  p.n_core = 20000;
  p.core_mass = 1e17;
  const Aggregate a = build_aggregate(*ball_, p, 3);
  const auto& s = a.particles;
  const auto& rep = a.report;
  const double r = s.radius[0];
  // The interior: a ball 4 d inside the solid's surface (5 sphere radii), where the lattice is uncut.
  const double interior = interior_fraction(s, Vec3::Zero(), ball_radius - 4 * d);
  const double whole = sphere_volumes(s) / ball_->volume();
  std::printf(
      "HCP: %lld carved of %lld requested (first carve %lld, %d correction), r = %.4f d; phi interior %.5f, "
      "phi_eff over the shape %.5f (HCP %.5f); min gap %.3g r; packing %.3f s, carve %.3f s, check %.3f s\n",
      static_cast<long long>(rep.n_carved), static_cast<long long>(rep.n_requested),
      static_cast<long long>(rep.n_first_carve), rep.n_corrections, r / d, interior, whole, hcp_fraction,
      rep.min_gap / r, rep.packing_seconds, rep.carve_seconds, rep.check_seconds);
  // Interior phi is the lattice's own (the 1e-6 stretch costs 3e-6). Whole-shape phi_eff = N_carved V_sphere
  // / V_shape, and r was sized so that N_core V_sphere = phi_HCP V_shape (then rescaled once by the count):
  // it differs from the lattice value only by how many sites the surface happens to cut off.
  EXPECT_NEAR(interior / hcp_fraction, 1.0, 0.005);
  EXPECT_NEAR(whole / hcp_fraction, 1.0, 0.02);
  EXPECT_NEAR(rep.effective_packing_fraction, whole, 1e-12);
  EXPECT_NEAR(static_cast<double>(s.size()) / p.n_core, 1.0, 0.03);
  EXPECT_EQ(rep.n_carved, static_cast<std::int64_t>(s.size()));
  // Equal spheres; the closest pairs are lattice neighbours, 2 r (1 + 1e-6) apart.
  EXPECT_TRUE(std::all_of(s.radius.begin(), s.radius.end(), [&](double x) { return x == r; }));
  const double gap = sweep_min_gap(s);
  EXPECT_GT(gap, 0.0);
  EXPECT_NEAR(gap / (2 * r * 1e-6), 1.0, 1e-4);
  EXPECT_EQ(rep.min_gap, gap);
  // Every centre inside the shape; mass exact.
  std::vector<std::uint8_t> inside(s.size());
  ball_->contains(s.position, inside);
  EXPECT_EQ(std::count(inside.begin(), inside.end(), 0), 0);
  EXPECT_NEAR(exact_mass(s) / p.core_mass, 1.0, 1e-12);
  expect_ids_in_order(s);
}

TEST_F(Aggregates, RandomPackingAtSixTenthsHasThatFractionNoOverlapsAndTheCount) {
  AggregateParams p;
  p.kind = AggregateKind::random;
  p.packing_fraction = 0.6;
  p.n_core = 20000;
  p.core_mass = 1e17;
  const Aggregate a = build_aggregate(*ball_, p, 4);
  const auto& s = a.particles;
  const auto& rep = a.report;
  const double interior = interior_fraction(s, Vec3::Zero(), ball_radius - 4 * d);
  const double whole = sphere_volumes(s) / ball_->volume();
  std::printf(
      "random 0.6: %lld carved of %lld (first %lld), bulk phi %.5f (reached %d), interior %.5f, phi_eff "
      "%.5f; min gap %.3g r; packing %.3f s, carve %.3f s, check %.3f s\n",
      static_cast<long long>(rep.n_carved), static_cast<long long>(rep.n_requested),
      static_cast<long long>(rep.n_first_carve), rep.bulk_packing_fraction, rep.reached_target, interior,
      whole, rep.min_gap / s.radius[0], rep.packing_seconds, rep.carve_seconds, rep.check_seconds);
  EXPECT_TRUE(rep.reached_target);
  EXPECT_NEAR(rep.bulk_packing_fraction, 0.6, 1e-9);  // the generator meets a reachable target exactly
  EXPECT_NEAR(interior / 0.6, 1.0, 0.03);
  EXPECT_NEAR(whole / 0.6, 1.0, 0.03);
  EXPECT_NEAR(static_cast<double>(s.size()) / p.n_core, 1.0, 0.03);
  const double gap = sweep_min_gap(s);
  EXPECT_GE(gap, 0.0);
  EXPECT_EQ(rep.min_gap, gap);
  EXPECT_NEAR(exact_mass(s) / p.core_mass, 1.0, 1e-12);
  expect_ids_in_order(s);
}

TEST_F(Aggregates, BulkDensityRulesGiveTheCoreMassAndTheRescaledVolume) {
  for (const AggregateKind kind : {AggregateKind::hcp, AggregateKind::random}) {
    AggregateParams p;
    p.kind = kind;
    p.n_core = 8000;
    p.packing_fraction = 0.6;
    p.core_mass = 3.0e16;  // kg: bulk 1920 kg/m^3 in the 25-km cube
    const Aggregate a = build_aggregate(*cube_, p, 7);
    p.density_rule = BulkDensityRule::grain_density;
    p.grain_density = 2600.0;
    const Aggregate b = build_aggregate(*cube_, p, 7);
    const auto& sa = a.particles;
    const auto& sb = b.particles;
    ASSERT_EQ(sa.size(), sb.size());  // the same carve, scaled

    // (a) every sphere of density (M / V_shape) / phi_eff, phi_eff measured here; mass exact.
    const double phi = sphere_volumes(sa) / cube_->volume();
    const double rho_a = p.core_mass / cube_->volume() / phi;
    double worst_a = 0.0;
    for (std::size_t k = 0; k < sa.size(); ++k)
      worst_a = std::max(worst_a, std::fabs(sa.mass[k] / (ball_volume(sa.radius[k]) * rho_a) - 1.0));
    EXPECT_LT(worst_a, 1e-12);
    EXPECT_NEAR(exact_mass(sa) / p.core_mass, 1.0, 1e-12);
    EXPECT_LT(a.report.mass_relative_error, 1e-12);
    EXPECT_EQ(a.report.scale, 1.0);

    // (b) spheres of the grain density, the same mass, and the solid scaled to M / (phi_eff rho_g): the
    // ratio of the radii of (b) to those of (a) is the length scale of the volume change.
    double worst_b = 0.0;
    for (std::size_t k = 0; k < sb.size(); ++k)
      worst_b =
          std::max(worst_b, std::fabs(sb.mass[k] / (ball_volume(sb.radius[k]) * p.grain_density) - 1.0));
    EXPECT_LT(worst_b, 1e-12);
    EXPECT_NEAR(exact_mass(sb) / p.core_mass, 1.0, 1e-12);
    const double length = sb.radius[0] / sa.radius[0];
    const double expected_volume = p.core_mass / (phi * p.grain_density);
    EXPECT_NEAR(std::pow(length, 3) * cube_->volume() / expected_volume, 1.0, 1e-12);
    EXPECT_NEAR(b.report.volume / expected_volume, 1.0, 1e-12);
    EXPECT_NEAR(b.report.bulk_density / (phi * p.grain_density), 1.0, 1e-12);
    // Scaled about the carve's centre of mass: the centre of mass is where (a)'s is, and every sphere of (b)
    // is (a)'s moved away from it by the same factor.
    Vec3 ca = Vec3::Zero(), cb = Vec3::Zero();
    for (std::size_t k = 0; k < sa.size(); ++k)
      ca += sa.mass[k] * sa.position[k], cb += sb.mass[k] * sb.position[k];
    ca /= p.core_mass, cb /= p.core_mass;
    EXPECT_LT((ca - cb).norm(), 1e-9 * cube_edge);
    double worst_position = 0.0;
    for (std::size_t k = 0; k < sa.size(); ++k)
      worst_position =
          std::max(worst_position, (sb.position[k] - (ca + length * (sa.position[k] - ca))).norm());
    EXPECT_LT(worst_position, 1e-9 * cube_edge);
    EXPECT_GE(sweep_min_gap(sb), 0.0);
    std::printf(
        "%s, cube: phi_eff %.4f; (a) rho_particle %.1f kg/m^3; (b) rho_g %.0f, volume x %.4f (%.4f "
        "expected)\n",
        kind == AggregateKind::hcp ? "hcp" : "random", phi, rho_a, p.grain_density, std::pow(length, 3),
        expected_volume / cube_->volume());
  }
}

TEST_F(Aggregates, PowerLawRadiiCarveWithoutOverlaps) {
  AggregateParams p;
  p.kind = AggregateKind::random;
  p.packing_fraction = 0.6;
  p.radii = ic::RadiiPowerLaw{0.5, 1.0, 3.0};  // relative sizes: a factor 2 spread
  p.n_core = 20000;
  p.core_mass = 1e17;
  const Aggregate a = build_aggregate(*ball_, p, 8);
  const auto& s = a.particles;
  const auto [lo, hi] = std::minmax_element(s.radius.begin(), s.radius.end());
  const double whole = sphere_volumes(s) / ball_->volume();
  std::printf("power law: %zu carved of %lld, r_max / r_min = %.3f, phi_eff %.4f, min gap %.3g r_min\n",
              s.size(), static_cast<long long>(p.n_core), *hi / *lo, whole, sweep_min_gap(s) / *lo);
  EXPECT_GE(sweep_min_gap(s), 0.0);
  EXPECT_LE(*hi / *lo, 2.0 * (1 + 1e-12));
  EXPECT_GT(*hi / *lo, 1.9);  // 2e4 draws reach both ends of the distribution
  EXPECT_NEAR(static_cast<double>(s.size()) / p.n_core, 1.0, 0.03);
  EXPECT_NEAR(whole / 0.6, 1.0, 0.03);
  // Mass per sphere proportional to r^3 (one particle density).
  for (std::size_t k = 1; k < s.size(); ++k)
    ASSERT_NEAR(s.mass[k] / s.mass[0], std::pow(s.radius[k] / s.radius[0], 3), 1e-12 * s.mass[k] / s.mass[0]);
  EXPECT_NEAR(exact_mass(s) / p.core_mass, 1.0, 1e-12);
}

TEST_F(Aggregates, FiftyThousandSpheresInSeconds) {
  for (const AggregateKind kind : {AggregateKind::hcp, AggregateKind::random}) {
    AggregateParams p;
    p.kind = kind;
    p.n_core = 50000;
    p.core_mass = 1e17;
    Stopwatch clock;
    const Aggregate a = build_aggregate(*ball_, p, 9);
    const double seconds = clock.seconds();
    std::printf(
        "%s, N_core = 5e4: %lld carved, phi_eff %.4f, %.2f s (packing %.2f, carve %.2f, check %.3f)\n",
        kind == AggregateKind::hcp ? "hcp" : "random 0.6", static_cast<long long>(a.report.n_carved),
        a.report.effective_packing_fraction, seconds, a.report.packing_seconds, a.report.carve_seconds,
        a.report.check_seconds);
    EXPECT_NEAR(static_cast<double>(a.report.n_carved) / p.n_core, 1.0, 0.03);
    EXPECT_GE(a.report.min_gap, 0.0);
    EXPECT_LT(seconds, 30.0);  // a guard only (a few seconds expected; the machine is shared)
  }
}

TEST_F(Aggregates, CountCorrectionRescalesOnce) {
  AggregateParams p;
  p.kind = AggregateKind::hcp;
  p.n_core = 5000;
  p.core_mass = 1e16;
  p.count_tolerance = 0.0;  // always correct
  const Aggregate a = build_aggregate(*cube_, p, 5);
  std::printf("correction: first carve %lld, after one rescale %lld (of %lld)\n",
              static_cast<long long>(a.report.n_first_carve), static_cast<long long>(a.report.n_carved),
              static_cast<long long>(p.n_core));
  EXPECT_EQ(a.report.n_corrections, a.report.n_first_carve == p.n_core ? 0 : 1);
  EXPECT_NEAR(static_cast<double>(a.report.n_carved) / p.n_core, 1.0, 0.03);
  // The radius is the analytic one times (n_first / n_core)^(1/3).
  const double r0 = sizing_radius(a.report.bulk_packing_fraction, cube_->volume(), p.n_core);
  EXPECT_NEAR(
      a.particles.radius[0] / (r0 * std::cbrt(static_cast<double>(a.report.n_first_carve) / p.n_core)), 1.0,
      1e-14);
  p.correct_count = false;
  const Aggregate b = build_aggregate(*cube_, p, 5);
  EXPECT_EQ(b.report.n_corrections, 0);
  EXPECT_EQ(b.report.n_carved, a.report.n_first_carve);
  EXPECT_NEAR(b.particles.radius[0] / r0, 1.0, 1e-15);
}

TEST_F(Aggregates, SameSeedSameBitsOtherSeedOtherCarve) {
  AggregateParams p;
  p.kind = AggregateKind::random;
  p.n_core = 3000;
  p.core_mass = 1e16;
  p.packing_cell = 3000;
  const Aggregate a = build_aggregate(*cube_, p, 21), b = build_aggregate(*cube_, p, 21);
  ASSERT_EQ(a.particles.size(), b.particles.size());
  EXPECT_EQ(a.particles.position, b.particles.position);
  EXPECT_EQ(a.particles.radius, b.particles.radius);
  EXPECT_EQ(a.particles.mass, b.particles.mass);
  const Aggregate c = build_aggregate(*cube_, p, 22);
  EXPECT_FALSE(c.particles.size() == a.particles.size() && c.particles.position == a.particles.position);
  p.kind = AggregateKind::hcp;
  const Aggregate h1 = build_aggregate(*cube_, p, 21), h2 = build_aggregate(*cube_, p, 21);
  EXPECT_EQ(h1.particles.position, h2.particles.position);
}

TEST_F(Aggregates, RejectsBadParams) {
  AggregateParams p;
  p.n_core = 100;
  p.core_mass = 1e15;
  auto message = [&](const AggregateParams& q) -> std::string {
    try {
      (void)build_aggregate(*cube_, q, 1);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  AggregateParams q = p;
  q.kind = AggregateKind::settled;
  q.settle_max_n = 50;
  EXPECT_NE(message(q).find("handoff.aggregate.settle_max_n"), std::string::npos);
  q = p;
  q.n_core = 0;
  EXPECT_NE(message(q).find("handoff.aggregate.n_core"), std::string::npos);
  q = p;
  q.core_mass = -1;
  EXPECT_NE(message(q).find("handoff.aggregate.core_mass"), std::string::npos);
  q = p;
  q.density_rule = BulkDensityRule::grain_density;
  EXPECT_NE(message(q).find("handoff.aggregate.grain_density"), std::string::npos);
  q = p;
  q.kind = AggregateKind::random;
  q.packing_fraction = 0.74;
  EXPECT_NE(message(q).find("handoff.aggregate.packing_fraction"), std::string::npos);
}

}  // namespace
}  // namespace gravel::handoff

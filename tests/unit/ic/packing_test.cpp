#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "gravel/core/error.hpp"
#include "gravel/ic/hcp.hpp"
#include "gravel/ic/random_packing.hpp"
#include "ic_test_support.hpp"

namespace gravel::ic {
namespace {

constexpr double pi = std::numbers::pi;

// ---- checks written for these tests, independent of ic/packing_grid ------------------------------------

struct GapReport {
  double min_gap = std::numeric_limits<double>::infinity();  // over pairs closer than reach
  std::size_t overlaps = 0;                                  // pairs with gap < 0
};

/// Every pair within `reach` (centre distance) of the points, with the minimum image in the periodic cube
/// [0, box)^3 when box > 0, or in open space when box == 0: a plain bucket grid, all 27 neighbour buckets,
/// each pair seen from both sides.
template <class PairFn>
void for_each_close_pair(const std::vector<Vec3>& x, double box, double reach, PairFn&& fn) {
  Vec3 lo = Vec3::Zero(), extent = Vec3::Constant(box);
  if (box == 0.0) {
    lo = x.front();
    Vec3 hi = x.front();
    for (const Vec3& p : x) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    extent = hi - lo + Vec3::Constant(1e-9 * reach);
  }
  std::array<int, 3> side{};
  for (int a = 0; a < 3; ++a) side[a] = std::max(1, static_cast<int>(extent[a] / reach));
  const bool periodic = box > 0.0;
  const bool brute = periodic && std::min({side[0], side[1], side[2]}) < 3;
  if (brute) side = {1, 1, 1};
  auto bucket_of = [&](const Vec3& p, int a) {
    return std::clamp(static_cast<int>((p[a] - lo[a]) / extent[a] * side[a]), 0, side[a] - 1);
  };
  std::vector<std::vector<std::size_t>> bucket(static_cast<std::size_t>(side[0]) * side[1] * side[2]);
  auto flat = [&](int bx, int by, int bz) {
    return (static_cast<std::size_t>(bz) * side[1] + by) * side[0] + bx;
  };
  for (std::size_t i = 0; i < x.size(); ++i)
    bucket[flat(bucket_of(x[i], 0), bucket_of(x[i], 1), bucket_of(x[i], 2))].push_back(i);
  auto separation = [&](const Vec3& a, const Vec3& b) {
    Vec3 d = b - a;
    if (periodic)
      for (int k = 0; k < 3; ++k) d[k] -= box * std::round(d[k] / box);
    return d;
  };
  for (std::size_t i = 0; i < x.size(); ++i) {
    const int b[3] = {bucket_of(x[i], 0), bucket_of(x[i], 1), bucket_of(x[i], 2)};
    const int r = brute ? 0 : 1;
    std::vector<std::size_t> seen;  // neighbour buckets, each once (periodic wrap can repeat them)
    for (int dz = -r; dz <= r; ++dz)
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          int c[3] = {b[0] + dx, b[1] + dy, b[2] + dz};
          bool outside = false;
          for (int a = 0; a < 3; ++a) {
            if (periodic)
              c[a] = (c[a] % side[a] + side[a]) % side[a];
            else if (c[a] < 0 || c[a] >= side[a])
              outside = true;
          }
          if (outside) continue;
          const std::size_t f = flat(c[0], c[1], c[2]);
          if (std::find(seen.begin(), seen.end(), f) != seen.end()) continue;
          seen.push_back(f);
          for (std::size_t j : bucket[f]) {
            if (j == i) continue;
            const Vec3 d = separation(x[i], x[j]);
            if (d.norm() < reach) fn(i, j, d);
          }
        }
  }
}

GapReport gaps(const particles::ParticleSet& p, double box) {
  const double r_max = *std::max_element(p.radius.begin(), p.radius.end());
  GapReport report;
  for_each_close_pair(p.position, box, 2.5 * r_max, [&](std::size_t i, std::size_t j, const Vec3& d) {
    const double gap = d.norm() - (p.radius[i] + p.radius[j]);
    report.min_gap = std::min(report.min_gap, gap);
    if (gap < 0.0) ++report.overlaps;
  });
  report.overlaps /= 2;  // each pair was seen from both sides
  return report;
}

double sphere_volume(const particles::ParticleSet& p) {
  double v = 0.0;
  for (double r : p.radius) v += 4.0 / 3.0 * pi * r * r * r;
  return v;
}

/// Steinhardt bond order with the 12 nearest neighbours (Steinhardt, Nelson & Ronchetti 1983; solid-like
/// bonds after ten Wolde, Ruiz-Montero & Frenkel 1996). Reference values for perfect lattices:
/// q6 = 0.575 (FCC), 0.485 (HCP); dense random packings ~0.35-0.4 locally, ~0 globally.
struct BondOrder {
  double mean_q6 = 0.0;               // of the particles considered
  double global_q6 = 0.0;             // of the average q6m over all their bonds
  double crystalline_fraction = 0.0;  // >= 7 of 12 bonds with normalised q6(i).q6(j) > 0.7
};

BondOrder bond_order(const particles::ParticleSet& p, double box, const std::vector<bool>& consider) {
  const std::size_t n = p.size();
  const double diameter = 2.0 * p.radius[0];
  std::vector<std::vector<std::pair<double, Vec3>>> near(n);
  for_each_close_pair(p.position, box, 1.6 * diameter,
                      [&](std::size_t i, std::size_t, const Vec3& d) { near[i].emplace_back(d.norm(), d); });
  // Y_6^m for m = 0..6 (m < 0 follow by symmetry); the normalisation cancels in q6 only up to a constant,
  // so it is written out.
  std::array<double, 7> norm{};
  for (int m = 0; m <= 6; ++m) {
    double ratio = 1.0;  // (6 - m)! / (6 + m)!
    for (int k = 6 - m + 1; k <= 6 + m; ++k) ratio /= k;
    norm[m] = std::sqrt(13.0 / (4.0 * pi) * ratio);
  }
  using Q = std::array<std::complex<double>, 7>;
  std::vector<Q> q(n);
  std::vector<std::vector<std::size_t>> neighbours(n);
  Q global{};
  std::size_t bonds = 0;
  for_each_close_pair(p.position, box, 1.6 * diameter, [](std::size_t, std::size_t, const Vec3&) {});
  // Map each neighbour vector back to its index with a second pass that keeps indices.
  std::vector<std::vector<std::pair<double, std::size_t>>> near_index(n);
  for_each_close_pair(p.position, box, 1.6 * diameter, [&](std::size_t i, std::size_t j, const Vec3& d) {
    near_index[i].emplace_back(d.norm(), j);
  });
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<std::pair<double, std::size_t>> order;
    order.reserve(near[i].size());
    for (std::size_t a = 0; a < near[i].size(); ++a) order.emplace_back(near[i][a].first, a);
    std::sort(order.begin(), order.end());
    std::sort(near_index[i].begin(), near_index[i].end());
    const std::size_t k = std::min<std::size_t>(12, order.size());
    for (std::size_t b = 0; b < k; ++b) {
      const Vec3 u = near[i][order[b].second].second / order[b].first;
      const double theta = std::acos(std::clamp(u.z(), -1.0, 1.0));
      const double phi = std::atan2(u.y(), u.x());
      for (int m = 0; m <= 6; ++m)
        q[i][m] += norm[m] * std::assoc_legendre(6, m, std::cos(theta)) * std::polar(1.0, m * phi) /
                   static_cast<double>(k);
      neighbours[i].push_back(near_index[i][b].second);
    }
  }
  auto dot = [&](const Q& a, const Q& b) {  // sum over m = -6..6 of a_m conj(b_m)
    double s = (a[0] * std::conj(b[0])).real();
    for (int m = 1; m <= 6; ++m) s += 2.0 * (a[m] * std::conj(b[m])).real();
    return s;
  };
  BondOrder result;
  std::size_t count = 0, crystalline = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!consider[i] || neighbours[i].size() < 12) continue;
    ++count;
    result.mean_q6 += std::sqrt(4.0 * pi / 13.0 * dot(q[i], q[i]));
    for (int m = 0; m <= 6; ++m) global[m] += q[i][m] * 12.0;
    bonds += 12;
    int solid = 0;
    for (std::size_t j : neighbours[i])
      if (dot(q[i], q[j]) / std::sqrt(dot(q[i], q[i]) * dot(q[j], q[j])) > 0.7) ++solid;
    if (solid >= 7) ++crystalline;
  }
  result.mean_q6 /= static_cast<double>(count);
  for (auto& g : global) g /= static_cast<double>(bonds);
  result.global_q6 = std::sqrt(4.0 * pi / 13.0 * dot(global, global));
  result.crystalline_fraction = static_cast<double>(crystalline) / static_cast<double>(count);
  return result;
}

void expect_a_valid_packing(const PeriodicPacking& r, const std::vector<double>& radii, double density) {
  const particles::ParticleSet& p = r.particles;
  ASSERT_EQ(p.size(), radii.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(p.id[i], i);
    EXPECT_EQ(p.radius[i], radii[i]) << i;
    EXPECT_DOUBLE_EQ(p.mass[i], density * 4.0 / 3.0 * pi * std::pow(radii[i], 3)) << i;
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(p.position[i][a], 0.0) << i;
      EXPECT_LT(p.position[i][a], r.box) << i;
    }
    EXPECT_EQ(p.velocity[i], Vec3::Zero());
  }
  EXPECT_NEAR(r.packing_fraction, sphere_volume(p) / std::pow(r.box, 3), 1e-12);
  const GapReport g = gaps(p, r.box);
  EXPECT_EQ(g.overlaps, 0u);
  EXPECT_GE(g.min_gap, 0.0);
  // A jammed packing has (nearly) touching spheres; one that reached its target was dilated onto it.
  if (!r.reached_target) {
    EXPECT_LT(g.min_gap, 1e-6 * radii[0]) << "a jammed packing has touching spheres";
  }
  EXPECT_GE(r.min_gap, 0.0);
}

// ---- equal spheres ---------------------------------------------------------------------------------------

class EqualSpheres : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    RandomPacking p;
    p.n = 10000;
    p.radii = RadiiEqual{0.25};  // m
    p.density = 2500.0;
    const auto start = std::chrono::steady_clock::now();
    packing_ = new PeriodicPacking(random_close_packing(p, 7));
    std::printf("[ packing  ] 10^4 equal spheres: phi %.4f after %ld iterations in %.2f s\n",
                packing_->packing_fraction, static_cast<long>(packing_->iterations),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  static void TearDownTestSuite() {
    delete packing_;
    packing_ = nullptr;
  }
  static PeriodicPacking* packing_;
};
PeriodicPacking* EqualSpheres::packing_ = nullptr;

TEST_F(EqualSpheres, ReachTheTargetWithoutOverlaps) {
  const PeriodicPacking& r = *packing_;
  EXPECT_TRUE(r.reached_target);
  EXPECT_NEAR(r.packing_fraction, 0.63, 1e-9);  // met exactly, not overshot
  expect_a_valid_packing(r, std::vector<double>(10000, 0.25), 2500.0);
}

TEST_F(EqualSpheres, AreNotCrystallised) {
  const std::vector<bool> all(packing_->particles.size(), true);
  const BondOrder order = bond_order(packing_->particles, packing_->box, all);
  std::printf("[ packing  ] q6 %.3f, global Q6 %.4f, crystalline %.4f\n", order.mean_q6, order.global_q6,
              order.crystalline_fraction);
  EXPECT_LT(order.mean_q6, 0.45);    // FCC 0.575, HCP 0.485
  EXPECT_LT(order.global_q6, 0.05);  // no preferred orientation of the bonds
  EXPECT_LT(order.crystalline_fraction, 0.05);
}

TEST(BondOrder, RecognisesTheHcpLattice) {
  // The crystallinity measure of the test above, on a crystal: it must say so.
  HcpLattice lattice;
  lattice.radius = 0.25;
  const particles::ParticleSet p = hcp_box(lattice, Vec3::Zero(), Vec3::Constant(6.0));
  std::vector<bool> interior(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    interior[i] = (p.position[i].array() > 1.0).all() && (p.position[i].array() < 5.0).all();
  const BondOrder order = bond_order(p, 0.0, interior);
  EXPECT_NEAR(order.mean_q6, 0.485, 0.002);
  EXPECT_GT(order.global_q6, 0.48);
  EXPECT_GT(order.crystalline_fraction, 0.99);
}

TEST(RandomPacking, JamsNearRandomCloseWhenTheTargetIsOutOfReach) {
  // Jodrey & Tory (1985) 0.642-0.649, the maximally random jammed state ~0.637 (PHYSICS.md 7.1): a
  // random packing of equal spheres jams near there, well below the crystal's 0.7405.
  RandomPacking p;
  p.n = 3000;
  p.packing_fraction = 0.70;
  const PeriodicPacking r = random_close_packing(p, 3);
  EXPECT_FALSE(r.reached_target);
  EXPECT_GT(r.packing_fraction, 0.63);
  EXPECT_LT(r.packing_fraction, 0.65);
  EXPECT_LT(r.iterations, p.max_iterations);
  expect_a_valid_packing(r, std::vector<double>(3000, 1.0), 0.0);
  const BondOrder order = bond_order(r.particles, r.box, std::vector<bool>(r.particles.size(), true));
  EXPECT_LT(order.crystalline_fraction, 0.05);
}

TEST(RandomPacking, MaxIterationsStopsWithAnOverlapFreePacking) {
  RandomPacking p;
  p.n = 2000;
  p.max_iterations = 50;
  const PeriodicPacking r = random_close_packing(p, 3);
  EXPECT_FALSE(r.reached_target);
  EXPECT_EQ(r.iterations, 50);
  EXPECT_LT(r.packing_fraction, 0.6);
  EXPECT_EQ(gaps(r.particles, r.box).overlaps, 0u);
}

TEST(RandomPacking, SameSeedSameBitsOtherSeedOtherPacking) {
  RandomPacking p;
  p.n = 2000;
  p.radii = RadiiUniform{0.8, 1.2};
  const PeriodicPacking a = random_close_packing(p, 11);
  const PeriodicPacking b = random_close_packing(p, 11);
  testing::expect_bitwise_equal(a.particles, b.particles);
  EXPECT_EQ(a.box, b.box);
  EXPECT_EQ(a.iterations, b.iterations);
  const PeriodicPacking c = random_close_packing(p, 12);
  EXPECT_NE(a.particles.position[0], c.particles.position[0]);
  EXPECT_NE(a.particles.radius[0], c.particles.radius[0]);
}

TEST(RandomPacking, SmallSetsUseTheWholeBoxAsOneCell) {
  RandomPacking p;
  p.n = 60;  // a box ~6.5 radii wide: fewer than 3 cells a side
  p.packing_fraction = 0.6;
  const PeriodicPacking r = random_close_packing(p, 5);
  EXPECT_TRUE(r.reached_target);
  expect_a_valid_packing(r, std::vector<double>(60, 1.0), 0.0);
}

// ---- polydisperse ------------------------------------------------------------------------------------

TEST(RandomPacking, UniformRadiiPackWithoutOverlaps) {
  RandomPacking p;
  p.n = 10000;
  p.radii = RadiiUniform{0.6, 1.4};
  p.packing_fraction = 0.64;
  const auto start = std::chrono::steady_clock::now();
  const PeriodicPacking r = random_close_packing(p, 21);
  std::printf("[ packing  ] 10^4 radii uniform in [0.6, 1.4]: phi %.4f after %ld iterations in %.2f s\n",
              r.packing_fraction, static_cast<long>(r.iterations),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  EXPECT_TRUE(r.reached_target);
  EXPECT_GE(r.packing_fraction, 0.62);
  expect_a_valid_packing(r, sample_radii(p.radii, p.n, 21), 0.0);
}

TEST(RandomPacking, PowerLawRadiiPackDenserThanEqualOnes) {
  RandomPacking p;
  p.n = 10000;
  p.radii = RadiiPowerLaw{0.5, 2.0, 3.0};
  p.packing_fraction = 0.70;  // out of reach: run to jamming
  const auto start = std::chrono::steady_clock::now();
  const PeriodicPacking r = random_close_packing(p, 22);
  std::printf(
      "[ packing  ] 10^4 radii dN/dr ~ r^-3 in [0.5, 2]: jammed at phi %.4f after %ld iterations "
      "in %.2f s\n",
      r.packing_fraction, static_cast<long>(r.iterations),
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  EXPECT_GT(r.packing_fraction, 0.645);  // polydispersity raises random close packing (PHYSICS.md 7.1)
  expect_a_valid_packing(r, sample_radii(p.radii, p.n, 22), 0.0);
}

TEST(RandomPacking, RadiiFromAListKeepTheirOrder) {
  RadiiList list;
  for (int i = 0; i < 3000; ++i) list.radii.push_back(i % 3 == 0 ? 1.4 : 1.0);  // bidisperse 1 : 1.4
  RandomPacking p;
  p.radii = list;  // n = 0: the list's length
  const PeriodicPacking r = random_close_packing(p, 4);
  EXPECT_TRUE(r.reached_target);
  expect_a_valid_packing(r, list.radii, 0.0);
}

TEST(SampleRadii, FollowTheirDistributions) {
  const std::int64_t n = 20000;
  const auto uniform = sample_radii(RadiiUniform{0.5, 1.5}, n, 9);
  EXPECT_LT(testing::ks_distance(uniform, [](double r) { return std::clamp(r - 0.5, 0.0, 1.0); }),
            1.63 / std::sqrt(static_cast<double>(n)));  // 1 % level
  const auto power = sample_radii(RadiiPowerLaw{0.5, 2.0, 3.0}, n, 9);
  // dN/dr ~ r^-3 on [0.5, 2]: CDF (0.5^-2 - r^-2) / (0.5^-2 - 2^-2).
  EXPECT_LT(testing::ks_distance(power, [](double r) { return (4.0 - 1.0 / (r * r)) / 3.75; }),
            1.63 / std::sqrt(static_cast<double>(n)));
  const auto flat = sample_radii(RadiiPowerLaw{1.0, 3.0, 0.0}, n, 9);  // exponent 0: uniform
  EXPECT_LT(testing::ks_distance(flat, [](double r) { return (r - 1.0) / 2.0; }),
            1.63 / std::sqrt(static_cast<double>(n)));
  const auto log_uniform = sample_radii(RadiiPowerLaw{1.0, 4.0, 1.0}, n, 9);
  EXPECT_LT(testing::ks_distance(log_uniform, [](double r) { return std::log(r) / std::log(4.0); }),
            1.63 / std::sqrt(static_cast<double>(n)));
  // Sphere i draws from its own stream: a shorter list is a prefix of a longer one.
  const auto prefix = sample_radii(RadiiUniform{0.5, 1.5}, 100, 9);
  EXPECT_TRUE(std::equal(prefix.begin(), prefix.end(), uniform.begin()));
}

TEST(RandomPacking, RejectsInvalidParameters) {
  auto with = [](auto change) {
    RandomPacking p;
    p.n = 1000;
    change(p);
    return p;
  };
  EXPECT_THROW((void)random_close_packing(with([](RandomPacking& p) { p.n = -1; }), 1), ConfigError);
  EXPECT_THROW((void)random_close_packing(with([](RandomPacking& p) { p.n = 20; }), 1), ConfigError);
  EXPECT_THROW((void)random_close_packing(with([](RandomPacking& p) { p.packing_fraction = 0.75; }), 1),
               ConfigError);
  EXPECT_THROW((void)random_close_packing(with([](RandomPacking& p) { p.relaxation = 2.0; }), 1),
               ConfigError);
  EXPECT_THROW((void)random_close_packing(with([](RandomPacking& p) { p.contraction = 0.5; }), 1),
               ConfigError);
  EXPECT_THROW((void)random_close_packing(with([](RandomPacking& p) { p.density = -1.0; }), 1), ConfigError);
  EXPECT_THROW((void)random_close_packing(with([](RandomPacking& p) { p.radii = RadiiEqual{0.0}; }), 1),
               ConfigError);
  EXPECT_THROW((void)random_close_packing(with([](RandomPacking& p) {
                                            p.radii = RadiiUniform{2.0, 1.0};
                                          }),
                                          1),
               ConfigError);
  EXPECT_THROW((void)random_close_packing(with([](RandomPacking& p) {
                                            p.radii = RadiiList{{1.0, 2.0}};
                                          }),
                                          1),
               ConfigError);  // n = 1000 but two radii
}

// ---- carving -----------------------------------------------------------------------------------------

class Carving : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    RandomPacking p;
    p.n = 4000;
    p.density = 3000.0;
    packing_ = new PeriodicPacking(random_close_packing(p, 17));
  }
  static void TearDownTestSuite() {
    delete packing_;
    packing_ = nullptr;
  }
  static PeriodicPacking* packing_;
};
PeriodicPacking* Carving::packing_ = nullptr;

TEST_F(Carving, BallLargerThanTheBoxHasTheBulkDensityAndNoOverlaps) {
  const PeriodicPacking& r = *packing_;
  const double radius = 1.3 * r.box;  // 2.6 boxes across: spheres from 4^3 tiles
  const Vec3 centre(0.3 * r.box, 0.1 * r.box, 0.7 * r.box);
  const particles::ParticleSet ball = carve_ball(r, radius, Containment::centre, centre);
  for (std::size_t i = 0; i < ball.size(); ++i) {
    EXPECT_EQ(ball.id[i], i);
    EXPECT_LE(ball.position[i].norm(), radius) << i;
    EXPECT_EQ(ball.radius[i], 1.0);
    EXPECT_DOUBLE_EQ(ball.mass[i], 3000.0 * 4.0 / 3.0 * pi);
  }
  // Centres inside: the packing's number density, N = phi V_ball / v_sphere (a dense packing's count in
  // a large region fluctuates far less than Poisson's sqrt(N) ~ 0.5 % here).
  const double expected = r.packing_fraction * std::pow(radius, 3);
  EXPECT_NEAR(static_cast<double>(ball.size()) / expected, 1.0, 0.01) << ball.size() << " vs " << expected;
  // Copies across tile faces are the periodic images the packing was built against: still no overlaps.
  EXPECT_EQ(gaps(ball, 0.0).overlaps, 0u);

  // Entirely inside = centre within R - r: the same number density over the smaller ball, N = phi (R - r)^3 /
  // r^3.
  const particles::ParticleSet whole_ball = carve_ball(r, radius, Containment::whole, centre);
  for (std::size_t i = 0; i < whole_ball.size(); ++i)
    EXPECT_LE(whole_ball.position[i].norm() + whole_ball.radius[i], radius) << i;
  EXPECT_LT(whole_ball.size(), ball.size());
  const double expected_whole = r.packing_fraction * std::pow(radius - 1.0, 3);
  EXPECT_NEAR(static_cast<double>(whole_ball.size()) / expected_whole, 1.0, 0.01) << whole_ball.size();
}

TEST_F(Carving, AnyRegionByPredicate) {
  const PeriodicPacking& r = *packing_;
  // An ellipsoid with semi-axes (a, b, c) about the origin of the tiling, spheres entirely inside.
  const Vec3 axes(1.6 * r.box, 1.0 * r.box, 0.6 * r.box);
  auto inside = [&](const Vec3& c, double radius) {
    const Vec3 shrunk = axes - Vec3::Constant(radius);  // a sufficient test for a sphere of that radius
    return (c.array() / shrunk.array()).matrix().squaredNorm() <= 1.0;
  };
  const particles::ParticleSet body = carve(r, -axes, axes, inside);
  ASSERT_GT(body.size(), 1000u);
  for (std::size_t i = 0; i < body.size(); ++i) EXPECT_TRUE(inside(body.position[i], body.radius[i])) << i;
  const double expected = r.packing_fraction * (axes - Vec3::Constant(1.0)).prod();  // phi V / v, v = 4/3 pi
  EXPECT_NEAR(static_cast<double>(body.size()) / expected, 1.0, 0.02);
  EXPECT_EQ(gaps(body, 0.0).overlaps, 0u);
}

TEST_F(Carving, RejectsBadRegions) {
  EXPECT_THROW(
      (void)carve(*packing_, Vec3::Constant(1.0), Vec3::Zero(), [](const Vec3&, double) { return true; }),
      std::invalid_argument);
  EXPECT_THROW((void)carve_ball(*packing_, 0.0), std::invalid_argument);
  EXPECT_THROW((void)carve(*packing_, Vec3::Zero(), Vec3::Constant(1e4 * packing_->box),
                           [](const Vec3&, double) { return true; }),
               std::invalid_argument);  // 10^12 tiles
}

// ---- 10^5 spheres, timed ------------------------------------------------------------------------------

TEST(RandomPackingLarge, HundredThousandEqualSpheres) {
  RandomPacking p;
  p.n = 100000;
  const auto start = std::chrono::steady_clock::now();
  const PeriodicPacking r = random_close_packing(p, 1);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("[ packing  ] 10^5 equal spheres: phi %.4f after %ld iterations in %.2f s\n",
              r.packing_fraction, static_cast<long>(r.iterations), seconds);
  EXPECT_TRUE(r.reached_target);
  EXPECT_GE(r.packing_fraction, 0.62);
  EXPECT_EQ(gaps(r.particles, r.box).overlaps, 0u);
  EXPECT_LT(seconds, 60.0);
}

// Not in the default run (~10-15 s): --gtest_also_run_disabled_tests --gtest_filter='*Large*'
TEST(RandomPackingLarge, DISABLED_HundredThousandPowerLawSpheres) {
  RandomPacking p;
  p.n = 100000;
  p.radii = RadiiPowerLaw{0.5, 2.0, 3.0};
  p.packing_fraction = 0.65;
  const auto start = std::chrono::steady_clock::now();
  const PeriodicPacking r = random_close_packing(p, 1);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("[ packing  ] 10^5 power-law spheres: phi %.4f after %ld iterations in %.2f s\n",
              r.packing_fraction, static_cast<long>(r.iterations), seconds);
  EXPECT_TRUE(r.reached_target);
  EXPECT_EQ(gaps(r.particles, r.box).overlaps, 0u);
}

}  // namespace
}  // namespace gravel::ic

// merge: pairwise merging against hand-derived values; overlap removal against brute-force overlap checks
// and conservation laws computed here in long double.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <numeric>
#include <vector>

#include "gravel/core/rng.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/merge/merge.hpp"

namespace gravel::merge {
namespace {

using particles::Field;
using particles::ParticleSet;

constexpr double pi = 3.14159265358979323846;

struct Totals {
  long double mass = 0;
  long double momentum[3] = {0, 0, 0};
  long double angular[3] = {0, 0, 0};  // about the origin: orbit + spin
  long double momentum_scale = 0;      // sum of |m v|: what round-off is relative to
  long double angular_scale = 0;       // sum of |m r x v| + |I w|
  long double volume = 0;
};

Totals totals(const ParticleSet& p) {
  Totals t;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const long double m = p.mass[i];
    const long double r[3] = {p.position[i].x(), p.position[i].y(), p.position[i].z()};
    const long double v[3] = {p.velocity[i].x(), p.velocity[i].y(), p.velocity[i].z()};
    const long double inertia = 0.4L * m * p.radius[i] * p.radius[i];
    long double w[3] = {0, 0, 0};
    if (p.has(Field::spin)) w[0] = p.spin[i].x(), w[1] = p.spin[i].y(), w[2] = p.spin[i].z();
    const long double l[3] = {m * (r[1] * v[2] - r[2] * v[1]), m * (r[2] * v[0] - r[0] * v[2]),
                              m * (r[0] * v[1] - r[1] * v[0])};
    t.mass += m;
    long double mv2 = 0, l2 = 0, s2 = 0;
    for (int a = 0; a < 3; ++a) {
      t.momentum[a] += m * v[a];
      t.angular[a] += l[a] + inertia * w[a];
      mv2 += m * v[a] * m * v[a];
      l2 += l[a] * l[a];
      s2 += inertia * w[a] * inertia * w[a];
    }
    t.momentum_scale += std::sqrt(mv2);
    t.angular_scale += std::sqrt(l2) + std::sqrt(s2);
    t.volume += 4.0L / 3.0L * pi * p.radius[i] * p.radius[i] * p.radius[i];
  }
  return t;
}

/// Relative changes of M, P and L between two states (P and L relative to the input's sums of magnitudes).
struct Drift {
  double mass, momentum, angular;
};
Drift drift(const Totals& a, const Totals& b) {
  long double dp = 0, dl = 0;
  for (int k = 0; k < 3; ++k) {
    dp = std::max(dp, std::fabs(a.momentum[k] - b.momentum[k]));
    dl = std::max(dl, std::fabs(a.angular[k] - b.angular[k]));
  }
  return {static_cast<double>(std::fabs(a.mass - b.mass) / a.mass),
          static_cast<double>(dp / a.momentum_scale), static_cast<double>(dl / a.angular_scale)};
}

/// Overlapping pairs by brute force (no grid).
std::size_t brute_force_overlaps(const ParticleSet& p) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double reach = p.radius[i] + p.radius[j];
      if ((p.position[i] - p.position[j]).squaredNorm() < reach * reach) ++n;
    }
  return n;
}

ParticleSet make_set(std::size_t n) {
  ParticleSet p;
  p.resize(n);
  p.require(Field::spin);
  for (std::size_t i = 0; i < n; ++i) p.id[i] = i;
  return p;
}

Vec3 random_vector(Rng& rng, double scale) {
  return Vec3(rng.uniform(-scale, scale), rng.uniform(-scale, scale), rng.uniform(-scale, scale));
}

/// n spheres of radii in [0.5, 1.5] filling a cube at volume fraction `fraction`, random v and spin.
ParticleSet random_cloud(std::size_t n, double fraction, std::uint64_t seed) {
  Rng rng(seed);
  ParticleSet p = make_set(n);
  double volume = 0;
  for (std::size_t i = 0; i < n; ++i) {
    p.radius[i] = rng.uniform(0.5, 1.5);
    volume += 4.0 / 3.0 * pi * std::pow(p.radius[i], 3);
  }
  const double box = std::cbrt(volume / fraction);
  for (std::size_t i = 0; i < n; ++i) {
    p.position[i] =
        Vec3(1e3, -2e3, 5e2) + Vec3(rng.uniform(0, box), rng.uniform(0, box), rng.uniform(0, box));
    p.mass[i] = 2.5e3 * 4.0 / 3.0 * pi * std::pow(p.radius[i], 3) * rng.uniform(0.8, 1.2);
    p.velocity[i] = random_vector(rng, 1.0);
    p.spin[i] = random_vector(rng, 1e-2);
    p.id[i] = 1000 + 7 * i;
  }
  return p;
}

TEST(MergePair, HandDerivedVolumeConserving) {
  // a: m 1 at (-3, 0, 0) moving -y at 3; b: m 3 at (1, 0, 0) moving +y at 1. Centre of mass at rest at the
  // origin; L = 1 (-3 x) x (-3 y) + 3 (x) x (y) = 12 z, plus a's spin (2/5) 1 1^2 (1, 0, 0).
  Body a{1.0, 1.0, Vec3(-3, 0, 0), Vec3(0, -3, 0), Vec3(1, 0, 0), Vec3(1, 0, 0)};
  Body b{3.0, 1.0, Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3::Zero(), Vec3(0, 0, 2)};
  const Body m = merge_pair(a, b);
  EXPECT_DOUBLE_EQ(m.mass, 4.0);
  EXPECT_DOUBLE_EQ(m.radius, std::cbrt(2.0));
  EXPECT_NEAR((m.position - Vec3::Zero()).norm(), 0.0, 1e-15);
  EXPECT_NEAR((m.velocity - Vec3::Zero()).norm(), 0.0, 1e-15);
  EXPECT_NEAR((m.acceleration - Vec3(0.25, 0, 1.5)).norm(), 0.0, 1e-15);
  const double inertia = 0.4 * 4.0 * std::pow(2.0, 2.0 / 3.0);
  EXPECT_NEAR((m.spin - Vec3(0.4, 0, 12) / inertia).norm(), 0.0, 1e-14);
}

TEST(MergePair, HandDerivedFixedDensity) {
  // Same pair at density 3 / pi: R = (3 * 4 / (4 pi * 3 / pi))^(1/3) = 1, I = 1.6, w = (0.4, 0, 12) / 1.6.
  Body a{1.0, 1.0, Vec3(-3, 0, 0), Vec3(0, -3, 0), Vec3(1, 0, 0), Vec3::Zero()};
  Body b{3.0, 1.0, Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3::Zero(), Vec3::Zero()};
  const Body m = merge_pair(a, b, 3.0 / pi);
  EXPECT_NEAR(m.radius, 1.0, 1e-15);
  EXPECT_NEAR((m.spin - Vec3(0.25, 0, 7.5)).norm(), 0.0, 1e-14);
}

TEST(MergePair, OrderDoesNotMatterAndMomentaAreConserved) {
  Rng rng(5);
  for (int trial = 0; trial < 100; ++trial) {
    Body a{rng.uniform(0.1, 10),  rng.uniform(0.1, 2),   random_vector(rng, 5),
           random_vector(rng, 3), random_vector(rng, 1), Vec3::Zero()};
    Body b{rng.uniform(0.1, 10),  rng.uniform(0.1, 2),   random_vector(rng, 5),
           random_vector(rng, 3), random_vector(rng, 1), Vec3::Zero()};
    const Body ab = merge_pair(a, b), ba = merge_pair(b, a);
    EXPECT_NEAR((ab.spin - ba.spin).norm(), 0.0, 1e-13 * (1 + ab.spin.norm()));
    const Vec3 p = a.mass * a.velocity + b.mass * b.velocity;
    EXPECT_NEAR((ab.mass * ab.velocity - p).norm(), 0.0,
                1e-14 * (a.mass * a.velocity.norm() + b.mass * b.velocity.norm()));
    const auto am = [](const Body& x) {
      return Vec3(x.mass * x.position.cross(x.velocity) + 0.4 * x.mass * x.radius * x.radius * x.spin);
    };
    const Vec3 l = am(a) + am(b);
    EXPECT_NEAR((am(ab) - l).norm(), 0.0, 1e-13 * (am(a).norm() + am(b).norm()));
    EXPECT_NEAR(std::pow(ab.radius, 3), std::pow(a.radius, 3) + std::pow(b.radius, 3), 1e-13);
  }
}

TEST(ResolveOverlaps, ChainOfTenBecomesNonOverlappingWithMomentaConserved) {
  // Ten spheres of radius 1 on a line 1.5 apart: every neighbour pair overlaps. Far from the origin, with
  // random masses, velocities and spins, and ids not in spatial order.
  Rng rng(11);
  ParticleSet p = make_set(10);
  const std::uint64_t ids[10] = {17, 3, 42, 8, 5, 99, 23, 61, 2, 70};
  for (std::size_t k = 0; k < 10; ++k) {
    p.id[k] = ids[k];
    p.radius[k] = 1.0;
    p.mass[k] = rng.uniform(1.0, 3.0);
    p.position[k] = Vec3(3e4 + 1.5 * static_cast<double>(k), -1e4, 2e4);
    p.velocity[k] = random_vector(rng, 2.0);
    p.spin[k] = random_vector(rng, 0.5);
  }
  ASSERT_EQ(brute_force_overlaps(p), 9u);
  const Totals before = totals(p);
  const MergeReport report = resolve_overlaps(p);
  EXPECT_EQ(brute_force_overlaps(p), 0u);
  EXPECT_EQ(report.n_final, p.size());
  EXPECT_EQ(report.n_merges, 10 - p.size());
  EXPECT_LT(p.size(), 10u);
  EXPECT_NE(std::find(p.id.begin(), p.id.end(), 2u), p.id.end());  // the lowest id always survives
  const Drift d = drift(before, totals(p));
  std::printf("chain of 10: %zu left, relative drift M %.2e  P %.2e  L %.2e\n", p.size(), d.mass, d.momentum,
              d.angular);
  EXPECT_LT(d.mass, 1e-15);
  EXPECT_LT(d.momentum, 1e-14);
  EXPECT_LT(d.angular, 1e-14);
  EXPECT_NEAR(static_cast<double>(totals(p).volume / before.volume), 1.0, 1e-14);
}

TEST(ResolveOverlaps, ChainAtFixedDensityConservesMomenta) {
  // At a bulk density the merged spheres can come out smaller than the volumes' sum; still M, P, L kept.
  Rng rng(12);
  ParticleSet p = make_set(10);
  for (std::size_t k = 0; k < 10; ++k) {
    p.radius[k] = 1.0;
    p.mass[k] = 4.0 / 3.0 * pi * 2000.0;
    p.position[k] = Vec3(1.5 * static_cast<double>(k), 0.1 * static_cast<double>(k % 3), 0);
    p.velocity[k] = random_vector(rng, 1.0);
    p.spin[k] = random_vector(rng, 0.1);
  }
  const Totals before = totals(p);
  MergeParams params;
  params.density = 3000.0;  // denser than the spheres: products shrink
  resolve_overlaps(p, params);
  EXPECT_EQ(brute_force_overlaps(p), 0u);
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.mass[i] > 4.0 / 3.0 * pi * 2000.0 * 1.5) {  // a product: radius from the density
      EXPECT_NEAR(p.radius[i], std::cbrt(3.0 * p.mass[i] / (4.0 * pi * 3000.0)), 1e-14 * p.radius[i]);
    }
  const Drift d = drift(before, totals(p));
  EXPECT_LT(d.mass, 1e-15);
  EXPECT_LT(d.momentum, 1e-14);
  EXPECT_LT(d.angular, 1e-14);
}

TEST(ResolveOverlaps, TouchingSpheresAreLeftAlone) {
  ParticleSet p = make_set(3);
  for (std::size_t k = 0; k < 3; ++k) {
    p.radius[k] = 0.5;
    p.mass[k] = 1.0;
    p.position[k] = Vec3(static_cast<double>(k), 0, 0);  // exactly touching: distance == sum of radii
    p.velocity[k] = Vec3(0, static_cast<double>(k), 0);
  }
  const ParticleSet copy = p;
  const MergeReport report = resolve_overlaps(p);
  EXPECT_EQ(report.n_merges, 0u);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p.position, copy.position);
  EXPECT_EQ(p.velocity, copy.velocity);
}

TEST(ResolveOverlaps, RandomCloudOfTenThousand) {
  ParticleSet p = random_cloud(10000, 0.3, 21);
  const std::size_t overlaps_before = brute_force_overlaps(p);
  ASSERT_GT(overlaps_before, 1000u);
  const Totals before = totals(p);
  const MergeReport report = resolve_overlaps(p);
  EXPECT_EQ(brute_force_overlaps(p), 0u);
  EXPECT_EQ(report.n_final, p.size());
  EXPECT_EQ(report.n_merges, 10000 - p.size());
  const Drift d = drift(before, totals(p));
  std::printf(
      "random cloud 1e4 (%zu overlapping pairs): %zu left after %zu merges in %.3f s; drift M %.2e P %.2e "
      "L %.2e\n",
      overlaps_before, p.size(), report.n_merges, report.seconds, d.mass, d.momentum, d.angular);
  EXPECT_LT(d.mass, 1e-13);
  EXPECT_LT(d.momentum, 1e-13);
  EXPECT_LT(d.angular, 1e-13);
  EXPECT_NEAR(static_cast<double>(totals(p).volume / before.volume), 1.0, 1e-12);
  std::vector<std::uint64_t> ids = p.id;
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(std::adjacent_find(ids.begin(), ids.end()), ids.end());
}

TEST(ResolveOverlaps, FiftyThousandInWellUnderASecond) {
  ParticleSet p = random_cloud(50000, 0.2, 22);
  const Totals before = totals(p);
  const std::clock_t cpu = std::clock();
  const MergeReport report = resolve_overlaps(p);
  const double cpu_seconds = static_cast<double>(std::clock() - cpu) / CLOCKS_PER_SEC;
  const Drift d = drift(before, totals(p));
  std::printf(
      "random cloud 5e4: %zu left after %zu merges in %.3f s wall, %.3f s cpu; drift M %.2e P %.2e L %.2e\n",
      p.size(), report.n_merges, report.seconds, cpu_seconds, d.mass, d.momentum, d.angular);
  EXPECT_LT(cpu_seconds, 1.0);  // CPU time: the wall clock of a shared machine says little
  EXPECT_LT(d.angular, 1e-13);
}

TEST(ResolveOverlaps, ResultDependsOnIdsNotOnStorageOrder) {
  const ParticleSet p = random_cloud(3000, 0.3, 31);
  ParticleSet a = p;
  resolve_overlaps(a);
  // The same spheres stored in a shuffled order.
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  Rng rng(4);
  for (std::size_t i = order.size() - 1; i > 0; --i) std::swap(order[i], order[rng.next() % (i + 1)]);
  ParticleSet b = p;
  b.permute(std::span<const std::size_t>(order));
  resolve_overlaps(b);
  ASSERT_EQ(a.size(), b.size());
  std::vector<std::size_t> ia(a.size()), ib(b.size());
  std::iota(ia.begin(), ia.end(), std::size_t{0});
  std::iota(ib.begin(), ib.end(), std::size_t{0});
  std::sort(ia.begin(), ia.end(), [&](auto x, auto y) { return a.id[x] < a.id[y]; });
  std::sort(ib.begin(), ib.end(), [&](auto x, auto y) { return b.id[x] < b.id[y]; });
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a.id[ia[k]], b.id[ib[k]]);
    EXPECT_EQ(a.mass[ia[k]], b.mass[ib[k]]);  // bit-identical
    EXPECT_EQ(a.position[ia[k]], b.position[ib[k]]);
    EXPECT_EQ(a.spin[ia[k]], b.spin[ib[k]]);
  }
}

TEST(ResolveOverlaps, HeaviestFirstOrderAlsoRemovesEveryOverlap) {
  ParticleSet p = random_cloud(3000, 0.3, 32);
  const Totals before = totals(p);
  MergeParams params;
  params.order = InsertionOrder::mass_descending;
  resolve_overlaps(p, params);
  EXPECT_EQ(brute_force_overlaps(p), 0u);
  const Drift d = drift(before, totals(p));
  EXPECT_LT(d.mass, 1e-14);
  EXPECT_LT(d.momentum, 1e-14);
  EXPECT_LT(d.angular, 1e-14);
}

TEST(ResolveOverlaps, ProductsTakeTheHeavierColourAndItsDensity) {
  // Three spheres in a row, each overlapping the next: colour 0 (light), 1 (heavy), 0 (light). The product
  // is one body of colour 1 (the heaviest part) whose radius follows colour 1's density; the log lists
  // both merges, into the lowest id.
  ParticleSet p = make_set(3);
  p.require(Field::color);
  const double masses[3] = {1.0, 5.0, 1.0};
  for (std::size_t k = 0; k < 3; ++k) {
    p.id[k] = 10 + k;
    p.mass[k] = masses[k];
    p.radius[k] = 1.0;
    p.position[k] = Vec3(1.5 * static_cast<double>(k), 0, 0);
    p.color[k] = k == 1 ? 1 : 0;
  }
  const Totals before = totals(p);
  MergeParams params;
  const double unit = 4.0 / 3.0 * pi;  // each sphere at its colour's density: 1 / unit and 5 / unit
  params.material_density = {1.0 / unit, 5.0 / unit};
  const MergeReport report = resolve_overlaps(p, params);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p.id[0], 10u);
  EXPECT_EQ(p.color[0], 1);
  EXPECT_EQ(report.n_mixed, 2u);
  EXPECT_NEAR(p.radius[0], std::cbrt(7.0 / 5.0), 1e-15);
  EXPECT_NEAR((p.position[0] - Vec3(1.5, 0, 0)).norm(), 0.0, 1e-14);  // the centre of mass
  ASSERT_EQ(report.events.size(), 2u);
  EXPECT_EQ(report.events[0].survivor, 10u);
  EXPECT_EQ(report.events[0].absorbed, 11u);
  EXPECT_EQ(report.events[1].survivor, 10u);
  EXPECT_EQ(report.events[1].absorbed, 12u);
  const Drift d = drift(before, totals(p));
  EXPECT_LT(d.mass, 1e-15);
}

TEST(ResolveOverlaps, AlikeOnlyLeavesOverlapsBetweenColoursAndOrigins) {
  // Four spheres in a row 1.5 apart: colours 0, 0, 1, 1 and origins 7, 7, 7, 9. Only the first pair is
  // alike (colour and origin), so it alone merges; the other overlaps are left for the caller.
  ParticleSet p = make_set(4);
  p.require({Field::color, Field::origin});
  for (std::size_t k = 0; k < 4; ++k) {
    p.mass[k] = 1.0;
    p.radius[k] = 1.0;
    p.position[k] = Vec3(1.5 * static_cast<double>(k), 0, 0);
  }
  p.color = {0, 0, 1, 1};
  p.origin = {7, 7, 7, 9};
  MergeParams params;
  params.alike_only = true;
  const MergeReport report = resolve_overlaps(p, params);
  EXPECT_EQ(report.n_merges, 1u);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p.id[0], 0u);
  EXPECT_EQ(p.mass[0], 2.0);
  EXPECT_EQ(report.n_mixed, 0u);
}

TEST(ResolveOverlaps, WithoutAMaterialDensityTheVolumeIsKept) {
  ParticleSet p = make_set(2);
  p.require(Field::color);
  p.mass = {8.0, 8.0};
  p.radius = {1.0, 1.0};
  p.position[1] = Vec3(1.0, 0, 0);
  p.color = {3, 3};  // no density listed for colour 3
  MergeParams params;
  params.material_density = {1000.0};
  const MergeReport report = resolve_overlaps(p, params);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(report.n_mixed, 0u);
  EXPECT_EQ(p.color[0], 3);
  EXPECT_NEAR(p.radius[0], std::cbrt(2.0), 1e-15);
}

TEST(ResolveOverlaps, RejectsDuplicateIdsAndBadMasses) {
  ParticleSet p = make_set(2);
  p.mass = {1.0, 1.0};
  p.id = {4, 4};
  EXPECT_THROW(resolve_overlaps(p), std::invalid_argument);
  p.id = {4, 5};
  p.mass[1] = 0.0;
  EXPECT_THROW(resolve_overlaps(p), std::invalid_argument);
}

}  // namespace
}  // namespace gravel::merge

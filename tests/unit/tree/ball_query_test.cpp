// tree: the ball query (for_each_within) against brute force over every particle, on clumpy data (deep,
// unbalanced trees), for many centres and radii: zero, tiny, clump-sized, cloud-sized and huge.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "gravel/core/rng.hpp"
#include "gravel/ic/clumpy.hpp"
#include "gravel/tree/tree.hpp"
#include "test_scenes.hpp"

using namespace gravel;

namespace {

/// The indices with |x_j - centre| <= radius, by brute force.
std::vector<std::uint32_t> brute_force(const std::vector<Vec3>& x, const Vec3& centre, double radius) {
  std::vector<std::uint32_t> out;
  for (std::uint32_t j = 0; j < x.size(); ++j)
    if ((x[j] - centre).norm() <= radius) out.push_back(j);
  return out;
}

std::vector<std::uint32_t> query(const tree::Tree& t, const std::vector<Vec3>& x, const Vec3& centre,
                                 double radius) {
  std::vector<std::uint32_t> out;
  t.for_each_within(x, centre, radius, [&](std::uint32_t j) { out.push_back(j); });
  return out;
}

/// Compares as sets and also checks that nothing was visited twice.
void expect_same(std::vector<std::uint32_t> got, const std::vector<std::uint32_t>& expected,
                 const Vec3& centre, double radius, int& failures) {
  std::sort(got.begin(), got.end());
  const bool duplicates = std::adjacent_find(got.begin(), got.end()) != got.end();
  if ((got != expected || duplicates) && ++failures <= 5)
    ADD_FAILURE() << "ball (" << centre.transpose() << "), radius " << radius << ": " << got.size()
                  << " visited (duplicates: " << duplicates << "), brute force " << expected.size();
}

particles::ParticleSet clumpy(std::int64_t n, std::uint64_t seed) {
  ic::ClumpyCloud c;
  c.n = n;
  c.total_mass = 1.0e10;
  c.radius = 1.0e3;
  c.n_clumps = 30;
  c.clump_radius = 5.0;
  c.particle_radius = 0.05;
  return ic::clumpy_cloud(c, seed, ic::whole(static_cast<std::uint64_t>(n)));
}

}  // namespace

TEST(BallQuery, MatchesBruteForceOnClumpyCloud) {
  auto p = clumpy(20000, 31);
  tree::Tree t;
  t.build(p, 8);
  Rng rng(5);
  const double radii[] = {0.0, 1e-6, 0.3, 2.0, 10.0, 60.0, 400.0, 3000.0, 1e30};
  int failures = 0, queries = 0;
  std::size_t visited = 0;
  for (int k = 0; k < 60; ++k) {
    // Centres on particles (inside clumps), near particles, and anywhere in (and beyond) the cloud.
    const std::size_t j = rng.next() % p.size();
    const Vec3 centres[] = {
        p.position[j],
        p.position[j] + Vec3(rng.normal(), rng.normal(), rng.normal()),
        Vec3(rng.uniform(-1500, 1500), rng.uniform(-1500, 1500), rng.uniform(-1500, 1500)),
    };
    for (const Vec3& c : centres) {
      for (double r : radii) {
        const auto expected = brute_force(p.position, c, r);
        expect_same(query(t, p.position, c, r), expected, c, r, failures);
        visited += expected.size();
        ++queries;
      }
      // A random radius too, from the spread of scales.
      const double r = std::pow(10.0, rng.uniform(-2, 3.5));
      expect_same(query(t, p.position, c, r), brute_force(p.position, c, r), c, r, failures);
      ++queries;
    }
  }
  std::printf("%d ball queries, %zu particles found in all, %d mismatches\n", queries, visited, failures);
  EXPECT_EQ(failures, 0);
}

// Radius 0 at a particle finds it and every particle at exactly the same place, nothing else.
TEST(BallQuery, ZeroRadiusFindsCoincidentParticles) {
  auto p = testing_support::random_ball(3000, 1.0, 1.0, 0.0, 8);
  for (int k = 0; k < 25; ++k) p.position[100 + k] = Vec3(0.1, 0.2, 0.3);
  tree::Tree t;
  t.build(p, 4);
  auto found = query(t, p.position, Vec3(0.1, 0.2, 0.3), 0.0);
  EXPECT_EQ(found.size(), 25u);
  for (auto j : found) EXPECT_EQ(p.position[j], Vec3(0.1, 0.2, 0.3));
  for (std::size_t i = 0; i < p.size(); i += 97) {
    int failures = 0;
    expect_same(query(t, p.position, p.position[i], 0.0), brute_force(p.position, p.position[i], 0.0),
                p.position[i], 0.0, failures);
    EXPECT_EQ(failures, 0);
  }
}

TEST(BallQuery, HugeRadiusVisitsEveryParticleOnce) {
  auto p = clumpy(5000, 2);
  tree::Tree t;
  t.build(p, 16);
  auto found = query(t, p.position, Vec3(1e5, 0, 0), 1e10);
  std::sort(found.begin(), found.end());
  ASSERT_EQ(found.size(), p.size());
  for (std::uint32_t j = 0; j < found.size(); ++j) EXPECT_EQ(found[j], j);
}

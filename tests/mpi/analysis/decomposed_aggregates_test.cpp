// analysis: the aggregate search on the domain decomposition — two rings and a chain of touching spheres,
// which every ORB cut crosses (a ring twice), and singles, with scrambled ids dealt out to the ranks in a
// scrambled order: the same aggregates (members by count and lowest id) and the same moments (to
// rounding) as the serial search of all spheres, the same records on every rank, and each rank holding
// only its share of the spheres.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "gravel/analysis/aggregates.hpp"
#include "gravel/analysis/decomposed_aggregates.hpp"
#include "gravel/core/constants.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/parallel/communicator.hpp"

using namespace gravel;

namespace {

constexpr std::size_t kRing = 120, kChain = 90, kSingles = 60;

/// Spheres of radius 1 and mass 3: two rings of kRing (spacing 2.05, linked at gap 0.1) turning about
/// their axes, a straight chain of kChain along x, and singles 4 apart; ids a permutation of the rows.
particles::ParticleSet scene() {
  particles::ParticleSet p;
  p.require(particles::Field::spin);
  const auto add = [&](const Vec3& x, const Vec3& v) {
    const std::size_t i = p.size();
    p.resize(i + 1);
    p.position[i] = x, p.velocity[i] = v, p.radius[i] = 1.0, p.mass[i] = 3.0;
    p.spin[i] = Vec3(0.0, 0.0, 0.01);
  };
  const double ring = 2.05 * static_cast<double>(kRing) / (2.0 * constants::pi);
  for (std::size_t k = 0; k < kRing; ++k) {
    const double phi = 2.0 * constants::pi * static_cast<double>(k) / static_cast<double>(kRing);
    const Vec3 r(std::cos(phi), std::sin(phi), 0.0);
    add(ring * r, 0.02 * Vec3(-r.y(), r.x(), 0.0));                                               // in z = 0
    add(Vec3(0.0, 0.0, 10.0) + ring * r, Vec3(1.0, 0.0, 0.0) + 0.05 * Vec3(r.y(), -r.x(), 0.0));  // z = 10
  }
  for (std::size_t k = 0; k < kChain; ++k)
    add(Vec3(-90.0 + 2.05 * static_cast<double>(k), 60.0, 0.0), Vec3(0, 0, 0.3));
  Rng rng(3);
  for (std::size_t k = 0; k < kSingles; ++k)
    add(Vec3(4.0 * static_cast<double>(k % 10), 4.0 * static_cast<double>(k / 10), -40.0),
        Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)));
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) p.id[i] = 1000 + (i * 331) % n;  // 331 is prime to n
  return p;
}

double relative(double a, double b) {
  return std::abs(a - b) / std::max({std::abs(a), std::abs(b), 1e-300});
}

}  // namespace

TEST(DecomposedAggregates, SameAsTheSerialSearchOnEveryRank) {
  const parallel::Communicator comm;
  const particles::ParticleSet all = scene();
  ASSERT_EQ(std::gcd(all.size(), std::size_t{331}), 1u);
  particles::ParticleSet local;
  local.require(particles::Field::spin);
  for (std::size_t k = 0; k < all.size(); ++k) {
    const std::size_t i = (k * 7919) % all.size();
    if (static_cast<int>(k % static_cast<std::size_t>(comm.size())) == comm.rank()) local.append(all, i);
  }
  const analysis::DecomposedAggregates found = analysis::find_aggregates(local, 0.1, comm);
  const std::vector<analysis::Aggregate> serial = analysis::find_aggregates(all, 0.1);

  // Each rank holds its share (ORB by count), and its labels are those of its spheres' aggregates.
  const std::size_t share = all.size() / static_cast<std::size_t>(comm.size());
  EXPECT_LE(found.local.size(), share + 1);
  EXPECT_EQ(comm.sum(found.local.size()), all.size());

  ASSERT_EQ(found.aggregates.size(), 3 + kSingles);
  ASSERT_EQ(serial.size(), found.aggregates.size());
  for (std::size_t k = 0; k < serial.size(); ++k) {
    const analysis::Aggregate &a = found.aggregates[k], &s = serial[k];
    EXPECT_EQ(a.label, s.label) << k;
    EXPECT_EQ(a.n_members, s.n_members) << k;
    EXPECT_LE(relative(a.mass, s.mass), 1e-14) << k;
    EXPECT_LE((a.centre - s.centre).norm(), 1e-12 * s.centre.norm() + 1e-12) << k;
    EXPECT_LE((a.velocity - s.velocity).norm(), 1e-12) << k;
    EXPECT_LE((a.inertia - s.inertia).norm(), 1e-12 * s.inertia.norm()) << k;
    EXPECT_LE((a.angular_momentum - s.angular_momentum).norm(), 1e-12 * s.angular_momentum.norm()) << k;
    EXPECT_LE(relative(a.spin_period, s.spin_period), 1e-12) << k;
    EXPECT_LE((a.semi_axes - s.semi_axes).norm(), 1e-12 * s.semi_axes.norm()) << k;
    EXPECT_EQ(a.bounding_radius, s.bounding_radius) << k;  // a max: no rounding of sums
  }
  EXPECT_EQ(found.aggregates[0].n_members, kRing);
  EXPECT_EQ(found.aggregates[2].n_members, kChain);
  for (std::size_t i = 0; i < found.local.size(); ++i) {
    const auto it = std::find_if(serial.begin(), serial.end(), [&](const analysis::Aggregate& s) {
      return std::any_of(s.members.begin(), s.members.end(),
                         [&](std::size_t r) { return all.id[r] == found.local.id[i]; });
    });
    ASSERT_NE(it, serial.end());
    EXPECT_EQ(found.label[i], it->label) << "id " << found.local.id[i];
  }

  // The same bits on every rank: rank 0's records broadcast and compared.
  std::vector<double> mine;
  for (const analysis::Aggregate& a : found.aggregates)
    mine.insert(mine.end(), {a.mass, a.centre.x(), a.inertia(0, 1), a.angular_momentum.z(), a.semi_axes[2]});
  std::vector<double> root = mine;
  comm.broadcast(root);
  EXPECT_EQ(mine, root);
}

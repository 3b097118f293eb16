// ORB decomposition and migration at any rank count: nothing lost or duplicated, every particle on the rank
// that owns it, work balanced, and the edge cases of PHYSICS.md §4.4 / issue 4 (empty ranks, everything on
// one rank, everything at one point, a far outlier) handled.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "gravel/domain/decomposition.hpp"
#include "test_scenes.hpp"

using namespace gravel;

namespace {

/// The particles [first, last) of a set of n, generated identically on every rank.
particles::ParticleSet share(const particles::ParticleSet& all, std::size_t first, std::size_t last) {
  return testing_support::slice(all, first, last - first);
}

/// Sum of mass over all ranks, all ids gathered and sorted.
void expect_all_present(const particles::ParticleSet& local, std::size_t n, double total_mass,
                        const parallel::Communicator& comm) {
  // Every collective first, the assertions after: a failing ASSERT must not leave other ranks waiting.
  auto ids = comm.all_gather_v<std::uint64_t>(local.id);
  double mass = 0.0;
  for (double m : local.mass) mass += m;
  const double all_mass = comm.sum(mass);
  std::sort(ids.begin(), ids.end());
  EXPECT_NEAR(all_mass, total_mass, 1e-12 * total_mass);
  ASSERT_EQ(ids.size(), n) << "particles lost or duplicated";
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(ids[i], i) << "id " << i << " lost or duplicated";
}

void expect_owned(const particles::ParticleSet& local, const domain::Decomposition& d,
                  const parallel::Communicator& comm) {
  for (std::size_t i = 0; i < local.size(); ++i)
    EXPECT_EQ(d.owner(local.position[i], local.id[i]), comm.rank()) << "particle " << local.id[i];
}

/// Largest rank's share of the work over the ideal share.
double imbalance(double local_work, const parallel::Communicator& comm) {
  const double total = comm.sum(local_work);
  return comm.max(local_work) / (total / comm.size());
}

}  // namespace

TEST(Orb, BalancesCountsAndLosesNothing) {
  parallel::Communicator comm;
  const std::size_t n = 20011;
  const auto all = testing_support::random_ball(n, 1.0e4, 1.0, 1.0, 5);
  auto local = share(all, n * comm.rank() / comm.size(), n * (comm.rank() + 1) / comm.size());
  const auto d = domain::Decomposition::balance(local, {}, comm);
  domain::migrate(local, d, comm);
  expect_all_present(local, n, double(n), comm);
  expect_owned(local, d, comm);
  const double ratio = imbalance(double(local.size()), comm);
  if (comm.is_root()) std::printf("ranks %d: particles per rank max / mean = %.6f\n", comm.size(), ratio);
  EXPECT_LE(ratio, 1.0 + double(comm.size()) / double(n) + 1e-12);  // within a particle per rank
}

TEST(Orb, BalancesMeasuredWork) {
  parallel::Communicator comm;
  const std::size_t n = 12007;
  const auto all = testing_support::random_ball(n, 1.0, 1.0, 0.0, 8);
  auto local = share(all, n * comm.rank() / comm.size(), n * (comm.rank() + 1) / comm.size());
  // Work rising steeply towards +x: equal work, not equal counts.
  std::vector<double> work(local.size());
  for (std::size_t i = 0; i < local.size(); ++i)
    work[i] = 1.0 + 20.0 * std::pow(1.0 + local.position[i].x(), 3);
  const auto d = domain::Decomposition::balance(local, work, comm);
  std::vector<int> owner(local.size());
  double max_weight = 0.0, mine = 0.0;
  for (std::size_t i = 0; i < local.size(); ++i) max_weight = std::max(max_weight, work[i]);
  // Work that lands on each rank, computed before migration so the weights stay with their particles.
  std::vector<double> per_rank(comm.size(), 0.0);
  for (std::size_t i = 0; i < local.size(); ++i) per_rank[d.owner(local.position[i], local.id[i])] += work[i];
  comm.sum_in_place<double>(per_rank);
  mine = per_rank[comm.rank()];
  const double total = std::accumulate(per_rank.begin(), per_rank.end(), 0.0);
  max_weight = comm.max(max_weight);
  const double ratio = imbalance(mine, comm);
  if (comm.is_root()) std::printf("ranks %d: work per rank max / mean = %.6f\n", comm.size(), ratio);
  // Each bisection can miss its target by one particle's work.
  EXPECT_LE(comm.max(mine) - total / comm.size(), 2.0 * std::log2(2.0 * comm.size()) * max_weight);
}

TEST(Orb, MoreRanksThanParticles) {
  parallel::Communicator comm;
  const std::size_t n = 3;
  const auto all = testing_support::random_ball(n, 1.0, 1.0, 0.0, 2);
  auto local = comm.is_root() ? all : share(all, 0, 0);
  const auto d = domain::Decomposition::balance(local, {}, comm);
  domain::migrate(local, d, comm);
  expect_all_present(local, n, double(n), comm);
  expect_owned(local, d, comm);
  EXPECT_LE(comm.max<std::uint64_t>(local.size()), (n + comm.size() - 1) / comm.size());
}

TEST(Orb, NoParticlesAtAll) {
  parallel::Communicator comm;
  particles::ParticleSet local;
  const auto d = domain::Decomposition::balance(local, {}, comm);
  domain::migrate(local, d, comm);
  EXPECT_EQ(comm.sum<std::uint64_t>(local.size()), 0u);
}

TEST(Orb, EverythingStartsOnOneRank) {
  parallel::Communicator comm;
  const std::size_t n = 5003;
  const auto all = testing_support::random_ball(n, 1.0, 1.0, 0.0, 3);
  auto local = comm.rank() == comm.size() - 1 ? all : share(all, 0, 0);
  const auto d = domain::Decomposition::balance(local, {}, comm);
  domain::migrate(local, d, comm);
  expect_all_present(local, n, double(n), comm);
  expect_owned(local, d, comm);
  EXPECT_LE(imbalance(double(local.size()), comm), 1.0 + double(comm.size()) / double(n) + 1e-12);
}

TEST(Orb, EverythingAtOnePoint) {
  parallel::Communicator comm;
  const std::size_t n = 1001;
  auto all = testing_support::random_ball(n, 1.0, 1.0, 0.0, 4);
  for (auto& x : all.position) x = Vec3(3.0, -2.0, 1.0);
  auto local = share(all, n * comm.rank() / comm.size(), n * (comm.rank() + 1) / comm.size());
  const auto d = domain::Decomposition::balance(local, {}, comm);
  domain::migrate(local, d, comm);
  expect_all_present(local, n, double(n), comm);
  expect_owned(local, d, comm);
  // The ids break the ties: coincident particles are still shared out evenly.
  EXPECT_LE(imbalance(double(local.size()), comm), 1.0 + double(comm.size()) / double(n) + 1e-12);
}

TEST(Orb, OneParticleFarAway) {
  parallel::Communicator comm;
  const std::size_t n = 4001;
  auto all = testing_support::random_ball(n, 1.0, 1.0, 0.0, 6);
  all.position[17] = Vec3(1e9, 0, 0);
  auto local = share(all, n * comm.rank() / comm.size(), n * (comm.rank() + 1) / comm.size());
  const auto d = domain::Decomposition::balance(local, {}, comm);
  domain::migrate(local, d, comm);
  expect_all_present(local, n, double(n), comm);
  expect_owned(local, d, comm);
  EXPECT_LE(imbalance(double(local.size()), comm), 1.0 + double(comm.size()) / double(n) + 1e-12);
}

TEST(Orb, SerialisedDecompositionRoutesTheSame) {
  parallel::Communicator comm;
  const std::size_t n = 3001;
  const auto all = testing_support::random_ball(n, 1.0, 1.0, 0.0, 9);
  auto local = share(all, n * comm.rank() / comm.size(), n * (comm.rank() + 1) / comm.size());
  const auto d = domain::Decomposition::balance(local, {}, comm);
  const auto copy = domain::Decomposition::deserialise(d.serialise(), comm.size());
  for (std::size_t i = 0; i < all.size(); ++i)
    EXPECT_EQ(copy.owner(all.position[i], all.id[i]), d.owner(all.position[i], all.id[i]));
}

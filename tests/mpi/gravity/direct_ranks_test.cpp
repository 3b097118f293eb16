// Direct gravity gives the same accelerations on any number of ranks (acceptance: 1e-13 relative).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "gravel/gravity/direct_sum.hpp"
#include "test_scenes.hpp"

using namespace gravel;

TEST(DirectSumRanks, SameAccelerationsAsOneRank) {
  parallel::Communicator world;
  const std::size_t n = 3001;  // not divisible by 2 or 4: uneven blocks
  const auto all = testing_support::random_ball(n, 1.0e4, 1.0e12, 60.0);
  config::GravityDirect prm;

  // Reference: every particle on one rank (this process alone).
  auto serial = all;
  serial.require(particles::Field::potential);
  gravity::DirectSum(prm).add_accelerations(serial, parallel::Communicator(MPI_COMM_SELF), true);

  // The same particles split over all ranks, in uneven blocks.
  const std::size_t first = n * world.rank() / world.size();
  const std::size_t last = n * (world.rank() + 1) / world.size();
  auto local = testing_support::slice(all, first, last - first);
  local.require(particles::Field::potential);
  gravity::DirectSum(prm).add_accelerations(local, world, true);

  double worst = 0.0;
  for (std::size_t i = 0; i < local.size(); ++i) {
    const Vec3& ref = serial.acceleration[first + i];
    worst = std::max(worst, (local.acceleration[i] - ref).norm() / ref.norm());
    EXPECT_NEAR(local.potential[i], serial.potential[first + i],
                1e-13 * std::abs(serial.potential[first + i]));
  }
  worst = world.max(worst);
  if (world.is_root())
    std::printf("ranks %d: max relative acceleration difference %.3e\n", world.size(), worst);
  EXPECT_LE(worst, 1e-13);
}

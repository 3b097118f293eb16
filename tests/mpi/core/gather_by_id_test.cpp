// parallel::all_gather_by_id: rows dealt out over the ranks in a scrambled order come back on every rank
// whole and in id order, each row with its own values.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "gravel/parallel/gather_by_id.hpp"

using namespace gravel;

TEST(GatherById, EveryRankGetsEveryRowInIdOrder) {
  parallel::Communicator world;
  const std::size_t n = 1001, width = 3;
  std::vector<std::uint64_t> ids;
  std::vector<double> values;
  // Row k goes to rank (7 k) mod P, ids in descending order on each rank: nothing is in order.
  for (std::size_t k = n; k-- > 0;) {
    if (static_cast<int>((7 * k) % static_cast<std::size_t>(world.size())) != world.rank()) continue;
    const std::uint64_t id = 5 * k + 2;
    ids.push_back(id);
    for (std::size_t c = 0; c < width; ++c)
      values.push_back(static_cast<double>(id) + 0.25 * static_cast<double>(c));
  }
  const parallel::RowsById rows = parallel::all_gather_by_id(ids, values, width, world);
  ASSERT_EQ(rows.size(), n);
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_EQ(rows.ids[k], 5 * k + 2);
    for (std::size_t c = 0; c < width; ++c)
      EXPECT_EQ(rows.row(k)[c], static_cast<double>(5 * k + 2) + 0.25 * static_cast<double>(c));
  }
}

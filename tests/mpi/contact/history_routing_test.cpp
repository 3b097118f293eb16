// route_histories against the answer it must give: particles dealt to random ranks, contact entries held by
// random ranks (most with their first particle, as after a rebuild's migration, some anywhere, a few of
// particles that are gone and a few with walls); every rank must end with exactly the entries of its
// particles — by the first id, and with `both` by either — each once, histories intact. Few entries on
// the move go to every rank; many (all of them anywhere, as at a restart on another rank count) by the
// directory.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "gravel/contact/history_routing.hpp"

using namespace gravel;

namespace {

constexpr std::uint64_t kParticles = 40000;
constexpr std::uint64_t kGone = 100;  // ids [kParticles, kParticles + kGone): merged away, held by no rank

struct World {
  std::vector<int> holder;                        // per particle id: its rank
  std::vector<contact::Entry> all;                // every entry of every rank
  std::vector<std::vector<contact::Entry>> held;  // per rank: the entries it starts with
};

/// The same on every rank (one seed).
World make_world(int ranks, unsigned seed, std::uint64_t n_entries = 12000, std::uint64_t anywhere_in = 10) {
  std::mt19937_64 rng(seed);
  World w;
  w.holder.resize(kParticles);
  for (auto& h : w.holder) h = static_cast<int>(rng() % static_cast<std::uint64_t>(ranks));
  w.held.resize(ranks);
  std::set<std::pair<std::uint64_t, std::uint64_t>> seen;
  for (std::uint64_t k = 0; k < n_entries; ++k) {
    contact::Entry e;
    e.id_a = rng() % (kParticles + kGone);
    e.id_b = rng() % 50 == 0 ? contact::boundary_id(rng() % 3) : rng() % (kParticles + kGone);
    if (e.id_b == e.id_a) continue;
    if (e.id_b < contact::boundary_id(1000) && e.id_b < e.id_a) std::swap(e.id_a, e.id_b);
    if (!seen.insert({e.id_a, e.id_b}).second) continue;  // a pair is held once
    e.history.twist = static_cast<double>(k);             // a mark to check it arrives intact
    e.history.age = static_cast<std::uint32_t>(k + 1);
    // Most entries start with the holder of their first particle, one in anywhere_in anywhere.
    const bool anywhere = e.id_a >= kParticles || rng() % anywhere_in == 0;
    const int at = anywhere ? static_cast<int>(rng() % static_cast<std::uint64_t>(ranks)) : w.holder[e.id_a];
    w.all.push_back(e);
    w.held[at].push_back(e);
  }
  return w;
}

bool by_ids(const contact::Entry& x, const contact::Entry& y) {
  return x.id_a < y.id_a || (x.id_a == y.id_a && x.id_b < y.id_b);
}

void check(bool both, unsigned seed, std::uint64_t n_entries = 12000, std::uint64_t anywhere_in = 10) {
  const parallel::Communicator world;
  const World w = make_world(world.size(), seed, n_entries, anywhere_in);
  std::vector<std::uint64_t> local;
  for (std::uint64_t id = 0; id < kParticles; ++id)
    if (w.holder[id] == world.rank()) local.push_back(id);
  std::shuffle(local.begin(), local.end(), std::mt19937_64(seed + 1 + world.rank()));  // any order
  std::vector<contact::Entry> mine = contact::route_histories(w.held[world.rank()], local, world, both);
  std::sort(mine.begin(), mine.end(), by_ids);

  auto here = [&](std::uint64_t id) { return id < kParticles && w.holder[id] == world.rank(); };
  std::vector<contact::Entry> expected;
  for (const contact::Entry& e : w.all)
    if (here(e.id_a) || (both && here(e.id_b))) expected.push_back(e);
  std::sort(expected.begin(), expected.end(), by_ids);
  ASSERT_EQ(mine.size(), expected.size()) << "rank " << world.rank() << (both ? ", both" : "");
  for (std::size_t k = 0; k < mine.size(); ++k) {
    EXPECT_EQ(mine[k].id_a, expected[k].id_a);
    EXPECT_EQ(mine[k].id_b, expected[k].id_b);
  }
  for (std::size_t k = 0; k < mine.size(); ++k) {  // histories intact
    EXPECT_EQ(mine[k].history.twist, expected[k].history.twist);
    EXPECT_EQ(mine[k].history.age, expected[k].history.age);
  }
}

TEST(HistoryRouting, EachRankGetsTheEntriesOfItsFirstIds) {
  check(false, 5);
}
TEST(HistoryRouting, WithBothEachRankGetsTheEntriesOfEitherId) {
  check(true, 6);
}
// Over 10^5 entries on the move: the directory's way.
TEST(HistoryRouting, ManyOnTheMoveGoByTheDirectory) {
  check(false, 8, 250000, 1);
  check(true, 9, 250000, 1);
}

TEST(HistoryRouting, SettledEntriesStayWhereTheyAre) {
  const parallel::Communicator world;
  World w = make_world(world.size(), 7);
  // Every entry with its first particle's holder: nothing to send.
  for (auto& h : w.held) h.clear();
  for (const contact::Entry& e : w.all)
    if (e.id_a < kParticles) w.held[w.holder[e.id_a]].push_back(e);
  std::vector<std::uint64_t> local;
  for (std::uint64_t id = 0; id < kParticles; ++id)
    if (w.holder[id] == world.rank()) local.push_back(id);
  std::vector<contact::Entry> expected = w.held[world.rank()];
  std::sort(expected.begin(), expected.end(), by_ids);
  std::vector<contact::Entry> mine = contact::route_histories(w.held[world.rank()], local, world, false);
  std::sort(mine.begin(), mine.end(), by_ids);
  ASSERT_EQ(mine.size(), expected.size());
  for (std::size_t k = 0; k < mine.size(); ++k) {
    EXPECT_EQ(mine[k].id_a, expected[k].id_a);
    EXPECT_EQ(mine[k].id_b, expected[k].id_b);
  }
}

}  // namespace

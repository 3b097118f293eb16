// ContactArrays keeps each pair's history whatever the order of the records: arrange() and
// arrange_contacts() put the records of the pairs in contact first (in pair order) and resize() keeps the
// pairs it keeps.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "gravel/contact/contact_arrays.hpp"

namespace gravel::contact {
namespace {

/// A history with every field it keeps distinct (all but the energy, which follows from the springs),
/// touching (age > 0) or not at random.
dem::History made_up(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  dem::History h;
  h.shear = Vec3(u(rng), u(rng), u(rng));
  h.normal_old = Vec3(u(rng), u(rng), u(rng));
  h.roll = Vec3(u(rng), u(rng), u(rng));
  h.twist = u(rng);
  h.age = rng() % 3 == 0 ? 0u : static_cast<std::uint32_t>(1 + rng() % 100);
  return h;
}

bool same_bits(const dem::History& x, const dem::History& y) {
  const double a[] = {x.shear.x(),      x.shear.y(), x.shear.z(), x.normal_old.x(), x.normal_old.y(),
                      x.normal_old.z(), x.roll.x(),  x.roll.y(),  x.roll.z(),       x.twist};
  const double b[] = {y.shear.x(),      y.shear.y(), y.shear.z(), y.normal_old.x(), y.normal_old.y(),
                      y.normal_old.z(), y.roll.x(),  y.roll.y(),  y.roll.z(),       y.twist};
  return std::memcmp(a, b, sizeof a) == 0 && x.age == y.age;
}

struct Filled {
  ContactArrays pairs;
  std::vector<dem::History> set;
};

Filled filled(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Filled f;
  f.pairs.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    f.set.push_back(made_up(rng));
    f.pairs.a[k] = static_cast<std::uint32_t>(k), f.pairs.b[k] = static_cast<std::uint32_t>(k + 1);
    f.pairs.set_history(k, f.set[k]);
  }
  return f;
}

TEST(ContactArrays, ArrangePutsTouchingRecordsFirstInPairOrderAndKeepsEveryHistory) {
  Filled f = filled(1000, 7);
  f.pairs.arrange();
  std::size_t touching = 0;
  for (const auto& h : f.set) touching += h.age > 0;
  ASSERT_GT(touching, 0u);
  ASSERT_LT(touching, f.set.size());
  std::uint32_t expected_touching = 0, expected_rest = static_cast<std::uint32_t>(touching);
  for (std::size_t k = 0; k < f.set.size(); ++k) {
    EXPECT_TRUE(same_bits(f.pairs.history(k), f.set[k])) << "pair " << k;
    EXPECT_EQ(f.pairs.slot[k], f.set[k].age > 0 ? expected_touching++ : expected_rest++) << "pair " << k;
    // The record itself sits at its slot.
    EXPECT_EQ(f.pairs.records[f.pairs.slot[k] * kHistoryDoubles + kTwist], f.set[k].twist) << "pair " << k;
  }
}

TEST(ContactArrays, RearrangingAfterContactsChangeKeepsEveryHistory) {
  Filled f = filled(777, 11);
  f.pairs.arrange();
  std::mt19937_64 rng(12);
  for (std::size_t k = 0; k < f.set.size(); k += 3) {  // some contacts end, some begin
    f.set[k] = made_up(rng);
    f.pairs.set_history(k, f.set[k]);
  }
  f.pairs.arrange();
  for (std::size_t k = 0; k < f.set.size(); ++k)
    EXPECT_TRUE(same_bits(f.pairs.history(k), f.set[k])) << "pair " << k;
}

TEST(ContactArrays, ResizeAfterArrangeKeepsTheKeptPairsAndStartsNewOnesFresh) {
  Filled f = filled(500, 3);
  f.pairs.arrange();
  f.pairs.resize(800);
  for (std::size_t k = 0; k < 500; ++k) EXPECT_TRUE(same_bits(f.pairs.history(k), f.set[k])) << "pair " << k;
  for (std::size_t k = 500; k < 800; ++k)
    EXPECT_TRUE(same_bits(f.pairs.history(k), dem::History{})) << "pair " << k;
  for (std::size_t k = 0; k < 800; ++k) EXPECT_EQ(f.pairs.slot[k], k);
  f.pairs.arrange();
  f.pairs.resize(200);
  ASSERT_EQ(f.pairs.size(), 200u);
  for (std::size_t k = 0; k < 200; ++k) EXPECT_TRUE(same_bits(f.pairs.history(k), f.set[k])) << "pair " << k;
}

// What the pair pass runs between rebuilds: where every pair apart holds an empty history (a contact that
// ends is cleared), arrange_contacts() gives the slots and histories of arrange(), and leaves every record
// after the contacts' zero (free for the pairs apart), also after contacts have ended and begun.
TEST(ContactArrays, ArrangeContactsGivesArrangesSlotsWhenThePairsApartAreEmpty) {
  std::mt19937_64 rng(21);
  const auto contact_or_empty = [&] {
    const dem::History h = made_up(rng);
    return h.age > 0 ? h : dem::History{};
  };
  Filled f = filled(30000, 5);  // over 20000 pairs: arrange_contacts() copies on all threads
  for (std::size_t k = 0; k < f.set.size(); ++k)
    f.set[k] = contact_or_empty(), f.pairs.set_history(k, f.set[k]);
  for (int round = 0; round < 3; ++round) {
    ContactArrays reference = f.pairs;
    reference.arrange();
    f.pairs.arrange_contacts();
    std::size_t touching = 0;
    for (std::size_t k = 0; k < f.set.size(); ++k) {
      touching += f.set[k].age > 0;
      EXPECT_EQ(f.pairs.slot[k], reference.slot[k]) << "round " << round << ", pair " << k;
      EXPECT_TRUE(same_bits(f.pairs.history(k), f.set[k])) << "round " << round << ", pair " << k;
    }
    ASSERT_GT(touching, 100u);
    for (std::size_t i = touching * kHistoryDoubles; i < f.pairs.records.size(); ++i)
      ASSERT_EQ(f.pairs.records[i], 0.0) << "round " << round << ", record double " << i;
    for (std::size_t k = round; k < f.set.size(); k += 4)
      f.set[k] = contact_or_empty(), f.pairs.set_history(k, f.set[k]);
  }
}

}  // namespace
}  // namespace gravel::contact

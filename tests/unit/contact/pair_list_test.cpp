// The broad phase against direct summation: every pair the list holds, and no other, is one a test of all
// pairs finds — polydisperse spheres (radii over a factor 20) with margins of their own, local bodies and
// ghosts, with and without the mirrors of domain.reproducible. The tree walk it checks is once per leaf,
// for all the leaf's bodies at once (pair_list.cpp).
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <random>
#include <tuple>
#include <vector>

#include "gravel/contact/pair_list.hpp"

namespace gravel::contact {
namespace {

struct Scene {
  Bodies bodies;
  std::vector<double> margin;
  tree::Tree local_tree, ghost_tree;
};

/// n_local local bodies and n_ghost ghosts mixed in the same cube; ids a random permutation.
Scene make_scene(std::size_t n_local, std::size_t n_ghost, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const std::size_t n = n_local + n_ghost;
  std::vector<std::uint64_t> ids(n);
  for (std::size_t i = 0; i < n; ++i) ids[i] = 1000 + 7 * i;
  std::shuffle(ids.begin(), ids.end(), rng);
  auto fill = [&](std::size_t first, std::size_t count) {
    particles::ParticleSet p;
    p.resize(count);
    for (std::size_t k = 0; k < count; ++k) {
      p.id[k] = ids[first + k];
      p.mass[k] = 1.0;
      // Mostly small, a few large: a large body's pairs reach many leaves away.
      p.radius[k] = unit(rng) < 0.02 ? 2.0 : 0.1 + 0.4 * unit(rng);
      p.position[k] = Vec3(unit(rng), unit(rng), unit(rng)) * 12.0;
    }
    return p;
  };
  Scene s;
  particles::ParticleSet local = fill(0, n_local);
  s.local_tree.build(local, 16);  // body order = the local tree's
  particles::ParticleSet ghosts = fill(n_local, n_ghost);
  s.bodies.n_local = n_local;
  for (const particles::ParticleSet* p : {&local, &ghosts}) {
    for (std::size_t k = 0; k < p->size(); ++k) {
      BodyState b;
      b.position = p->position[k];
      b.radius = p->radius[k];
      b.mass = p->mass[k];
      b.velocity = b.spin = b.half_spin = Vec3::Zero();
      s.bodies.state.push_back(b);
      s.bodies.id.push_back(p->id[k]);
      s.margin.push_back(0.3 * unit(rng) * p->radius[k]);
    }
  }
  particles::ParticleSet ghost_copy = ghosts;  // its tree reorders it; original_index maps back
  s.ghost_tree.build(ghost_copy, 16);
  return s;
}

using Pair = std::tuple<std::uint32_t, std::uint32_t>;

/// Every pair by a test of all pairs, with the list's arithmetic: (a local, b, id_a < id_b) within
/// R_a + m_a + R_b + m_b, sorted; then with mirrors (ghost g, local a, id_g < id_a), tested as the ghost's
/// owner tests it.
std::vector<Pair> all_pairs(const Scene& s, bool mirrors) {
  const auto& st = s.bodies.state;
  const auto& id = s.bodies.id;
  const std::size_t n_local = s.bodies.n_local;
  std::vector<Pair> owned, mirrored;
  for (std::uint32_t a = 0; a < n_local; ++a) {
    for (std::uint32_t b = 0; b < st.size(); ++b) {
      if (id[b] > id[a]) {
        const double r = st[a].radius + s.margin[a] + st[b].radius + s.margin[b];
        if ((st[b].position - st[a].position).squaredNorm() <= r * r) owned.emplace_back(a, b);
      } else if (mirrors && b >= n_local) {
        const double r = st[b].radius + s.margin[b] + st[a].radius + s.margin[a];
        if ((st[a].position - st[b].position).squaredNorm() <= r * r) mirrored.emplace_back(b, a);
      }
    }
  }
  std::sort(owned.begin(), owned.end());
  std::stable_sort(mirrored.begin(), mirrored.end(), [](const Pair& x, const Pair& y) {
    return std::tie(std::get<1>(x), std::get<0>(x)) < std::tie(std::get<1>(y), std::get<0>(y));
  });
  owned.insert(owned.end(), mirrored.begin(), mirrored.end());
  return owned;
}

std::vector<Pair> listed(const PairList& list) {
  std::vector<Pair> out;
  const ContactArrays& c = list.contacts();
  for (std::size_t k = 0; k < c.size(); ++k) out.emplace_back(c.a[k], c.b[k]);
  return out;
}

TEST(PairList, HoldsExactlyThePairsADirectTestFinds) {
  for (const bool mirrors : {false, true}) {
    const Scene s = make_scene(3000, 1500, mirrors ? 2 : 1);
    PairList list;
    list.rebuild(s.bodies, s.margin, s.local_tree, &s.ghost_tree, {}, mirrors);
    const std::vector<Pair> expected = all_pairs(s, mirrors);
    ASSERT_GT(expected.size(), 5000u) << "the scene must be dense enough to have many pairs";
    EXPECT_EQ(listed(list), expected) << (mirrors ? "with mirrors" : "without mirrors");
    std::size_t owned = 0;
    for (const auto& [a, b] : expected) owned += a < s.bodies.n_local;
    EXPECT_EQ(list.owned(), owned);
  }
}

TEST(PairList, WithoutGhostsHoldsTheLocalPairs) {
  Scene s = make_scene(2500, 0, 3);
  PairList list;
  list.rebuild(s.bodies, s.margin, s.local_tree, nullptr, {});
  EXPECT_EQ(listed(list), all_pairs(s, false));
}

// The same list, to the bits, on any number of threads (runs restart bit-identically whatever
// OMP_NUM_THREADS): pairs, owned count, and every history carried over, in the records where arrange()
// puts them (the contacts' first, each group in pair order).
TEST(PairList, SameListOnOneTwoAndThreeThreads) {
  const Scene s = make_scene(3000, 1500, 4);
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  PairList first;
  first.rebuild(s.bodies, s.margin, s.local_tree, &s.ghost_tree, {}, true);
  // Histories for two pairs in three, a third of them not in contact (age 0), the mirrors' too.
  std::vector<Entry> carried;
  const ContactArrays& c0 = first.contacts();
  for (std::size_t k = 0; k < c0.size(); k += 3) {
    for (std::size_t j = k; j < std::min(k + 2, c0.size()); ++j) {
      dem::History h;
      h.shear = Vec3(1.0 + double(j), 2.0, 3.0);
      h.twist = 0.5 * double(j);
      h.age = static_cast<std::uint32_t>(j % 3);
      carried.push_back({s.bodies.id[c0.a[j]], s.bodies.id[c0.b[j]], h});
    }
  }
  std::vector<PairList> lists(3);
  for (int threads = 1; threads <= 3; ++threads) {
    omp_set_num_threads(threads);
    lists[threads - 1].rebuild(s.bodies, s.margin, s.local_tree, &s.ghost_tree, carried, true);
  }
  omp_set_num_threads(saved);
  const ContactArrays& one = lists[0].contacts();
  ASSERT_GT(one.size(), 5000u);
  std::size_t n_touching = 0;
  for (std::size_t k = 0; k < one.size(); ++k) n_touching += one.age[k] > 0;
  ASSERT_GT(n_touching, 1000u);
  for (std::size_t k = 0, touching = 0, apart = n_touching; k < one.size(); ++k)
    ASSERT_EQ(one.slot[k], one.age[k] > 0 ? touching++ : apart++) << "pair " << k;
  std::map<std::pair<std::uint64_t, std::uint64_t>, dem::History> by_ids;
  for (const Entry& e : carried) by_ids[{e.id_a, e.id_b}] = e.history;
  for (std::size_t k = 0; k < one.size(); ++k) {
    const auto it = by_ids.find({s.bodies.id[one.a[k]], s.bodies.id[one.b[k]]});
    const dem::History expected = it == by_ids.end() ? dem::History{} : it->second;
    const dem::History h = one.history(k);
    ASSERT_TRUE(h.shear == expected.shear && h.twist == expected.twist && h.age == expected.age) << k;
  }
  const auto same = [](const auto& x, const auto& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0;
  };
  for (int threads = 2; threads <= 3; ++threads) {
    const ContactArrays& other = lists[threads - 1].contacts();
    EXPECT_EQ(lists[threads - 1].owned(), lists[0].owned()) << threads << " threads";
    EXPECT_TRUE(same(one.a, other.a) && same(one.b, other.b)) << threads << " threads";
    EXPECT_TRUE(same(one.slot, other.slot) && same(one.age, other.age)) << threads << " threads";
    EXPECT_TRUE(same(one.records, other.records) && same(one.wake, other.wake)) << threads << " threads";
  }
}

}  // namespace
}  // namespace gravel::contact

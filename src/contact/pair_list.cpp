#include "gravel/contact/pair_list.hpp"

#include <omp.h>
#include <algorithm>
#include <cmath>

#include "gravel/core/huge_pages.hpp"
#include "pair_kernel.hpp"

namespace gravel::contact {
namespace {

/// Calls visit(k) for every particle k (in the tree's order) of a cell that may lie within `reach` of a
/// point of `box`: a cell is skipped when its box is farther than reach + its largest radius + `margin_max`.
template <class Visit>
void for_each_near(const tree::Tree& t, const tree::Box& box, double reach, double margin_max,
                   Visit&& visit) {
  if (t.empty()) return;
  const auto& cells = t.cells();
  std::uint32_t stack[256];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const tree::Cell& c = cells[stack[--top]];
    const double r = reach + c.max_radius + margin_max;
    if (c.box.distance_squared(box) > r * r) continue;
    if (c.is_leaf()) {
      for (std::uint32_t k = c.first; k < c.first + c.count; ++k) visit(k);
      continue;
    }
    stack[top++] = static_cast<std::uint32_t>(c.right);
    stack[top++] = static_cast<std::uint32_t>(c.left);
  }
}

/// A small open-addressing table from (id_a, id_b) to a history: the carried histories, looked up once
/// per new pair.
class HistoryTable {
 public:
  explicit HistoryTable(std::span<const Entry> entries) : entries_(entries) {
    std::size_t size = 16;
    while (size < 2 * entries.size()) size *= 2;
    mask_ = size - 1;
    slots_.assign(size, kEmpty);
    for (std::uint32_t e = 0; e < entries.size(); ++e) {
      std::size_t s = hash(entries[e].id_a, entries[e].id_b) & mask_;
      while (slots_[s] != kEmpty) s = (s + 1) & mask_;
      slots_[s] = e;
    }
  }
  [[nodiscard]] const dem::History* find(std::uint64_t a, std::uint64_t b) const {
    if (entries_.empty()) return nullptr;
    for (std::size_t s = hash(a, b) & mask_; slots_[s] != kEmpty; s = (s + 1) & mask_) {
      const Entry& e = entries_[slots_[s]];
      if (e.id_a == a && e.id_b == b) return &e.history;
    }
    return nullptr;
  }

 private:
  static constexpr std::uint32_t kEmpty = ~std::uint32_t{0};
  static std::size_t hash(std::uint64_t a, std::uint64_t b) {
    std::uint64_t h = a * 0x9E3779B97F4A7C15ull ^ (b + 0x632BE59BD9B4E019ull + (a << 6) + (a >> 2));
    h ^= h >> 31;
    h *= 0xBF58476D1CE4E5B9ull;
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
  std::span<const Entry> entries_;
  std::vector<std::uint32_t> slots_;
  std::size_t mask_ = 0;
};

}  // namespace

void PairList::rebuild(const Bodies& bodies, std::span<const double> margin, const tree::Tree& local_tree,
                       const tree::Tree* ghost_tree, std::span<const Entry> carried, bool mirrors) {
  const std::size_t n_local = bodies.n_local;
  const auto& state = bodies.state;
  const auto& id = bodies.id;
  double margin_max = 0.0;
  for (double m : margin) margin_max = std::max(margin_max, m);
  const HistoryTable table(carried);

  // The trees are walked once per leaf of the local tree, for every body of the leaf at once (a walk per
  // body cost most of a rebuild): a cell near a body is near the box of its leaf. Each thread takes a
  // contiguous range of leaves, whose bodies are contiguous (body order is the local tree's), so
  // concatenating the threads' lists in thread order gives pairs sorted by a whatever the thread count.
  struct Found {
    std::uint32_t a, b;
    const dem::History* history;
  };
  const std::vector<std::uint32_t>& leaves = local_tree.leaves();  // in body order
  const int threads = omp_get_max_threads();
  // found[t]: thread t's owned pairs; found[threads + t] its mirrors, which follow every owned pair. On huge
  // pages: megabytes of fresh 4 KiB pages would fault in one at a time (docs/performance.md).
  std::vector<HugeVector<Found>> found(2 * std::size_t(threads));
  std::vector<std::size_t> touching(found.size(), 0);  // of each list's pairs, those in contact (age > 0)
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    const std::size_t leaf_begin = leaves.size() * t / threads, leaf_end = leaves.size() * (t + 1) / threads;
    HugeVector<Found>& out = found[t];
    HugeVector<Found>& mirrored = found[threads + t];
    std::size_t touching_out = 0, touching_mirrored = 0;
    const auto add = [&](HugeVector<Found>& list, std::size_t& in_contact, std::uint32_t a, std::uint32_t b) {
      const dem::History* history = table.find(id[a], id[b]);
      list.push_back({a, b, history});
      in_contact += history && history->age > 0 ? 1 : 0;
    };
    std::vector<std::uint32_t> near, partners, lower_ghosts;
    std::vector<double> near_x, near_y, near_z, near_reach;
    std::vector<double> close;  // 1: may touch (doubles: so that the test vectorises)
    for (std::size_t l = leaf_begin; l < leaf_end; ++l) {
      const tree::Cell& leaf = local_tree.cells()[leaves[l]];
      double leaf_reach = 0.0;
      for (std::uint32_t a = leaf.first; a < leaf.first + leaf.count; ++a)
        leaf_reach = std::max(leaf_reach, state[a].radius + margin[a]);
      near.clear();
      for_each_near(local_tree, leaf.box, leaf_reach, margin_max,
                    [&](std::uint32_t k) { near.push_back(k); });
      if (ghost_tree) {
        const auto& ghost_of = ghost_tree->original_index();
        for_each_near(*ghost_tree, leaf.box, leaf_reach, margin_max, [&](std::uint32_t k) {
          near.push_back(static_cast<std::uint32_t>(n_local + ghost_of[k]));
        });
      }
      // The near bodies' centres and reaches side by side, for a quick test of every body of the leaf
      // against each (vectorised); the few that pass get the exact test below.
      const std::size_t n_near = near.size();
      near_x.resize(n_near), near_y.resize(n_near), near_z.resize(n_near), near_reach.resize(n_near);
      close.resize(n_near);
      for (std::size_t j = 0; j < n_near; ++j) {
        const BodyState& s = state[near[j]];
        near_x[j] = s.position.x(), near_y[j] = s.position.y(), near_z[j] = s.position.z();
        near_reach[j] = s.radius + margin[near[j]];
      }
      for (std::uint32_t a = leaf.first; a < leaf.first + leaf.count; ++a) {
        const Vec3& x = state[a].position;
        const double reach_a = state[a].radius + margin[a];
        partners.clear();
        lower_ghosts.clear();
        auto consider = [&](std::uint32_t b) {
          if (id[b] <= id[a]) {
            // A mirror, tested as its owner tests it (from the lower id): both ranks list it or neither.
            if (!mirrors || b < n_local) return;
            const double r = state[b].radius + margin[b] + state[a].radius + margin[a];
            if ((x - state[b].position).squaredNorm() <= r * r) lower_ghosts.push_back(b);
            return;
          }
          const double r = reach_a + state[b].radius + margin[b];
          if ((state[b].position - x).squaredNorm() <= r * r) partners.push_back(b);
        };
        // Looser than the exact test by far more than its rounding: it lets through every pair that passes.
        const double xa = x.x(), ya = x.y(), za = x.z();
        const double* __restrict nx = near_x.data();
        const double* __restrict ny = near_y.data();
        const double* __restrict nz = near_z.data();
        const double* __restrict nr = near_reach.data();
        double* __restrict flag = close.data();
        for (std::size_t j = 0; j < n_near; ++j) {
          const double dx = nx[j] - xa, dy = ny[j] - ya, dz = nz[j] - za, r = reach_a + nr[j];
          flag[j] = dx * dx + dy * dy + dz * dz <= r * r * (1.0 + 1e-9) ? 1.0 : 0.0;
        }
        for (std::size_t j = 0; j < n_near; ++j)
          if (close[j] != 0.0) consider(near[j]);
        std::sort(partners.begin(), partners.end());
        for (std::uint32_t b : partners) add(out, touching_out, a, b);
        std::sort(lower_ghosts.begin(), lower_ghosts.end());
        for (std::uint32_t g : lower_ghosts) add(mirrored, touching_mirrored, g, a);
      }
    }
    touching[t] = touching_out;
    touching[threads + t] = touching_mirrored;
  }
  // Each list's first pair, and the first record of its pairs in contact and of its others: the records
  // go straight to where ContactArrays::arrange() would move them (the contacts' first, both in pair
  // order), and the lists are copied in on all threads.
  std::vector<std::size_t> pair_at(found.size() + 1, 0), touching_at(found.size() + 1, 0);
  for (std::size_t l = 0; l < found.size(); ++l) {
    pair_at[l + 1] = pair_at[l] + found[l].size();
    touching_at[l + 1] = touching_at[l] + touching[l];
  }
  owned_ = pair_at[threads];
  contacts_.clear();  // every pair's history is set below: none of the old list's need keeping
  contacts_.resize(pair_at.back());
  const std::size_t n_touching = touching_at.back();
  const dem::History fresh;
#pragma omp parallel num_threads(threads)
  for (std::size_t l = omp_get_thread_num(); l < found.size(); l += threads) {
    std::size_t k = pair_at[l];
    auto in_contact = static_cast<std::uint32_t>(touching_at[l]);
    auto apart = static_cast<std::uint32_t>(n_touching + pair_at[l] - touching_at[l]);
    for (const Found& c : found[l]) {
      contacts_.a[k] = c.a;
      contacts_.b[k] = c.b;
      contacts_.slot[k] = c.history && c.history->age > 0 ? in_contact++ : apart++;
      contacts_.set_history(k, c.history ? *c.history : fresh);
      ++k;
    }
  }
}

void PairList::touching(const Bodies& bodies, const dem::Law& law, std::vector<Entry>& out) const {
  // In pair order, on all threads (every rebuild starts with it): each block of pairs counts its contacts,
  // then writes them after those of the blocks before it. Blocks by index: the same on any thread count.
  constexpr std::size_t kBlock = 4096;
  const std::size_t blocks = (owned_ + kBlock - 1) / kBlock;
  std::vector<std::size_t> before(blocks + 1, 0);  // contacts in the blocks before each
  const bool many = owned_ > 20000;                // else not worth a team
#pragma omp parallel if (many)
  {
#pragma omp for schedule(static)
    for (std::size_t block = 0; block < blocks; ++block) {
      const std::size_t end = std::min(owned_, (block + 1) * kBlock);
      std::size_t count = 0;
      for (std::size_t k = block * kBlock; k < end; ++k) count += contacts_.age[k] > 0 ? 1 : 0;
      before[block + 1] = count;
    }
#pragma omp single
    {
      for (std::size_t block = 0; block < blocks; ++block) before[block + 1] += before[block];
      const std::size_t n = before[blocks];
      if (out.capacity() < n) {  // room to grow: a reallocation faults in fresh pages (ssdem.hpp, carried_)
        out = {};
        out.reserve(n + n / 4);
      }
      out.resize(n);
    }
#pragma omp for schedule(static)
    for (std::size_t block = 0; block < blocks; ++block) {
      const std::size_t end = std::min(owned_, (block + 1) * kBlock);
      std::size_t at = before[block];
      for (std::size_t k = block * kBlock; k < end; ++k) {
        if (contacts_.age[k] == 0) continue;
        const std::uint32_t a = contacts_.a[k], b = contacts_.b[k];
        dem::History h = contacts_.history(k);
        h.energy = detail::held_energy(law, h, bodies.state[a].radius, bodies.state[b].radius);
        out[at++] = Entry{bodies.id[a], bodies.id[b], h};
      }
    }
  }
}

}  // namespace gravel::contact

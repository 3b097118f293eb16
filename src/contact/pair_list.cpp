#include "gravel/contact/pair_list.hpp"

#include <algorithm>
#include <cmath>
#include <omp.h>

namespace gravel::contact {
namespace {

/// Calls visit(k) for every particle k (in the tree's order) of a cell that may lie within `reach` of x:
/// a cell is skipped when its box is farther than reach + its largest radius + `margin_max`.
template <class Visit>
void for_each_near(const tree::Tree& t, const Vec3& x, double reach, double margin_max, Visit&& visit) {
  if (t.empty()) return;
  const auto& cells = t.cells();
  std::uint32_t stack[256];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const tree::Cell& c = cells[stack[--top]];
    const double r = reach + c.max_radius + margin_max;
    if (c.box.distance_squared(x) > r * r) continue;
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

  // Each thread takes a contiguous range of bodies, so concatenating the threads' lists in thread order
  // gives pairs sorted by a whatever the thread count.
  struct Found {
    std::uint32_t a, b;
    const dem::History* history;
  };
  const int threads = omp_get_max_threads();
  std::vector<std::vector<Found>> found(threads), mirrored(threads);
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    const std::size_t begin = n_local * t / threads, end = n_local * (t + 1) / threads;
    std::vector<Found>& out = found[t];
    std::vector<std::uint32_t> partners, lower_ghosts;
    for (std::size_t a = begin; a < end; ++a) {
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
      for_each_near(local_tree, x, reach_a, margin_max, [&](std::uint32_t k) { consider(k); });
      if (ghost_tree) {
        const auto& ghost_of = ghost_tree->original_index();
        for_each_near(*ghost_tree, x, reach_a, margin_max, [&](std::uint32_t k) {
          consider(static_cast<std::uint32_t>(n_local + ghost_of[k]));
        });
      }
      std::sort(partners.begin(), partners.end());
      for (std::uint32_t b : partners) out.push_back({static_cast<std::uint32_t>(a), b, table.find(id[a], id[b])});
      std::sort(lower_ghosts.begin(), lower_ghosts.end());
      for (std::uint32_t g : lower_ghosts)
        mirrored[t].push_back({g, static_cast<std::uint32_t>(a), table.find(id[g], id[a])});
    }
  }
  owned_ = 0;
  for (const auto& f : found) owned_ += f.size();
  for (auto& f : mirrored) found.push_back(std::move(f));  // after every owned pair
  std::size_t total = 0;
  for (const auto& f : found) total += f.size();
  contacts_.clear();  // every pair's history is set below: none of the old list's need keeping
  contacts_.resize(total);
  std::size_t k = 0;
  const dem::History fresh;
  for (const auto& f : found) {
    for (const Found& c : f) {
      contacts_.a[k] = c.a;
      contacts_.b[k] = c.b;
      contacts_.set_history(k, c.history ? *c.history : fresh);
      ++k;
    }
  }
  contacts_.arrange();
}

std::vector<Entry> PairList::touching(const Bodies& bodies) const {
  std::vector<Entry> out;
  for (std::size_t k = 0; k < owned_; ++k)
    if (contacts_.age[k] > 0) out.push_back(Entry{bodies.id[contacts_.a[k]], bodies.id[contacts_.b[k]], contacts_.history(k)});
  return out;
}

}  // namespace gravel::contact

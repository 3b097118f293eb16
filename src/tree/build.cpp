// Tree::build — partition the particles into a k-d tree, then the geometry bottom-up.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>

#include "gravel/core/huge_pages.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/tree/tree.hpp"
#include "partition.hpp"

namespace gravel::tree {
namespace {

// Beyond this depth, cells are split by count (median) instead of space: bounded depth whatever the
// coordinates (a particle 10^6 times further out than the rest costs ~20 extra levels, not thousands).
constexpr int kMaxSpatialDepth = 96;

/// Partitions ranges of entries in place, but a range of at least kParallelSplit entries goes from the buffer
/// it is in (entries or scratch) to the other one in the same positions: the parts of a split are then in
/// the other buffer (`in_scratch` follows them). A range that is split serially, or is a leaf, is first
/// moved back into entries, so that at the end all of them are there.
struct Partitioner {
  Entry* entries;
  Entry* scratch;  // as many as entries, if there are at least kParallelSplit
  const std::vector<Vec3>& positions;
  int bucket_size;

  [[nodiscard]] Entry* buffer(bool in_scratch) const { return in_scratch ? scratch : entries; }

  void settle(std::uint32_t first, std::uint32_t count, bool& in_scratch) const {
    if (!in_scratch) return;
    std::copy_n(scratch + first, count, entries + first);
    in_scratch = false;
  }

  static void bounds(const Entry* data, std::uint32_t count, float lo[3], float hi[3]) {
    if (count >= kParallelSplit) return parallel_bounds(data, count, lo, hi);
    for (int d = 0; d < 3; ++d) lo[d] = hi[d] = data[0].x[d];
    for (std::uint32_t i = 1; i < count; ++i)
      for (int d = 0; d < 3; ++d) {
        lo[d] = std::min(lo[d], data[i].x[d]);
        hi[d] = std::max(hi[d], data[i].x[d]);
      }
  }

  /// Splits [first, first + count) in two; returns the size of the first part (0 < k < count).
  std::uint32_t split(std::uint32_t first, std::uint32_t count, int depth, bool& in_scratch) const {
    if (count < kParallelSplit) settle(first, count, in_scratch);
    Entry* begin = buffer(in_scratch) + first;
    float lo[3], hi[3];
    bounds(begin, count, lo, hi);
    // A cell small against its distance from the float reference point (a rubble pile 1 au from the
    // origin) would have indistinguishable float coordinates: re-express its entries relative to its own
    // first particle, in double first, so the split keeps seeing its real geometry.
    float span = 0.0f, reach = 0.0f;
    for (int d = 0; d < 3; ++d) {
      span = std::max(span, hi[d] - lo[d]);
      reach = std::max({reach, std::abs(lo[d]), std::abs(hi[d])});
    }
    if (span < 1e-4f * reach) {
      const Vec3 reference = positions[begin[0].index];
#pragma omp parallel for schedule(static) if (count >= kParallelSplit)
      for (std::uint32_t i = 0; i < count; ++i) {
        const Vec3 d = positions[begin[i].index] - reference;
        for (int a = 0; a < 3; ++a) begin[i].x[a] = static_cast<float>(d[a]);
      }
      bounds(begin, count, lo, hi);
    }
    int axis = 0;
    for (int d = 1; d < 3; ++d)
      if (hi[d] - lo[d] > hi[axis] - lo[axis]) axis = d;
    if (hi[axis] > lo[axis] && depth < kMaxSpatialDepth) {
      const float mid = lo[axis] + 0.5f * (hi[axis] - lo[axis]);
      std::uint32_t k = 0;
      if (count >= kParallelSplit) {
        k = parallel_partition(begin, buffer(!in_scratch) + first, count, axis, mid);
        in_scratch = !in_scratch;
        begin = buffer(in_scratch) + first;
      } else {
        k = static_cast<std::uint32_t>(
            std::partition(begin, begin + count, [&](const Entry& e) { return e.x[axis] < mid; }) - begin);
      }
      if (k > 0 && k < count) return k;
    }
    // Coincident (or float-indistinguishable) positions, or too deep: halve by count along the axis.
    const std::uint32_t k = count / 2;
    std::nth_element(begin, begin + k, begin + count,
                     [&](const Entry& a, const Entry& b) { return a.x[axis] < b.x[axis]; });
    return k;
  }

  /// Builds the subtree of [first, first + count) into `cells` in depth-first order; returns its root.
  std::int32_t build(std::uint32_t first, std::uint32_t count, int depth, bool in_scratch,
                     std::vector<Tree::Split>& cells, int& max_depth) const {
    const auto self = static_cast<std::int32_t>(cells.size());
    cells.emplace_back();
    cells[self].first = first;
    cells[self].count = count;
    max_depth = std::max(max_depth, depth);
    if (count <= static_cast<std::uint32_t>(bucket_size)) {
      settle(first, count, in_scratch);
      return self;
    }
    const std::uint32_t k = split(first, count, depth, in_scratch);
    const std::int32_t left = build(first, k, depth + 1, in_scratch, cells, max_depth);
    const std::int32_t right = build(first + k, count - k, depth + 1, in_scratch, cells, max_depth);
    cells[self].left = left;
    cells[self].right = right;
    return self;
  }
};

}  // namespace

void Tree::build(particles::ParticleSet& p, int bucket_size, std::span<std::byte> lent) {
  Stopwatch clock;
  bucket_size_ = std::max(1, bucket_size);
  cells_.clear();
  leaves_.clear();
  subtree_roots_.clear();
  largest_first_.clear();
  depth_ = 0;
  const auto n = static_cast<std::uint32_t>(p.size());
  original_index_.resize(n);
  if (n == 0) {
    build_seconds_ = 0.0;
    return;
  }
  // On huge pages: a fresh array of 4 KiB pages costs a page fault per 256 entries, which took as long as
  // the partition itself (10 us a fault on the benchmark machine, docs/performance.md).
  HugeBuffer<Entry> entries(n);
  // The partition's scratch: the lent memory if large enough (Entry is a trivial type: the bytes hold
  // entries once written), else a fresh buffer, zeroed on one thread (faulting it in from both threads
  // inside the partition was slower).
  const std::size_t scratch_count = n >= kParallelSplit ? n : 0;
  HugeVector<Entry> own_scratch(lent.size() >= scratch_count * sizeof(Entry) ? 0 : scratch_count);
  Entry* scratch = own_scratch.data();
  if (own_scratch.empty()) {
    scratch = reinterpret_cast<Entry*>(lent.data());
    std::uninitialized_default_construct_n(scratch, scratch_count);  // no code: only their lifetime begins
  }
#pragma omp parallel for schedule(static)
  for (std::uint32_t i = 0; i < n; ++i) {
    entries[i] = {{static_cast<float>(p.position[i].x()), static_cast<float>(p.position[i].y()),
                   static_cast<float>(p.position[i].z())},
                  i};
  }
  const Partitioner partitioner{entries.data(), scratch, p.position, bucket_size_};

  // The top of the tree one split at a time (those of large ranges on all threads), until there are
  // enough independent subtrees for every thread; then the subtrees in parallel, each into its own array;
  // then everything stitched together in depth-first order.
  struct Pending {
    std::uint32_t first, count;
    int depth;
    bool in_scratch;
  };
  const std::uint32_t grain =
      std::max<std::uint32_t>(4096, n / (8 * static_cast<std::uint32_t>(omp_get_max_threads())));
  std::vector<Split> top;
  std::vector<Pending> pending;  // subtrees still to build
  const auto build_top = [&](auto&& self, std::uint32_t first, std::uint32_t count, int depth,
                             bool in_scratch) -> std::int32_t {
    const auto index = static_cast<std::int32_t>(top.size());
    top.emplace_back();
    top[index].first = first;
    top[index].count = count;
    if (count <= grain || count <= static_cast<std::uint32_t>(partitioner.bucket_size)) {
      top[index].left = -2;  // marks a placeholder, for subtree `right`
      top[index].right = static_cast<std::int32_t>(pending.size());
      pending.push_back({first, count, depth, in_scratch});
      return index;
    }
    const std::uint32_t k = partitioner.split(first, count, depth, in_scratch);
    const std::int32_t left = self(self, first, k, depth + 1, in_scratch);
    const std::int32_t right = self(self, first + k, count - k, depth + 1, in_scratch);
    top[index].left = left;
    top[index].right = right;
    depth_ = std::max(depth_, depth);
    return index;
  };
  build_top(build_top, 0, n, 0, false);

  largest_first_.resize(pending.size());
  std::iota(largest_first_.begin(), largest_first_.end(), 0u);
  std::stable_sort(largest_first_.begin(), largest_first_.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return pending[a].count > pending[b].count; });
  // Kept from one build to the next (Tree::staging_): clearing keeps their capacity.
  std::vector<std::vector<Split>>& subtrees = staging_;
  subtrees.resize(pending.size());
  std::vector<int> subtree_depth(pending.size(), 0);
  std::vector<std::uint32_t> leaves_before(pending.size() + 1, 0);  // [s + 1]: subtree s's, then a prefix sum
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t i = 0; i < pending.size(); ++i) {
    const std::size_t s = largest_first_[i];
    // About 2 cells per 11 particles at bucket 16 (uniform sphere): with room for 4, the array does not
    // grow (each growth a fresh allocation, whose pages fault in one by one).
    subtrees[s].clear();
    subtrees[s].reserve(
        4 * std::size_t{pending[s].count} / static_cast<std::size_t>(partitioner.bucket_size) + 1);
    const Pending& todo = pending[s];
    partitioner.build(todo.first, todo.count, todo.depth, todo.in_scratch, subtrees[s], subtree_depth[s]);
    for (const Split& c : subtrees[s]) leaves_before[s + 1] += c.left < 0 ? 1u : 0u;
  }
  for (std::size_t s = 0; s < pending.size(); ++s) leaves_before[s + 1] += leaves_before[s];
  depth_ = std::max(depth_, *std::max_element(subtree_depth.begin(), subtree_depth.end()));
  // The partition is done: keep only the permutation (freeing the entries before the cells are stitched
  // together lowers the peak memory of a build).
#pragma omp parallel for schedule(static)
  for (std::uint32_t i = 0; i < n; ++i) original_index_[i] = entries[i].index;
  entries = {};
  own_scratch = {};

  // Depth-first order: a top cell, then its left part, then its right part. Only the few top cells are
  // walked here, to place them and the subtrees; the subtrees are then copied into place in parallel.
  subtree_roots_.resize(pending.size());  // where each subtree lands in cells_
  std::vector<std::int32_t> top_at(top.size());
  std::uint32_t placed = 0;
  const auto place = [&](auto&& self, std::int32_t t) -> void {
    top_at[t] = static_cast<std::int32_t>(placed);
    if (top[t].left == -2) {
      subtree_roots_[top[t].right] = placed;
      placed += static_cast<std::uint32_t>(subtrees[top[t].right].size());
      return;
    }
    ++placed;
    self(self, top[t].left);
    self(self, top[t].right);
  };
  place(place, 0);
  cells_.resize(placed);
  leaves_.resize(leaves_before.back());
  for (std::size_t t = 0; t < top.size(); ++t) {
    if (top[t].left == -2) continue;
    Cell& c = cells_[top_at[t]];
    c.first = top[t].first, c.count = top[t].count;
    c.left = top_at[top[t].left], c.right = top_at[top[t].right];
  }
  const auto n_subtrees = static_cast<std::ptrdiff_t>(subtrees.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (std::ptrdiff_t i = 0; i < n_subtrees; ++i) {
    const std::uint32_t s = largest_first_[i];
    const auto offset = static_cast<std::int32_t>(subtree_roots_[s]);
    Cell* out = cells_.data() + offset;
    // Every leaf is in a subtree (a top cell has more particles than a bucket), so a subtree's leaves
    // follow those of the subtrees before it in leaves_.
    std::uint32_t* leaf = leaves_.data() + leaves_before[s];
    for (const Split& c : subtrees[s]) {  // shifting the child indices
      out->first = c.first, out->count = c.count;
      out->left = c.left < 0 ? c.left : c.left + offset;
      out->right = c.right < 0 ? c.right : c.right + offset;
      if (c.left < 0) *leaf++ = static_cast<std::uint32_t>(out - cells_.data());
      ++out;
    }
  }

  // Particles into tree order.
  p.permute(std::span<const std::uint32_t>(original_index_), lent);

  // Geometry bottom-up: the subtrees in parallel, then the top cells.
#pragma omp parallel for schedule(dynamic, 1)
  for (std::ptrdiff_t i = 0; i < n_subtrees; ++i) summarise(p, subtree_roots_[largest_first_[i]], {});
  summarise(p, 0, subtree_roots_);
  build_seconds_ = clock.seconds();
}

}  // namespace gravel::tree

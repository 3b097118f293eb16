// The parallel passes of the tree build over a large range of entries: bounds and a stable partition.
#include "partition.hpp"

#include <algorithm>
#include <vector>

#include "gravel/core/streaming_stores.hpp"

namespace gravel::tree {
namespace {

std::uint32_t block_count(std::uint32_t count) {
  return (count + kBlock - 1) / kBlock;
}

// A range this large (4 MiB of entries) is not in the cache when it is next read: its passes write with
// streaming stores (core/streaming_stores.hpp), a third less traffic in passes bound by memory bandwidth
// on two threads. Smaller ranges write plainly, so that the next pass finds them in the cache.
constexpr std::uint32_t kStreamed = std::uint32_t{1} << 18;

template <bool streamed>
void store(Entry* to, const Entry& e) {
  if constexpr (streamed)
    copy_streaming(reinterpret_cast<std::byte*>(to), reinterpret_cast<const std::byte*>(&e), sizeof(Entry));
  else
    *to = e;
}

/// Each block's entries of `from` to where the prefix sums `before` place its two sides in `to`.
template <bool streamed>
void scatter(const Entry* from, Entry* to, std::uint32_t count, int axis, float mid,
             const std::vector<std::uint32_t>& before) {
  const std::uint32_t blocks = block_count(count);
#pragma omp for schedule(static) nowait
  for (std::uint32_t b = 0; b < blocks; ++b) {
    const std::uint32_t begin = b * kBlock, end = std::min(count, begin + kBlock);
    std::uint32_t first = before[b], second = before[blocks] + (begin - before[b]);
    for (std::uint32_t i = begin; i < end; ++i) {  // without a branch: the sides come at random
      const std::uint32_t side = from[i].x[axis] < mid ? 1u : 0u;
      store<streamed>(to + (side ? first : second), from[i]);
      first += side;
      second += 1u - side;
    }
  }
  if (streamed) fence_streaming_stores();
}

}  // namespace

void parallel_bounds(const Entry* entries, std::uint32_t count, float lo[3], float hi[3]) {
  // Per block, then the blocks in order: min and max are exact, so this is the serial scan's box.
  const std::uint32_t blocks = block_count(count);
  std::vector<float> box(6 * std::size_t{blocks});
#pragma omp parallel for schedule(static)
  for (std::uint32_t b = 0; b < blocks; ++b) {
    const std::uint32_t begin = b * kBlock, end = std::min(count, begin + kBlock);
    float l[3], h[3];
    for (int d = 0; d < 3; ++d) l[d] = h[d] = entries[begin].x[d];
    for (std::uint32_t i = begin + 1; i < end; ++i)
      for (int d = 0; d < 3; ++d) {
        l[d] = std::min(l[d], entries[i].x[d]);
        h[d] = std::max(h[d], entries[i].x[d]);
      }
    std::copy_n(l, 3, &box[6 * std::size_t{b}]);
    std::copy_n(h, 3, &box[6 * std::size_t{b} + 3]);
  }
  for (int d = 0; d < 3; ++d) lo[d] = box[d], hi[d] = box[3 + d];
  for (std::uint32_t b = 1; b < blocks; ++b)
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], box[6 * std::size_t{b} + d]);
      hi[d] = std::max(hi[d], box[6 * std::size_t{b} + 3 + d]);
    }
}

std::uint32_t parallel_partition(const Entry* from, Entry* to, std::uint32_t count, int axis, float mid) {
  // Each block counts its first side; the prefix sums give every block where its two sides go; each block
  // then copies its entries there, in order.
  const std::uint32_t blocks = block_count(count);
  std::vector<std::uint32_t> before(std::size_t{blocks} + 1, 0);  // first-side entries in earlier blocks
#pragma omp parallel
  {
#pragma omp for schedule(static)
    for (std::uint32_t b = 0; b < blocks; ++b) {
      const std::uint32_t begin = b * kBlock, end = std::min(count, begin + kBlock);
      std::uint32_t k = 0;
      for (std::uint32_t i = begin; i < end; ++i) k += from[i].x[axis] < mid ? 1u : 0u;
      before[b + 1] = k;
    }
#pragma omp single
    for (std::uint32_t b = 0; b < blocks; ++b) before[b + 1] += before[b];
    if (count >= kStreamed)
      scatter<true>(from, to, count, axis, mid, before);
    else
      scatter<false>(from, to, count, axis, mid, before);
  }
  return before[blocks];
}

}  // namespace gravel::tree

// tree (private): the entries the build partitions, and the passes over a large range of them on all
// threads (build.cpp calls them for the top cells, which a single thread would otherwise split alone).
#pragma once

#include <cstdint>

namespace gravel::tree {

/// What the partition moves around: a float copy of the position (only used to choose splits), relative to
/// a reference point, and the particle's index. 16 bytes, so a partition pass streams through memory.
struct Entry {
  float x[3];
  std::uint32_t index;
};

/// Ranges of at least this many entries are bounded and partitioned by the functions below, on all
/// threads, in blocks of kBlock; smaller ones serially in place. A constant, not a function of the thread
/// count: which algorithm splits a range, hence the tree, is the same on any number of threads.
constexpr std::uint32_t kParallelSplit = std::uint32_t{1} << 16;
constexpr std::uint32_t kBlock = std::uint32_t{1} << 14;

/// The float bounding box of entries [0, count).
void parallel_bounds(const Entry* entries, std::uint32_t count, float lo[3], float hi[3]);

/// Stable partition of from[0, count) into to[0, count): those with x[axis] < mid first, each side in its
/// old order (the one result of any thread count); returns the first side's size. Not in place: a copy
/// back would be a third of the pass's memory traffic, so the tree build alternates between two buffers.
std::uint32_t parallel_partition(const Entry* from, Entry* to, std::uint32_t count, int axis, float mid);

}  // namespace gravel::tree

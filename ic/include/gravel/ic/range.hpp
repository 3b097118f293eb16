// ic: which global particle indices one process generates. Knows nothing of MPI or of particles.
#pragma once

#include <cstdint>

namespace gravel::ic {

/// The global indices [first, first + count) of a set of n particles. Generators produce exactly these
/// particles, with id = global index, so a set can be generated in pieces (one per MPI rank) and the
/// pieces are bit for bit the particles that generating [0, n) at once would give.
struct Range {
  std::uint64_t first = 0;
  std::uint64_t count = 0;

  [[nodiscard]] constexpr std::uint64_t end() const noexcept { return first + count; }
  friend constexpr bool operator==(const Range&, const Range&) = default;
};

/// All of [0, n).
[[nodiscard]] constexpr Range whole(std::uint64_t n) noexcept {
  return Range{0, n};
}

/// Contiguous, balanced blocks: rank r of `size` gets n / size indices, plus one for the first n % size
/// ranks. The blocks are in rank order and cover [0, n) exactly. Throws std::invalid_argument unless
/// 0 <= rank < size.
[[nodiscard]] Range block_range(std::uint64_t n, int rank, int size);

}  // namespace gravel::ic

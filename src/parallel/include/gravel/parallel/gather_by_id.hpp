// parallel: every rank's rows, gathered on every rank in id order — the order no rank count changes, for
// the work that is done whole on each rank (replicated tree gravity, hard-sphere collisions).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "gravel/parallel/communicator.hpp"

namespace gravel::parallel {

/// Rows of `width` doubles, one per id, sorted by id (ids may repeat if the callers' did: a caller that
/// needs them unique checks neighbours).
struct RowsById {
  std::vector<std::uint64_t> ids;
  std::vector<double> values;  // row k at [width k, width (k + 1))
  std::size_t width = 0;

  [[nodiscard]] std::size_t size() const { return ids.size(); }
  [[nodiscard]] const double* row(std::size_t k) const { return values.data() + width * k; }
};

/// Collective: this rank's rows (ids[i], values [width i, width (i + 1))) and every other rank's, on every
/// rank, in id order (ties in rank order).
[[nodiscard]] RowsById all_gather_by_id(std::span<const std::uint64_t> ids, std::span<const double> values,
                                        std::size_t width, const Communicator& comm);

}  // namespace gravel::parallel

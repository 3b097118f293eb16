#include "gravel/parallel/gather_by_id.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace gravel::parallel {

RowsById all_gather_by_id(std::span<const std::uint64_t> ids, std::span<const double> values,
                          std::size_t width, const Communicator& comm) {
  if (values.size() != width * ids.size())
    throw std::invalid_argument("all_gather_by_id: values must hold width doubles per id");
  const std::vector<std::uint64_t> all_ids = comm.all_gather_v<std::uint64_t>(ids);
  const std::vector<double> all_values = comm.all_gather_v<double>(values);
  std::vector<std::size_t> order(all_ids.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return all_ids[a] < all_ids[b]; });
  RowsById out;
  out.width = width;
  out.ids.resize(order.size());
  out.values.resize(all_values.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    out.ids[k] = all_ids[order[k]];
    std::copy_n(all_values.begin() + static_cast<std::ptrdiff_t>(width * order[k]), width,
                out.values.begin() + static_cast<std::ptrdiff_t>(width * k));
  }
  return out;
}

}  // namespace gravel::parallel

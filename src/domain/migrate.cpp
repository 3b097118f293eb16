#include <algorithm>
#include <numeric>

#include "gravel/domain/decomposition.hpp"

namespace gravel::domain {

void send_to(particles::ParticleSet& p, std::span<const int> destination,
             const parallel::Communicator& comm) {
  const auto P = static_cast<std::size_t>(comm.size());
  const int me = comm.rank();
  // The particles that leave, grouped by destination, each group in local order (a stable counting sort,
  // computed once for every column). Particles that stay do not move at all.
  std::vector<int> send_counts(P, 0);
  for (int r : destination)
    if (r != me) ++send_counts[static_cast<std::size_t>(r)];
  const std::vector<int> receive_counts = comm.all_to_all_counts(send_counts);
  const std::size_t leaving = std::accumulate(send_counts.begin(), send_counts.end(), std::size_t{0});
  const std::size_t arriving = std::accumulate(receive_counts.begin(), receive_counts.end(), std::size_t{0});
  if (comm.max<std::uint64_t>(leaving + arriving) == 0) return;  // the common case between rebalances

  std::vector<std::size_t> start(P, 0);
  for (std::size_t r = 1; r < P; ++r) start[r] = start[r - 1] + static_cast<std::size_t>(send_counts[r - 1]);
  std::vector<std::size_t> order(leaving);
  for (std::size_t i = 0; i < destination.size(); ++i)
    if (destination[i] != me) order[start[static_cast<std::size_t>(destination[i])]++] = i;
  // Column by column (the one column list): pack the leavers, exchange, close the gaps they leave
  // (keeping the order of those that stay), append the arrivals (by sending rank).
  p.for_each_column([&](const particles::ColumnInfo&, auto& column) {
    using T = typename std::decay_t<decltype(column)>::value_type;
    std::vector<T> packed(leaving);
    for (std::size_t k = 0; k < leaving; ++k) packed[k] = column[order[k]];
    std::vector<T> received = comm.all_to_all_v<T>(packed, send_counts, receive_counts);
    std::size_t kept = 0;
    for (std::size_t i = 0; i < column.size(); ++i)
      if (destination[i] == me) column[kept++] = column[i];
    column.resize(kept);
    column.insert(column.end(), received.begin(), received.end());
  });
}

std::uint64_t migrate(particles::ParticleSet& p, const Decomposition& d, const parallel::Communicator& comm) {
  if (comm.size() == 1) return 0;
  std::vector<int> destination(p.size());
  std::uint64_t leaving = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    destination[i] = d.owner(p.position[i], p.id[i]);
    leaving += destination[i] != comm.rank();
  }
  send_to(p, destination, comm);
  return leaving;
}

}  // namespace gravel::domain

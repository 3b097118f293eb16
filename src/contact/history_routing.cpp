#include "gravel/contact/history_routing.hpp"

#include <algorithm>

namespace gravel::contact {
namespace {

bool by_ids(const Entry& x, const Entry& y) {
  return x.id_a < y.id_a || (x.id_a == y.id_a && x.id_b < y.id_b);
}

struct Owner {
  std::uint64_t id;
  std::uint64_t rank;
};

}  // namespace
}  // namespace gravel::contact

namespace gravel::parallel {
template <>
struct Elements<contact::Owner> {
  using scalar = std::uint64_t;
  static constexpr int count = 2;
};
}  // namespace gravel::parallel

namespace gravel::contact {

namespace {

/// The holders of the ids of `routed` entries (from every rank) by a directory, rank id mod P, which
/// learns who holds each local id; the entries go to the directory of their first id (with `both`, also
/// of their second), which sends them on to the holders. Returns the entries that reached this rank.
std::vector<Entry> by_directory(const std::vector<Entry>& routed,
                                const std::vector<std::uint64_t>& sorted_local,
                                const parallel::Communicator& comm, bool both) {
  const int ranks = comm.size();
  auto directory_of = [&](std::uint64_t id) {
    return static_cast<int>(id % static_cast<std::uint64_t>(ranks));
  };
  std::vector<std::vector<Owner>> owners(ranks);
  for (std::uint64_t id : sorted_local)
    owners[directory_of(id)].push_back({id, static_cast<std::uint64_t>(comm.rank())});
  std::vector<Owner> directory = comm.all_to_all_v(owners);
  std::sort(directory.begin(), directory.end(), [](const Owner& a, const Owner& b) { return a.id < b.id; });
  std::vector<std::vector<Entry>> out(ranks);
  for (const Entry& e : routed) {
    out[directory_of(e.id_a)].push_back(e);
    if (both && directory_of(e.id_b) != directory_of(e.id_a)) out[directory_of(e.id_b)].push_back(e);
  }
  const std::vector<Entry> at_directory = comm.all_to_all_v(out);
  for (auto& o : out) o.clear();
  auto holder = [&](std::uint64_t id) {
    auto it = std::lower_bound(directory.begin(), directory.end(), id,
                               [](const Owner& o, std::uint64_t x) { return o.id < x; });
    return it != directory.end() && it->id == id ? static_cast<int>(it->rank) : -1;
  };
  for (const Entry& e : at_directory) {
    // A directory sends an entry on to the holders of the ids it serves (once if they are one rank; a
    // rank that gets it from two directories keeps one copy). Boundaries have no holder.
    const int of_a = directory_of(e.id_a) == comm.rank() ? holder(e.id_a) : -1;
    const int of_b = both && directory_of(e.id_b) == comm.rank() ? holder(e.id_b) : -1;
    if (of_a >= 0) out[of_a].push_back(e);
    if (of_b >= 0 && of_b != of_a) out[of_b].push_back(e);
  }
  return comm.all_to_all_v(out);
}

// Up to this many entries on the move in all, every rank takes them all and keeps its own: one collective
// instead of the directory's three (after a rebuild's migration only the pairs of the few particles that
// changed rank move). 10^5 entries are about 12 MB.
constexpr std::uint64_t kGatherAll = 100000;

}  // namespace

std::vector<Entry> route_histories(std::vector<Entry> entries, std::span<const std::uint64_t> local_ids,
                                   const parallel::Communicator& comm, bool both) {
  std::vector<std::uint64_t> sorted(local_ids.begin(), local_ids.end());
  std::sort(sorted.begin(), sorted.end());
  auto is_local = [&](std::uint64_t id) { return std::binary_search(sorted.begin(), sorted.end(), id); };
  // Wanted here: the entries of local first ids (and with `both`, of local second ids). Maybe wanted
  // elsewhere too: those of a first id (with `both`, or a second id other than a boundary's) not local.
  auto wanted = [&](const Entry& e) { return is_local(e.id_a) || (both && is_local(e.id_b)); };
  std::vector<Entry> staying, routed;
  for (const Entry& e : entries) {
    const bool a_here = is_local(e.id_a), b_here = both && is_local(e.id_b);
    if (a_here || b_here) staying.push_back(e);
    if (!a_here || (both && !b_here && e.id_b <= boundary_id(std::size_t{1} << 32))) routed.push_back(e);
  }
  entries = std::move(staying);
  const std::uint64_t moving = comm.size() == 1 ? 0 : comm.sum<std::uint64_t>(routed.size());
  if (moving == 0) return entries;
  std::vector<Entry> arrived;
  if (moving <= kGatherAll) {
    arrived = comm.all_gather_v<Entry>(routed);
    std::erase_if(arrived, [&](const Entry& e) { return !wanted(e); });
  } else {
    arrived = by_directory(routed, sorted, comm, both);
  }
  // An entry may arrive twice (from two directories), or be one this rank kept (with `both`): one copy.
  std::sort(arrived.begin(), arrived.end(), by_ids);
  arrived.erase(
      std::unique(arrived.begin(), arrived.end(),
                  [](const Entry& x, const Entry& y) { return x.id_a == y.id_a && x.id_b == y.id_b; }),
      arrived.end());
  auto arrived_too = [&](const Entry& e) {
    return std::binary_search(arrived.begin(), arrived.end(), e, by_ids);
  };
  std::erase_if(entries, arrived_too);
  entries.insert(entries.end(), arrived.begin(), arrived.end());
  return entries;
}

}  // namespace gravel::contact

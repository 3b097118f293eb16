#include "gravel/contact/history_routing.hpp"

#include <algorithm>

namespace gravel::contact {
namespace {

bool by_ids(const Entry& x, const Entry& y) { return x.id_a < y.id_a || (x.id_a == y.id_a && x.id_b < y.id_b); }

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

std::vector<Entry> route_histories(std::vector<Entry> entries, std::span<const std::uint64_t> local_ids,
                                   const parallel::Communicator& comm, bool both) {
  std::vector<std::uint64_t> sorted(local_ids.begin(), local_ids.end());
  std::sort(sorted.begin(), sorted.end());
  auto is_local = [&](std::uint64_t id) { return std::binary_search(sorted.begin(), sorted.end(), id); };
  const int ranks = comm.size();
  // Wanted here: the entries of local first ids (and with `both`, of local second ids).
  auto wanted = [&](const Entry& e) { return is_local(e.id_a) || (both && is_local(e.id_b)); };
  const bool settled = std::all_of(entries.begin(), entries.end(), [&](const Entry& e) {
    return is_local(e.id_a) && (!both || is_local(e.id_b) || e.id_b > boundary_id(std::size_t{1} << 32));
  });
  if (ranks == 1 || comm.min(static_cast<int>(settled)) == 1) {
    std::erase_if(entries, [&](const Entry& e) { return !wanted(e); });
    std::sort(entries.begin(), entries.end(), by_ids);
    return entries;
  }
  auto directory_of = [&](std::uint64_t id) { return static_cast<int>(id % static_cast<std::uint64_t>(ranks)); };
  // 1. The directory: rank id mod P learns who holds each id.
  std::vector<std::vector<Owner>> owners(ranks);
  for (std::uint64_t id : sorted) owners[directory_of(id)].push_back({id, static_cast<std::uint64_t>(comm.rank())});
  std::vector<Owner> directory = comm.all_to_all_v(owners);
  std::sort(directory.begin(), directory.end(), [](const Owner& a, const Owner& b) { return a.id < b.id; });
  // 2. Entries to the directory of their first particle, 3. and on to its holder.
  // (With `both`, also to the directory of the second, which sends it on if its holder is another.)
  std::vector<std::vector<Entry>> out(ranks);
  for (const Entry& e : entries) {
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
    // rank that gets it from two directories keeps one copy, below). Boundaries have no holder.
    const int of_a = directory_of(e.id_a) == comm.rank() ? holder(e.id_a) : -1;
    const int of_b = both && directory_of(e.id_b) == comm.rank() ? holder(e.id_b) : -1;
    if (of_a >= 0) out[of_a].push_back(e);
    if (of_b >= 0 && of_b != of_a) out[of_b].push_back(e);
  }
  std::vector<Entry> mine = comm.all_to_all_v(out);
  std::sort(mine.begin(), mine.end(), by_ids);
  // A rank holding both particles of an entry served by two directories gets it twice.
  mine.erase(std::unique(mine.begin(), mine.end(), [](const Entry& x, const Entry& y) {
               return x.id_a == y.id_a && x.id_b == y.id_b;
             }), mine.end());
  return mine;
}

}  // namespace gravel::contact

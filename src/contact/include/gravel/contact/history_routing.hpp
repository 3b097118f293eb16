// contact: sending contact histories to the rank that now holds each pair's first particle (after a
// migration, or a restart on another number of ranks), by a directory keyed on the particle id.
#pragma once

#include <span>
#include <vector>

#include "gravel/contact/pair_list.hpp"
#include "gravel/parallel/communicator.hpp"

namespace gravel::parallel {
template <>
struct Elements<contact::Entry> {
  using scalar = std::uint8_t;
  static constexpr int count = sizeof(contact::Entry);
};
}  // namespace gravel::parallel

namespace gravel::contact {

/// Collective: every entry (from any rank) whose id_a is among some rank's `local_ids` ends up on that
/// rank, once; entries of particles that no longer exist are dropped. Returns this rank's entries, in no
/// particular order (their users look them up by ids). Only the entries whose particles are not all here
/// move: none, and nothing is sent; up to 10^5 in all, every rank takes them all and keeps its own;
/// more (a restart on another rank count), by a directory (rank id mod P learns who holds each id; the
/// entries go there, then on to the holder). With `both`, an entry also goes to the rank holding id_b
/// (if another; the mirrors of domain.reproducible).
[[nodiscard]] std::vector<Entry> route_histories(std::vector<Entry> entries,
                                                 std::span<const std::uint64_t> local_ids,
                                                 const parallel::Communicator& comm, bool both = false);

}  // namespace gravel::contact

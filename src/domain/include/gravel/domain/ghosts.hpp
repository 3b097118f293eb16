// domain: the ghost (halo) layer — copies of other ranks' particles near this rank's domain, and the reverse
// step that adds per-ghost contributions (forces, torques) into the owners' rows (the combiner cache of
// pkdgrav's MDL, PHYSICS.md §4.5). Knows columns and regions; never contact laws or forces.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gravel/core/error.hpp"
#include "gravel/domain/import_region.hpp"
#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::domain {

class Ghosts;

/// Collective: imports onto this rank a copy of every particle of every OTHER rank that needs(region, x_j,
/// R_j), where region = import_region(local, margin, reach) of this rank (see Reach: with Reach::centres
/// and margin = 2 R_max + skin, or Reach::spheres and margin = skin, every j within R_i + R_j + skin of a
/// local i is present). A rank without particles imports nothing. Each rank may pass its own margin.
/// Communication: the regions (9 doubles per rank, gathered), the counts (one alltoall) and the selected
/// particles only (one alltoallv of packed rows), never the other particles.
///
/// After: ghosts.particles() holds those copies with every column of `local` (same fields, values as at
/// the call), ordered by origin rank, then by origin row (deterministic); ghosts.origin_rank()[k] !=
/// comm.rank() and ghosts.origin_row()[k] are where copy k lives; no particle appears twice and none is
/// local. `local` is unchanged. The layer also remembers which local rows it exported to which rank:
/// add_back and refresh stay valid until `local` is reordered, resized or migrated (Tree::build permutes:
/// build the local tree before importing, or import again).
/// Throws Error on every rank alike (none is left waiting) if any rank passes a negative or NaN margin,
/// or if ranks with particles carry different optional fields.
[[nodiscard]] Ghosts import_ghosts(const particles::ParticleSet& local, double margin,
                                   const parallel::Communicator& comm, Reach reach = Reach::centres);

/// The ghosts of one rank and the routes back to their owners.
///
/// Pair rule for exact Newton's third law across ranks (PHYSICS.md §4.5): with the same Reach and margin
/// on every rank, each pair within the guaranteed reach is seen from both sides (j is a ghost on i's rank
/// and i on j's), so "a rank evaluates the pair (i local, j local or ghost) iff id_i < id_j" evaluates
/// every pair exactly once; the reaction on a ghost goes into a per-ghost array that add_back returns.
class Ghosts {
 public:
  /// No ghosts, and no routes: add_back and refresh throw until import_ghosts fills it.
  Ghosts() = default;

  [[nodiscard]] const particles::ParticleSet& particles() const { return particles_; }
  /// Mutable so that a caller can refresh a column in place: particles().velocity = refresh(...).
  [[nodiscard]] particles::ParticleSet& particles() { return particles_; }
  [[nodiscard]] std::size_t size() const { return particles_.size(); }
  [[nodiscard]] bool empty() const { return particles_.empty(); }

  /// Where ghost k lives: its rank and its row there at import time.
  [[nodiscard]] std::span<const int> origin_rank() const { return origin_rank_; }
  [[nodiscard]] std::span<const std::uint64_t> origin_row() const { return origin_row_; }
  /// Every rank's import region, as used for the selection (identical on every rank).
  [[nodiscard]] const std::vector<ImportRegion>& regions() const { return regions_; }

  /// This rank's side of the exchange: the local rows it exported (as a ghost to someone), grouped by
  /// importing rank (ascending), each group in row order; a row appears once per importing rank.
  [[nodiscard]] std::span<const std::uint64_t> exported_rows() const { return exported_rows_; }
  /// Rows of `local` at import time (add_back and refresh check their local arrays against it).
  [[nodiscard]] std::size_t n_local() const { return n_local_; }
  /// Bytes this rank sent to other ranks in import_ghosts: the packed rows (every column plus the origin
  /// row, one row per exported row). bytes_sent_fixed: the region gather and the counts on top, O(P)
  /// and independent of the ghosts.
  [[nodiscard]] std::size_t bytes_sent() const { return bytes_sent_; }
  [[nodiscard]] std::size_t bytes_sent_fixed() const { return bytes_sent_fixed_; }
  /// Bytes one add_back or refresh of T sends from this rank (add_back: size() values; refresh: one value
  /// per exported row).
  template <class T>
  [[nodiscard]] std::size_t bytes_add_back() const {
    return size() * sizeof(T);
  }
  template <class T>
  [[nodiscard]] std::size_t bytes_refresh() const {
    return exported_rows_.size() * sizeof(T);
  }

  /// Collective reverse step: adds ghost_values[k] (one per ghost, in ghost order) into
  /// local_values[origin_row()[k]] on rank origin_rank()[k].
  /// After: every owner row has received each contribution exactly once, added in the order of the
  /// importing ranks (ascending) after the value it already held: the same bits for the same input.
  /// Ghosts and routes are unchanged (add_back may be called again, e.g. for torques).
  /// Arrays of the wrong size are a bug: Error is thrown on that rank before any message is sent (the
  /// other ranks would wait in the exchange), as for refresh.
  template <class T>
  void add_back(std::span<const T> ghost_values, std::span<T> local_values,
                const parallel::Communicator& comm) const;
  template <class T>
  void add_back(const std::vector<T>& ghost_values, std::vector<T>& local_values,
                const parallel::Communicator& comm) const {
    add_back<T>(std::span<const T>(ghost_values), std::span<T>(local_values), comm);
  }

  /// Collective: keeps the ghosts k with kept[k] != 0, in their order, and drops the others from this
  /// layer and from their owners' routes, so that refresh and add_back move only the kept ones. For a
  /// caller whose import region is a conservative box: after its own search it knows which ghosts have a
  /// partner here (in the demo's contacts, one in four), and the per-step exchanges need no others.
  /// kept.size() != size() is a bug: Error before any message, as for refresh.
  void retain(std::span<const std::uint8_t> kept, const parallel::Communicator& comm);

  /// Collective forward step along the same routes: returns, in ghost order, the owners' current
  /// local_values of each ghost (e.g. velocities after a kick) without selecting or moving particles again.
  template <class T>
  [[nodiscard]] std::vector<T> refresh(std::span<const T> local_values,
                                       const parallel::Communicator& comm) const;
  template <class T>
  [[nodiscard]] std::vector<T> refresh(const std::vector<T>& local_values,
                                       const parallel::Communicator& comm) const {
    return refresh<T>(std::span<const T>(local_values), comm);
  }

 private:
  friend Ghosts import_ghosts(const particles::ParticleSet&, double, const parallel::Communicator&, Reach);
  /// Throws Error unless the routes exist for this communicator and the arrays have the imported sizes.
  void check_routes(std::size_t n_ghost_values, std::size_t n_local_values,
                    const parallel::Communicator& comm, const char* step) const;

  particles::ParticleSet particles_;
  std::vector<int> origin_rank_;
  std::vector<std::uint64_t> origin_row_;
  std::vector<ImportRegion> regions_;
  std::vector<std::uint64_t> exported_rows_;
  std::vector<int> export_counts_;  // per rank: rows exported to it
  std::vector<int> import_counts_;  // per rank: ghosts imported from it
  std::size_t n_local_ = 0;
  std::size_t bytes_sent_ = 0;
  std::size_t bytes_sent_fixed_ = 0;
};

// ---- template definitions -----------------------------------------------------------------------------

template <class T>
void Ghosts::add_back(std::span<const T> ghost_values, std::span<T> local_values,
                      const parallel::Communicator& comm) const {
  check_routes(ghost_values.size(), local_values.size(), comm, "add_back");
  // The reverse of the import: what came from rank r goes back to rank r, which receives, by importing
  // rank, one value per row it exported there — in the order of exported_rows().
  const std::vector<T> arrived = comm.all_to_all_v<T>(ghost_values, import_counts_, export_counts_);
  for (std::size_t k = 0; k < arrived.size(); ++k) local_values[exported_rows_[k]] += arrived[k];
}

template <class T>
std::vector<T> Ghosts::refresh(std::span<const T> local_values, const parallel::Communicator& comm) const {
  check_routes(size(), local_values.size(), comm, "refresh");
  std::vector<T> packed(exported_rows_.size());
  for (std::size_t k = 0; k < packed.size(); ++k) packed[k] = local_values[exported_rows_[k]];
  return comm.all_to_all_v<T>(packed, export_counts_, import_counts_);
}

}  // namespace gravel::domain

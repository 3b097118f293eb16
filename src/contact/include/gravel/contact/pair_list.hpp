// contact: the broad phase — every pair of bodies that touches or may touch before the next rebuild (a
// Verlet list: each body carries a margin), found with the tree's cells, each pair once (from the lower id
// to the higher), with its contact history stored next to it.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gravel/contact/bodies.hpp"
#include "gravel/contact/contact_arrays.hpp"
#include "gravel/dem/pair_force.hpp"
#include "gravel/tree/tree.hpp"

namespace gravel::contact {

/// A contact's history keyed by the two global ids (id_a < id_b; a boundary partner has id_b =
/// boundary_id(k)): the form in which histories migrate, are checkpointed and seed a rebuilt list.
struct Entry {
  std::uint64_t id_a = 0, id_b = 0;
  dem::History history;
};

/// Walls and fixed spheres as contact partners: ids at the top of the id range.
[[nodiscard]] constexpr std::uint64_t boundary_id(std::size_t k) {
  return ~std::uint64_t{0} - k;
}

class PairList {
 public:
  /// Rebuilds the list: every pair (a, b) with a local, id_a < id_b and
  /// |x_a - x_b| <= R_a + R_b + margin[a] + margin[b]. `local_tree` is a tree over the local bodies in
  /// body order (original_index the identity), `ghost_tree` one over the ghosts (its original_index maps
  /// to ghost number; may be empty). Pairs are sorted by (a, b). Histories are taken from `carried` for
  /// pairs it holds (by ids); other pairs start fresh. Uses OpenMP threads; deterministic.
  /// With `mirrors`, the pairs (ghost a, local b) with id_a < id_b follow them, as [owned(), size()):
  /// pairs another rank owns, evaluated here too (from the same bodies and histories, hence to the same
  /// bits) so that every local body has all its pairs on its own rank (domain.reproducible).
  void rebuild(const Bodies& bodies, std::span<const double> margin, const tree::Tree& local_tree,
               const tree::Tree* ghost_tree, std::span<const Entry> carried, bool mirrors = false);

  [[nodiscard]] std::size_t size() const { return contacts_.size(); }
  /// The pairs this rank owns (the first id local) are [0, owned()); the rest are mirrors.
  [[nodiscard]] std::size_t owned() const { return owned_; }
  [[nodiscard]] ContactArrays& contacts() { return contacts_; }
  [[nodiscard]] const ContactArrays& contacts() const { return contacts_; }

  /// The histories of the owned pairs in contact (age > 0), by ids; their energies from their springs
  /// under `law` (the records do not keep them). Written over `out`, whose capacity is reused.
  void touching(const Bodies& bodies, const dem::Law& law, std::vector<Entry>& out) const;

 private:
  ContactArrays contacts_;
  std::size_t owned_ = 0;
};

}  // namespace gravel::contact

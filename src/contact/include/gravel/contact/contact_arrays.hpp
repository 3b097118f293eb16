// contact: the candidate pairs and their histories. The pair indices are arrays of their own (the narrow
// phase streams through them); a pair's history is one record of consecutive doubles, because the pair
// loop reaches the touching pairs by index: one or two cache lines per pair instead of one per field
// (measured at 10^5 spheres, where the histories no longer fit in the cache). After a rebuild, and again
// once enough contacts have begun since (Ssdem::pair_pass), the records of the pairs in contact come
// first, in pair order (arrange, arrange_contacts): contacts last many steps, so the pair loop reads most
// of its records as one stream instead of one in three.
#pragma once

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

#include "gravel/core/huge_pages.hpp"
#include "gravel/dem/pair_force.hpp"

namespace gravel::contact {

/// The doubles of dem::History in a record, in this order: all but its age and the energy its springs
/// hold, which follows from them (detail::held_energy). Without it a record is 80 bytes instead of 88, and
/// the pair loop reads fewer lines (docs/performance.md).
enum HistoryField : int {
  kShearX,
  kShearY,
  kShearZ,
  kNormalX,
  kNormalY,
  kNormalZ,
  kRollX,
  kRollY,
  kRollZ,
  kTwist,
  kHistoryDoubles
};

struct ContactArrays {
  HugeVector<std::uint32_t> a, b;  // body indices: a local, b local or a ghost; id_a < id_b
  HugeVector<double> records;      // kHistoryDoubles per pair; pair k's at position slot[k]
  HugeVector<std::uint32_t> slot;  // a permutation of [0, size())
  HugeVector<std::uint32_t> age;   // steps in contact (0: not touching)
  /// A pair not in contact cannot touch before the bodies' travel since the rebuild (Ssdem::travel_)
  /// reaches wake: until then the sweep skips it (its gap, at the step it was last tested, marked ahead of
  /// the travel then). 0 for a new pair: tested at once.
  HugeVector<double> wake;

  [[nodiscard]] std::size_t size() const { return a.size(); }
  void clear() { resize(0); }
  /// Pairs [0, min(n, size())) keep their histories; the records return to pair order.
  void resize(std::size_t n) {
    if (std::min(n, size()) > 0) {  // nothing kept: nothing to move
      std::vector<std::uint32_t> in_order(size());
      std::iota(in_order.begin(), in_order.end(), 0u);
      place_records(in_order);
    }
    a.resize(n), b.resize(n), age.resize(n), slot.resize(n), wake.resize(n);
    std::iota(slot.begin(), slot.end(), 0u);
    records.resize(n * kHistoryDoubles);
  }
  /// The records of the pairs in contact (age > 0) first, in pair order, then the others'.
  void arrange() {
    std::size_t n_touching = 0;
    place_records(contacts_first(n_touching));
  }
  /// arrange() where every pair apart (age 0) holds an empty history, as between the pair passes (a
  /// contact that ends is cleared): only the contacts' records move, through a copy of them alone, and
  /// the pairs apart take the free positions in pair order, all zero. The same slots and histories as
  /// arrange(), for a fraction of its time (its cycles visit every record, at random). On all threads: the
  /// sweep waits for it (every ~45 steps at 10^5 spheres; docs/performance.md).
  void arrange_contacts() {
    std::size_t n_touching = 0;
    const std::vector<std::uint32_t> place = contacts_first(n_touching);
    moving_.resize(n_touching * kHistoryDoubles);
    const bool many = size() > 20000;  // else not worth a team
#pragma omp parallel for schedule(static) if (many)
    for (std::size_t k = 0; k < size(); ++k) {
      if (age[k] == 0) continue;
      double* r = at(slot[k]);
      std::copy_n(r, kHistoryDoubles, moving_.data() + std::size_t{place[k]} * kHistoryDoubles);
      if (slot[k] >= n_touching) std::fill_n(r, kHistoryDoubles, 0.0);  // freed for a pair apart
    }
#pragma omp parallel for schedule(static) if (many)
    for (std::size_t i = 0; i < moving_.size(); ++i) records[i] = moving_[i];
    slot.assign(place.begin(), place.end());
  }
  [[nodiscard]] double* record(std::size_t k) {
    return at(slot[k]);
  }
  [[nodiscard]] const double* record(std::size_t k) const {
    return at(slot[k]);
  }

  /// Pair k's history, but for its energy (left 0: see HistoryField).
  [[nodiscard]] dem::History history(std::size_t k) const {
    const double* r = record(k);
    dem::History h;
    h.shear = Vec3(r[kShearX], r[kShearY], r[kShearZ]);
    h.normal_old = Vec3(r[kNormalX], r[kNormalY], r[kNormalZ]);
    h.roll = Vec3(r[kRollX], r[kRollY], r[kRollZ]);
    h.twist = r[kTwist];
    h.age = age[k];
    return h;
  }
  /// Keeps all of h but its energy.
  void set_history(std::size_t k, const dem::History& h) {
    double* r = record(k);
    r[kShearX] = h.shear.x(), r[kShearY] = h.shear.y(), r[kShearZ] = h.shear.z();
    r[kNormalX] = h.normal_old.x(), r[kNormalY] = h.normal_old.y(), r[kNormalZ] = h.normal_old.z();
    r[kRollX] = h.roll.x(), r[kRollY] = h.roll.y(), r[kRollZ] = h.roll.z();
    r[kTwist] = h.twist;
    age[k] = h.age;
  }

 private:
  /// Each pair's position with the contacts' (age > 0) first, in pair order, then the others', in pair
  /// order; n_touching set to the contacts' count.
  [[nodiscard]] std::vector<std::uint32_t> contacts_first(std::size_t& n_touching) const {
    n_touching = 0;
    for (std::size_t k = 0; k < size(); ++k) n_touching += age[k] > 0;
    std::vector<std::uint32_t> place(size());
    std::uint32_t next_touching = 0, next_apart = static_cast<std::uint32_t>(n_touching);
    for (std::size_t k = 0; k < size(); ++k) place[k] = age[k] > 0 ? next_touching++ : next_apart++;
    return place;
  }
  HugeVector<double> moving_;  // arrange_contacts()'s copy of the contacts' records, kept for its next call
  double* at(std::size_t position) {
    return records.data() + position * kHistoryDoubles;
  }
  [[nodiscard]] const double* at(std::size_t position) const {
    return records.data() + position * kHistoryDoubles;
  }
  /// Moves pair k's record to position place[k] (a permutation), in place, one cycle at a time: a
  /// second copy of the records would double their memory at every rebuild.
  void place_records(const std::vector<std::uint32_t>& place) {
    std::vector<std::uint32_t> destination(size());  // of the record now at each position
    for (std::size_t k = 0; k < size(); ++k) destination[slot[k]] = place[k];
    std::vector<bool> moved(size());
    double carried[kHistoryDoubles];
    for (std::size_t start = 0; start < size(); ++start) {
      if (moved[start]) continue;
      std::copy_n(at(start), kHistoryDoubles, carried);
      std::size_t p = start;
      do {  // the record from p goes to its destination; the one found there is carried on
        const std::size_t q = destination[p];
        std::swap_ranges(carried, carried + kHistoryDoubles, at(q));
        moved[p] = true;
        p = q;
      } while (p != start);
    }
    slot.assign(place.begin(), place.end());
  }
};

}  // namespace gravel::contact

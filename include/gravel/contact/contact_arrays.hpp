// contact: the candidate pairs and their histories. The pair indices are arrays of their own (the narrow
// phase streams through them); a pair's history is one record of consecutive doubles, because the pair
// loop reaches the touching pairs by index: one or two cache lines per pair instead of one per field
// (measured at 10^5 spheres, where the histories no longer fit in the cache).
#pragma once

#include <cstdint>
#include <vector>

#include "gravel/dem/pair_force.hpp"

namespace gravel::contact {

/// The doubles of dem::History (all but its age) in a record, in this order.
enum HistoryField : int {
  kShearX, kShearY, kShearZ, kNormalX, kNormalY, kNormalZ, kRollX, kRollY, kRollZ, kTwist, kEnergy,
  kHistoryDoubles
};

struct ContactArrays {
  std::vector<std::uint32_t> a, b;  // body indices: a local, b local or a ghost; id_a < id_b
  std::vector<double> records;      // kHistoryDoubles per pair
  std::vector<std::uint32_t> age;   // steps in contact (0: not touching)

  [[nodiscard]] std::size_t size() const { return a.size(); }
  void clear() { resize(0); }
  void resize(std::size_t n) {
    a.resize(n), b.resize(n), age.resize(n);
    records.resize(n * kHistoryDoubles);
  }
  [[nodiscard]] double* record(std::size_t k) { return records.data() + k * kHistoryDoubles; }
  [[nodiscard]] const double* record(std::size_t k) const { return records.data() + k * kHistoryDoubles; }
  [[nodiscard]] double energy(std::size_t k) const { return record(k)[kEnergy]; }

  [[nodiscard]] dem::History history(std::size_t k) const {
    const double* r = record(k);
    dem::History h;
    h.shear = Vec3(r[kShearX], r[kShearY], r[kShearZ]);
    h.normal_old = Vec3(r[kNormalX], r[kNormalY], r[kNormalZ]);
    h.roll = Vec3(r[kRollX], r[kRollY], r[kRollZ]);
    h.twist = r[kTwist];
    h.energy = r[kEnergy];
    h.age = age[k];
    return h;
  }
  void set_history(std::size_t k, const dem::History& h) {
    double* r = record(k);
    r[kShearX] = h.shear.x(), r[kShearY] = h.shear.y(), r[kShearZ] = h.shear.z();
    r[kNormalX] = h.normal_old.x(), r[kNormalY] = h.normal_old.y(), r[kNormalZ] = h.normal_old.z();
    r[kRollX] = h.roll.x(), r[kRollY] = h.roll.y(), r[kRollZ] = h.roll.z();
    r[kTwist] = h.twist, r[kEnergy] = h.energy;
    age[k] = h.age;
  }
};

}  // namespace gravel::contact

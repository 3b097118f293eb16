// contact: the bodies a contact pass works on — this rank's particles followed by ghosts of other ranks —
// with the state the contact law needs, one record per body so a pair touches two records.
#pragma once

#include <cstdint>
#include <vector>

#include "gravel/core/huge_pages.hpp"
#include "gravel/core/vec3.hpp"
#include "gravel/parallel/communicator.hpp"

namespace gravel::contact {

/// What a pair needs of one body (PHYSICS.md §1: velocities and spins are the predicted ones). Two whole
/// cache lines: the first holds all the touch test reads (and the velocity and mass), so a candidate
/// costs one line per body; 14 doubles unpadded would straddle three lines for half the bodies.
struct alignas(64) BodyState {
  Vec3 position;                  // m
  double radius;                  // m
  Vec3 velocity;                  // m/s, predicted: v_n + dt a_n
  double mass;                    // kg
  Vec3 spin;                      // rad/s, predicted
  Vec3 half_spin;                 // rad/s, omega_{n+1/2}: drove the last drift (transports the springs)
  double unused[2] = {0.0, 0.0};  // pads the record to two lines
};
/// The pair kernel reads bodies as this many consecutive doubles (pair_kernel.inc), fields in the order
/// above.
inline constexpr int kBodyDoubles = 16;
static_assert(sizeof(BodyState) == kBodyDoubles * sizeof(double));

/// Force and torque on one body, summed over its contacts.
struct Load {
  Vec3 force = Vec3::Zero();
  Vec3 torque = Vec3::Zero();
  Load& operator+=(const Load& o) {
    force += o.force;
    torque += o.torque;
    return *this;
  }
};

/// A side of a pair whose force one thread of the sweep leaves to be added after it (evaluate.cpp): the
/// body's first pairs fell to an earlier thread, and its sum must go on from that one's, in pair order.
struct DeferredLoad {
  std::uint32_t body;
  bool is_b;  // the pair's b: its force is subtracted (as in the sweep, for the same bits)
  Load load;  // the force on the pair's a, and this side's torque
  void add_to(Load& sum) const {
    if (is_b)
      sum.force -= load.force;
    else
      sum.force += load.force;
    sum.torque += load.torque;
  }
};

/// Sums over a run of touching pairs (one call of the pair kernel), each in pair order.
struct PairTotals {
  double dissipated = 0.0;  // J this step
  double stored = 0.0;      // J in the springs afterwards
  double ratio = 0.0;       // the largest overlap / smaller radius
  std::size_t deepest = 0;  // its position in the touching list (the first of equals); the run's end if
                            // no overlap is > 0
};

/// What a sweep over candidate pairs found besides its forces and sums.
struct SweepResult {
  std::size_t touching = 0;  // candidates in contact
  std::size_t tested = 0;    // candidates tested (the others' wakes lay ahead of the travel)
  std::size_t started = 0;   // contacts that began (apart at the last test, touching now)
  double ended = 0.0;        // J: what the springs of the contacts that ended held
};

struct Bodies {
  std::size_t n_local = 0;  // [0, n_local): this rank's particles; the rest are ghosts
  std::vector<std::uint64_t> id;
  HugeVector<BodyState> state;

  [[nodiscard]] std::size_t size() const { return id.size(); }
};

}  // namespace gravel::contact

namespace gravel::parallel {
// Both travel as plain doubles.
template <>
struct Elements<contact::BodyState> {
  using scalar = double;
  static constexpr int count = sizeof(contact::BodyState) / sizeof(double);
};
template <>
struct Elements<contact::Load> {
  using scalar = double;
  static constexpr int count = 6;
};
}  // namespace gravel::parallel

// merge (internal): the energy one step's merges take from the particles' kinetic and potential energy, as
// the leapfrog sees it. Within a kick-drift-kick step, merging two bodies at time t of
// the drift ends the step in the same state as merging them at its start (their centre of mass moves at
// the mid-step velocity either way, and the orbital angular momentum mu r x u does not change along the
// drift); only the opening kick of the other bodies differs, by the acceleration the merge would have
// changed. So the step's merges are counted where the leapfrog's energy is defined, at the step's start:
//   - the change of K + W of the merged configuration at that instant (exact, Newtonian, O(N) per merge),
//     the merged body's spin being the one it has at the end (its orbital part mu r x u at the mid-step
//     velocities);
//   - plus the change of the leapfrog's conserved modified energy, h^2 [v.U''.v / 12 - sum m |a|^2 / 24]
//     (Hairer, Lubich & Wanner, Geometric Numerical Integration, IX.3), without which a merging pair's
//     energy at contact is off by ~(h/T)^2 of its binding, T = sqrt(r^3 / GM), and stays so;
//   - plus the other bodies' energy change from their opening kick having seen the unmerged bodies.
// Counted at the merge's own instant instead, the ledger drifts by 1e-4 of the total energy in a collapse
// at a step of T/120. A bounce is counted alike: each of its bodies then follows the drift of another
// start, x(t) - t v' at the velocity it bounced to, and the ledger moves it there (the change of K + W and
// of the h^2 terms), so that a body that bounces and then merges in one step is counted once.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gravel/core/vec3.hpp"
#include "gravel/merge/merge.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::merge::detail {

class MergeLedger {
 public:
  /// The step's start from the drift's particles: positions at the start, mid-step velocities and the
  /// opening kick's accelerations; dt is the whole step.
  MergeLedger(const particles::ParticleSet& p, double dt, double G);

  /// Rows lo and hi (both in the step, not yet merged in `p`) merge into `merged`, which takes row lo.
  /// Recorded: the sums over the other bodies are done at the end, several merges in one pass.
  void merge(const particles::ParticleSet& p, std::uint32_t lo, std::uint32_t hi, const Body& merged);

  /// Rows lo and hi (not yet changed in `p`) bounce at time t of the drift into `a` and `b` (at their
  /// positions of time t), losing `dissipated` of kinetic energy: each now follows the path of another
  /// start, x(t) - t v', which the ledger moves it to if it merges in the step (with a body that merges,
  /// directly or through further collisions), so that it is counted once; otherwise the bounce counts
  /// as its kinetic loss.
  void bounce(const particles::ParticleSet& p, std::uint32_t lo, std::uint32_t hi, const Body& a,
              const Body& b, double t, double dissipated);

  /// Once, at the drift's end: the energy taken [J] (K + W before less after) by the merges; `p` holds
  /// the survivors' drift velocities and opening-kick accelerations (a merged body's mass-weighted).
  [[nodiscard]] double energy_taken(const particles::ParticleSet& p, std::span<const std::uint8_t> alive);

 private:
  double h_, G_;
  // Columns (merge_ledger_kernel.hpp): position and velocity at the step's start (a merged body: its
  // parts' centre of mass), the acceleration the merges so far would have changed there, and the mass
  // (0 once merged into another).
  std::vector<double> x_, y_, z_, vx_, vy_, vz_, dax_, day_, daz_, mass_;
  double force_before_ = 0.0;     // sum m |a|^2 at the start
  double modified_change_ = 0.0;  // of K + W + h^2 v.U''.v / 12, merged less unmerged, at the start
  /// A merge of rows lo and hi into lo, or (lo == hi) a body's start moved to x, v by a bounce with the
  /// body in row `partner` (the pair's two moves; the first holds the bounce's kinetic loss).
  struct Event {
    std::uint32_t lo, hi, partner;
    Vec3 x = Vec3::Zero(), v = Vec3::Zero();
    double spin_change = 0.0;  // of the spin energy
    double dissipated = 0.0;   // a bounce's first move: its kinetic loss at its time
  };
  std::vector<Event> events_;  // in the order done

  /// Drops the bounces among bodies that merge in no way in the step; returns their kinetic loss.
  double keep_the_merging_groups(std::size_t n);

  void replay(std::size_t first, std::size_t last);
};

}  // namespace gravel::merge::detail

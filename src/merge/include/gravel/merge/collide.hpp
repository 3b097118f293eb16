// merge: one step's drift of hard spheres with its collisions (PHYSICS.md §3.1): every pair whose spheres
// meet before the end of the drift is found, the collisions are resolved in time order, and after each one
// the bodies it changed are searched again, so that chained and simultaneous collisions in one step are all
// found. One rank's spheres; the order of events is by (time, ids), not by storage order.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gravel/merge/hard_sphere.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::merge {

/// Spheres that already overlap when the drift begins (pkdgrav's iOverlapOption).
enum class OverlapPolicy : std::uint8_t {
  error,       // PhysicsError naming the pair
  merge,       // merged at the start of the drift, whatever the outcome rule
  push_apart,  // moved apart to touching along the line of centres, the centre of mass kept
};

struct CollideParams {
  OutcomeRule outcomes;
  Restitution restitution;  // its elastic_below is set per collision from elastic_below_escape
  /// A bounce slower along the line of centres than this multiple of the pair's escape speed is elastic
  /// (Restitution::elastic_below): resting contact in a self-gravitating pile.
  double elastic_below_escape = 1.0;
  OverlapPolicy overlap = OverlapPolicy::error;
  double G = 0.0;                             // for the escape speed and the spin check
  std::int64_t max_bounces_per_step = 10000;  // per body; more is an error (an inelastic collapse)
};

/// One collision, as merges.csv and the diagnostics report it.
struct CollisionEvent {
  double time = 0.0;                 // into the drift [s]
  std::uint64_t id_a = 0, id_b = 0;  // id_a < id_b; a merge keeps id_a
  double mass_a = 0.0, mass_b = 0.0;
  double speed = 0.0, escape_speed = 0.0;
  Outcome outcome = Outcome::bounce;
  bool overlapped = false;  // a merge of overlapping spheres (given so, or grown into by a merge)
  double dissipated = 0.0;  // kinetic energy lost (translation and spin) at the collision's time [J]
};

struct CollideReport {
  std::vector<CollisionEvent> events;  // in the order resolved (time, then ids)
  std::size_t merges = 0, bounces = 0;
  std::size_t pushed_apart = 0;    // overlapping pairs moved apart before the drift (OverlapPolicy)
  double dissipated = 0.0;         // kinetic energy lost [J], the events' sum
  double bounce_dissipated = 0.0;  // of it in the bounces, where no merge may happen [J]
  /// What the step's collisions took from the particles' kinetic plus potential energy as the leapfrog
  /// counts it [J], the energy ledger's figure: where merges may happen, every collision counted at the
  /// step's start (merge_ledger.hpp); in bounces alone, their kinetic loss at their time.
  double energy_taken = 0.0;
  double search_seconds = 0.0;   // the swept balls into the grid and the first predictions
  double ledger_seconds = 0.0;   // the merges' energy ledger (merge_ledger.hpp): O(N) per merge
  double resolve_seconds = 0.0;  // the events, their re-predictions, and the final drift
};

/// Drifts `p` by dt (x += dt v) with its collisions: each pair that touches within the drift, approaching,
/// is moved to contact, bounced or merged, and drifted on from there with its new velocities. A merged
/// body that has grown into a neighbour takes it in at once (a merge, whatever the outcome rule). A merged
/// body keeps the lower id and that particle's other columns (a merge's product takes the heavier part's
/// colour); the absorbed particle is erased. Spins must be allocated. Mass, momentum and angular momentum
/// (orbit + spin about any point) are kept to round-off. Throws PhysicsError for an overlap at the start
/// (policy error) or a body that bounces more than max_bounces_per_step times.
CollideReport drift_and_collide(particles::ParticleSet& p, double dt, const CollideParams& params);

}  // namespace gravel::merge

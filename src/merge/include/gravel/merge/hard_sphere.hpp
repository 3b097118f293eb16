// merge: hard-sphere collisions of two spheres — when they touch, and what comes of it: a bounce with
// normal and tangential restitution, or a perfect merge unless it is too fast or would spin beyond breakup
// (PHYSICS.md §3.1-3.3, pkdgrav's collision.c). Pure functions of two bodies; the search and the time
// order of a step's collisions are in collide.hpp.
#pragma once

#include "gravel/merge/merge.hpp"

namespace gravel::merge {

/// The smallest t >= 0 at which two spheres moving in straight lines touch: |r + v t| = reach, with
/// r = x_b - x_a, v = v_b - v_a and reach = R_a + R_b. Only for approaching pairs (r.v < 0); +infinity
/// when they never touch (receding, parallel, or passing by). Pairs that already overlap give 0.
[[nodiscard]] double time_of_impact(const Vec3& r, const Vec3& v, double reach);

/// Restitution of a bounce: eps_n of the normal relative speed, eps_t of the tangential speed of the
/// contact points (1: smooth, -1: perfectly rough); each in [-1, 1], eps_n in [0, 1].
struct Restitution {
  double eps_n = 1.0;
  double eps_t = 1.0;
  /// Below this normal approach speed [m/s] a bounce is elastic in the normal direction (eps_n = 1): the
  /// spheres of a pile coming to rest then bounce on at that speed instead of ever more often at ever
  /// smaller speeds, an inelastic collapse that never ends within a step (pkdgrav's minimum speed).
  double elastic_below = 0.0;
};

/// pkdgrav's rough-sphere bounce (PHYSICS.md §3.2) of two touching spheres a, b that approach: the contact
/// points' relative velocity u goes to -eps_n u_n + eps_t u_t; linear momentum and the angular momentum
/// about any point (orbit + spin, I = 2/5 m R^2) are kept. Positions are not moved.
void bounce(Body& a, Body& b, const Restitution& restitution);

/// What a collision may become (the [contacts.hard_sphere] outcomes).
struct OutcomeRule {
  bool merge = true;
  bool bounce = false;
  /// Merge only at a relative speed <= merge_limit * v_esc, v_esc^2 = 2 G (m_a + m_b) / (R_a + R_b);
  /// a negative value is an absolute speed limit [m/s], |merge_limit|. Ignored when only merging.
  double merge_limit = 1.0;
  /// With bounces allowed: a merge whose product would spin beyond breakup (w^2 > G M / R^3) bounces.
  bool spin_check = true;
  double density = 0.0;  // of a merged body [kg/m^3]; 0 keeps the volume (merge_pair)
};

enum class Outcome { merge, bounce };

struct Decision {
  Outcome outcome = Outcome::bounce;
  double speed = 0.0;           // |v_b - v_a| at contact [m/s]
  double escape_speed = 0.0;    // mutual v_esc [m/s]
  bool too_fast = false;        // the speed test refused the merge
  bool spins_too_fast = false;  // the spin check refused the merge
};

/// The outcome of the collision of touching spheres a and b (gravitational constant G).
[[nodiscard]] Decision decide(const Body& a, const Body& b, const OutcomeRule& rule, double G);

/// Kinetic energy of a body, translation and spin [J].
[[nodiscard]] double kinetic_energy(const Body& b);

}  // namespace gravel::merge

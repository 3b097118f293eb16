// handoff: a ball of equal spheres settled under its own gravity with our SSDEM (PHYSICS.md §2, §7.2), the
// raw material of the "settled" aggregate. Single rank (threads inside the contact and gravity modules),
// deterministic. Knows nothing of shapes, SPH particles or carving (aggregate.cpp does that).
#pragma once

#include <cstdint>

#include "gravel/config/keys.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::handoff {

/// The settling run, in its own units: sphere radius 1, grain density 1, G = 1 (the result is scale-free).
struct SettleParams {
  std::int64_t n = 0;                   // spheres; >= 100
  double cloud_packing_fraction = 0.5;  // the loose, overlap-free start (ic::sphere_cloud), in (0, 0.6]
  // Friction (PHYSICS.md §2.3-2.4): what decides phi; the dashpots only decide how fast it comes to rest.
  double mu_s = config::keys::handoff_aggregate["mu_s"].number;
  double mu_r = config::keys::handoff_aggregate["mu_r"].number;
  double mu_t = 0.0;
  double beta = 0.5;
  double eps_n = config::keys::handoff_aggregate["eps_n"]
                     .number;  // strong normal damping: the pile comes to rest in few bounces
  double eps_t = 0.3;
  double max_overlap = 0.01;       // of a radius, at the pile's gravitational pressure (§2.8 static rule)
  double steps_per_contact = 20;   // dt = contact duration / this (§2.8: 10-20 minimum)
  double damping_time = 0.25;      // drag: velocities and spins decay by e in this many free-fall times
  double kinetic_fraction = 1e-6;  // settled: kinetic energy below this fraction of its peak
  std::int64_t max_steps =
      config::keys::handoff_aggregate["settle_max_steps"].integer;  // then stop and report not settled
};

struct SettleReport {
  bool settled = false;  // the kinetic energy fell below kinetic_fraction of its peak
  std::int64_t steps = 0;
  double dt = 0.0;            // settle time units
  double damping_time = 0.0;  // settle time units
  double k_n = 0.0;
  double peak_kinetic = 0.0;     // translation + spin
  double final_kinetic = 0.0;    // at the last step
  double largest_overlap = 0.0;  // / radius, over every step
  double rest_overlap = 0.0;     // / radius: the largest overlap at rest
  int push_sweeps = 0;           // sweeps that pushed the overlapping pairs apart (-1: did not finish)
  int push_lists = 0;            // pair lists the push built (a new one when a sphere moved 0.05)
  double expansion = 1.0;        // a position scaling after that if overlaps were left (1: none)
  double outer_radius = 0.0;     // R_out: 2^(1/3) x the median centre distance (the ball's radius if
                                 // it were uniform; robust against a few spheres rolled off the top)
  double interior_radius = 0.0;  // R_out - skin: the part with the bulk packing fraction
  double interior_packing_fraction = 0.0;  // exact sphere volume inside the interior ball / its volume
  double rest_packing_fraction = 0.0;      // the same at rest, before the overlaps were removed (overlap
                                           // volumes counted twice: ~1e-4 at 2 % overlaps)
  std::uint64_t rebuilds = 0;              // of the contacts' pair list
  double cloud_seconds = 0.0;              // the start (ic::sphere_cloud)
  double contact_seconds = 0.0;            // broad phase and pair loop
  double gravity_seconds = 0.0;
  double push_seconds = 0.0;  // removing the overlaps left at rest
  double seconds = 0.0;
};

struct SettledBall {
  /// Equal spheres of radius 1 (mass 4/3 pi), centre of mass at the origin, at rest (velocities, spins
  /// zero), no two overlapping; ids 0..n-1 by increasing distance from the centre (ties by position).
  particles::ParticleSet particles;
  SettleReport report;
};

/// Surface skin [radii] left out of the interior: the top layer of a settled pile is looser and uneven
/// over about one diameter; 3 radii keeps the carve clear of it.
inline constexpr double kSettleSkin = 3.0;

/// Settles p.n equal spheres into a self-gravitating ball (PHYSICS.md §7.2, what pkdgrav users do with
/// rpg + pkdgrav). The start is ic::sphere_cloud at cloud_packing_fraction (no overlaps, at rest).
/// Gravity: the tree ([gravity] defaults but quadrupole), refreshed every 10 steps and held in between (the
/// field changes on the free-fall time, hundreds of steps; a tree costs more than a contact pass). Contacts:
/// our SSDEM with k_n from the static rule of PHYSICS.md §2.8, k_n = phi rho g H R / max_overlap with g the
/// surface gravity and H the radius of the settled ball (phi = 0.6 assumed), dt = contact duration /
/// steps_per_contact. A drag multiplies velocities and spins by exp(-dt / (damping_time t_ff)) each step:
/// without it, grains on the surface of a weakly bound pile roll and spin for 10^5 steps with moderate
/// friction (the kinetic energy stalls near 1e-3 of its peak, as tests/validation/ssdem_rubble_pile_test
/// found); with it the collapse is a little slower than free fall and every friction comes to rest. The
/// structure is still made by the contacts: the drag never stops a grain the contacts would move.
/// Stepped with kick-drift-kick until the kinetic energy (with spins) is below kinetic_fraction of its
/// peak, checked every step, or max_steps (then report.settled is false; the ball is still returned).
/// The overlaps left at rest (~2 % of a radius at the centre, up to ~5 % on force chains) are removed by
/// pushing each overlapping pair apart by its overlap, in sweeps over a pair list that is rebuilt as the
/// spheres move, until none is left. Unloading the contacts dilates the ball a little, the same at any
/// size: interior phi 0.648-0.651 at rest, 0.639-0.640 after, from 4,000 to 131,000 spheres. (Should the
/// sweeps not finish, the overlaps left are removed by scaling all positions about the centre of mass by
/// 2 / (2 - x_max): report.expansion, 1 in every measured run.)
/// Throws ConfigError (naming the handoff.aggregate key) for invalid parameters; PhysicsError if the
/// contact guards trip (an overlap above half a radius).
[[nodiscard]] SettledBall settle_ball(const SettleParams& p, std::uint64_t seed);

}  // namespace gravel::handoff

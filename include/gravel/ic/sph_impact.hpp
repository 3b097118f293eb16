// ic: a synthetic SPH end state of a cratering impact — a deterministic stand-in for a miluphcuda or SWIFT
// run, to test and benchmark the handoff without one. No I/O, no MPI.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "gravel/core/vec3.hpp"
#include "gravel/ic/sph_state.hpp"

namespace gravel::ic {

/// Material ids of the synthetic state (miluphcuda numbers its materials from 0).
inline constexpr std::int32_t kTargetMaterial = 0;
inline constexpr std::int32_t kImpactorMaterial = 1;

struct SphImpact {
  std::uint64_t n = 400000;            // SPH particles, core and ejecta
  double core_radius = 25e3;           // m: radius of the undeformed core sphere
  double density = 2700.0;             // kg/m^3: mean SPH density (basalt)
  double ejecta_fraction = 0.05;       // share of the particles in the ejecta, [0, 0.5]
  double slow_ejecta_fraction = 0.1;   // share of the ejecta that is slow, near the surface, [0, 1]
  double max_ejecta_speed = 1000.0;    // m/s: fastest ejecta (> 3 escape speeds)
  double spin_period = 6.0 * 3600.0;   // s: rigid rotation of the core; 0 = none
  double expansion_speed = 1.0;        // m/s: radial expansion speed at the core radius, >= 0
  double age = 120.0;                  // s since the impact: how far the ejecta have flown
  double smoothing_factor = 1.5;       // smoothing length / lattice spacing, [1.2, 2]
};

/// The core's surface: the sphere of radius R deformed by low-order zonal harmonics about random axes,
///   r_s(u) = R (1 + sum_k a_k P_{l_k}(u . e_k)),   (l, |a|) = (2, 0.12), (2, 0.06), (3, 0.07), (4, 0.03),
/// with 1 - sum |a_k| = 0.72 > 0, so r_s is single-valued and positive; minus spherical bites (craters)
/// of centre c_j and radius b_j. craters[0] is the impact crater (b = 0.45 R, 45 % of b deep), craters[1]
/// an older one (b = 0.25 R, 30 % of b deep) more than 90 degrees away.
struct CoreShape {
  struct Lobe {
    int degree = 2;
    double amplitude = 0.0;
    Vec3 axis = Vec3::UnitZ();
  };
  struct Crater {
    Vec3 centre = Vec3::Zero();
    double radius = 0.0;
  };
  double radius = 1.0;  // m: R
  std::vector<Lobe> lobes;
  std::vector<Crater> craters;

  /// r_s(direction) [m]; `direction` need not be normalised (nonzero).
  [[nodiscard]] double surface_radius(const Vec3& direction) const noexcept;
  /// max(|x| - r_s(x), max_j (b_j - |x - c_j|)) [m]: < 0 inside the core; roughly the distance to the
  /// surface outside it (never more than the radial distance to the undented surface or the bowls).
  [[nodiscard]] double level(const Vec3& x) const noexcept;
  [[nodiscard]] bool contains(const Vec3& x) const noexcept { return level(x) < 0.0; }
};

/// One piece of the state: rows [first, first + count). `bound`: on a bound orbit about the core as a
/// whole (two-body test of its centre of mass against the core's); the core itself is bound, the spray is
/// not (some of its slow particles are, one by one).
struct SphComponent {
  enum class Kind : std::uint8_t { core, sheet, clump, group, spray };
  Kind kind = Kind::core;
  std::size_t first = 0;
  std::size_t count = 0;
  bool bound = false;
};

struct SphImpactState {
  SphState state;  // rows [0, n_core) the core, then the ejecta
  std::uint64_t n_core = 0;
  std::uint64_t n_ejecta = 0;  // n_fast + n_slow
  std::uint64_t n_slow = 0;    // the slow near-surface ejecta, rows [n - n_slow, n)
  double spacing = 0.0;        // m: lattice spacing d; every particle has mass density * d^3
  double escape_speed = 0.0;   // m/s: sqrt(2 G M_core / R_eq), R_eq the core's equal-volume radius
  CoreShape shape;
  /// What was made, for tests of the handoff: the core first, then the ejecta (the spray), every row in
  /// exactly one, in row order; empty ones left out.
  std::vector<SphComponent> components;
};

/// A deterministic function of (parameters, seed); the same on every machine. Construction:
///  1. Shape: lobes and craters drawn from the seed (CoreShape).
///  2. Core: a simple cubic lattice of spacing d through the origin, the sites inside the shape; d is
///     adjusted (Newton on the count ~ V / d^3) until at least n_core = n - n_ejecta sites are inside, and
///     the extra sites nearest the surface (largest level) are dropped, so the filled volume is the shape's
///     volume to a fraction of a lattice layer. Each site is jittered by up to 0.12 d per axis. Mass
///     density * d^3 (equal masses, as an SPH run set up on a lattice); density rho0 (1 - 0.05 D)
///     (1 + 0.01 N(0,1)); smoothing length f d (1 + 0.02 N(0,1)); material 0, except 50 % of the particles
///     within 0.15 b of the impact crater's bowl, which are impactor material (1); damage
///     D = exp(-(|x - c_0| - b_0) / (0.3 R)) clipped to [0, 1] (1 at the bowl).
///     Velocity: rigid rotation about an axis drawn from the seed, omega = 2 pi / spin_period, plus
///     homologous expansion expansion_speed x / R, plus 0.02 m/s noise — slower than the escape speed.
///  3. Fast ejecta (n_ejecta - n_slow): four jets whose axes lean 10-35 degrees from the impact crater's
///     normal, each a cone of half-angle 8-15 degrees. A particle leaves a point of the crater bowl (within
///     half the rim radius of the crater's axis) at time t_l in [0, age / 2] with a speed from the
///     truncated power law N(>v) ~ v^-1.2 on [1.5 v_esc, max_ejecta_speed] (cratering ejecta scaling,
///     Housen & Holsapple 2011, exponent 3 mu with mu ~ 0.4 [M]), so the speeds span more than a decade;
///     it sits at launch + (3 d + v (age - t_l)) along its direction, velocity = core velocity at launch
///     + v direction (ballistic, no gravity). 30 % are impactor material; damage 1.
///  4. Slow ejecta (slow_ejecta_fraction of the ejecta): a conical curtain, launched from the bowl within
///     0.9 rim radii of the axis, within 8 degrees of a direction leaning 25-50 degrees from the normal
///     away from the axis, at 0.3-1.2 v_esc (some bound, some not), 3-8 d above the launch point plus
///     their flight. They test the boundness half of the core/ejecta split.
///  5. Spacing: a drawn ejecta position is redrawn if it is closer than 2.5 d to the core's surface
///     (level < 2.5 d; so a friends-of-friends linking length of 1.5-2 d keeps it out of the core's group)
///     or closer than 1.3 d to an ejecta particle already placed — an SPH code keeps its particles about a
///     spacing apart, expanding ejecta spread further, and equal-volume spheres at rho0 (radius 0.62 d)
///     then do not overlap. The redraws thin out the slowest jet ejecta, which crowd near the crater (at
///     the defaults ~14 % of the fast ones stay below 100 m/s instead of ~60 %). If 100000 redraws find no place, ConfigError (too many ejecta for the room
///     that `age` gives them; the defaults leave ample room at every n).
///  6. What an SPH code would report for the thinned ejecta: smoothing length at the cap h_max = 2 d that
///     SPH codes put on h (below the 2.5 d clearance), and density the SPH sum sum_j m W(r_ij, h_max)
///     over every particle (cubic spline, support 2 h_max) — below rho0, m W(0, h_max) = m / (pi h_max^3)
///     for an isolated one; then h = min(h_max, smoothing_factor (m / rho)^(1/3)).
/// Throws ConfigError "sph_impact.<key> must be ..." for invalid parameters (n < 1000 among them).
[[nodiscard]] SphImpactState sph_impact(const SphImpact& parameters, std::uint64_t seed);

}  // namespace gravel::ic

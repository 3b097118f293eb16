// ic: a synthetic SPH end state of a cratering impact — a deterministic stand-in for a miluphcuda or SWIFT
// run, to test and benchmark the handoff without one. No I/O, no MPI.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "gravel/core/vec3.hpp"
#include "gravel/particles/sph_state.hpp"

namespace gravel::ic {

/// Material ids of the synthetic state (miluphcuda numbers its materials from 0). The sparse style has
/// only the first two; the coherent style gives the target an iron inner core.
inline constexpr std::int32_t kTargetMaterial = 0;    // basalt: the target's mantle
inline constexpr std::int32_t kImpactorMaterial = 1;  // the impactor: lines the crater, ~30 % of the ejecta
inline constexpr std::int32_t kIronMaterial = 2;      // the target's inner core (coherent style)

/// sparse: ejecta all isolated particles, one density, equal masses — the first generator, kept bit for bit.
/// coherent: what real end states hold and the handoff must cope with — three materials, unequal masses,
/// a compressed and damaged core, ejecta sheets at material density that touch the core, bound clumps,
/// small coherent groups, and a sparse spray like the sparse style's ejecta.
enum class SphImpactStyle : std::uint8_t { sparse, coherent };

struct SphImpact {
  std::uint64_t n = 400000;           // SPH particles, core and ejecta
  double core_radius = 25e3;          // m: radius of the undeformed core sphere
  double density = 2700.0;            // kg/m^3: basalt (sparse: mean SPH density; coherent: material 0)
  double ejecta_fraction = 0.05;      // share of the particles in the ejecta (coherent: spray), [0, 0.5]
  double slow_ejecta_fraction = 0.1;  // share of the ejecta (coherent: of the spray) that is slow, [0, 1]
  double max_ejecta_speed = 1000.0;   // m/s: fastest ejecta (> 3 escape speeds)
  double spin_period = 6.0 * 3600.0;  // s: rigid rotation of the core; 0 = none
  double expansion_speed = 1.0;       // m/s: radial expansion speed at the core radius, >= 0
  double age = 120.0;                 // s since the impact: how far the ejecta have flown
  double smoothing_factor = 1.5;      // smoothing length / lattice spacing, [1.2, 2]

  SphImpactStyle style = SphImpactStyle::sparse;
  // The coherent style only (the sparse style ignores them):
  double impactor_density = 1800.0;  // kg/m^3: reference density of material 1
  double iron_density = 7800.0;      // kg/m^3: reference density of material 2
  double iron_core_fraction = 0.35;  // iron where |x| < this x the surface radius along x, [0, 0.6]
  double compression = 0.1;          // central overdensity: x (1 + compression (1 - (r/r_s)^2)), [0, 0.5]
  double mass_spread = 0.2;          // mass rho0 d^3 (1 + mass_spread u), u uniform in [-0.5, 0.5], [0, 1)
  double sheet_fraction = 0.2;       // share of the particles in the ejecta sheets, [0, 0.4]
  std::uint32_t n_sheets = 3;        // [1, 8]
  std::uint32_t sheet_layers = 3;    // particle layers across a sheet, [2, 4]
  double sheet_root_speed = 1.3;     // slowest speed / escape speed at the point nearest the core, [1.1, 3]
  double sheet_tip_speed = 4.0;      // fastest sheet speed / escape_speed, > sheet_root_speed
  double clump_fraction = 0.03;      // share of the particles in each of the three clumps, [0, 0.08]
  std::uint32_t n_groups = 40;       // small coherent groups of 3-40 particles, [0, 200]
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
  particles::SphState state;  // rows [0, n_core) the core, then the ejecta
  std::uint64_t n_core = 0;
  std::uint64_t n_ejecta = 0;  // n - n_core (sparse: n_fast + n_slow; coherent: everything but the core)
  std::uint64_t n_slow = 0;    // the slow near-surface ejecta (coherent: of the spray), rows [n - n_slow, n)
  double spacing = 0.0;        // m: lattice spacing d; a particle has mass about rho0(material) d^3
  double escape_speed = 0.0;   // m/s: sqrt(2 G M_core / R_eq), R_eq = (3 n_core d^3 / (4 pi))^(1/3)
  CoreShape shape;
  /// The core first, then (coherent) the clumps (touching, near, far), the sheets, the groups, and the
  /// spray last; every row in exactly one, in row order; empty ones left out. Sparse: the core, the spray.
  std::vector<SphComponent> components;
};

/// A deterministic function of (parameters, seed); the same on every machine.
///
/// The sparse style. Construction:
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
///     the defaults ~14 % of the fast ones stay below 100 m/s instead of ~60 %). If 100000 redraws find
///     no place, ConfigError (too many ejecta for the room that `age` gives them; the defaults leave
///     ample room at every n).
///  6. What an SPH code would report for the thinned ejecta: smoothing length at the cap h_max = 2 d that
///     SPH codes put on h (below the 2.5 d clearance), and density the SPH sum sum_j m W(r_ij, h_max)
///     over every particle (cubic spline, support 2 h_max) — below rho0, m W(0, h_max) = m / (pi h_max^3)
///     for an isolated one; then h = min(h_max, smoothing_factor (m / rho)^(1/3)).
///
/// The coherent style: the hard cases of real end states (a miluphcuda giant-collision state; a 200 km
/// basalt target hit at 1 km/s handed off 28 % of its particles as ejecta, mostly in sheets). Below,
/// rho0(k) is material k's reference density (density, impactor_density, iron_density), u a uniform
/// deviate in [-0.5, 0.5], N a standard normal one. Every particle has mass rho0 d^3 (1 + mass_spread u)
/// — an SPH code sets up equal volumes, so iron is ~3x heavier than basalt — and all but the spray's
/// have SPH density rho0 C (1 - 0.05 D) (1 + 0.01 N), the smooth local density, not mass / d^3 (C = 1
/// outside the core), and smoothing length f d (1 + 0.02 N). Construction:
///  1. Shape as in the sparse style (the same draws, so the same shape for a seed).
///  2. Counts: n_spray = ejecta_fraction n, the sheets sheet_fraction n (split evenly), each clump
///     clump_fraction n, the groups' sizes drawn in [3, 40]; the core is the rest (at least 40 %).
///  3. Core: the sparse style's lattice (spacing d for n_core sites) and velocities. Material: iron where
///     |x| < iron_core_fraction r_s(x) (an interface inside the body), else impactor within 0.12 b_0 of the
///     impact crater's bowl (a lining), else basalt. C = 1 + compression (1 - min(1, |x|^2 / r_s(x)^2));
///     damage D = max(exp(-(|x - c_0| - b_0) / (0.3 R)), exp(-(r_s(x) - |x|) / (0.05 R))) clipped to [0, 1]
///     — high at the bowl and at the outer surface. M_core, X_core, V_core: its mass, centre of mass and
///     mean velocity; the ejecta's velocities below are relative to V_core.
///  4. Clumps, lattice balls (spacing d, 0.1 d jitter) of clump_fraction n particles, in directions
///     80-100 (touching), 125-150 (near) and 95-120 (far) degrees from the crater's normal, 120 degrees
///     apart about it: the touching clump slid along its direction until its particles' least distance to
///     a core particle is 0.9 d (a friends-of-friends at 1.5 d joins it to the core), the near one until it
///     is 2.2 d (just beyond 1.5 d: a separate group, but close), the far one 0.3 R from the surface.
///     Materials: touching half impactor, half basalt; near iron inside 0.6 of its radius, basalt around;
///     far iron. Damage 0.5 + 0.5 (r / r_clump)^2. Velocity relative to the core: touching co-rotating plus
///     0.1 of the two-body escape speed sqrt(2 G (M_core + m) / distance) outward (at most 0.8 of it in
///     all), near 0.3 of it in a random direction, far 0.6 of it across the line of centres (a bound
///     eccentric orbit); plus its own spin, period 3-6 h about a random axis.
///  5. Sheets: n_sheets sectors of a cone about the crater's normal leaning 35-50 degrees from it, each
///     half the azimuth 2 pi / n_sheets wide, rooted on a circle 2 d outside the crater's rim (moved out
///     while the sector's middle line would drop into the bowl: the lobes raise or lower the surface about
///     the rim by several spacings), starting 3 d below where that middle line meets the core (and 2 d
///     lower at a time until some particle is within 1.2 d of the core); sheet_layers layers d apart
///     across it, rows d apart along it and particles at least d apart along each row (0.06 d jitter), so
///     the material-density spheres of neighbours overlap. A site is dropped if it is inside the core
///     (level < -0.3 d or in the bowl's hollow), within 0.8 d of a core or touching-clump particle or
///     within 2.5 d of anything else; the rows go on outward until the sheet has its share. So each
///     sheet's root lies on the core's surface particles, its nearest 0.8-1.2 d from them. The inner layer
///     (toward the axis) is impactor, the others basalt; damage 1. Speed along the sheet's line, growing
///     linearly from v_root = sheet_root_speed sqrt(2 G M_core / r_min) at its lowest row (r_min its
///     least distance to X_core: every particle unbound) to max(sheet_tip_speed v_esc, 1.5 v_root) at its
///     tip — homologous, as if each row had left a common virtual origin below the root at one time.
///  6. Groups (n_groups): each the lattice sites nearest a point, 3-40 of them, launched like the fast
///     spray (within 0.7 rim radii of the axis, within 30 degrees of the normal, the spray's speed law,
///     flight 0.5-1 age), redrawn unless all its particles are 2.5 d from the surface and from everything
///     placed and its speed is above 1.3 two-body escape speeds; spin of period 0.5-2 h; 30 % of the groups
///     impactor, the rest basalt; damage 1.
///  7. Spray: the sparse style's fast jets and slow curtain (steps 3-5) with n_spray particles (the
///     curtain drawn first: near the crater the sheets and groups leave it the least room), kept 2.5 d
///     from everything coherent as well, and step 6's summation density over every particle, the masses
///     as they are.
/// escape_speed uses M_core as it is. Throws ConfigError "sph_impact.<key> must be ..." for invalid
/// parameters (n < 1000 among them; n < 10000 in the coherent style).
[[nodiscard]] SphImpactState sph_impact(const SphImpact& parameters, std::uint64_t seed);

}  // namespace gravel::ic

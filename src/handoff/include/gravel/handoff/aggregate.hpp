// handoff: the fresh aggregate that replaces the SPH core (PHYSICS.md §5.3 steps 3-4): a sphere packing
// sized so that about n_core centres fall inside the core's Shape, carved by centre, with masses from the
// bulk-density rule. Uses only Shape's public interface (no CGAL); knows nothing of SPH particles,
// velocities or ejecta (the momentum remap is step 5, elsewhere).
#pragma once

#include <cstdint>
#include <limits>
#include <span>

#include "gravel/config/keys.hpp"
#include "gravel/core/vec3.hpp"
#include "gravel/handoff/settle.hpp"
#include "gravel/handoff/shape.hpp"
#include "gravel/ic/random_packing.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::handoff {

/// How the spheres of the aggregate are packed before carving (PHYSICS.md §7.2).
enum class AggregateKind : std::uint8_t {
  hcp,     // the HCP lattice (equal spheres, phi = pi / (3 sqrt 2) / (1 + separation)^3)
  random,  // a random close packing of a periodic cube (ic::random_close_packing), tiled over the shape's box
  settled,  // equal spheres settled under self-gravity with our SSDEM (settle_ball; interior phi
            // 0.639-0.640 at any size with the default start and friction), its interior scaled so that it
            // holds the shape
};

/// Which density is held fixed (PHYSICS.md §5.3 step 4).
enum class BulkDensityRule : std::uint8_t {
  /// (a) mass-consistent with the SPH body: rho_bulk = M_core / V_shape, rho_particle = rho_bulk / phi_eff;
  /// the aggregate keeps the shape's size.
  mass_consistent,
  /// (b) the grains have density grain_density: rho_bulk = phi_eff grain_density, and the aggregate
  /// (positions about its centre of mass, and radii) is scaled by (M_core / (rho_bulk V_shape))^(1/3).
  grain_density,
};

struct AggregateParams {
  AggregateKind kind = AggregateKind::hcp;
  std::int64_t n_core = 0;  // spheres wanted inside the shape (the carve gives this within ~1 %); > 0
  double core_mass = 0.0;   // kg: M_core, the SPH core's mass; > 0. The aggregate's mass is this to round-off
  BulkDensityRule density_rule = BulkDensityRule::mass_consistent;
  double grain_density = 0.0;  // kg/m^3, grain_density rule only; > 0 there

  // hcp
  double hcp_separation = 1e-6;  // relative lattice stretch (ic::HcpLattice::separation), >= 0

  // random
  double packing_fraction = config::keys::handoff_aggregate["packing_fraction"]
                                .number;  // target of the random packing, in (0, 0.7); equal spheres jam at
                                          // ~0.637 (then the jammed packing is used and its phi reported)
  ic::RadiusDistribution radii = ic::RadiiEqual{};  // relative sizes only: the packing is scaled as a whole
  std::int64_t packing_cell = 20000;  // at most this many spheres in the periodic cube that is tiled

  // settled: friction and damping of the settling run (settle.n is set from n_core, see build_aggregate);
  // equal spheres only (radii is not used)
  SettleParams settle;
  std::int64_t settle_max_n =
      config::keys::handoff_aggregate["settle_max_n"]
          .integer;             // refuse (ConfigError) to settle more spheres than this: a bound on
                                // the time, which grows as n^(4/3) (130,942 spheres, the ball for
                                // n_core 50,000 in an ellipsoid 1 : 0.8 : 0.6, took 115 s on 2 cores)
  double settle_margin = 0.02;  // settle this fraction more than the sizing estimate needs

  // sizing: after the first carve, one more with the length scale times (n_carved / n_core)^(1/3) if the
  // count is off by more than count_tolerance (relative)
  bool correct_count = true;
  double count_tolerance = 0.005;
};

struct AggregateReport {
  std::int64_t n_requested = 0;
  std::int64_t n_first_carve = 0;      // carved count with the first, analytic, sizing
  std::int64_t n_carved = 0;           // final count (= particles.size())
  int n_corrections = 0;               // 0 or 1 (settled: up to 3)
  double bulk_packing_fraction = 0.0;  // phi of the packing carved from (lattice value, or the periodic
                                       // packing's exact one)
  double effective_packing_fraction =
      0.0;                              // phi_eff = sum of sphere volumes / shape volume (scale-invariant)
  bool reached_target = true;           // random: the packing reached params.packing_fraction; settled: the
                                        // ball settled (kinetic energy below the threshold) and the carve
                                        // reached n_core without reaching into the ball's surface skin
  std::int64_t n_settled = 0;           // settled: spheres in the settled ball
  double bounding_radius = 0.0;         // settled: m, radius about bounding_centre that holds the shape
  Vec3 bounding_centre = Vec3::Zero();  // settled: m, the centroid of the shape (sampled)
  SettleReport settle;                  // settled: the settling run
  double shape_volume = 0.0;            // m^3: Shape::volume()
  double volume = 0.0;                  // m^3: volume of the aggregate's shape, scale^3 shape_volume
  double scale = 1.0;                   // grain_density rule: length factor applied; 1 otherwise
  Vec3 scale_centre = Vec3::Zero();     // m: fixed point of that scaling (the carve's centre of mass);
                                        // a point x of the aggregate was scale_centre + (x - c) / scale
  double radius_min = 0.0, radius_max = 0.0;                 // m, after scaling
  double min_gap = std::numeric_limits<double>::infinity();  // m: smallest surface gap between spheres whose
                                                             // centres are within 3 radius_max of each other
  double bulk_density = 0.0;                                 // kg/m^3: M_core / volume
  double particle_density = 0.0;     // kg/m^3: of every sphere, bulk_density / phi_eff
  double mass_relative_error = 0.0;  // |exact sum of masses - M_core| / M_core (checked <= 1e-12)
  double packing_seconds = 0.0;      // building the periodic packing (random), settling the ball (settled,
                                     // with the shape's bounding ball) or nothing (hcp)
  double carve_seconds = 0.0;        // tiling / lattice and the inside tests, all carves
  double check_seconds = 0.0;        // the overlap check
};

struct Aggregate {
  /// Ids 0..n-1 in carve order: hcp (layer k, row j, column i) of the lattice; random (tile z, y, x, index
  /// in the periodic packing); settled (distance from the settled ball's centre). Mass, radius, position set;
  /// velocity and acceleration zero; no optional field.
  particles::ParticleSet particles;
  AggregateReport report;
};

/// PHYSICS.md §5.3 steps 3-4. The packing is anchored at the centre of the shape's box with an offset in
/// [0, 1) lattice cells (hcp) or tiles (random) drawn from `seed`, sized so that its number density times
/// the shape's volume is n_core (equal spheres: r = (phi V / (n_core 4/3 pi))^(1/3)), and the spheres whose
/// centre the shape contains are kept (Containment::centre: the skin's missing and protruding parts cancel
/// on average, so phi_eff ~ phi_bulk). Masses m_k = rho_particle 4/3 pi r_k^3, then all times
/// M_core / sum m (exact sum), so the total is M_core to round-off.
/// Settled: the shape's bounding ball (centroid c, radius R_b, from a 64^3 grid of inside tests) must fit
/// inside the interior of the settled ball (radius R_int, its looser surface skin left out), so the ball is
/// scaled by R_b / R_int or more; the number of spheres settled, n_core (V_b / V_shape) (R_out / R_int)^3
/// (1 + settle_margin), makes that scaling carve about n_core, and up to three corrections (never below
/// R_b / R_int) bring the count within count_tolerance. The settled ball is centred on c; no offset.
/// After: no two spheres overlap (checked on a cell grid, O(n); PhysicsError otherwise). Deterministic:
/// the same shape, params and seed give the same bits. Throws ConfigError (naming the handoff.aggregate key)
/// for invalid params; PhysicsError if nothing is carved.
[[nodiscard]] Aggregate build_aggregate(const Shape& shape, const AggregateParams& params,
                                        std::uint64_t seed);

/// Radius [m] of n equal spheres whose volume is packing_fraction times `volume`: (phi V / (n 4/3 pi))^(1/3).
[[nodiscard]] double sizing_radius(double packing_fraction, double volume, std::int64_t n);

/// The smallest surface gap |x_i - x_j| - (r_i + r_j) over the pairs whose centres are closer than
/// 3 max radius (negative: an overlap); +infinity if there is no such pair. Cell grid of edge 3 max radius
/// (coarsened to at most ~8 cells per sphere), each pair tested once: O(n) for spheres of similar size.
[[nodiscard]] double min_gap(std::span<const Vec3> positions, std::span<const double> radii);

}  // namespace gravel::handoff

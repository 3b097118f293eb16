// handoff: the whole SPH -> N-body handoff of PHYSICS.md §5.3 on one rank — split, shape, aggregate, momentum
// remap, ejecta with merging, verification — joining the stages of split/shape/aggregate/remap.hpp and
// merge/. Knows the stages' interfaces and the config struct; no MPI, no files (the app reads and writes).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "gravel/config/config.hpp"
#include "gravel/core/vec3.hpp"
#include "gravel/handoff/aggregate.hpp"
#include "gravel/handoff/remap.hpp"
#include "gravel/handoff/shape.hpp"
#include "gravel/handoff/split.hpp"
#include "gravel/ic/sph_state.hpp"
#include "gravel/io/sph_input.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::handoff {

struct PipelineParams {
  SplitParams split;
  double alpha_multiple = 2.0;  // ShapeParams::alpha_multiple (spacing and volume come from the SPH core)
  /// AggregateParams without n_core / core_mass, which the pipeline sets.
  AggregateParams aggregate;
  /// Exactly one > 0: the spheres of the core, or the particles wanted in all, n_core = n_out - (ejecta
  /// spheres left after merging among themselves); absorption into core spheres can lower the final count.
  std::int64_t n_core = 0;
  std::int64_t n_out = 0;
  RemapParams remap;
  /// kg/m^3: density of the ejecta spheres, r = (3 m / (4 pi rho))^(1/3), and of bodies made by merging
  /// ejecta; nullopt: the grain density under the grain_density rule, else the SPH core's median density
  /// (the material's; not each particle's own, whose spheres always overlap their SPH neighbours).
  std::optional<double> ejecta_density;
  std::uint64_t seed = 1;  // build_aggregate's placement
};

/// The config's choices as the stages' parameters (every value was validated by config/).
[[nodiscard]] PipelineParams pipeline_params(const config::Handoff& handoff);
/// How to read the config's SPH file.
[[nodiscard]] io::SphReadOptions sph_read_options(const config::Handoff& handoff);

struct PipelineReport {
  std::size_t n_sph = 0;          // SPH particles read
  std::size_t n_core_sph = 0;     // of them in the core (split_core)
  std::size_t n_ejecta_sph = 0;   // and ejecta
  std::size_t n_core = 0;         // core spheres in the output (the carved aggregate; ids [0, n_core))
  std::size_t n_ejecta = 0;       // ejecta spheres in the output (after merging; ids [n_core, n_out))
  std::size_t n_out = 0;          // particles written
  std::size_t n_merges = 0;       // ejecta-ejecta merges (n_ejecta_sph - n_ejecta = n_merges + n_absorbed)
  std::size_t n_absorbed = 0;     // ejecta absorbed by core spheres
  std::size_t n_overlaps = 0;     // overlapping pairs in the output (|x_i - x_j| < R_i + R_j): must be 0
  double min_gap = std::numeric_limits<double>::infinity();  // m, smallest surface gap of the output
  double min_radius = 0.0, max_radius = 0.0;                  // m
  // Output against the SPH input, every particle; L about the origin, spins included as (2/5) m R^2 omega.
  double mass_rel_error = 0.0;              // |M_out - M_in| / M_in
  double momentum_rel_error = 0.0;          // |P_out - P_in| / |P_in| (sum m |v| if |P_in| < 1e-3 of it)
  double angular_momentum_rel_error = 0.0;  // |L_out - L_in| / |L_in| (sum m |x| |v| if |L_in| < 1e-3 of it)
  /// Two-sample KS distance of the mass-weighted distributions of |v - V_core| (V_core the SPH core's
  /// centre-of-mass velocity), SPH input against output, all particles.
  double ks_speed = 0.0;
  double ks_speed_core = 0.0;  // the same for the core alone (RemapReport::speed_ks)
  // Stage results worth printing.
  double spacing = 0.0;                // m: median (m / rho)^(1/3) of the SPH core
  double alpha_radius = 0.0;           // m
  double shape_volume = 0.0;           // m^3
  double sph_core_volume = 0.0;        // m^3: sum m / rho of the SPH core
  double packing_fraction = 0.0;       // phi_eff of the carved aggregate
  double particle_density = 0.0;       // kg/m^3 of the core spheres
  int split_iterations = 0;
  bool split_converged = false;
  std::size_t remap_fallbacks = 0;
  // Wall-clock seconds; read_s and write_s are the caller's (0 here), total_s the sum of all.
  double read_s = 0.0, split_s = 0.0, shape_s = 0.0, aggregate_s = 0.0, remap_s = 0.0, ejecta_s = 0.0,
         verify_s = 0.0, write_s = 0.0, total_s = 0.0;
};

struct PipelineResult {
  /// Core spheres first (ids 0..n_core-1, carve order), then the ejecta spheres (SPH order); ids 0..N-1.
  /// Mass, radius, position, velocity, spin set; acceleration zero.
  particles::ParticleSet particles;
  PipelineReport report;
  std::optional<Shape> shape;  // the core's shape, for writing it out
  /// The split, for the plots (io/handoff_plot_data.hpp): per SPH particle 1 core, 0 ejecta, and the SPH
  /// core's centre-of-mass velocity, the frame of the report's speeds.
  std::vector<std::uint8_t> sph_is_core;
  Vec3 core_velocity = Vec3::Zero();
};

/// PHYSICS.md §5.3 steps 1-7 on `sph` (all of it on this rank):
///  1. split_core(sph, params.split);
///  6a. each ejecta SPH particle becomes a sphere of its mass, position and velocity (spin 0), their mutual
///     overlaps merged (merge::resolve_overlaps, ascending SPH index), which fixes n_core for n_out;
///  2. Shape::build of the core's positions, spacing = median (m / rho)^(1/3) and volume = sum m / rho of
///     the core;
///  3-4. build_aggregate(shape, n_core, M_core = the core's exact mass);
///  5. remap_momentum (translated to the SPH core's centre of mass; P and L of the core reproduced);
///  6b. the ejecta spheres added by merge::add_ejecta (overlaps with core spheres absorbed by them);
///  7. verify: overlaps, min gap, M, P, L, KS of the speeds (the report).
/// Deterministic. Throws ConfigError (naming the handoff key) for inconsistent params (n_out not above
/// the ejecta count), PhysicsError from a stage that cannot proceed (no core, degenerate shape).
[[nodiscard]] PipelineResult run_pipeline(const ic::SphState& sph, const PipelineParams& params);

/// Pairs of spheres that overlap (|x_i - x_j| < R_i + R_j), counted once, and the smallest surface gap
/// over the pairs closer than 2.5 max R (+infinity if none; touching pairs of the largest spheres count).
/// Cell grid of edge 2.5 max R: O(N) for similar sizes.
struct OverlapCount {
  std::size_t n_overlaps = 0;
  double min_gap = std::numeric_limits<double>::infinity();
};
[[nodiscard]] OverlapCount count_overlaps(std::span<const Vec3> positions, std::span<const double> radii);

}  // namespace gravel::handoff

// handoff: the whole SPH -> N-body handoff of PHYSICS.md §5.3 on one rank — split, groups, shapes, one
// packing carved into every fragment, the spray, mass placement and momentum remap per fragment,
// verification — joining the stages of the other handoff headers. Knows the stages' interfaces and the
// config struct; no MPI, no files (the app reads and writes).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "gravel/config/config.hpp"
#include "gravel/core/vec3.hpp"
#include "gravel/handoff/aggregate.hpp"
#include "gravel/handoff/remap.hpp"
#include "gravel/handoff/shape.hpp"
#include "gravel/handoff/split.hpp"
#include "gravel/io/sph_input.hpp"
#include "gravel/particles/particle_set.hpp"
#include "gravel/particles/sph_state.hpp"

namespace gravel::handoff {

/// When the spray is thinned (spray.hpp: merged within groups to about the output's sphere mass).
enum class SprayThinning : std::uint8_t {
  /// Only when one sphere per spray particle would give the spray more of n_out than its share of the
  /// mass (its spheres lighter on average than M / n_out); then to the resampled spheres' mean mass.
  automatic,
  always,  // to the resampled spheres' mean mass
  never,   // one sphere per spray particle (overlaps merged); n_out must leave room for them
};

struct PipelineParams {
  SplitParams split;
  /// Friends-of-friends groups (at the split's linking length) of the material that is not core, with at
  /// least this many SPH particles, are resampled like the core; smaller ones are spray.
  std::size_t min_fragment_sph =
      static_cast<std::size_t>(config::keys::handoff_split["min_fragment_sph"].integer);
  double alpha_multiple =
      config::keys::handoff_shape["alpha_multiple"]
          .number;  // ShapeParams::alpha_multiple (spacing and volume from each fragment's SPH)
  /// The packing (kind, its parameters) and the density rule; n_core / core_mass are not used here.
  AggregateParams aggregate;
  /// Exactly one > 0: the spheres of the core (every fragment gets spheres of the same size), or the
  /// particles wanted in all (resampled spheres + spray), reached within ~0.5 %.
  std::int64_t n_core = 0;
  std::int64_t n_out = 0;
  RemapParams remap;
  SprayThinning thin = SprayThinning::automatic;
  /// kg/m^3: the density of every spray sphere and merged spray body, all materials; nullopt: each
  /// material's median SPH density over the fragments' particles (over all its particles if it is only
  /// spray), or the grain density under the grain_density rule.
  std::optional<double> spray_density;
  std::uint64_t seed = config::keys::handoff["seed"].integer;  // the packing's placement
};

/// The config's choices as the stages' parameters (every value was validated by config/).
[[nodiscard]] PipelineParams pipeline_params(const config::Handoff& handoff);
/// How to read the config's SPH file.
[[nodiscard]] io::SphReadOptions sph_read_options(const config::Handoff& handoff);

/// One material's ledger and fidelity, SPH input against output.
struct MaterialReport {
  std::int32_t id = 0;
  std::size_t n_sph = 0, n_out = 0;       // SPH particles, output spheres of the material
  double sph_mass = 0.0, out_mass = 0.0;  // kg
  double mass_rel_error = 0.0;            // |out - sph| / sph
  double median_sph_density = 0.0;        // kg/m^3, over all its SPH particles
  double max_density_ratio = 0.0;         // densest sphere of the material / median_sph_density
  double ks_speed = 0.0;                  // KS distance of mass-weighted |v - V_com|, its SPH vs its spheres
};

struct PipelineReport {
  std::size_t n_sph = 0;                 // SPH particles read
  std::size_t n_core_sph = 0;            // of them in the core (split_core)
  std::size_t n_ejecta_sph = 0;          // and not (fragments and spray)
  std::size_t n_fragments = 0;           // fragments resampled besides the core
  std::size_t n_fragment_sph = 0;        // SPH particles in them
  std::size_t n_fallback_fragments = 0;  // groups of >= min_fragment_sph too small to shape: made spray
  std::size_t n_spray_sph = 0;           // SPH particles in the spray
  std::size_t n_core = 0;                // core spheres in the output (ids [0, n_core))
  std::size_t n_fragment = 0;  // spheres of the other resampled fragments (ids [n_core, n_core + n_fragment))
  std::size_t n_spray = 0;     // spray spheres (the rest of the ids)
  std::size_t n_ejecta = 0;    // n_fragment + n_spray (n_core + n_ejecta = n_out)
  std::size_t n_out = 0;       // particles written
  std::size_t n_thinned = 0;   // spray merges made by thinning
  std::size_t n_merges = 0;    // spray merges made to remove overlaps (whole groups, then the rest)
  std::size_t n_pushed = 0;    // spray pairs of two groups or materials pushed apart (overlapping)
  std::size_t n_shrunk = 0;    // spray spheres shrunk to touch another group's or material's
  std::size_t n_dropped_fragment = 0;   // resampled spheres left out: they overlapped an earlier fragment's
  std::size_t n_dropped_spray = 0;      // resampled spheres left out: they overlapped a spray sphere
  std::size_t n_shifted_fragments = 0;  // fragments moved as a whole to hold their SPH centre of mass
  double target_mass = 0.0;             // kg: the thinning target (0: not thinned)
  std::size_t n_overlaps = 0;  // overlapping pairs in the output (|x_i - x_j| < R_i + R_j): must be 0
  double min_gap = std::numeric_limits<double>::infinity();  // m, smallest surface gap of the output
  double min_radius = 0.0, max_radius = 0.0;                 // m
  // Output against the SPH input, every particle, spins included as (2/5) m R^2 omega.
  double mass_rel_error = 0.0;                  // |M_out - M_in| / M_in
  double material_mass_rel_error = 0.0;         // the largest over the materials
  double momentum_rel_error = 0.0;              // |P_out - P_in| / |P_in| (sum m |v| if |P_in| < 1e-3 of it)
  double com_shift = 0.0;                       // |X_out - X_in| / the SPH rms radius about X_in
  double angular_momentum_com_rel_error = 0.0;  // |L_out(X_out) - L_in(X_in)| / |L_in(X_in)|, about the COMs
  double angular_momentum_rel_error = 0.0;  // the same about the origin (sum m |x| |v| if |L_in| is small)
  /// Two-sample KS distance of the mass-weighted distributions of |v - V_com| (V_com the SPH input's
  /// centre-of-mass velocity, which the output keeps), SPH input against output, all particles.
  double ks_speed = 0.0;
  double ks_speed_core = 0.0;             // the core alone (|v - V_core|, V_core the SPH core's COM velocity)
  double max_density_ratio = 0.0;         // densest sphere over its material's median SPH density
  std::vector<MaterialReport> materials;  // ascending id
  // Fragment spectrum: masses of the SPH groups (the core and the friends-of-friends groups of the rest)
  // and of the output's bodies (its spheres grouped by the SPH group they were made from, their origin:
  // each resampled fragment one body, each spray group's spheres one body), heaviest first. Mass that
  // moved from one group into another (a merge across groups) shows here.
  std::vector<double> sph_group_masses, body_masses;
  double largest_body_mass_fraction = 0.0;       // output: the heaviest body / M
  double sph_largest_group_mass_fraction = 0.0;  // input: the heaviest group / M
  double heaviest_sphere_mass_fraction = 0.0;    // the heaviest output sphere / M
  double spectrum_top10_rel_error = 0.0;  // the largest |m_body - m_group| / m_group over the ten heaviest
  double fragments_mass_rel_error = 0.0;  // |mass outside the heaviest, output - input| / input's
  // Mass placement over the fragments.
  double max_mass_correction = 0.0;       // the exact correction's largest relative change of a sphere's mass
  std::size_t n_limited_corrections = 0;  // fragments whose centre-of-mass correction had to be limited
  // Stage results worth printing (the core's).
  double spacing = 0.0;           // m: median (m / rho)^(1/3) of the SPH core
  double alpha_radius = 0.0;      // m
  double shape_volume = 0.0;      // m^3
  double sph_core_volume = 0.0;   // m^3: sum m / rho of the SPH core
  double packing_fraction = 0.0;  // phi_eff of the carved core: sum of sphere volumes / shape volume
  double sphere_radius = 0.0;     // m: of the resampled spheres (the mean, for a random packing)
  std::size_t n_settled = 0;      // settled kind: spheres of the settled ball (0 otherwise)
  double settle_s = 0.0;          // settled kind: seconds settling it (within aggregate_s)
  int split_iterations = 0;
  bool split_converged = false;
  std::size_t remap_fallbacks = 0;
  // Wall-clock seconds; read_s and write_s are the caller's (0 here), total_s the sum of all.
  double read_s = 0.0, split_s = 0.0, shape_s = 0.0, aggregate_s = 0.0, remap_s = 0.0, ejecta_s = 0.0,
         verify_s = 0.0, write_s = 0.0, total_s = 0.0;
  /// One line per group of >= min_fragment_sph particles that could not be shaped (made spray).
  std::vector<std::string> notes;
};

struct PipelineResult {
  /// The core's spheres first (ids 0..n_core-1), then the other fragments' (heaviest fragment first), then
  /// the spray (by SPH row); ids 0..N-1. Mass, radius, position, velocity, spin, colour (the SPH
  /// material id) and origin (the smallest SPH row of the group it was made from) set; acceleration zero.
  particles::ParticleSet particles;
  PipelineReport report;
  std::optional<Shape> shape;  // the core's shape, for writing it out
  /// For the plots (io/handoff_plot_data.hpp): per SPH particle 1 core, 0 not; the frame of the speeds
  /// (the SPH input's centre-of-mass velocity).
  std::vector<std::uint8_t> sph_is_core;
  Vec3 frame_velocity = Vec3::Zero();
};

/// The handoff of PHYSICS.md §5.3, with fragments (all on this rank):
///  1. split_core; the friends-of-friends groups of the rest; groups of >= min_fragment_sph particles
///     are fragments, resampled as the core is, the others spray (groups.hpp);
///  2. a Shape of each fragment (spacing = its median (m / rho)^(1/3), volume = its sum m / rho); one
///     that cannot be shaped becomes spray (noted);
///  3. one packing (hcp, random or settled) carved into every shape at one sphere size, sized so that the
///     output has n_out particles; a fragment's spheres that overlap an earlier (heavier) fragment's are
///     left out, and a fragment left with fewer than 4 spheres becomes spray; one whose spheres cannot hold
///     its centre of mass by their masses alone is moved by what is left, or made spray if it then overlaps;
///  4. the spray (spray.hpp), thinned if params.thin says so; resampled spheres that overlap a spray
///     sphere are left out;
///  5. per fragment: materials and masses from its SPH particles (mass_placement.hpp: each material's
///     mass and the centre of mass exact), velocities sampled from its SPH particles of the same
///     material, then momentum and angular momentum about its centre of mass made exact
///     (conserve_momenta; spins take what an orbit cannot);
///  6. verify: overlaps, M per material, P, centre of mass, L about it, KS of the speeds per material,
///     densities, the fragment spectrum (the report).
/// Deterministic. Throws ConfigError (naming the handoff key) for inconsistent params (n_out too small),
/// PhysicsError from a stage that cannot proceed (no core, a core that cannot be shaped).
[[nodiscard]] PipelineResult run_pipeline(const particles::SphState& sph, const PipelineParams& params);

/// Pairs of spheres that overlap (|x_i - x_j| < R_i + R_j), counted once, and the smallest surface gap
/// over the pairs closer than 2.5 times the larger radius (+infinity if none; touching pairs count).
/// A k-d tree: O(N log N) for any mix of sizes.
struct OverlapCount {
  std::size_t n_overlaps = 0;
  double min_gap = std::numeric_limits<double>::infinity();
};
[[nodiscard]] OverlapCount count_overlaps(std::span<const Vec3> positions, std::span<const double> radii);

}  // namespace gravel::handoff

// handoff: which SPH particles are the core and which are ejecta (PHYSICS.md §5.2, recommended default):
// friends-of-friends, the gravitational boundness iteration and spatial connectivity. Knows the SPH state
// only; no shapes, no N-body particles, no MPI (the caller gathers the SPH state on one rank).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "gravel/config/keys.hpp"
#include "gravel/core/vec3.hpp"
#include "gravel/particles/sph_state.hpp"

namespace gravel::handoff {

/// What the friends-of-friends linking length is measured in.
enum class LinkingScale : std::uint8_t {
  /// b d, d = the median over all particles of (m / rho)^(1/3): one length for every pair. Default.
  spacing,
  /// b max(h_i, h_j), h the SPH smoothing length as the file gives it (miluphcuda links within one sml).
  smoothing_length,
};

/// Which particles the boundness test may drop.
enum class BoundnessRule : std::uint8_t {
  /// Every candidate is tested, members of the largest FoF group too, each against the aggregate without
  /// itself; the aggregate is the bound set's component holding most of the largest group. Default.
  add_remove,
  /// The largest FoF group is always core; only the other candidates are tested (miluphcuda's "add new").
  add_only,
};

struct SplitParams {
  LinkingScale scale = LinkingScale::spacing;
  double linking_factor = config::keys::handoff_split["linking_factor"]
                              .number;  // b, > 0 (§5.2: 1.0-1.5 spacings, or ~1 smoothing length)
  BoundnessRule rule = BoundnessRule::add_remove;
  bool connected_only = config::keys::handoff_split["connected_only"]
                            .flag;  // core = bound AND FoF-connected to the largest group (§5.2); false:
                                    // every bound candidate is core (detached bound clumps too)
  int max_iterations = 100;         // of the boundness iteration, >= 1
  // Optional thresholds (§5.2 option 3). A particle that fails one is never core: it takes no part in the
  // friends-of-friends, the boundness test or the connectivity (it is ejecta).
  double density_fraction =
      config::keys::handoff_split["density_fraction"].number;  // f: candidates need rho > f rho_0; 0 = off
  double reference_density =
      config::keys::handoff_split["reference_density"].number;  // rho_0 [kg/m^3]; 0 = the median SPH density
  double max_damage = config::keys::handoff_split["max_damage"]
                          .number;  // D_max: candidates need D < D_max; >= 1 = off (or no damage column)
};

struct SplitResult {
  std::vector<std::uint8_t> is_core;  // per SPH particle: 1 core, 0 ejecta
  std::size_t n_core = 0;
  std::size_t n_ejecta = 0;
  std::size_t n_candidates = 0;  // particles passing the thresholds
  std::size_t n_groups = 0;      // FoF groups among the candidates (singletons included)
  std::size_t n_largest_group = 0;
  std::size_t n_bound = 0;            // candidates bound to the final core (connected or not)
  double core_mass = 0.0;             // kg
  double ejecta_mass = 0.0;           // kg
  Vec3 core_position = Vec3::Zero();  // m: centre of mass of the core
  Vec3 core_velocity = Vec3::Zero();  // m/s: its velocity
  double spacing = 0.0;               // m: median (m / rho)^(1/3)
  double linking_length = 0.0;        // m: b d (LinkingScale::spacing) or b max h (the largest pair length)
  int iterations = 0;                 // boundness iterations done
  bool converged = false;             // the core set reached a fixed point within max_iterations
  double fof_seconds = 0.0;           // neighbour search + groups
  double boundness_seconds = 0.0;
  double seconds = 0.0;  // total wall clock
};

/// Friends-of-friends: i and j are friends if |x_i - x_j| < max(l_i, l_j); groups are the connected
/// components. group[i] = the smallest index in i's group, so the labels depend on the point set and its
/// order only (not on the search). `linking_length` has one entry (the same for all) or positions.size().
/// O(N log N) (k-d tree). Throws std::invalid_argument for sizes that do not match or lengths <= 0.
[[nodiscard]] std::vector<std::uint32_t> friends_of_friends(std::span<const Vec3> positions,
                                                            std::span<const double> linking_length);

/// The median of (m / rho)^(1/3) [m] over the state's particles (the SPH spacing d of §5.3).
[[nodiscard]] double median_spacing(const particles::SphState& state);

/// The two-body escape test of miluphcuda's calc_aggregates (§5.2): a particle of mass m at x moving at v
/// is bound to a body of mass M, centre of mass X and velocity V if |v - V|^2 < 2 G (M + m) / |x - X|.
/// Exactly at the centre of mass it is bound.
[[nodiscard]] bool two_body_bound(double mass, const Vec3& position, const Vec3& velocity, double body_mass,
                                  const Vec3& body_position, const Vec3& body_velocity) noexcept;

/// Core/ejecta split, §5.2 recommended default:
///  1. candidates = particles passing the thresholds;
///  2. friends-of-friends among the candidates; the largest group (ties: the one with the smallest index)
///     is the seed and the first aggregate A;
///  3. repeat: bound = candidates k with two_body_bound(k, A without k); A' = the component, under the same
///     friend links restricted to bound particles, that holds most seed members (connected_only), or the
///     whole bound set; until A' == A (a fixed point) or max_iterations.
/// The core is the final A. Deterministic (no threads, no dependence on the search order).
/// Throws ConfigError naming the parameter for invalid params, PhysicsError if no particle is a candidate.
[[nodiscard]] SplitResult split_core(const particles::SphState& state, const SplitParams& params = {});

}  // namespace gravel::handoff

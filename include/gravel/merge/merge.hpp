// merge: perfect merging of hard spheres with mass, linear and angular momentum conserved (PHYSICS.md §3.3),
// and the removal of every overlap from a set of spheres by merging (handoff ejecta, PHYSICS.md §5.3 step 6).
// Knows particles only: no gravity, no tree, no MPI (callers gather the spheres on one rank first).
#pragma once

#include <cstddef>
#include <cstdint>

#include "gravel/core/vec3.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::merge {

/// One sphere as merging sees it: a uniform solid ball, moment of inertia I = (2/5) mass radius^2.
struct Body {
  double mass = 0.0;                 // kg
  double radius = 0.0;               // m
  Vec3 position = Vec3::Zero();      // m
  Vec3 velocity = Vec3::Zero();      // m/s
  Vec3 spin = Vec3::Zero();          // rad/s
  Vec3 acceleration = Vec3::Zero();  // m/s^2 (mass-weighted on merging, as pkdgrav does)
};

/// Richardson et al. 2000 Eqs. 3-4 (pkdgrav's perfect merging): M = m_a + m_b at the centre of mass with
/// the centre-of-mass velocity; spin from the conserved angular momentum about the centre of mass,
///   L = mu (r_a - r_b) x (v_a - v_b) + I_a w_a + I_b w_b,  mu = m_a m_b / M,  w = L / ((2/5) M R^2);
/// R = (3 M / (4 pi density))^(1/3) if density > 0 [kg/m^3], else (R_a^3 + R_b^3)^(1/3) (volume kept).
/// M, M v and the angular momentum about every fixed point are conserved (to round-off); kinetic energy
/// is not. Requires m_a + m_b > 0.
[[nodiscard]] Body merge_pair(const Body& a, const Body& b, double density = 0.0);

/// `guest` absorbed by `host`, which keeps its position and radius (so it cannot start overlapping its
/// neighbours): M = m_h + m_g, M v = m_h v_h + m_g v_g, and the spin takes the angular momentum the merged
/// body does not carry in its orbit, w = [m_g (r_g - r_h) x v_g + I_h w_h + I_g w_g] / ((2/5) M R_h^2), so
/// M, momentum and angular momentum about every fixed point are conserved. Not conserved: the centre of
/// mass jumps by m_g (r_h - r_g) / (total mass), and the host's density rises by m_g / m_h.
[[nodiscard]] Body absorb(const Body& host, const Body& guest);

/// What happens when a sphere that is not core overlaps a core sphere.
enum class CoreOverlap : std::uint8_t {
  /// Absorb it into the core sphere (absorb() above): core spheres keep their number, ids, positions and
  /// radii, so a densely packed core (the carved aggregate, gaps ~1e-6 radius) never cascades. Default.
  absorb,
  /// Merge as between any two spheres (merge_pair, lower id survives; the product is core). A grown core
  /// sphere then overlaps its touching neighbours, which merge in turn.
  merge,
};

/// Order in which the non-core spheres are added.
enum class InsertionOrder : std::uint8_t {
  id,              // ascending id (default): the result does not depend on the storage order
  mass_descending, // heaviest first (ties: ascending id), so big fragments are placed before dust
};

struct MergeParams {
  double density = 0.0;  // kg/m^3 bulk density of merged bodies; 0: merging keeps the total volume
  CoreOverlap core_overlap = CoreOverlap::absorb;
  InsertionOrder order = InsertionOrder::id;
};

struct MergeReport {
  std::size_t n_merges = 0;    // merge_pair calls
  std::size_t n_absorbed = 0;  // absorb calls (non-core into core)
  std::size_t n_core = 0;      // core spheres left, at [0, n_core) of the set
  std::size_t n_final = 0;     // spheres left
  double seconds = 0.0;
};

/// Removes every overlap (|r_i - r_j| < R_i + R_j; touching is allowed) by merging. Spheres [0, n_core) are
/// the core; they are placed first (ascending id), then the others one by one in `params.order`. Each new
/// sphere is merged with the lowest-id sphere already placed that it overlaps, the product is tested again
/// (it is bigger and has moved), and so on until it overlaps nothing; a non-core sphere overlapping a core
/// sphere is handled as `params.core_overlap` says (a core sphere is preferred as partner). The product of
/// two spheres keeps the lower id, the colour and every other column of that survivor.
/// After: no two spheres overlap; the survivors keep their relative order, core first ([0, n_core) of the
/// report); spin is allocated; mass, momentum and angular momentum (orbit + spin, about any point) equal
/// the input's to round-off. A hierarchical hash grid finds the overlaps: O(N) expected for spheres of
/// similar size. Throws std::invalid_argument for duplicate ids, n_core > size, or a non-positive mass.
MergeReport resolve_overlaps(particles::ParticleSet& set, std::size_t n_core, const MergeParams& params = {});

/// Appends `ejecta` to `set` (all of whose spheres count as core) and resolve_overlaps(set, old size).
/// Both sets end up with the union of their optional fields (zero-filled where missing).
MergeReport add_ejecta(particles::ParticleSet& set, const particles::ParticleSet& ejecta,
                       const MergeParams& params = {});

/// The sphere at index i of `set` (spin zero if the set has none), and writing one back.
[[nodiscard]] Body body_of(const particles::ParticleSet& set, std::size_t i);
void set_body(particles::ParticleSet& set, std::size_t i, const Body& body);

}  // namespace gravel::merge

// merge: perfect merging of hard spheres with mass, linear and angular momentum conserved (PHYSICS.md §3.3),
// and the removal of every overlap from a set of spheres by merging (the handoff's spray, PHYSICS.md §5.3.6).
// Knows particles only: no gravity, no tree, no MPI (callers gather the spheres on one rank first).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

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

/// Order in which the spheres are added.
enum class InsertionOrder : std::uint8_t {
  id,               // ascending id (default): the result does not depend on the storage order
  mass_descending,  // heaviest first (ties: ascending id), so big fragments are placed before dust
};

struct MergeParams {
  /// Density [kg/m^3] of a merged body, by the colour (material id) it takes: material_density[colour]
  /// if the set has colours and that entry exists and is > 0, else `density`; 0 keeps the total volume.
  std::vector<double> material_density;
  double density = 0.0;
  InsertionOrder order = InsertionOrder::id;
  /// Merge only spheres alike: of one colour and, if the set has origins, one origin; overlaps between
  /// others are left for the caller (the handoff keeps every material's and every group's mass exact).
  bool alike_only = false;
};

/// One merge: the sphere with id `absorbed` went into the one with id `survivor` (the lower id).
struct MergeEvent {
  std::uint64_t survivor = 0;
  std::uint64_t absorbed = 0;
};

struct MergeReport {
  std::size_t n_merges = 0;        // merge_pair calls
  std::size_t n_mixed = 0;         // of them between two colours (the product takes the heavier part's)
  std::size_t n_final = 0;         // spheres left
  std::vector<MergeEvent> events;  // every merge, in the order done
  double seconds = 0.0;
};

/// Removes every overlap (|r_i - r_j| < R_i + R_j; touching is allowed) by merging. The spheres are placed
/// one by one in `params.order`; each new sphere is merged with the lowest-id placed sphere it overlaps,
/// the product is tested again (it is bigger and has moved), and so on until it overlaps nothing. The
/// product of two spheres keeps the lower id and every column of that survivor but the colour, which is
/// the heavier part's (ties: the survivor's), and its radius follows from the density of that colour.
/// No sphere gains mass without its radius following (there is no absorption at a fixed radius).
/// After: no two spheres overlap (with alike_only, no two alike); the survivors keep their relative order;
/// spin is allocated; mass, momentum and angular momentum (orbit + spin, about any point) and the centre of
/// mass equal the input's to round-off. A hierarchical hash grid finds the overlaps: O(N) expected for
/// spheres of similar size. Throws std::invalid_argument for duplicate ids or a non-positive mass.
MergeReport resolve_overlaps(particles::ParticleSet& set, const MergeParams& params = {});

/// The sphere at index i of `set` (spin zero if the set has none), and writing one back.
[[nodiscard]] Body body_of(const particles::ParticleSet& set, std::size_t i);
void set_body(particles::ParticleSet& set, std::size_t i, const Body& body);

}  // namespace gravel::merge

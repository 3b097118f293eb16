// handoff: the spray — the SPH particles that are in no resampled fragment (isolated particles and small
// groups) — as spheres at their material's density: optionally thinned to the output's resolution within
// each group; a small group whose spheres of one material overlap merged into one body of that material;
// the overlaps left pushed apart and shrunk to touch, so that every group's and every material's mass
// stays exact; M, P, L and the centre of mass kept.
// Knows SPH particles, groups and merging; no shapes, no resampled fragments.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "gravel/handoff/groups.hpp"
#include "gravel/particles/particle_set.hpp"
#include "gravel/particles/sph_state.hpp"

namespace gravel::handoff {

struct SprayParams {
  /// kg/m^3 by material id: the density of every spray sphere and of the bodies merged from them.
  std::vector<double> material_density;
  /// kg: thinning target. Within one group, the particles of one material are split into
  /// round(their mass / target_mass) clusters of neighbours (at least one, at most one per particle),
  /// each merged into one sphere. 0: no thinning (one sphere per particle).
  double target_mass = 0.0;
  /// A group of at most this many particles whose spheres of one material overlap (a small coherent
  /// clump) is merged into one body of that material; larger groups are never merged whole.
  std::size_t max_merged_group = 9;
};

struct Spray {
  /// One sphere per surviving body: id = the smallest SPH row merged into it, colour = material, origin =
  /// the label (smallest row) of its group, mass, radius (material density, or less where it was shrunk
  /// to touch another material), position, velocity and spin (with the orbital angular momentum of merged
  /// parts about their centre of mass); acceleration zero. Ordered by id.
  particles::ParticleSet spheres;
  std::size_t n_sph = 0;           // SPH particles in
  std::size_t n_thinned = 0;       // merges made by thinning
  std::size_t n_group_merges = 0;  // merges of a small coherent group's spheres into one body
  std::size_t n_merges = 0;  // merges of spheres of one group and material that pushing left overlapping
  std::size_t n_pushed = 0;  // pushes apart of overlapping spheres of two groups or materials
  std::size_t n_shrunk = 0;  // spheres shrunk to touch a sphere of another group or material
};

/// The spray of `groups` (each group's rows; any order of groups). Deterministic. Throws ConfigError if
/// a material has no density in params.
[[nodiscard]] Spray make_spray(const particles::SphState& sph, std::span<const SphGroup> groups,
                               const SprayParams& params);

}  // namespace gravel::handoff

// gravity (internal): the locally essential tree (LET) — what one rank's tree must send another so that
// the other can walk it as if it were local: the cells its particles open, down to accepted cells (whose
// multipoles suffice) and opened leaves (whose particles are sent). Decided by the one opening criterion.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gravel/gravity/cell_moments.hpp"
#include "gravel/particles/particle_set.hpp"
#include "gravel/tree/box.hpp"
#include "gravel/tree/tree.hpp"

namespace gravel::gravity::detail {

/// The domain of a rank as the opening criterion sees it: the box of its particles and their largest radius.
struct Domain {
  tree::Box box;
  double max_radius = 0.0;
  std::uint64_t count = 0;
};

/// Serialises the part of `t` (built over `p`, with `moments`) that a rank with `domain` needs, into `out`
/// (appended). Accepted cells travel as childless cells with multipoles; opened leaves with their particles.
void pack_essential_tree(const tree::Tree& t, const CellMoments& moments, const particles::ParticleSet& p,
                         const Domain& domain, std::uint32_t min_cell_particles, std::vector<char>& out);

/// Cell::first of a childless remote cell that came without particles (accepted for the whole domain).
inline constexpr std::uint32_t kNoParticles = 0xffffffffu;

/// Another rank's essential tree, unpacked: cells in depth-first order (root first) whose leaves' particle
/// ranges index `position` / `mass` / `radius`, and the cells' opening radii and kernel coefficients.
struct RemoteTree {
  std::vector<tree::Cell> cells;
  std::vector<double> r_open;
  std::vector<float> multipoles;  // terms::n_gradient_coefficients per cell
  std::vector<Vec3> position;
  std::vector<double> mass, radius;
};

/// Unpacks one message of pack_essential_tree.
[[nodiscard]] RemoteTree unpack_essential_tree(std::span<const char> bytes);

}  // namespace gravel::gravity::detail

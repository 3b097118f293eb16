// sim: the impact scene of [initial] kind = "impact" — a target and an impactor, each built (rubble piles
// from ic's packings or handoff's settled ball) or read (snapshot, .ss), moved to its centre-of-mass frame
// and turned with its spin, then set on the two-body orbit that makes them meet at the asked speed and
// angle (ic::aim_impact). A file body is aimed by its largest aggregate of touching spheres (its radius and
// first touch are the body's, not those of spray far out); its whole mass moves on the orbit. Serial: the run
// builds it on rank 0 and the first domain sync shares it out.
#pragma once

#include <cstdint>
#include <string>

#include "gravel/config/config.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::sim {

struct ImpactScene {
  /// Target ids 0..n_t-1 and colour 0, impactor ids n_t.. and colour 1; spins only if a body turns.
  particles::ParticleSet particles;
  std::string summary;  // one line for the log
  /// impact.json for the output folder: the bodies' masses, radii and sphere counts, the goal (speed,
  /// angle, impact parameter), the reduced mass and Q_R = mu v^2 / (2 M_tot), the mutual escape speed, the
  /// start separation and the time to the first contact.
  std::string json;
};

[[nodiscard]] ImpactScene build_impact_scene(const config::Impact& impact, double G, std::uint64_t seed);

}  // namespace gravel::sim

// handoff (internal): a fragment on its way to spheres — its shape, its materials' densities, the masses
// and velocities of its spheres from its SPH particles. Used by the pipeline and its assembly.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "gravel/handoff/groups.hpp"
#include "gravel/handoff/mass_placement.hpp"
#include "gravel/handoff/pipeline.hpp"
#include "gravel/handoff/shape.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::handoff::detail {

/// A fragment on its way to spheres.
struct Fragment {
  SphGroup group;
  std::optional<Shape> shape;
  double spacing = 0.0;          // m: median (m / rho)^(1/3)
  double sph_volume = 0.0;       // m^3: sum m / rho
  double scale = 1.0;            // grain-density rule: the carve is scaled by this about the centre of mass
  Vec3 centre = Vec3::Zero();    // where the packing is anchored (box centre; settled: the points' centroid)
  Vec3 offset = Vec3::Zero();    // of the anchor, in lattice periods or tiles
  double bounding_radius = 0.0;  // m: the shape lies within this of `centre`
  bool spray = false;            // made spray (cannot be shaped, or too few spheres)
  particles::ParticleSet spheres;  // the current sizing's carve, then the kept spheres
  Vec3 shift = Vec3::Zero();       // m: the kept spheres moved by this to hold the centre of mass
  bool wide = false;               // settled kind: carved from the random packing (wider than the ball)
  double reference_density = 0.0;  // kg/m^3: mass-weighted mean of its materials' median SPH densities
};

/// The median of `values` (the upper one of an even count).
[[nodiscard]] double median(std::vector<double> values);

/// Density [kg/m^3] of the spray spheres by material id: the configured one, the grain density under
/// the grain-density rule, else the median SPH density of the material's particles in fragments (its
/// coherent, uncompressed-by-expansion state), or of all its particles if it is only spray.
std::vector<double> spray_densities(const particles::SphState& sph, const std::vector<Fragment>& fragments,
                                    const PipelineParams& params);

/// The median SPH density of each material's particles [kg/m^3] (those `selected`, all if it is empty), by
/// material id; 0 for a material without one.
std::vector<double> median_densities(const particles::SphState& sph,
                                     std::span<const std::uint8_t> selected = {});

/// Builds a fragment's shape; a fragment other than the core that cannot be shaped is made spray, noted.
void shape_fragment(const particles::SphState& sph, Fragment& f, const PipelineParams& params,
                    std::size_t index, PipelineReport& report);

/// The mass placement's parameters from the pipeline's.
MassParams mass_params(const PipelineParams& params);

/// The masses and materials of a fragment's spheres (mass_placement.hpp), set on f.spheres.
PlacedMasses place_fragment_masses(const particles::SphState& sph, Fragment& f, const PipelineParams& params);

/// Velocities and spins of one fragment's spheres from its SPH particles of each sphere's material, then
/// its momentum and angular momentum about its centre of mass made exact.
void remap_fragment(const particles::SphState& sph, Fragment& f, const PipelineParams& params,
                    PipelineReport& report);

}  // namespace gravel::handoff::detail

// handoff (internal): one sizing of the output — one packing carved into every fragment's shape at one
// sphere size, the overlaps between fragments and with the spray left out, the spray made (thinned as
// asked); fragments that cannot be resampled at that size become spray.
#pragma once

#include <cstddef>
#include <vector>

#include "fragment.hpp"
#include "gravel/handoff/groups.hpp"
#include "gravel/handoff/packing.hpp"
#include "gravel/handoff/spray.hpp"

namespace gravel::handoff::detail {

/// A random close packing of the aggregate's parameters with about `box_spheres` spheres (at most
/// packing_cell), to be tiled.
Packing random_packing(const PipelineParams& params, double box_spheres);

/// The packing the aggregate kind asks for. Settled: a ball big enough that the core's bounding ball fits
/// its interior at the sphere size `length_estimate` (packing units: radius 1).
Packing make_packing(const PipelineParams& params, const std::vector<Fragment>& fragments, double box_spheres,
                     double length_estimate);

/// One sizing: every fragment carved at `length`, the overlaps between fragments and with the spray left
/// out, the spray made (thinned as asked). Fragments left with too few spheres become spray.
struct Assembly {
  Spray spray;
  std::size_t n_resampled = 0, n_core = 0;
  std::size_t n_dropped_fragment = 0, n_dropped_spray = 0;
  std::size_t n_shifted = 0;  // fragments moved to hold their centre of mass
  double target_mass = 0.0;
};

Assembly assemble(const particles::SphState& sph, const Groups& groups, std::vector<Fragment>& fragments,
                  const Packing& packing, const Packing* wide, double length, const PipelineParams& params,
                  const SprayParams& spray_base, PipelineReport& report);

}  // namespace gravel::handoff::detail

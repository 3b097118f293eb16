// analysis: the aggregates of a reaccumulation — spheres linked by touching (friends of friends with the
// linking distance R_i + R_j + gap min(R_i, R_j)) — and the properties a rubble-pile study reports of
// each (pkdgrav's rpa): mass, centre and velocity, inertia, spin, and the semi-axes of the uniform
// ellipsoid of the same inertia. One rank's spheres (gather them first).
#pragma once

#include <cstddef>
#include <vector>

#include "gravel/core/vec3.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::analysis {

struct Aggregate {
  std::vector<std::size_t> members;  // rows of the particle set, ascending
  double mass = 0.0;                 // kg
  Vec3 centre = Vec3::Zero();        // m, centre of mass
  Vec3 velocity = Vec3::Zero();      // m/s, of the centre of mass
  /// About the centre of mass, each sphere a uniform ball (its own 2/5 m R^2 included) [kg m^2].
  Mat3 inertia = Mat3::Zero();
  Vec3 angular_momentum = Vec3::Zero();  // about the centre of mass, orbital and spin [kg m^2/s]
  Vec3 spin = Vec3::Zero();              // I^-1 L [rad/s]
  double spin_period = 0.0;              // 2 pi / |spin| [s]; infinite without spin
  /// The uniform ellipsoid of this mass and principal moments: a >= b >= c [m]. A single sphere: R, R, R.
  Vec3 semi_axes = Vec3::Zero();
  double equivalent_diameter = 0.0;  // of a sphere of the members' summed volume [m]
  double bounding_radius = 0.0;      // max over members of |x - centre| + R [m]
};

/// The aggregates, the heaviest first (ties: by the lowest member row). `gap` >= 0 in units of the smaller
/// radius of a pair: 0 links spheres that touch or overlap.
[[nodiscard]] std::vector<Aggregate> find_aggregates(const particles::ParticleSet& p, double gap);

/// One aggregate of the given rows of `p` (ascending), with every property above.
[[nodiscard]] Aggregate describe_aggregate(const particles::ParticleSet& p, std::vector<std::size_t> members);

/// Heaviest first; ties by the lowest member row (rows ascending in each aggregate), so that the order
/// depends on the rows alone.
void sort_heaviest_first(std::vector<Aggregate>& aggregates);

/// The cumulative size-frequency distribution: equivalent diameters, largest first; the k-th entry has
/// k + 1 aggregates at least as large.
[[nodiscard]] std::vector<double> cumulative_sizes(const std::vector<Aggregate>& aggregates);

}  // namespace gravel::analysis

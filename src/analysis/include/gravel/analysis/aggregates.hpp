// analysis: the aggregates of a reaccumulation — spheres linked by touching (friends of friends with the
// linking distance R_i + R_j + gap min(R_i, R_j)) — and the properties a rubble-pile study reports of
// each (pkdgrav's rpa): mass, centre and velocity, inertia, spin, and the semi-axes of the uniform
// ellipsoid of the same inertia. Here on one rank's spheres; decomposed_aggregates.hpp finds them on the
// domain decomposition with the same sums.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "gravel/core/vec3.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::analysis {

/// The relative size below which an aggregate's angular momentum is taken for rounding (a pile at rest
/// would otherwise report a period of 1e35 s and an obliquity at random).
inline constexpr double kSpinRounding = 1e-12;

struct Aggregate {
  std::uint64_t label = 0;  // the lowest particle id among its members
  std::size_t n_members = 0;
  /// Rows of the particle set, ascending: filled by find_aggregates (one rank), empty when the aggregates
  /// were found on the domain decomposition (their members are spread over the ranks).
  std::vector<std::size_t> members;
  double mass = 0.0;             // kg
  Vec3 centre = Vec3::Zero();    // m, centre of mass
  Vec3 velocity = Vec3::Zero();  // m/s, of the centre of mass
  /// About the centre of mass, each sphere a uniform ball (its own 2/5 m R^2 included) [kg m^2].
  Mat3 inertia = Mat3::Zero();
  Vec3 angular_momentum = Vec3::Zero();  // about the centre of mass, orbital and spin [kg m^2/s]
  /// The sum of the magnitudes of the terms summed into angular_momentum (m |r| (|v| + |V|), own |w|):
  /// an |L| below kSpinRounding of it is rounding, and the aggregate does not spin.
  double angular_momentum_scale = 0.0;
  Vec3 spin = Vec3::Zero();  // I^-1 L [rad/s]; zero if L is rounding
  double spin_period = 0.0;  // 2 pi / |spin| [s]; infinite without spin
  /// The uniform ellipsoid of this mass and principal moments: a >= b >= c [m]. A single sphere: R, R, R.
  Vec3 semi_axes = Vec3::Zero();
  double volume = 0.0;               // of its spheres, summed [m^3]
  double equivalent_diameter = 0.0;  // of a sphere of that volume [m]
  double bounding_radius = 0.0;      // max over members of |x - centre| + R [m] (joined: see merged())
};

/// First pass over (some of) an aggregate's spheres: sums that fix its centre and velocity. Sums over
/// disjoint parts of the same aggregate add (operator+=), so ranks can each sum their own part.
struct CentreSums {
  double count = 0.0, mass = 0.0, volume = 0.0;
  Vec3 moment = Vec3::Zero(), momentum = Vec3::Zero();  // sum m x, sum m v
  void add(const particles::ParticleSet& p, std::size_t i);
  CentreSums& operator+=(const CentreSums& o);
};

/// Second pass, about the aggregate's centre and velocity: inertia, angular momentum, bounding radius.
struct SpreadSums {
  Mat3 inertia = Mat3::Zero();
  Vec3 angular_momentum = Vec3::Zero();
  double angular_momentum_scale = 0.0;
  double bounding_radius = 0.0;  // combined by max
  void add(const particles::ParticleSet& p, std::size_t i, const Vec3& centre, const Vec3& velocity);
  SpreadSums& operator+=(const SpreadSums& o);
};

/// The aggregate of these sums: centre and velocity from `c`, inertia and the rest from `s` (which must
/// have been summed about exactly that centre and velocity), spin, period and axes derived.
[[nodiscard]] Aggregate make_aggregate(std::uint64_t label, const CentreSums& c, const SpreadSums& s);

/// The centre and velocity that make_aggregate takes from `c` (the second pass sums about them).
[[nodiscard]] Vec3 centre_of(const CentreSums& c);
[[nodiscard]] Vec3 velocity_of(const CentreSums& c);

/// The aggregates of one rank's spheres, heaviest first (ties: by label). `gap` >= 0 in units of the
/// smaller radius of a pair: 0 links spheres that touch or overlap.
[[nodiscard]] std::vector<Aggregate> find_aggregates(const particles::ParticleSet& p, double gap);

/// Union-find over rows; the root of a group is its lowest row.
class RowGroups {
 public:
  explicit RowGroups(std::size_t n);
  [[nodiscard]] std::size_t root(std::size_t i);
  void join(std::size_t a, std::size_t b);

 private:
  std::vector<std::size_t> parent_;
};

/// Joins, in `groups` (sized p.size()), every pair of rows of `p` within linking reach (see the top).
void link_touching(const particles::ParticleSet& p, double gap, RowGroups& groups);

/// One aggregate of the given rows of `p` (ascending), with every property above.
[[nodiscard]] Aggregate describe_aggregate(const particles::ParticleSet& p, std::vector<std::size_t> members);

/// The union of two aggregates, from their records alone: mass, centre and velocity combined, inertia and
/// angular momentum moved to the new centre (parallel axes), volumes and counts added, the lower label.
/// The bounding radius is max(|c_a - c| + b_a, |c_b - c| + b_b): a bound on the members' true maximum.
[[nodiscard]] Aggregate merged(const Aggregate& a, const Aggregate& b);

/// Heaviest first; ties by label, so that the order depends on the particles alone (not on their rows
/// or ranks).
void sort_heaviest_first(std::vector<Aggregate>& aggregates);

/// The cumulative size-frequency distribution: equivalent diameters, largest first; the k-th entry has
/// k + 1 aggregates at least as large.
[[nodiscard]] std::vector<double> cumulative_sizes(const std::vector<Aggregate>& aggregates);

}  // namespace gravel::analysis

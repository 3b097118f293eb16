// analysis: the outcome of a reaccumulation, as a rubble-pile study reports it (pkdgrav's companion
// analysis): the aggregates of touching spheres (aggregates.hpp), those that will collide joined
// (two_body.hpp), and of the largest remnant its share of the mass, spin, obliquity, shape, bulk density
// and porosity; its satellites, the binaries among the other bodies, and the escaping mass.
//
// Collective: the aggregates are found on the domain decomposition (decomposed_aggregates.hpp: O(N/P)
// particles per rank), then every rank works on the same aggregate records (O(K) for K aggregates; the
// joins and binaries are O(K^2)), so every field (lists included) is the same on every rank, and the same
// on every rank count but for the rounding of the moments' partial sums. Only the largest remnant's body
// is looked at again: each rank's spheres of it are reduced to their convex hull's vertices, gathered.
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include "gravel/analysis/aggregates.hpp"
#include "gravel/core/constants.hpp"
#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::analysis {

struct OutcomeOptions {
  double gap = 0.1;         // friends-of-friends linking gap in units of the smaller radius (aggregates.hpp)
  bool join_bound = true;   // join the aggregates that will collide (two_body.hpp's join_colliding)
  double G = constants::G;  // m^3 kg^-1 s^-2
};

/// The largest remnant: the heaviest aggregate after joining. Its share of the mass counts what the join
/// adds (bound clumps on colliding orbits, still in flight); its spin, obliquity, shape, hull, density and
/// porosity are those of its body, the heaviest aggregate of touching spheres in it (without joining, the
/// same). On a real handoff output the joined remnant held 1,106 aggregates spread over 10^7 m: its hull
/// would have given a bulk density of 56 kg/m^3.
struct LargestRemnant {
  std::size_t n_members = 0;
  double mass_fraction = 0.0;    // of all particles' mass
  std::size_t body_members = 0;  // spheres of its body (touching)
  double body_fraction = 0.0;    // the body's share of all particles' mass
  double spin_period = 0.0;      // s; infinite without spin
  /// Angle between its spin vector (I^-1 L about its own centre) and the total angular momentum of all
  /// particles about their centre of mass (orbits and spins) [rad]; NaN if either is zero.
  double obliquity = 0.0;
  Vec3 semi_axes = Vec3::Zero();   // of the uniform ellipsoid of its principal moments, a >= b >= c [m]
  double ellipsoid_density = 0.0;  // mass over that ellipsoid's volume [kg/m^3]
  /// The convex hull of its spheres: the hull of their centres inflated by the mean radius of the spheres
  /// on it (Steiner's formula; exact for spheres of one radius) [m^3].
  double hull_volume = 0.0;
  double hull_density = 0.0;         // mass / hull_volume [kg/m^3]
  double porosity = 0.0;             // 1 - (sum of the spheres' volumes) / hull_volume
  double equivalent_diameter = 0.0;  // m
};

/// An aggregate bound to the largest remnant (two-body energy with it < 0) and not joined to it.
struct Satellite {
  std::size_t aggregate = 0;  // index into Outcome::aggregates
  double mass_fraction = 0.0;
  double semi_major_axis = 0.0;  // of the orbit relative to the largest remnant [m]
  double eccentricity = 0.0;
  double pericentre = 0.0;  // m
};

/// Two aggregates, neither the largest remnant nor its satellite, each the other's most bound partner
/// (lowest two-body energy) among those.
struct Binary {
  std::array<std::size_t, 2> aggregates{};  // the heavier first
  std::array<double, 2> mass_fractions{};
  double semi_major_axis = 0.0;  // m
  double eccentricity = 0.0;
};

/// An aggregate unbound from the largest remnant (two-body energy with it >= 0).
struct Escaper {
  std::size_t aggregate = 0;
  double mass = 0.0;               // kg
  double speed_at_infinity = 0.0;  // relative to the largest remnant, sqrt(2 E / mu) [m/s]
};

struct Outcome {
  OutcomeOptions options;
  std::size_t n_particles = 0;           // 0: no particles, and nothing else is filled
  double total_mass = 0.0;               // kg
  Vec3 angular_momentum = Vec3::Zero();  // of all particles about their centre of mass [kg m^2/s]
  /// Heaviest first, after joining. Without members from the decomposed analysis; the serial one fills
  /// them for the touching aggregates (join_bound false) and leaves them empty for joined ones.
  std::vector<Aggregate> aggregates;
  std::size_t n_joined = 0;  // joins made by the boundness rule
  LargestRemnant largest;
  double second_fraction = 0.0;       // the second heaviest aggregate's share of the mass (0 if none)
  std::vector<Satellite> satellites;  // heaviest first
  std::vector<Binary> binaries;       // in the order of their heavier member
  double escaping_fraction = 0.0;     // the escapers' share of the mass (retired ones included)
  std::vector<Escaper> escapers;      // heaviest first (those still in the run)
  /// Escapers retired from the run (run.escape_radius; count_retired): single spheres flying free, in
  /// total_mass, every share of the mass and escaping_fraction, but in no aggregate nor in `escapers`.
  std::size_t n_retired = 0;
  double retired_mass = 0.0;              // kg
  std::vector<double> retired_diameters;  // m
};

/// Collective over comm: every rank passes its own particles (ids unique over all ranks). Every rank gets
/// the same Outcome (see the top of this file): the aggregates within `options.gap`; if
/// `options.join_bound`, those gravitationally bound as a two-body pair whose pericentre lies inside the
/// sum of their bounding radii joined (they will collide: a reaccumulating clump), while bound pairs with
/// the pericentre outside stay apart (satellites, binaries); then the largest remnant, its satellites, the
/// binaries among the rest, and the escapers.
[[nodiscard]] Outcome analyse_outcome(const particles::ParticleSet& local, const parallel::Communicator& comm,
                                      const OutcomeOptions& options);

/// Makes `o`, the outcome of the particles still in a run, that of the whole system: the retired escapers
/// (their masses and radii) join its mass, and every share (of the remnant, its body, the second largest,
/// the satellites and binaries) becomes a share of the whole; they count as escaping mass, and the
/// heaviest of them is the second largest body if it outweighs the one in the run.
void count_retired(Outcome& o, std::span<const double> masses, std::span<const double> radii);
/// The same when only their count and total mass are known (no diameters for the size distribution).
void count_retired(Outcome& o, std::size_t count, double mass);

/// Equivalent diameters of the aggregates and of the retired escapers, largest first: the cumulative
/// size-frequency distribution (the k-th is the size that k bodies reach).
[[nodiscard]] std::vector<double> cumulative_sizes(const Outcome& o);

/// The same on particles already whole on the calling rank (serial; `all` in any row order, but the
/// aggregates' member rows refer to it).
[[nodiscard]] Outcome analyse_outcome(const particles::ParticleSet& all, const OutcomeOptions& options);

}  // namespace gravel::analysis

// analysis: two aggregates as a two-body problem — their relative Kepler orbit (bound or not, semi-major
// axis, eccentricity, pericentre, speed at infinity) and the joining of those that will collide
// (pkdgrav-style: bound, with the pericentre inside the sum of their bounding radii).
#pragma once

#include <vector>

#include "gravel/analysis/aggregates.hpp"
#include "gravel/core/vec3.hpp"

namespace gravel::analysis {

/// The relative orbit of two point masses m1, m2 under G: r = x2 - x1, v = v2 - v1, mu = G (m1 + m2).
struct TwoBodyOrbit {
  double specific_energy = 0.0;  // v^2 / 2 - mu / r [J/kg]; the pair's energy is that times m1 m2 / (m1 + m2)
  double energy = 0.0;           // the pair's orbital energy in its centre-of-mass frame [J]
  bool bound = false;            // specific_energy < 0
  double semi_major_axis = 0.0;  // -mu / (2 specific_energy) [m]; negative when unbound, infinite at 0
  double eccentricity = 0.0;     // sqrt(1 + 2 specific_energy h^2 / mu^2)
  double pericentre = 0.0;       // h^2 / (mu (1 + e)) [m], bound or not
  double speed_at_infinity = 0.0;  // sqrt(2 specific_energy) when unbound, else 0 [m/s]
};

[[nodiscard]] TwoBodyOrbit two_body_orbit(double m1, const Vec3& x1, const Vec3& v1, double m2,
                                          const Vec3& x2, const Vec3& v2, double G);
[[nodiscard]] TwoBodyOrbit two_body_orbit(const Aggregate& a, const Aggregate& b, double G);

/// True if a and b will collide as a two-body pair: bound, and the pericentre at most the sum of their
/// bounding radii (an overlapping pair, r below that sum, is bound or not by its energy alone).
[[nodiscard]] bool will_collide(const Aggregate& a, const Aggregate& b, double G);

/// The aggregates after joining, and where each of the touching ones went.
struct Joined {
  std::vector<Aggregate> aggregates;  // heaviest first
  std::vector<std::size_t> part_of;   // per input aggregate: the index of the joined one holding it
  std::size_t joins = 0;
};

/// Joins the aggregates that will collide (will_collide), pkdgrav-style: in passes over the heaviest
/// first, each aggregate takes in every lighter one that will collide with it (merged(): its mass, centre,
/// velocity and bounding radius updated after each); passes repeat until one joins nothing. Bound pairs
/// whose pericentre is outside their bounding radii (satellites, binaries) stay apart. Works on the
/// records alone, so the same on every rank. O(K^2) per pass in the K aggregates.
[[nodiscard]] Joined join_colliding(std::vector<Aggregate> aggregates, double G);

}  // namespace gravel::analysis

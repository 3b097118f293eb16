// ic: random close packings of spheres in a periodic cube, monodisperse or polydisperse, by a force-biased
// algorithm. Serial and deterministic; no MPI, no I/O. Carving a shape out of the result: packing.hpp.
#pragma once

#include <cstdint>
#include <variant>
#include <vector>

#include "gravel/ic/packing.hpp"

namespace gravel::ic {

/// Radius distributions [m]. Sphere i draws its radius from Rng::stream(seed', i) (RadiiList: radii[i]).
struct RadiiEqual {
  double radius = 1.0;
};
struct RadiiUniform {  // radius uniform in [min, max]
  double min = 0.5;
  double max = 1.0;
};
struct RadiiPowerLaw {  // dN/dr proportional to r^-exponent on [min, max] (any real exponent)
  double min = 0.5;
  double max = 1.0;
  double exponent = 3.0;
};
struct RadiiList {  // sphere i gets radii[i]
  std::vector<double> radii;
};
using RadiusDistribution = std::variant<RadiiEqual, RadiiUniform, RadiiPowerLaw, RadiiList>;

struct RandomPacking {
  std::int64_t n = 0;                       // spheres (RadiiList: 0 or the list's length)
  RadiusDistribution radii = RadiiEqual{};  // m
  double packing_fraction = 0.63;           // target: stop as soon as the overlap-free packing reaches it
  double density = 0.0;                     // kg/m^3 of the spheres' material; 0 leaves every mass 0
  std::int64_t max_iterations = 20000;      // then stop with the packing reached so far
  // The algorithm's knobs. The defaults jam equal spheres at ~0.637 (0.63 is reached in ~700 iterations);
  // a slower contraction (larger) packs denser, up to ~0.64, and takes proportionally longer.
  double initial_packing_fraction = 0.75;  // of the outer spheres around the random initial centres
  double contraction = 1500.0;             // iterations over which the outer scale closes 1/e of its gap
  double relaxation = 1.5;                 // over-relaxation of the overlap removal, in (0, 2)
};

/// The radii of RandomPacking::radii for n spheres; sphere i draws from its own stream, so any subset of
/// indices gets the same radii. Throws ConfigError for an invalid distribution.
[[nodiscard]] std::vector<double> sample_radii(const RadiusDistribution& radii, std::int64_t n,
                                               std::uint64_t seed);

/// A random close packing of p.n spheres with the radii of p.radii in a periodic cube.
///
/// Force-biased algorithm (Moscinski, Bargiel, Rycerz & Jacobs 1989, Mol. Simul. 3, 201; Bargiel &
/// Moscinski 1991, Comput. Phys. Commun. 64, 183), in this code's own variant: every centre carries an
/// outer sphere s_out r_i and an inner one s_in r_i, s_in being the largest scale at which no two spheres
/// overlap (its packing fraction is the true one). The centres start uniform at random in a cube that the
/// outer spheres fill to initial_packing_fraction. Each iteration is one Gauss-Seidel sweep over a Verlet
/// list (periodic cell grid, O(n)) that pushes every overlapping pair of outer spheres apart along its line
/// of centres by `relaxation` x its overlap, the smaller sphere moving more (shares r_j^3 : r_i^3), then
/// shrinks s_out toward s_in by (s_out - s_in) / contraction (at most 0.2 s_out / contraction). It stops
/// once s_in gives p.packing_fraction, or when the two scales meet (jammed: the densest this protocol
/// reaches from that start, ~0.637 for equal spheres, ~0.64-0.67 polydisperse), or after max_iterations.
/// The inner configuration is then scaled to the requested radii (box = L / s_in, and a further 1e-10 so
/// that rounding never makes two spheres touch; a reached target is met exactly by dilating the centres,
/// since the first sweeps overshoot a low one) and checked pair by pair (PeriodicPacking::min_gap).
///
/// Serial and deterministic: the same parameters and seed give the same bits. Throws ConfigError for
/// invalid parameters, including too few spheres for a cube at least 6 largest radii wide.
[[nodiscard]] PeriodicPacking random_close_packing(const RandomPacking& p, std::uint64_t seed);

}  // namespace gravel::ic

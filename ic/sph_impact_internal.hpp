// ic (internal): what the two styles of sph_impact share — the shape and the core's lattice, random
// directions, hash grids, the crater's frame, the sparse spray of ejecta. Only ic/sph_impact*.cpp use it.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <unordered_map>
#include <utility>
#include <vector>

#include "gravel/core/constants.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/core/vec3.hpp"
#include "gravel/ic/sph_impact.hpp"

namespace gravel::ic::detail {

inline constexpr double kDegree = constants::pi / 180.0;

/// Ejecta placement (see sph_impact()): in lattice spacings d.
inline constexpr double kEjectaSeparation =
    1.3;  // > 2 x 0.62: their equal-volume spheres at rho0 do not touch
inline constexpr double kEjectaClearance = 2.5;  // from the core's surface: beyond a 1.5-2 d linking length
inline constexpr double kMaxSmoothing = 2.0;  // h cap, below the clearance so no ejecta's h reaches the core
inline constexpr int kMaxEjectaAttempts = 100000;  // redraws per ejecta particle before giving up

/// Throws ConfigError "sph_impact.<key> must be <rule>, got <value>." unless `ok`.
void require_parameter(bool ok, const char* key, const char* rule, double value);

Vec3 unit_vector(Rng& rng);
/// Two unit vectors completing `axis` (unit) to a right-handed orthonormal basis.
std::pair<Vec3, Vec3> perpendiculars(const Vec3& axis);
/// A direction uniform in the cone of half-angle `half_angle` about unit `axis`.
Vec3 in_cone(const Vec3& axis, double half_angle, Rng& rng);

/// Cell of edge `cell` holding x, as one hash key (21 bits per axis; a wrapped key only costs a
/// distance test).
std::uint64_t cell_key(const Vec3& x, double cell, int dx = 0, int dy = 0, int dz = 0);

/// Points accepted only when no accepted point is closer than `separation`: a hash grid of that cell
/// size, so a candidate meets the points of its 27 neighbouring cells.
class SeparatedPoints {
 public:
  explicit SeparatedPoints(double separation) : separation_(separation) {}
  bool try_add(const Vec3& x);

 private:
  double separation_;
  std::unordered_map<std::uint64_t, std::vector<Vec3>> cells_;
};

/// Points in a hash grid of cell edge `cell`, asked for the distance to the nearest of them.
class PointGrid {
 public:
  explicit PointGrid(double cell) : cell_(cell) {}
  void add(const Vec3& x) { cells_[cell_key(x, cell_)].push_back(x); }
  /// Distance from x to the nearest point: exact if below the cell edge, else some value >= it (infinity
  /// if no point is in the 27 cells around x).
  [[nodiscard]] double nearest(const Vec3& x) const;
  /// No point closer to x than r (r at most the cell edge); stops at the first one found.
  [[nodiscard]] bool clear_of(const Vec3& x, double r) const;

 private:
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<Vec3>> cells_;
};

/// SPH summation density rho(x) = sum_j m_j W(|x - x_j|, h) at each of `at`, over all `points`, with the
/// cubic spline kernel of support 2 h (Monaghan 1992), W(0) = 1 / (pi h^3): m_j = mass(j) * unit_mass
/// (the sparse style's equal masses: mass(j) = 1, unit_mass = m).
template <class Mass>
std::vector<double> summation_density(std::span<const Vec3> points, Mass mass, double unit_mass, double h,
                                      std::span<const Vec3> at) {
  const double support = 2.0 * h;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells;
  for (std::size_t j = 0; j < points.size(); ++j)
    cells[cell_key(points[j], support)].push_back(static_cast<std::uint32_t>(j));
  const double norm = unit_mass / (constants::pi * h * h * h);
  std::vector<double> rho(at.size(), 0.0);
  for (std::size_t i = 0; i < at.size(); ++i) {
    double sum = 0.0;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells.find(cell_key(at[i], support, dx, dy, dz));
          if (it == cells.end()) continue;
          for (const std::uint32_t j : it->second) {
            const double q = (at[i] - points[j]).norm() / h;
            if (q < 1.0)
              sum += mass(j) * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
            else if (q < 2.0)
              sum += mass(j) * (0.25 * (2.0 - q) * (2.0 - q) * (2.0 - q));
          }
        }
    rho[i] = norm * sum;
  }
  return rho;
}

CoreShape draw_shape(double radius, Rng& rng);

/// The core's sites: the cubic lattice of spacing `spacing` inside the shape, n_core of them (the
/// outermost extra ones dropped), in (k, j, i) lattice order (sph_impact() step 2).
struct CoreLattice {
  double spacing = 0.0;
  std::vector<Vec3> sites;
};
CoreLattice core_lattice(const CoreShape& shape, std::uint64_t n_core);

/// The core's velocity field: rigid rotation plus homologous expansion about the origin.
struct CoreMotion {
  Vec3 omega = Vec3::Zero();    // rad/s
  double expansion_rate = 0.0;  // 1/s
  [[nodiscard]] Vec3 at(const Vec3& x) const { return omega.cross(x) + expansion_rate * x; }
};

/// The impact crater (shape.craters[0]) seen from its axis: normal, two perpendiculars, rim radius.
struct CraterFrame {
  Vec3 centre = Vec3::Zero();
  double radius = 0.0;  // of the bite, b_0
  Vec3 normal = Vec3::UnitZ();
  Vec3 t1 = Vec3::UnitX();
  Vec3 t2 = Vec3::UnitY();
  double rim = 0.0;  // radius of the rim circle about the axis
  /// A point of the bowl within `reach` of the crater's axis, and the outward unit vector across the axis.
  std::pair<Vec3, Vec3> launch_point(Rng& rng, double reach) const;
};
CraterFrame crater_frame(const CoreShape& shape);

/// One particle of the sparse spray: where it is, how it moves, whether it is impactor material.
struct SprayParticle {
  Vec3 position;
  Vec3 velocity;
  bool impactor = false;
};

/// The sparse style's ejecta, sph_impact() steps 3-5: n_spray - n_slow in the jets, then n_slow in the
/// curtain, all drawn from `rng` (the curtain first if `slow_first`: it has the least room, by the crater;
/// the rows stay jets first). A drawn position is kept if accept(x) (which records it), else redrawn;
/// ConfigError after kMaxEjectaAttempts redraws.
std::vector<SprayParticle> draw_spray(const SphImpact& p, const CraterFrame& crater, const CoreMotion& motion,
                                      double spacing, double escape_speed, std::uint64_t n_spray,
                                      std::uint64_t n_slow, bool slow_first, Rng& rng,
                                      const std::function<bool(const Vec3&)>& accept);

/// The coherent style (sph_impact() with style coherent); the checks common to both styles are done.
SphImpactState sph_impact_coherent(const SphImpact& parameters, std::uint64_t seed);

}  // namespace gravel::ic::detail

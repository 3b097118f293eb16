// gravity (internal): the tile kernel of direct summation — sources against a tile of targets.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace gravel::gravity::detail {

/// Targets per call of the kernel: their coordinates and accumulators stay in L1/L2 while every source
/// of a block streams past them.
inline constexpr std::size_t kTileSize = 512;

/// Positions and softening radii in separate arrays, so the target loop vectorises.
struct Coordinates {
  std::vector<double> x, y, z, radius, mass;
  [[nodiscard]] std::size_t size() const { return x.size(); }
  void resize(std::size_t n) { x.resize(n), y.resize(n), z.resize(n), radius.resize(n), mass.resize(n); }
};

/// Compensated accumulators (value + error) per target, per component.
struct Accumulators {
  std::vector<double> ax, ax_err, ay, ay_err, az, az_err, phi, phi_err;
  void reset(std::size_t n);
};

struct KernelParams {
  bool spline = true;         // spline with T = R_i + R_j, else Plummer
  double plummer_eps2 = 0.0;  // eps^2 for Plummer
  bool with_potential = false;
  /// Source j is the same particle as target i when j == i + self_offset; negative: no self pairs.
  std::int64_t self_offset = -1;
};

/// Adds the contributions of `sources` (m_j b dr and m_j g: the caller multiplies by G) to the targets
/// [begin, end), end - begin <= kTileSize.
void accumulate(const Coordinates& targets, std::size_t begin, std::size_t end, const Coordinates& sources,
                const KernelParams& params, Accumulators& acc);

}  // namespace gravel::gravity::detail

// ic (internal): the periodic cell grid the packing generators find neighbours with. Knows nothing of
// particles or of the packing algorithm: points in a periodic cube, candidate pairs, the overlap check.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "gravel/core/vec3.hpp"

namespace gravel::ic::detail {

/// A point of the packing: three packed doubles, cheaper to index in the inner loops than an Eigen vector.
struct Point {
  double x = 0.0, y = 0.0, z = 0.0;
};

/// The 27 periodic images of a cube of edge `box`: image code 9 (sz + 1) + 3 (sy + 1) + (sx + 1) is the
/// shift box (sx, sy, sz), s in {-1, 0, 1}. Code 13 is no shift.
class PeriodicImages {
 public:
  static constexpr std::uint8_t none = 13;

  explicit PeriodicImages(double box) noexcept;
  [[nodiscard]] const Point& shift(std::uint8_t code) const noexcept { return shift_[code]; }

 private:
  std::array<Point, 27> shift_{};
};

/// Puts x into [0, box): periodic wrap that never returns box itself (x = -tiny would round to box).
[[nodiscard]] double wrap(double x, double box) noexcept;

/// Points of the periodic cube [0, box)^3 binned into n^3 cubic cells about `cell` wide and sorted by cell
/// (a counting sort: ties keep their input order, so the result is deterministic). Queries reach at most
/// `max_reach`; the grid is coarsened until the cells that far from a cell are distinct cells, and with
/// fewer than 3 cells a side it degenerates to one cell where every pair is a candidate with its minimum
/// image, which needs box >= 2 max_reach (the caller's to guarantee).
class PeriodicGrid {
 public:
  /// Positions must already be in [0, box).
  PeriodicGrid(std::span<const Point> positions, double box, double cell, double max_reach);

  /// order()[k] is the input index of the k-th point in cell order.
  [[nodiscard]] std::span<const std::uint32_t> order() const noexcept { return order_; }
  [[nodiscard]] int cells_per_side() const noexcept { return n_side_; }

  /// For every point k in cell order: on_point(k), then visit(l, image) for the candidates l != k whose
  /// cell comes within reach(k) of k's cell (a superset of the points within reach(k) of k). `image` is the
  /// PeriodicImages code of the shift that brings point l next to point k. With Half, only the later points
  /// of k's own cell and the points of the lexicographically forward half of the other cells: with a
  /// constant reach, every unordered pair within it is then visited exactly once. `sorted` are the
  /// positions in cell order (only the degenerate grid reads them, for the minimum image).
  template <bool Half, class Reach, class OnPoint, class Visit>
  void for_each_candidate(std::span<const Point> sorted, Reach&& reach, OnPoint&& on_point,
                          Visit&& visit) const;

 private:
  struct Offset {
    int dx, dy, dz;
    double min_distance;  // between any two points of cells this far apart
    bool forward;         // lexicographically after (0, 0, 0)
  };

  double box_;
  int n_side_ = 1;
  std::vector<Offset> offsets_;            // nonzero cell offsets within max_reach, nearest first
  std::vector<std::uint32_t> order_;       // cell order -> input index
  std::vector<std::uint32_t> cell_of_;     // cell of the k-th point in cell order
  std::vector<std::uint32_t> cell_start_;  // points [cell_start_[c], cell_start_[c + 1]) are in cell c
};

/// The smallest surface gap |x_i - x_j| - (r_i + r_j) over the pairs whose gap is below the smallest radius
/// (minimum image in the periodic cube [0, box)^3); +infinity if there is none. Negative means an overlap.
/// Needs box >= 2 (2 max radius + min radius).
[[nodiscard]] double min_periodic_gap(std::span<const Vec3> positions, std::span<const double> radii,
                                      double box);

// ---- implementation ----------------------------------------------------------------------------------

template <bool Half, class Reach, class OnPoint, class Visit>
void PeriodicGrid::for_each_candidate(std::span<const Point> sorted, Reach&& reach, OnPoint&& on_point,
                                      Visit&& visit) const {
  const auto n = static_cast<std::uint32_t>(order_.size());
  if (n_side_ == 1) {
    const double half = 0.5 * box_;
    for (std::uint32_t k = 0; k < n; ++k) {
      on_point(k);
      const Point& p = sorted[k];
      for (std::uint32_t l = Half ? k + 1 : 0; l < n; ++l) {
        if (l == k) continue;
        const Point& q = sorted[l];
        const int sx = q.x - p.x > half ? -1 : (q.x - p.x < -half ? 1 : 0);
        const int sy = q.y - p.y > half ? -1 : (q.y - p.y < -half ? 1 : 0);
        const int sz = q.z - p.z > half ? -1 : (q.z - p.z < -half ? 1 : 0);
        visit(l, static_cast<std::uint8_t>(9 * (sz + 1) + 3 * (sy + 1) + (sx + 1)));
      }
    }
    return;
  }
  const int side = n_side_;
  for (std::uint32_t k = 0; k < n; ++k) {
    on_point(k);
    const std::uint32_t c = cell_of_[k];
    for (std::uint32_t l = Half ? k + 1 : cell_start_[c]; l < cell_start_[c + 1]; ++l)
      if (l != k) visit(l, PeriodicImages::none);
    const double r = reach(k);
    const int cx = static_cast<int>(c % static_cast<std::uint32_t>(side));
    const int cy = static_cast<int>(c / static_cast<std::uint32_t>(side) % static_cast<std::uint32_t>(side));
    const int cz = static_cast<int>(c / static_cast<std::uint32_t>(side * side));
    for (const Offset& o : offsets_) {
      if (o.min_distance >= r) break;
      if (Half && !o.forward) continue;
      // Across the low face of the cube the neighbour lies near `box`: its image next to k is shifted by
      // -box (s = -1); across the high face, by +box. Offsets never exceed half the grid, so one wrap does.
      int x = cx + o.dx, y = cy + o.dy, z = cz + o.dz;
      int sx = 0, sy = 0, sz = 0;
      if (x < 0)
        x += side, sx = -1;
      else if (x >= side)
        x -= side, sx = 1;
      if (y < 0)
        y += side, sy = -1;
      else if (y >= side)
        y -= side, sy = 1;
      if (z < 0)
        z += side, sz = -1;
      else if (z >= side)
        z -= side, sz = 1;
      const auto cell = static_cast<std::uint32_t>((z * side + y) * side + x);
      const auto image = static_cast<std::uint8_t>(9 * (sz + 1) + 3 * (sy + 1) + (sx + 1));
      for (std::uint32_t l = cell_start_[cell]; l < cell_start_[cell + 1]; ++l) visit(l, image);
    }
  }
}

}  // namespace gravel::ic::detail

#include "packing_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

namespace gravel::ic::detail {

PeriodicImages::PeriodicImages(double box) noexcept {
  for (int code = 0; code < 27; ++code)
    shift_[code] = Point{(code % 3 - 1) * box, (code / 3 % 3 - 1) * box, (code / 9 - 1) * box};
}

double wrap(double x, double box) noexcept {
  x -= box * std::floor(x / box);
  return x < box ? x : x - box;  // x in [-tiny, 0) rounds to box above
}

PeriodicGrid::PeriodicGrid(std::span<const Point> positions, double box, double cell, double max_reach)
    : box_(box) {
  const auto n = static_cast<std::uint32_t>(positions.size());
  // At most ~8 cells per point: finer buys nothing, and the cell count stays an exact 32-bit integer.
  const double cap = std::cbrt(8.0 * std::max<double>(n, 1)) + 1.0;
  int side = static_cast<int>(std::clamp(std::floor(box / cell), 1.0, cap));
  int reach_cells = 1;
  for (; side >= 3; --side) {
    reach_cells = static_cast<int>(std::ceil(max_reach / (box / side)));
    if (2 * reach_cells + 1 <= side) break;  // the cells within reach of a cell are distinct cells
  }
  n_side_ = side >= 3 ? side : 1;
  const auto s = static_cast<std::uint32_t>(n_side_);
  const std::uint32_t n_cells = s * s * s;
  const double per_length = n_side_ / box;
  auto index = [&](double x) { return std::min(s - 1, static_cast<std::uint32_t>(x * per_length)); };

  std::vector<std::uint32_t> cell_of_input(n);
  cell_start_.assign(n_cells + 1, 0);
  for (std::uint32_t i = 0; i < n; ++i) {
    const Point& p = positions[i];
    cell_of_input[i] = n_side_ == 1 ? 0 : (index(p.z) * s + index(p.y)) * s + index(p.x);
    ++cell_start_[cell_of_input[i] + 1];
  }
  for (std::uint32_t c = 0; c < n_cells; ++c) cell_start_[c + 1] += cell_start_[c];
  order_.resize(n);
  cell_of_.resize(n);
  std::vector<std::uint32_t> next(cell_start_.begin(), cell_start_.end() - 1);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t k = next[cell_of_input[i]]++;
    order_[k] = i;
    cell_of_[k] = cell_of_input[i];
  }
  if (n_side_ == 1) return;

  const double h = box / n_side_;
  const int m = reach_cells;
  for (int dz = -m; dz <= m; ++dz)
    for (int dy = -m; dy <= m; ++dy)
      for (int dx = -m; dx <= m; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        auto gap = [](int d) { return std::max(0, std::abs(d) - 1); };
        const double min_distance =
            h * std::sqrt(static_cast<double>(gap(dx) * gap(dx) + gap(dy) * gap(dy) + gap(dz) * gap(dz)));
        if (min_distance >= max_reach) continue;
        const bool forward = dz > 0 || (dz == 0 && (dy > 0 || (dy == 0 && dx > 0)));
        offsets_.push_back(Offset{dx, dy, dz, min_distance, forward});
      }
  std::sort(offsets_.begin(), offsets_.end(), [](const Offset& a, const Offset& b) {
    return std::tie(a.min_distance, a.dz, a.dy, a.dx) < std::tie(b.min_distance, b.dz, b.dy, b.dx);
  });
}

double min_periodic_gap(std::span<const Vec3> positions, std::span<const double> radii, double box) {
  const std::size_t n = positions.size();
  if (n < 2) return std::numeric_limits<double>::infinity();
  std::vector<Point> wrapped(n);
  double r_min = radii[0], r_max = radii[0], r_sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    wrapped[i] = Point{wrap(positions[i].x(), box), wrap(positions[i].y(), box), wrap(positions[i].z(), box)};
    r_min = std::min(r_min, radii[i]);
    r_max = std::max(r_max, radii[i]);
    r_sum += radii[i];
  }
  // Each pair is measured from its larger sphere (ties: the later one), which reaches 2 r + r_min.
  const PeriodicGrid grid(wrapped, box, 2.0 * r_sum / static_cast<double>(n) + r_min, 2.0 * r_max + r_min);
  std::vector<Point> sorted(n);
  std::vector<double> radius(n);
  for (std::size_t k = 0; k < n; ++k) {
    sorted[k] = wrapped[grid.order()[k]];
    radius[k] = radii[grid.order()[k]];
  }
  const PeriodicImages images(box);
  double gap = std::numeric_limits<double>::infinity();
  std::uint32_t k = 0;
  grid.for_each_candidate<false>(
      sorted, [&](std::uint32_t p) { return 2.0 * radius[p] + r_min; }, [&](std::uint32_t p) { k = p; },
      [&](std::uint32_t l, std::uint8_t image) {
        if (radius[l] > radius[k] || (radius[l] == radius[k] && l < k)) return;
        const Point& s = images.shift(image);
        const double dx = sorted[l].x + s.x - sorted[k].x, dy = sorted[l].y + s.y - sorted[k].y,
                     dz = sorted[l].z + s.z - sorted[k].z;
        const double reach = radius[k] + radius[l] + r_min;
        const double d2 = dx * dx + dy * dy + dz * dz;
        if (d2 < reach * reach) gap = std::min(gap, std::sqrt(d2) - (radius[k] + radius[l]));
      });
  return gap;
}

}  // namespace gravel::ic::detail

// Tree::summarise — bottom-up geometry: box, mass, centre of mass, b_max and the largest radius, in double.
#include <cmath>

#include "gravel/tree/tree.hpp"

namespace gravel::tree {

namespace {

/// Cells of at least this many particles (the top cells, summarised after the subtrees on one thread) are
/// scanned on all threads.
constexpr std::uint32_t kParallelScan = std::uint32_t{1} << 16;

/// max |x - com| over the cell's particles; stops early once `bound` (an upper bound) is reached.
double exact_b_max(const particles::ParticleSet& p, const Cell& cell, double bound) {
  const double bound2 = bound * bound;
  double b2 = 0.0;
  if (cell.count >= kParallelScan) {
    // Without the early stop, but the same result: the largest distance (max is exact in any order),
    // or the bound if that reaches it.
    const auto end = static_cast<std::ptrdiff_t>(cell.first + cell.count);
#pragma omp parallel for schedule(static) reduction(max : b2)
    for (auto i = static_cast<std::ptrdiff_t>(cell.first); i < end; ++i)
      b2 = std::max(b2, (p.position[i] - cell.com).squaredNorm());
    return b2 >= bound2 ? bound : std::sqrt(b2);
  }
  for (std::uint32_t i = cell.first; i < cell.first + cell.count; ++i) {
    b2 = std::max(b2, (p.position[i] - cell.com).squaredNorm());
    if (b2 >= bound2) return bound;
  }
  return std::sqrt(b2);
}

}  // namespace

void Tree::summarise(const particles::ParticleSet& p, std::uint32_t c, std::span<const std::uint32_t> done) {
  for (const std::uint32_t d : done)
    if (d == c) return;
  Cell& cell = cells_[c];
  if (cell.is_leaf()) {
    Box box;
    double mass = 0.0, max_radius = 0.0;
    Vec3 weighted = Vec3::Zero();
    for (std::uint32_t i = cell.first; i < cell.first + cell.count; ++i) {
      box.extend(p.position[i]);
      mass += p.mass[i];
      weighted += p.mass[i] * p.position[i];
      max_radius = std::max(max_radius, p.radius[i]);
    }
    // Massless particles (tracers) still need a centre; the box centre serves.
    const Vec3 com = mass > 0.0 ? Vec3(weighted / mass) : box.centre();
    double b2 = 0.0;
    for (std::uint32_t i = cell.first; i < cell.first + cell.count; ++i)
      b2 = std::max(b2, (p.position[i] - com).squaredNorm());
    cell.box = box;
    cell.mass = mass;
    cell.com = com;
    cell.max_radius = max_radius;
    cell.b_max = std::sqrt(b2);
    return;
  }
  summarise(p, static_cast<std::uint32_t>(cell.left), done);
  summarise(p, static_cast<std::uint32_t>(cell.right), done);
  const Cell& l = cells_[cell.left];
  const Cell& r = cells_[cell.right];
  cell.box = l.box;
  cell.box.extend(r.box);
  cell.mass = l.mass + r.mass;
  cell.com = cell.mass > 0.0 ? Vec3((l.mass * l.com + r.mass * r.com) / cell.mass) : cell.box.centre();
  cell.max_radius = std::max(l.max_radius, r.max_radius);
  // The farthest particle exactly (a smaller b_max is a smaller opening radius: fewer interactions at
  // the same accuracy). The bounds through the children or the box corners skip most of the scan.
  const double via_children =
      std::max((l.com - cell.com).norm() + l.b_max, (r.com - cell.com).norm() + r.b_max);
  const double bound = std::min(via_children, cell.box.max_distance(cell.com));
  cell.b_max = exact_b_max(p, cell, bound);
}

std::size_t Tree::bytes() const {
  std::size_t staged = 0;
  for (const auto& cells : staging_) staged += cells.capacity() * sizeof(Split);
  return cells_.capacity() * sizeof(Cell) + staged +
         (leaves_.capacity() + subtree_roots_.capacity() + largest_first_.capacity() +
          original_index_.capacity()) *
             sizeof(std::uint32_t);
}

}  // namespace gravel::tree

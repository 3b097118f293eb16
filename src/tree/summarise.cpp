// Tree::summarise — bottom-up geometry (box, centre of mass, b_max, r_open) and multipole moments, in double.
#include <cmath>

#include "gravel/tree/opening.hpp"
#include "gravel/tree/tree.hpp"

namespace gravel::tree {

namespace {

/// max |x - com| over the cell's particles; stops early once `bound` (an upper bound) is reached.
double exact_b_max(const particles::ParticleSet& p, const Cell& cell, double bound) {
  const double bound2 = bound * bound;
  double b2 = 0.0;
  for (std::uint32_t i = cell.first; i < cell.first + cell.count; ++i) {
    b2 = std::max(b2, (p.position[i] - cell.com).squaredNorm());
    if (b2 >= bound2) return bound;
  }
  return std::sqrt(b2);
}

}  // namespace

RawMoments Tree::summarise(const particles::ParticleSet& p, std::int32_t c,
                           std::span<const Summarised> done) {
  for (const auto& d : done)
    if (d.cell == c) return d.moments;
  RawMoments moments{};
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
    for (std::uint32_t i = cell.first; i < cell.first + cell.count; ++i) {
      const Vec3 s = p.position[i] - com;
      b2 = std::max(b2, s.squaredNorm());
      add_particle(moments, p.mass[i], s.data());
    }
    cell.box = box;
    cell.mass = mass;
    cell.com = com;
    cell.max_radius = max_radius;
    cell.b_max = std::sqrt(b2);
  } else {
    const RawMoments left = summarise(p, cell.left, done);
    const RawMoments right = summarise(p, cell.right, done);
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
    const Vec3 dl = l.com - cell.com, dr = r.com - cell.com;
    add_shifted(moments, left, l.mass, dl.data());
    add_shifted(moments, right, r.mass, dr.data());
  }
  cell.r_open = opening_radius(cell.b_max, params_.theta);
  kernel_coefficients(moments, params_.order, cell.mass, cell.b_max,
                      &multipoles_[static_cast<std::size_t>(c) * terms::n_gradient_coefficients]);
  return moments;
}

std::size_t Tree::bytes() const {
  return cells_.capacity() * sizeof(Cell) + leaves_.capacity() * sizeof(std::uint32_t) +
         multipoles_.capacity() * sizeof(float) + original_index_.capacity() * sizeof(std::uint32_t);
}

}  // namespace gravel::tree

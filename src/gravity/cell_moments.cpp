#include "gravel/gravity/cell_moments.hpp"

#include "gravel/core/timer.hpp"
#include "gravel/gravity/multipoles.hpp"
#include "gravel/gravity/opening.hpp"

namespace gravel::gravity {
namespace {

struct Pass {
  const std::vector<tree::Cell>& cells;
  const particles::ParticleSet& p;
  int order;
  double theta;
  std::span<double> r_open;
  std::span<float> multipoles;

  /// Fills cell c's subtree (post-order) and returns c's raw moments about its centre of mass; a cell
  /// in `done` was filled already and returns its moments from there.
  RawMoments fill(std::uint32_t c, std::span<const std::uint32_t> done,
                  std::span<const RawMoments> done_moments) const {
    for (std::size_t k = 0; k < done.size(); ++k)
      if (done[k] == c) return done_moments[k];
    const tree::Cell& cell = cells[c];
    RawMoments moments{};
    if (cell.is_leaf()) {
      for (std::uint32_t i = cell.first; i < cell.first + cell.count; ++i) {
        const Vec3 s = p.position[i] - cell.com;
        add_particle(moments, p.mass[i], s.data());
      }
    } else {
      const RawMoments left = fill(static_cast<std::uint32_t>(cell.left), done, done_moments);
      const RawMoments right = fill(static_cast<std::uint32_t>(cell.right), done, done_moments);
      const tree::Cell& l = cells[cell.left];
      const tree::Cell& r = cells[cell.right];
      const Vec3 dl = l.com - cell.com, dr = r.com - cell.com;
      add_shifted(moments, left, l.mass, dl.data());
      add_shifted(moments, right, r.mass, dr.data());
    }
    r_open[c] = opening_radius(cell.b_max, theta);
    kernel_coefficients(moments, order, cell.mass, cell.b_max,
                        &multipoles[static_cast<std::size_t>(c) * terms::n_gradient_coefficients]);
    return moments;
  }
};

}  // namespace

void CellMoments::compute(const tree::Tree& t, const particles::ParticleSet& p, int order, double theta) {
  Stopwatch clock;
  const std::size_t n_cells = t.cells().size();
  r_open_.resize(n_cells);
  multipoles_.resize(n_cells * terms::n_gradient_coefficients);
  if (n_cells == 0) {
    seconds_ = 0.0;
    return;
  }
  const Pass pass{t.cells(), p, order, theta, r_open_, multipoles_};
  // The tree's parallel subtrees in parallel, then the cells above them.
  const std::vector<std::uint32_t>& roots = t.subtree_roots();
  const std::vector<std::uint32_t>& largest_first = t.subtrees_largest_first();
  std::vector<RawMoments> root_moments(roots.size());
  const auto n_roots = static_cast<std::ptrdiff_t>(roots.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (std::ptrdiff_t i = 0; i < n_roots; ++i) {
    const std::uint32_t s = largest_first[i];
    root_moments[s] = pass.fill(roots[s], {}, {});
  }
  pass.fill(0, roots, root_moments);
  seconds_ = clock.seconds();
}

std::size_t CellMoments::bytes() const {
  return r_open_.capacity() * sizeof(double) + multipoles_.capacity() * sizeof(float);
}

}  // namespace gravel::gravity

// gravity: what tree gravity adds to a tree's cells — the opening radius for theta and the multipole
// kernel coefficients. The tree itself knows only the cells' particles and bounds.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "gravel/core/huge_pages.hpp"
#include "gravel/gravity/multipole_terms.hpp"
#include "gravel/particles/particle_set.hpp"
#include "gravel/tree/tree.hpp"

namespace gravel::gravity {

class CellMoments {
 public:
  /// For every cell of `t` (built over `p`, in tree order): r_open for `theta` and the kernel
  /// coefficients of the multipoles up to `order` (1..4), bottom-up in double. Uses OpenMP threads.
  void compute(const tree::Tree& t, const particles::ParticleSet& p, int order, double theta);

  /// Cell c's opening radius [m] (opening.hpp).
  [[nodiscard]] double r_open(std::size_t c) const { return r_open_[c]; }
  [[nodiscard]] std::span<const double> r_open() const { return r_open_; }
  /// Cell c's kernel coefficients (terms::n_gradient_coefficients floats, see multipoles.hpp; used with
  /// the cell's mass and b_max).
  [[nodiscard]] const float* multipoles(std::size_t c) const {
    return &multipoles_[c * terms::n_gradient_coefficients];
  }
  /// The coefficients' storage, for a tree build to use as scratch: the next compute() rewrites it all.
  [[nodiscard]] std::span<std::byte> storage_to_lend() {
    return std::as_writable_bytes(std::span(multipoles_));
  }
  [[nodiscard]] std::size_t bytes() const;
  /// Wall time of the last compute().
  [[nodiscard]] double seconds() const { return seconds_; }

 private:
  // Every cell's entries are written by compute(), so a resize need not zero them first (serially: 41 MB
  // for the 180,000 cells of 10^6 particles); the walk reads the coefficients all over, on huge pages.
  HugeBuffer<double> r_open_;
  HugeBuffer<float> multipoles_;
  double seconds_ = 0.0;
};

}  // namespace gravel::gravity

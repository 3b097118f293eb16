// gravity: what tree gravity adds to a tree's cells — the opening radius for theta and the multipole
// kernel coefficients. The tree itself knows only the cells' particles and bounds.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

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
  [[nodiscard]] const std::vector<double>& r_open() const { return r_open_; }
  /// Cell c's kernel coefficients (terms::n_gradient_coefficients floats, see multipoles.hpp; used with
  /// the cell's mass and b_max).
  [[nodiscard]] const float* multipoles(std::size_t c) const {
    return &multipoles_[c * terms::n_gradient_coefficients];
  }
  [[nodiscard]] std::size_t bytes() const;
  /// Wall time of the last compute().
  [[nodiscard]] double seconds() const { return seconds_; }

 private:
  std::vector<double> r_open_;
  std::vector<float> multipoles_;
  double seconds_ = 0.0;
};

}  // namespace gravel::gravity

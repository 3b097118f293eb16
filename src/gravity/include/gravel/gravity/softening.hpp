// gravity: the softened pair kernels of PHYSICS.md §2.10 as pure functions. No particles, no MPI.
#pragma once

#include <cmath>

namespace gravel::gravity {

/// Force factor b and potential factor g of one pair: the acceleration of i due to j is
/// G m_j b (r_j - r_i) and its specific potential G m_j g, with r = |r_j - r_i|.
struct PairFactors {
  double b;  // [1/m^3]
  double g;  // [1/m] (negative)
};

/// Cubic-spline softening (Monaghan & Lattanzio 1985) with support T = R_i + R_j = 2h, as pkdgrav uses
/// for finite spheres: exactly Newtonian for r >= T, softened only while the spheres overlap.
/// Requires r > 0 or T > 0.
[[nodiscard]] inline PairFactors spline_factors(double r, double T) noexcept {
  if (r >= T) return {1.0 / (r * r * r), -1.0 / r};
  const double h = 0.5 * T;
  const double inv_h = 1.0 / h;
  const double inv_h3 = inv_h * inv_h * inv_h;
  const double u = r * inv_h;
  const double u2 = u * u;
  const double u3 = u2 * u;
  if (u < 1.0) {
    return {inv_h3 * (4.0 / 3.0 - 1.2 * u2 + 0.5 * u3),
            inv_h * (2.0 / 3.0 * u2 - 0.3 * u2 * u2 + 0.1 * u2 * u3 - 1.4)};
  }
  return {inv_h3 * (8.0 / 3.0 - 3.0 * u + 1.2 * u2 - u3 / 6.0) - 1.0 / (15.0 * r * r * r),
          inv_h * (4.0 / 3.0 * u2 - u3 + 0.3 * u2 * u2 - u2 * u3 / 30.0 - 1.6 + 1.0 / (15.0 * u))};
}

/// Plummer softening with length eps: b = (r^2 + eps^2)^(-3/2), g = -(r^2 + eps^2)^(-1/2).
[[nodiscard]] inline PairFactors plummer_factors(double r, double eps) noexcept {
  const double inv = 1.0 / std::sqrt(r * r + eps * eps);
  return {inv * inv * inv, -inv};
}

}  // namespace gravel::gravity

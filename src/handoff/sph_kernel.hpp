// handoff (internal): the SPH smoothing kernel the remap and the mass placement weight neighbours with.
#pragma once

namespace gravel::handoff::detail {

/// M4 cubic spline shape of q = r / support in [0, 1), times 1/support^3 so that particles with
/// different smoothing lengths are weighted consistently (the constant normalisation cancels).
[[nodiscard]] inline double kernel(double r, double support) noexcept {
  const double q = r / support;
  if (q >= 1.0) return 0.0;
  const double f = q < 0.5 ? 1.0 - 6.0 * q * q + 6.0 * q * q * q : 2.0 * (1.0 - q) * (1.0 - q) * (1.0 - q);
  return f / (support * support * support);
}

}  // namespace gravel::handoff::detail

// A double-precision P2P loop (exact 1/sqrt), only to measure what float buys; compiled for AVX-512.
#include <cmath>
#include <cstddef>

namespace gravel::bench::detail {

/// Newtonian P2P of `n_sources` sources on `n_targets` targets (no softening), accumulating into a*.
void p2p_double(const double* tx, const double* ty, const double* tz, std::size_t n_targets, const double* sx,
                const double* sy, const double* sz, const double* sm, std::size_t n_sources, double* ax,
                double* ay, double* az) {
  for (std::size_t j = 0; j < n_sources; ++j) {
    const double x = sx[j], y = sy[j], z = sz[j], m = sm[j];
#pragma omp simd
    for (std::size_t i = 0; i < n_targets; ++i) {
      const double dx = x - tx[i], dy = y - ty[i], dz = z - tz[i];
      const double r2 = dx * dx + dy * dy + dz * dz;
      const double rinv = r2 > 0.0 ? 1.0 / std::sqrt(r2) : 0.0;
      const double b = m * rinv * rinv * rinv;
      ax[i] += b * dx, ay[i] += b * dy, az[i] += b * dz;
    }
  }
}

}  // namespace gravel::bench::detail

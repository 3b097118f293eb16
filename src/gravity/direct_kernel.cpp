#include "direct_kernel.hpp"

#include <cmath>

#include "gravel/core/compensated_sum.hpp"
#include "gravel/gravity/softening.hpp"

namespace gravel::gravity::detail {

void Accumulators::reset(std::size_t n) {
  for (auto* v : {&ax, &ax_err, &ay, &ay_err, &az, &az_err, &phi, &phi_err}) v->assign(n, 0.0);
}

namespace {

inline void add_compensated(double& sum, double& error, double term) {
  const TwoSum t = two_sum(sum, term);
  sum = t.sum;
  error += t.error;
}

// The overlapping pairs of one source with a tile of targets: the spline-softened forces. Rare (only
// touching spheres), so scalar and out of line: keeping it out of the vector loop's body is worth 4x.
template <bool Potential>
[[gnu::noinline]] void add_softened_pairs(const double* tx, const double* ty, const double* tz,
                                          const double* tr, std::size_t n, double xj, double yj, double zj,
                                          double mj, double rj, std::int64_t self_i, double* ax,
                                          double* ax_err, double* ay, double* ay_err, double* az,
                                          double* az_err, double* phi, double* phi_err) {
  for (std::size_t i = 0; i < n; ++i) {
    if (static_cast<std::int64_t>(i) == self_i) continue;
    const double dx = xj - tx[i], dy = yj - ty[i], dz = zj - tz[i];
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double T = tr[i] + rj;
    if (r2 >= T * T && r2 > 0.0) continue;  // done in the vector pass
    if (T <= 0.0) continue;                 // coincident point masses: no defined force
    const PairFactors f = spline_factors(std::sqrt(r2), T);
    add_compensated(ax[i], ax_err[i], mj * f.b * dx);
    add_compensated(ay[i], ay_err[i], mj * f.b * dy);
    add_compensated(az[i], az_err[i], mj * f.b * dz);
    if constexpr (Potential) add_compensated(phi[i], phi_err[i], mj * f.g);
  }
}

// The loop over targets is independent per i (no reduction), so it vectorises without -ffast-math (but
// with -fno-trapping-math for its selects: CMakeLists.txt); the rare overlapping pairs (softened spline)
// are redone in a scalar pass. Built for several instruction sets, picked at run time, so one binary runs
// on old cluster nodes and uses AVX-512 where it exists.
template <bool Spline, bool Potential>
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void tile(
    const double* __restrict tx, const double* __restrict ty, const double* __restrict tz,
    const double* __restrict tr, std::size_t n, const Coordinates& s, double eps2, std::int64_t self_offset,
    double* __restrict ax, double* __restrict ax_err, double* __restrict ay, double* __restrict ay_err,
    double* __restrict az, double* __restrict az_err, double* __restrict phi, double* __restrict phi_err) {
  const std::size_t n_sources = s.size();
  std::int64_t needs_spline[kTileSize];
  for (std::size_t j = 0; j < n_sources; ++j) {
    const double xj = s.x[j], yj = s.y[j], zj = s.z[j], mj = s.mass[j], rj = s.radius[j];
    const std::int64_t self_i = self_offset < 0 ? -1 : static_cast<std::int64_t>(j) - self_offset;
    for (std::size_t i = 0; i < n; ++i) {
      const double dx = xj - tx[i], dy = yj - ty[i], dz = zj - tz[i];
      const double r2 = dx * dx + dy * dy + dz * dz;
      double b, g;
      if constexpr (Spline) {
        const double T = tr[i] + rj;
        // Bitwise & rather than &&: no branch, so the loop stays vectorisable.
        const bool newtonian = (r2 >= T * T) & (r2 > 0.0);
        const double safe = newtonian ? r2 : 1.0;
        const double inv_r = 1.0 / std::sqrt(safe);
        b = newtonian ? mj * inv_r * inv_r * inv_r : 0.0;
        g = newtonian ? -mj * inv_r : 0.0;
        // The self pair (r = 0) needs no correction: its force is zero and its potential is excluded.
        needs_spline[i] = (!newtonian) & (static_cast<std::int64_t>(i) != self_i);
      } else {
        const double inv_r = 1.0 / std::sqrt(r2 + eps2);
        b = mj * inv_r * inv_r * inv_r;
        g = static_cast<std::int64_t>(i) == self_i ? 0.0 : -mj * inv_r;
      }
      add_compensated(ax[i], ax_err[i], b * dx);
      add_compensated(ay[i], ay_err[i], b * dy);
      add_compensated(az[i], az_err[i], b * dz);
      if constexpr (Potential) add_compensated(phi[i], phi_err[i], g);
    }
    if constexpr (Spline) {
      // A store per lane and a separate OR-scan: a counter inside the loop above would block vectorisation.
      std::int64_t softened = 0;
      for (std::size_t i = 0; i < n; ++i) softened |= needs_spline[i];
      if (softened != 0)
        add_softened_pairs<Potential>(tx, ty, tz, tr, n, xj, yj, zj, mj, rj, self_i, ax, ax_err, ay, ay_err,
                                      az, az_err, phi, phi_err);
    }
  }
}

}  // namespace

void accumulate(const Coordinates& t, std::size_t begin, std::size_t end, const Coordinates& sources,
                const KernelParams& p, Accumulators& a) {
  const std::size_t n = end - begin;
  const std::int64_t offset = p.self_offset < 0 ? -1 : p.self_offset + static_cast<std::int64_t>(begin);
  auto run = [&](auto kernel) {
    kernel(t.x.data() + begin, t.y.data() + begin, t.z.data() + begin, t.radius.data() + begin, n, sources,
           p.plummer_eps2, offset, a.ax.data() + begin, a.ax_err.data() + begin, a.ay.data() + begin,
           a.ay_err.data() + begin, a.az.data() + begin, a.az_err.data() + begin, a.phi.data() + begin,
           a.phi_err.data() + begin);
  };
  if (p.spline) {
    p.with_potential ? run(tile<true, true>) : run(tile<true, false>);
  } else {
    p.with_potential ? run(tile<false, true>) : run(tile<false, false>);
  }
}

}  // namespace gravel::gravity::detail

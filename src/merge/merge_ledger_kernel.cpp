#include "merge_ledger_kernel.hpp"

#include <cmath>

namespace gravel::merge::detail {

// Selects, not branches, for the rows that add nothing (CMakeLists.txt: -fno-trapping-math), and an
// OpenMP simd reduction, which reorders only these sums; the result does not feed back into any path.
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) PairSums merge_sums(
    const LedgerColumns& c, const MergingPair& pair, double G, std::size_t begin, std::size_t end) {
  const double ma = pair.ma, mb = pair.mb, M = ma + mb, fa = ma / M, fb = mb / M;
  const double xa = pair.xa[0], ya = pair.xa[1], za = pair.xa[2];
  const double xb = pair.xb[0], yb = pair.xb[1], zb = pair.xb[2];
  const double xm = pair.X[0], ym = pair.X[1], zm = pair.X[2];
  const double vxa = pair.va[0], vya = pair.va[1], vza = pair.va[2];
  const double vxb = pair.vb[0], vyb = pair.vb[1], vzb = pair.vb[2];
  const double vxm = pair.V[0], vym = pair.V[1], vzm = pair.V[2];
  const double* __restrict x = c.x;
  const double* __restrict y = c.y;
  const double* __restrict z = c.z;
  const double* __restrict vx = c.vx;
  const double* __restrict vy = c.vy;
  const double* __restrict vz = c.vz;
  double* __restrict dax = c.dax;
  double* __restrict day = c.day;
  double* __restrict daz = c.daz;
  const double* __restrict mass = c.mass;
  const std::size_t lo = pair.lo, hi = pair.hi;
  double potential = 0.0, hessian = 0.0, px = 0.0, py = 0.0, pz = 0.0;
#pragma omp simd reduction(+ : potential, hessian, px, py, pz)
  for (std::size_t k = begin; k < end; ++k) {
    const bool other = (k != lo) & (k != hi) & (mass[k] > 0.0);
    const double mk = other ? mass[k] : 0.0;
    const double rax = x[k] - xa, ray = y[k] - ya, raz = z[k] - za;
    const double rbx = x[k] - xb, rby = y[k] - yb, rbz = z[k] - zb;
    const double rmx = x[k] - xm, rmy = y[k] - ym, rmz = z[k] - zm;
    const double ia = 1.0 / std::sqrt(other ? rax * rax + ray * ray + raz * raz : 1.0);
    const double ib = 1.0 / std::sqrt(other ? rbx * rbx + rby * rby + rbz * rbz : 1.0);
    const double im = 1.0 / std::sqrt(other ? rmx * rmx + rmy * rmy + rmz * rmz : 1.0);
    potential += mk * (ma * ia + mb * ib - M * im);
    // q(u, r) for the three pairs: (3 (u.r / |r|)^2 - u^2) / |r|^3.
    const double uax = vx[k] - vxa, uay = vy[k] - vya, uaz = vz[k] - vza;
    const double ubx = vx[k] - vxb, uby = vy[k] - vyb, ubz = vz[k] - vzb;
    const double umx = vx[k] - vxm, umy = vy[k] - vym, umz = vz[k] - vzm;
    const double ura = (uax * rax + uay * ray + uaz * raz) * ia;
    const double urb = (ubx * rbx + uby * rby + ubz * rbz) * ib;
    const double urm = (umx * rmx + umy * rmy + umz * rmz) * im;
    const double ia3 = ia * ia * ia, ib3 = ib * ib * ib, im3 = im * im * im;
    const double qa = (3.0 * ura * ura - (uax * uax + uay * uay + uaz * uaz)) * ia3;
    const double qb = (3.0 * urb * urb - (ubx * ubx + uby * uby + ubz * ubz)) * ib3;
    const double qm = (3.0 * urm * urm - (umx * umx + umy * umy + umz * umz)) * im3;
    hessian += mk * (M * qm - ma * qa - mb * qb);
    // g = r / |r|^3 from each point to k.
    const double wa = ma * ia3, wb = mb * ib3, wm = M * im3;
    const double keep = other ? G : 0.0;
    dax[k] += keep * (wa * rax + wb * rbx - wm * rmx);
    day[k] += keep * (wa * ray + wb * rby - wm * rmy);
    daz[k] += keep * (wa * raz + wb * rbz - wm * rmz);
    px += mk * (im3 * rmx - fa * ia3 * rax - fb * ib3 * rbx);
    py += mk * (im3 * rmy - fa * ia3 * ray - fb * ib3 * rby);
    pz += mk * (im3 * rmz - fa * ia3 * raz - fb * ib3 * rbz);
  }
  PairSums s;
  s.potential = potential;
  s.hessian = hessian;
  s.pull[0] = px, s.pull[1] = py, s.pull[2] = pz;
  return s;
}

}  // namespace gravel::merge::detail

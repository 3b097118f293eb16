// merge (internal): the O(N) loop of a merge's energy ledger (merge_ledger.hpp), over columns so that it
// vectorises; built for several instruction sets and picked at run time.
#pragma once

#include <cstddef>

namespace gravel::merge::detail {

/// The bodies at the step's start, one column per coordinate. mass[k] = 0 for a body no longer in the
/// step (it then adds nothing).
struct LedgerColumns {
  double *x, *y, *z;        // position
  double *vx, *vy, *vz;     // velocity
  double *dax, *day, *daz;  // acceleration change so far
  const double* mass;
  std::size_t n;
};

/// One pair a (row lo) and b (row hi) of masses ma, mb merging into m at X (velocity V).
struct MergingPair {
  std::size_t lo, hi;
  double ma, mb;
  double xa[3], xb[3], X[3];
  double va[3], vb[3], V[3];
};

/// Over every other body k (weight m_k): the sums sum_k m_k (ma / |r_a| + mb / |r_b| - M / |r_m|) and
/// sum_k m_k (M q(u_m, r_m) - ma q(u_a, r_a) - mb q(u_b, r_b)) with q(u, r) = (3 (u.r)^2 / r^2 - u^2) / r^3,
/// and the field of the others at X less the pair's mass-weighted mean, sum_k m_k (g_m - fa g_a - fb g_b)
/// with g = r / |r|^3 (r from the pair's point to k). Adds G (ma g_a + mb g_b - M g_m) to each k's
/// acceleration change (rows lo and hi are left as they were).
struct PairSums {
  double potential = 0.0, hessian = 0.0;
  double pull[3] = {0.0, 0.0, 0.0};
};
/// Over the rows [begin, end).
PairSums merge_sums(const LedgerColumns& c, const MergingPair& pair, double G, std::size_t begin,
                    std::size_t end);

}  // namespace gravel::merge::detail

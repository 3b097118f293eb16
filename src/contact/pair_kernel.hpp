// contact (internal): the vectorised pair kernel — the contact law of dem/pair_force.hpp evaluated for
// blocks of touching pairs, one field per array, compiled once per instruction set (pair_kernel.inc) and
// chosen at run time. dem::contact_response stays the reference it is tested against.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "gravel/contact/bodies.hpp"
#include "gravel/contact/contact_arrays.hpp"
#include "gravel/dem/law.hpp"

namespace gravel::contact::detail {

/// The energy a contact's friction springs hold (dem::History::energy as dem::contact_response leaves it),
/// from the springs, for bodies of radii ra and rb: the records keep only the springs (ContactArrays).
[[nodiscard]] inline double held_energy(const dem::Law& law, const dem::History& h, double ra, double rb) {
  const double r_star = ra * rb / (ra + rb);
  double held = 0.0;
  if (law.tangential) held += 0.5 * law.k_t * h.shear.squaredNorm();
  if (law.rolling) held += 0.5 * dem::rolling_scaled(law.k_n, law.beta_r * r_star) * h.roll.squaredNorm();
  if (law.twisting) held += 0.5 * dem::twisting_scaled(law.k_t, law.beta_t * r_star) * h.twist * h.twist;
  return held;
}

/// Per touching pair results (arrays of the touching count), or their sums.
struct KernelOutput {
  double *fx, *fy, *fz;     // force on a
  double *tax, *tay, *taz;  // torque on a
  double *tbx, *tby, *tbz;  // torque on b
  double* dissipated;       // J this step (0 at dt = 0)
  double* stored;           // J in the springs afterwards
  double* overlap_ratio;    // overlap / smaller radius
  /// Pair o's force and torques are at fx[o * stride] ... tbz[o * stride]: 1 for separate arrays, 9 for
  /// one record of the nine per pair (fx = record, fy = record + 1, ...).
  std::size_t force_stride = 1;
  /// Set: each pair's force and torques are added to loads[a] and loads[b] in pair order (one thread),
  /// and fx..tbz are not written. The force and torque arrays written, then summed per body in the same
  /// order, give the same bits.
  Load* loads = nullptr;
  /// Set with loads: bit 1 of shared[k] marks pair k's a, bit 2 its b, as a side not added to the loads.
  /// With `deferred` (several threads): such a side's body had its first pairs on an earlier thread, and
  /// the side is appended to *deferred in pair order. Without (domain.reproducible): a pair with either bit
  /// has its force and torques written to fx..tbz, to be summed per body afterwards.
  const std::uint8_t* shared = nullptr;
  std::vector<DeferredLoad>* deferred = nullptr;
  /// Set: the call's sums of dissipated, stored and the deepest overlap go here, and the three per-pair
  /// arrays are not written.
  PairTotals* totals = nullptr;
};

/// Evaluates touching pairs [begin, end) of `touching` (pair indices into `pairs`) for a step of dt (0:
/// the forces only): reads the bodies (`bodies`: kBodyDoubles doubles per body, the layout of BodyState),
/// updates the pairs' histories and writes the results at the same positions in `out`.
using PairKernel = void (*)(const dem::Law& law, double dt, const double* bodies, ContactArrays& pairs,
                            const std::uint32_t* touching, std::size_t begin, std::size_t end,
                            const KernelOutput& out);

/// One pass over candidates [begin, end) of `pairs`: each pair in contact, or apart with its wake at or
/// below `travel` (ContactArrays::wake: the bodies' travel since the rebuild), is tested; the others
/// cannot touch yet and are skipped. A tested pair that touches has its age counted up and the law
/// evaluated (in blocks, as `PairKernel`; results at the pair's index in the per-pair arrays, or added to
/// the loads in pair order); one apart has its wake set to travel + its gap, and if it was touching it
/// loses its history (age 0) and its springs' energy goes to `ended`. Candidates with a body flagged in
/// `fast` (if not null) are appended to `fast_pairs` for the tunnelling check. `totals` (required) gets
/// the sums; its `deepest` is a pair index (pairs.size() if nothing overlaps).
using PairSweep = SweepResult (*)(const dem::Law& law, double dt, const double* bodies, ContactArrays& pairs,
                                  std::size_t begin, std::size_t end, double travel, const std::uint8_t* fast,
                                  std::vector<std::uint32_t>* fast_pairs, const KernelOutput& out);

struct PairKernels {
  PairKernel evaluate;
  PairSweep sweep;
  const char* isa;
};
const PairKernels& pair_kernels_sse2();
const PairKernels& pair_kernels_avx2();
const PairKernels& pair_kernels_avx512();
/// The widest this CPU runs (GRAVEL_SIMD=sse2|avx2|avx512 overrides, as for the gravity kernels).
const PairKernels& best_pair_kernels();

}  // namespace gravel::contact::detail

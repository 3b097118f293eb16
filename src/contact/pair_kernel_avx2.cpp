// The pair kernel compiled for avx2 (flags in CMakeLists.txt).
#include <algorithm>

#include "pair_kernel.hpp"

namespace gravel::contact::detail {
namespace avx2 {
#include "pair_kernel.inc"
}  // namespace avx2

const PairKernels& pair_kernels_avx2() {
  static const PairKernels k{&avx2::evaluate_pairs, &avx2::sweep_pairs, "avx2"};
  return k;
}

}  // namespace gravel::contact::detail

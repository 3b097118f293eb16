// The pair kernel compiled for avx512 (flags in CMakeLists.txt).
#include <algorithm>

#include "pair_kernel.hpp"

namespace gravel::contact::detail {
namespace avx512 {
#include "pair_kernel.inc"
}  // namespace avx512

const PairKernels& pair_kernels_avx512() {
  static const PairKernels k{&avx512::evaluate_pairs, &avx512::sweep_pairs, "avx512"};
  return k;
}

}  // namespace gravel::contact::detail

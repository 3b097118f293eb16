// The pair kernel compiled for sse2 (flags in CMakeLists.txt).
#include <algorithm>

#include "pair_kernel.hpp"

namespace gravel::contact::detail {
namespace sse2 {
#include "pair_kernel.inc"
}  // namespace sse2

const PairKernels& pair_kernels_sse2() {
  static const PairKernels k{&sse2::evaluate_pairs, &sse2::sweep_pairs, "sse2"};
  return k;
}

}  // namespace gravel::contact::detail

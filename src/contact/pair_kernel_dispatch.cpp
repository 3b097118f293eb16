#include <cstdlib>
#include <string_view>

#include "pair_kernel.hpp"

namespace gravel::contact::detail {

const PairKernels& best_pair_kernels() {
  static const PairKernels& chosen = []() -> const PairKernels& {
    if (const char* forced = std::getenv("GRAVEL_SIMD")) {
      const std::string_view name(forced);
      if (name == "sse2") return pair_kernels_sse2();
      if (name == "avx2") return pair_kernels_avx2();
      if (name == "avx512") return pair_kernels_avx512();
    }
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f")) return pair_kernels_avx512();
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return pair_kernels_avx2();
    return pair_kernels_sse2();
  }();
  return chosen;
}

}  // namespace gravel::contact::detail

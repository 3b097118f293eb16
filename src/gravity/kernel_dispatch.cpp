#include <cstdlib>
#include <string_view>

#include "gravel/gravity/interaction_list.hpp"

namespace gravel::gravity::detail {

const Kernels& best_kernels() {
  static const Kernels& chosen = []() -> const Kernels& {
    if (const char* forced = std::getenv("GRAVEL_SIMD")) {
      const std::string_view name(forced);
      if (name == "sse2") return kernels_sse2();
      if (name == "avx2") return kernels_avx2();
      if (name == "avx512") return kernels_avx512();
    }
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f")) return kernels_avx512();
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return kernels_avx2();
    return kernels_sse2();
  }();
  return chosen;
}

}  // namespace gravel::gravity::detail

// The tree kernels for avx512 (compile flags set in CMakeLists.txt).
#include "gravel/gravity/interaction_list.hpp"
#include "gravel/gravity/multipole_terms.hpp"
#include "simd.hpp"

namespace gravel::gravity::detail {
namespace avx512 {
#include "tree_kernels.inc"
}  // namespace avx512

const Kernels& kernels_avx512() {
  return avx512::table();
}

}  // namespace gravel::gravity::detail

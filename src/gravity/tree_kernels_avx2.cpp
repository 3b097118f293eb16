// The tree kernels for avx2 (compile flags set in CMakeLists.txt).
#include "gravel/gravity/interaction_list.hpp"
#include "gravel/gravity/multipole_terms.hpp"
#include "simd.hpp"

namespace gravel::gravity::detail {
namespace avx2 {
#include "tree_kernels.inc"
}  // namespace avx2

const Kernels& kernels_avx2() {
  return avx2::table();
}

}  // namespace gravel::gravity::detail

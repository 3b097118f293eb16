// The tree kernels for sse2 (compile flags set in CMakeLists.txt).
#include "gravel/gravity/interaction_list.hpp"
#include "gravel/gravity/multipole_terms.hpp"
#include "simd.hpp"

namespace gravel::gravity::detail {
namespace sse2 {
#include "tree_kernels.inc"
}  // namespace sse2

const Kernels& kernels_sse2() {
  return sse2::table();
}

}  // namespace gravel::gravity::detail

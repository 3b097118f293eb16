#include <cstdlib>
#include <string_view>

#include "pair_kernel.hpp"

namespace gravel::contact::detail {

KernelLaw flatten(const dem::Law& law, double dt) {
  KernelLaw k;
  k.dt = dt;
  k.k_n = law.normal.k_n;
  k.normal_damping = law.normal.damping;
  if (const auto* t = std::get_if<dem::TangentialSpring>(&law.tangential)) {
    k.tangential = true, k.cundall_strack = t->cundall_strack;
    k.k_t = t->k_t, k.tangential_damping = t->damping, k.mu_s = t->mu_s;
  }
  if (const auto* r = std::get_if<dem::RollingSds>(&law.rolling))
    k.rolling = true, k.mu_r = r->mu_r, k.beta_r = r->beta;
  if (const auto* t = std::get_if<dem::TwistingSds>(&law.twisting))
    k.twisting = k.tangential, k.mu_t = t->mu_t, k.beta_t = t->beta;
  if (const auto* c = std::get_if<dem::CohesionZhang>(&law.cohesion))
    k.cohesion = true, k.cohesion_c = c->c, k.beta_c = c->beta;
  return k;
}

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

// bench (internal): measure the tree kernels themselves — interaction rates per instruction set, and what
// float arithmetic costs in accuracy against double. `gravel bench kernels` prints it.
#pragma once

#include <string>
#include <vector>

namespace gravel::bench {

struct KernelRate {
  std::string kernel;  // "p2p", "m2p order 4", "p2p double (reference)"
  std::string isa;
  double interactions_per_second = 0.0;  // on one core, targets and lists in cache
};

struct KernelBenchmark {
  std::vector<KernelRate> rates;
  std::string best_isa;              // the one runs use on this CPU
  double p2p_float_vs_double = 0.0;  // largest relative difference of a target's P2P acceleration
  double m2p_float_vs_double = 0.0;  // the same for M2P (order 4) against gravity::evaluate_reference
};

/// Runs each kernel on synthetic lists (64 targets, 640 source particles, 200 cells) for about
/// `seconds` each, single-threaded.
[[nodiscard]] KernelBenchmark benchmark_kernels(double seconds = 0.2);

}  // namespace gravel::bench

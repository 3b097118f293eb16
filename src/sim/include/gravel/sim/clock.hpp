// sim: the simulated clock of a run.
#pragma once

#include <cstdint>

#include "gravel/config/config.hpp"

namespace gravel::sim {

struct Clock {
  std::int64_t step = 0;
  double time = 0.0;  // s
  double dt = 0.0;    // s

  /// Time is accumulated (not step * dt) and checkpointed as is, so a restart continues bit-identically.
  void advance() {
    ++step;
    time += dt;
  }
};

/// Whether the run has reached its end ([run] n_steps, or t_end to within half a step).
[[nodiscard]] inline bool run_complete(const Clock& c, const config::Run& run) {
  if (run.n_steps) return c.step >= *run.n_steps;
  return c.time + 0.5 * c.dt >= *run.t_end;
}

/// Steps from `c` to the end (for progress and ETA).
[[nodiscard]] inline double steps_remaining(const Clock& c, const config::Run& run) {
  if (run.n_steps) return static_cast<double>(*run.n_steps - c.step);
  return (*run.t_end - c.time) / c.dt;
}

}  // namespace gravel::sim

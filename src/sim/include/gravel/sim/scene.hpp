// sim: which modules a config builds — printed by `gravel check` and at the start of a run.
#pragma once

#include <string>
#include <vector>

#include "gravel/config/config.hpp"

namespace gravel::sim {

/// One line per module the run will construct ("gravity: direct summation, ..."). A module not listed
/// is not built, allocates nothing and costs nothing per step.
[[nodiscard]] std::vector<std::string> describe_modules(const config::Config& config);

}  // namespace gravel::sim

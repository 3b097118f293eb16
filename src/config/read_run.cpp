#include <algorithm>

#include "gravel/core/strings.hpp"
#include "readers.hpp"

namespace gravel::config {

void forbid_unless(const Section& section, std::string_view key, bool condition, const std::string& why) {
  if (!condition && section.has(key)) section.fail(key, "is given but " + why);
}

void read_run(Section& s, Run& run) {
  constexpr const Table& K = keys::run;
  run.name = s.text(K["name"]);
  // The name becomes a directory name (out/<name>) and appears in file names.
  const bool control = std::any_of(run.name.begin(), run.name.end(),
                                   [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; });
  if (run.name.empty() || run.name.find('/') != std::string::npos || control)
    s.fail("name",
           "must be a non-empty name without '/' or control characters, got " + toml_string(run.name));

  run.t_end = s.optional_quantity(K["t_end"]);
  run.n_steps = s.optional_integer(K["n_steps"]);
  if (run.t_end && run.n_steps) s.fail("n_steps", "contradicts run.t_end: give one of them, not both");
  if (!run.t_end && !run.n_steps) s.fail("t_end", "is required (or run.n_steps): how long to run");

  constexpr const KeySpec& dt = K["dt"];
  if (s.is_string(dt) && s.peek_text(dt) == dt.word) {
    run.dt_auto = true;
    s.word(dt);
  } else {
    run.dt = s.quantity(dt);
    if (run.t_end && *run.t_end / run.dt > 1e13)
      s.fail("dt", "is too small for run.t_end: more than 1e13 steps");
  }

  run.seed = static_cast<std::uint64_t>(s.integer(K["seed"]));
  run.stop_when_steady = s.choice(K["stop_when"]) == "largest_remnant_steady";
  forbid_unless(s, "steady_tolerance", run.stop_when_steady,
                "run.stop_when is not \"largest_remnant_steady\"");
  forbid_unless(s, "steady_window", run.stop_when_steady, "run.stop_when is not \"largest_remnant_steady\"");
  if (run.stop_when_steady) {
    run.steady_tolerance = s.number(K["steady_tolerance"]);
    const auto window = s.optional_quantity(K["steady_window"]);
    if (!window) s.fail("steady_window", "is required with stop_when = \"largest_remnant_steady\"");
    run.steady_window = *window;
  }
  run.escape_radius = s.optional_number(K["escape_radius"]);
}

void read_analysis(Section& s, Analysis& a) {
  constexpr const Table& K = keys::analysis;
  a.every = s.integer(K["every"]);
  a.gap = s.number(K["gap"]);
  a.join_bound = s.choice(K["join"]) == "bound";
}

void read_diagnostics(Section& s, Diagnostics& d) {
  constexpr const Table& K = keys::diagnostics;
  d.every = s.integer(K["every"]);
  d.progress = Diagnostics::progress_of(s.choice(K["progress"]));
}

void read_domain(Section& s, Domain& d) {
  constexpr const Table& K = keys::domain;
  d.rebalance_threshold = s.number(K["rebalance_threshold"]);
  d.rebalance_every = s.integer(K["rebalance_every"]);
  d.reproducible = s.boolean(K["reproducible"]);
}

}  // namespace gravel::config

#include "readers.hpp"

#include <algorithm>

#include "gravel/core/strings.hpp"

namespace gravel::config {

std::string with_unit(double value, units::Dimension dimension) {
  const std::string unit = units::si_unit(dimension);
  return format_double(value) + (unit.empty() ? "" : " " + unit);
}

void forbid_unless(const Section& section, std::string_view key, bool condition, const std::string& why) {
  if (!condition && section.has(key)) section.fail(key, "is given but " + why);
}

void read_run(Section& s, Run& run) {
  run.name = s.text("name", "run");
  // The name becomes a directory name (out/<name>) and appears in file names.
  const bool control = std::any_of(run.name.begin(), run.name.end(),
                                   [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; });
  if (run.name.empty() || run.name.find('/') != std::string::npos || control)
    s.fail("name",
           "must be a non-empty name without '/' or control characters, got " + toml_string(run.name));

  run.t_end = s.optional_quantity("t_end", units::time);
  run.n_steps = s.optional_integer("n_steps");
  if (run.t_end && run.n_steps) s.fail("n_steps", "contradicts run.t_end: give one of them, not both");
  if (!run.t_end && !run.n_steps) s.fail("t_end", "is required (or run.n_steps): how long to run");
  if (run.t_end && *run.t_end < 0.0)
    s.fail("t_end", "must be >= 0, got " + with_unit(*run.t_end, units::time));
  if (run.n_steps && *run.n_steps < 0) s.fail("n_steps", "must be >= 0, got " + std::to_string(*run.n_steps));

  if (s.has("dt") && s.is_string("dt") && s.peek_text("dt") == "auto") {
    run.dt_auto = true;
    s.text("dt", std::nullopt);
  } else {
    run.dt = s.quantity("dt", units::time, std::nullopt);
    if (!(run.dt > 0.0)) s.fail("dt", "must be > 0, got " + with_unit(run.dt, units::time));
    if (run.t_end && *run.t_end / run.dt > 1e13)
      s.fail("dt", "is too small for run.t_end: more than 1e13 steps");
  }

  const std::int64_t seed = s.integer("seed", 1);
  if (seed < 0) s.fail("seed", "must be >= 0, got " + std::to_string(seed));
  run.seed = static_cast<std::uint64_t>(seed);
}

void read_diagnostics(Section& s, Diagnostics& d) {
  d.every = s.integer("every", 10);
  if (d.every < 1) s.fail("every", "must be >= 1 (steps between reports), got " + std::to_string(d.every));
  const std::string progress = s.choice("progress", {"auto", "on", "off"}, "auto");
  d.progress = progress == "on"    ? Diagnostics::Progress::on
               : progress == "off" ? Diagnostics::Progress::off
                                   : Diagnostics::Progress::automatic;
}

}  // namespace gravel::config

namespace gravel::config {

void read_domain(Section& s, Domain& d) {
  d.rebalance_threshold = s.number("rebalance_threshold", 0.1);
  if (!(d.rebalance_threshold >= 0.0))
    s.fail("rebalance_threshold",
           "must be >= 0 (e.g. 0.1: rebalance when a rank has 10 % more work than the mean), got " +
               format_double(d.rebalance_threshold));
  d.rebalance_every = s.integer("rebalance_every", 0);
  if (d.rebalance_every < 0) s.fail("rebalance_every", "must be >= 0 (steps; 0: only by the threshold)");
  d.reproducible = s.boolean("reproducible", false);
}

}  // namespace gravel::config

#include "readers.hpp"

namespace gravel::config {

void read_output(Section& s, const Run& run, Output& out) {
  constexpr const Table& K = keys::output;
  out.dir = s.text(K["dir"], "out/" + run.name);
  if (out.dir.empty()) s.fail("dir", "must not be empty");
  out.snapshot_every = s.integer(K["snapshot_every"]);
  out.snapshot_interval = s.optional_quantity(K["snapshot_interval"]);
  out.initial_snapshot = s.boolean(K["initial_snapshot"]);
  out.final_snapshot = s.boolean(K["final_snapshot"]);
  out.ss_copy = s.boolean(K["ss_copy"]);
}

void read_checkpoint(Section& s, Checkpoint& c) {
  constexpr const Table& K = keys::checkpoint;
  c.every = s.integer(K["every"]);
  c.wall_interval = s.quantity(K["wall_interval"]);
  c.keep = static_cast<int>(s.integer(K["keep"]));
  c.at_end = s.boolean(K["at_end"]);
}

}  // namespace gravel::config

// io: escapers.h5 — the particles a run retired (run.escape_radius), each with its state and the time it
// left. Layout: a gravel snapshot of the retired particles (read_snapshot reads it; "format" is
// "gravel-snapshot", so any snapshot reader sees their columns), plus two datasets of the same length:
//   /escape_time [N] float64 (s), /escape_step [N] int64 — when each particle was retired.
// Root attributes time and step: those of the last retirement written.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gravel/io/snapshot.hpp"
#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::io {

/// One rank's share of the retired particles; time and step have one entry per particle.
struct Escapers {
  particles::ParticleSet particles;
  std::vector<double> time;  // s
  std::vector<std::int64_t> step;
};

/// Collective and atomic: writes every rank's `local` escapers to `path` (all ranks must carry the same
/// optional fields; a rank may have none).
void write_escapers(const std::string& path, const Escapers& local, const SnapshotMeta& meta,
                    const parallel::Communicator& comm);

/// Collective: reads `path` back, each rank a contiguous block of rows.
[[nodiscard]] Escapers read_escapers(const std::string& path, const parallel::Communicator& comm);

}  // namespace gravel::io

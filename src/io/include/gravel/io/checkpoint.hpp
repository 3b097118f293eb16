// io: checkpoints — everything that changes the future of a run, in one HDF5 file with the snapshot layout
// (so read_snapshot also reads it), guarded by a checksum. Knows the state to save, not how it evolves.
//
// Beyond the snapshot layout (snapshot.hpp; format "gravel-checkpoint", format_version 1):
//   root attributes dt, rng_state (uint64[4]), dissipated_energy, initial_energy, rank_counts (int64[P]: the
//     particles each of the P writing ranks held, rows in rank order), checksum (uint64);
//   group /state: one attribute per named value of CheckpointState::doubles / integers;
//   group /extra: one dataset per NamedArray (attributes `units`, `rank_counts`), for data such as contact
//     histories whose rows are not particles.
// The checksum is the wrapping sum over particles of a 64-bit hash of all that particle's column values,
// plus one such sum per extra array over its rows, hashed together with the scalar state; so it does not
// depend on row order or on the number of writing ranks, and any changed bit of stored data changes it
// (with probability 1 - 2^-64).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gravel/core/rng.hpp"
#include "gravel/io/named_array.hpp"
#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::io {

inline constexpr const char* checkpoint_format = "gravel-checkpoint";
inline constexpr std::int64_t checkpoint_format_version = 1;

/// The scalar state of a run. Later modules add theirs to `doubles` / `integers` (unique names).
struct CheckpointState {
  std::int64_t step = 0;
  double time = 0.0;  // s
  double dt = 0.0;    // s
  Rng::State rng_state{};
  double dissipated_energy = 0.0;  // J, accumulated by damping and merging
  double initial_energy = 0.0;     // J, total energy at step 0 (reference of the energy-error diagnostic)
  std::string run_name;
  std::string config_text;
  std::vector<std::pair<std::string, double>> doubles;         // read back in name order
  std::vector<std::pair<std::string, std::int64_t>> integers;  // read back in name order
};

struct Checkpoint {
  particles::ParticleSet particles;  // this rank's rows
  CheckpointState state;
  std::vector<NamedArray> extras;  // this rank's rows of each extra array
  std::int64_t n_total = 0;
  std::vector<std::int64_t> rank_counts;  // as written
  std::uint64_t checksum = 0;             // as stored, and verified
};

/// Collective and atomic: writes every column of `local` (state and diagnostic), `state` (taken from rank 0)
/// and `extras` (every rank passes the same names, types and components; its own rows).
void write_checkpoint(const std::string& path, const particles::ParticleSet& local,
                      const CheckpointState& state, const std::vector<NamedArray>& extras,
                      const parallel::Communicator& comm);

/// Collective: reads and verifies a checkpoint. On as many ranks as wrote it, rank r gets exactly the
/// particles (and extra rows) it wrote, in the same order, so a continued run is bit-identical; on another
/// number of ranks, contiguous nearly equal blocks. Throws the same IoError on every rank:
/// "<path>: checkpoint is truncated or not an HDF5 file (...)." or
/// "<path>: checkpoint is corrupted (checksum mismatch: stored ..., computed ...)." or a validation error.
[[nodiscard]] Checkpoint read_checkpoint(const std::string& path, const parallel::Communicator& comm);

/// Collective: nullopt if `path` is a readable, uncorrupted checkpoint, else the reason (the IoError text).
[[nodiscard]] std::optional<std::string> verify_checkpoint(const std::string& path,
                                                           const parallel::Communicator& comm);

/// Collective: the checksum write_checkpoint stores for this state (the same on every rank).
[[nodiscard]] std::uint64_t checkpoint_checksum(const particles::ParticleSet& local,
                                                const CheckpointState& state,
                                                const std::vector<NamedArray>& extras,
                                                const parallel::Communicator& comm);

}  // namespace gravel::io

// io: the checkpoints of one run in one directory — naming, keeping the newest K, and finding the newest
// one that is intact, so a run can fall back past a damaged file.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "gravel/io/checkpoint.hpp"
#include "gravel/parallel/communicator.hpp"

namespace gravel::io {

/// Files "<dir>/checkpoint_<step:09d>.h5".
class CheckpointSeries {
 public:
  CheckpointSeries(std::string dir, int keep);

  [[nodiscard]] std::string path_for(std::int64_t step) const;

  /// Collective: creates the directory if needed, writes the checkpoint of `state.step` atomically, then
  /// deletes older checkpoints beyond the newest `keep` (counting this one). Checkpoints of later steps
  /// (left by an abandoned run) are not touched. Failing deletions are retried by the next write.
  /// Returns the path written.
  std::string write(const particles::ParticleSet& local, const CheckpointState& state,
                    const std::vector<NamedArray>& extras, const parallel::Communicator& comm) const;

  /// Collective: the checkpoint files present, oldest (lowest step) first, as seen by rank 0.
  [[nodiscard]] std::vector<std::string> list(const parallel::Communicator& comm) const;

  struct Rejected {
    std::string path;
    std::string reason;  // the IoError sentence
  };
  struct Latest {
    std::optional<std::string> path;  // newest checkpoint that passed verify_checkpoint, if any
    std::vector<Rejected> rejected;   // newer ones that failed, newest first
  };
  /// Collective: verifies checkpoints newest first and returns the first intact one; `on_rejected`, if
  /// given, is called (on every rank) for each damaged one skipped, e.g. to log a warning.
  [[nodiscard]] Latest latest_valid(const parallel::Communicator& comm,
                                    const std::function<void(const Rejected&)>& on_rejected = {}) const;

  [[nodiscard]] const std::string& dir() const { return dir_; }
  [[nodiscard]] int keep() const { return keep_; }

 private:
  std::string dir_;
  int keep_;
};

}  // namespace gravel::io

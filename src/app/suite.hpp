// app (internal): `gravel suite` — one base config and axes of values, expanded into runs, each in its own
// folder with its own config; run locally or as a Slurm array, watched, summarised.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gravel/config/config.hpp"
#include "gravel/config/load.hpp"

namespace gravel::app {

/// One run of a suite: its name, its folder <dir>/<name>, the axis values it takes (TOML text, in the order
/// of Suite::axes), and its config (the base with those values and output.dir = folder), parsed and as text.
struct SuiteRun {
  std::string name;
  std::string folder;
  std::vector<std::string> values;
  std::vector<config::Override> overrides;
  config::Config config;
  std::string config_text;  // what <folder>/config.toml holds
};

/// A suite file, read, expanded and validated: every run's config parsed by config::parse.
struct Suite {
  std::string file;     // the suite file, as named on the command line
  std::string name;     // [suite] name (default: the file's stem): the Slurm job name
  std::string base;     // the base config's path (relative to the suite file's folder)
  std::string dir;      // where the run folders go (relative to the working directory)
  std::string workdir;  // absolute: the working directory the runs are run from
  std::int64_t ranks = 1;
  std::int64_t jobs = 1;
  std::vector<std::string> sbatch;  // extra #SBATCH options
  std::vector<std::string> axes;    // dotted config keys, grid axes first, then the [[list]] keys
  std::vector<SuiteRun> runs;
};

/// Reads, expands and validates SUITE; nothing is written. ConfigError (one sentence naming the suite
/// file, with a line where one is known) for any mistake.
[[nodiscard]] Suite load_suite(const std::string& file);

/// Writes each run's folder (config.toml, resolved.toml) and <dir>/runs.csv (name, folder, axis values).
/// Files are written atomically; a config.toml that differs from the existing one of a run that already
/// has output is refused (the suite was edited under it).
void write_suite_folders(const Suite& suite);

// ---- state of a run, from its folder ----

enum class RunState { pending, running, interrupted, failed, done };
[[nodiscard]] const char* state_name(RunState state);
[[nodiscard]] RunState run_state(const SuiteRun& run);
/// Whether the folder holds a checkpoint (checkpoints/checkpoint_*.h5), or any output of a run.
[[nodiscard]] bool has_checkpoint(const std::string& folder);
[[nodiscard]] bool has_output(const std::string& folder);
/// The newest snapshot_*.h5 of the folder, or "" if there is none.
[[nodiscard]] std::string newest_snapshot(const std::string& folder);

/// Runs the pending runs `jobs` at a time (see gravel suite --help). Returns the exit status.
int run_suite(const Suite& suite, std::int64_t jobs);
/// One line per run: name, state, step, model time, wall time, ETA.
void print_status(const Suite& suite);
/// Writes <dir>/suite.slurm; returns its path.
std::string write_slurm_script(const Suite& suite);
/// Writes <dir>/summary.csv and the plots (scripts/suite_summary.py). Returns the exit status.
int write_summary(const Suite& suite);

// ---- processes ----

/// Starts `words` (words[0] is the program) with stdout and stderr to `output` (appended if `append`);
/// returns the child's pid. IoError if it cannot start.
int spawn(const std::vector<std::string>& words, const std::string& output, bool append);
/// Waits for `pid`; its exit status (128 + the signal if a signal ended it). Retries after EINTR.
int wait_for(int pid);
/// Exit status of a waitpid() status word (128 + signal for a signal).
[[nodiscard]] int exit_status(int wait_status);

}  // namespace gravel::app

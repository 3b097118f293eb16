// app: gravel suite SUITE.toml — expand a suite into run folders, then run, watch, script or summarise it.
#include <cstdio>

#include "commands.hpp"
#include "gravel/core/error.hpp"
#include "suite.hpp"

namespace gravel::app {
namespace {

constexpr const char* kHelp =
    R"(usage: gravel suite SUITE.toml [--jobs J] [--dry-run | --status | --slurm | --summary]

A suite is one base config and axes of values; each combination is one run in its own folder.

  [suite]
  base = "impact.toml"          # the base config, relative to the suite file's folder (required)
  dir = "out/suites/impacts"    # the run folders (default out/suites/<suite file stem>)
  name = "impacts"              # the Slurm job name (default: the suite file's stem)
  ranks = 1                     # mpirun -np (srun --ntasks) of each run
  jobs = 1                      # runs at a time (--jobs J overrides)
  sbatch = ["--time=1-00:00:00"]   # extra #SBATCH lines of --slurm
  [grid]                        # the cartesian product of its axes (the first varies slowest)
  "initial.angle" = [15, 45, 75]         # a dotted config key and its values
  "contacts.ssdem.mu_s" = [0.2, 0.5]
  "handoff.input" = { glob = "sph/*.h5" }   # the files a glob matches, sorted
  [[list]]                      # rows, each setting the same keys: crossed with the grid
  "initial.impactor.speed" = "5 km/s"    # (only [[list]] rows: one run per row)
  "initial.angle" = 30

Each run is named from its values (angle-15_mu_s-0.2) and gets <dir>/<name>/config.toml (the base with its
values and output.dir = that folder: gravel run <dir>/<name>/config.toml runs it alone) and resolved.toml.
Every run's config is validated before anything is written; a mistake is one sentence naming the suite
file and line. Relative paths (dir, globs, the configs' files) are from the working directory: run gravel
suite, and its runs, from one folder (the Slurm script cd's there).

  (no option)  run the runs not done, J at a time: mpirun -np R gravel run <config> > <name>/run.out;
               then gravel analyse <newest snapshot> --json > <name>/analysis.json and <name>/done.
               Rerun to resume: done runs are skipped, an interrupted one continues from its latest
               checkpoint (one with output but no checkpoint starts again with --overwrite). A failed run
               is reported in one line and the others go on (exit status 1 at the end). SIGTERM/SIGINT
               stop the runs (each writes a checkpoint) and the suite (exit status 75).
  --jobs J     runs at a time
  --dry-run    write the folders and list the runs, run nothing
  --status     one line per run: state (done, running, interrupted, pending, failed), step, model time,
               wall time, ETA (from <name>/diagnostics.csv; running: <name>/suite.pid is alive)
  --slurm      write <dir>/suite.slurm, a job array (one task per run, --requeue) doing the same steps
  --summary    write <dir>/summary.csv (a row per finished run: the axis values, largest_fraction,
               spin_period_s, b_over_a, c_over_a, n_satellites, second_fraction, escaping_fraction, Q_R)
               and the plots summary_qstar.png (M_lr/M_tot against Q_R, with Q*_RD fitted to
               1 - Q_R/(2 Q*_RD); Q_R from each run's impact.json) and summary_sfd.png (N(>D) of each run)

Not under mpirun: gravel suite starts its runs under mpirun itself.
)";

}  // namespace

int suite_command(Arguments& args, const parallel::Communicator& comm) {
  if (args.wants_help()) {
    if (comm.is_root()) std::fputs(kHelp, stdout);
    return 0;
  }
  const bool dry_run = args.flag("--dry-run"), status = args.flag("--status"), slurm = args.flag("--slurm"),
             summary = args.flag("--summary");
  const auto jobs_text = args.option("--jobs");
  const auto files = args.positional();
  if (files.size() != 1)
    throw UsageError("gravel suite needs exactly one SUITE.toml (see gravel suite --help).");
  if (dry_run + status + slurm + summary > 1)
    throw UsageError("gravel suite: give one of --dry-run, --status, --slurm and --summary.");
  if (comm.size() > 1)
    throw UsageError("gravel suite starts its runs under mpirun itself: start it without mpirun (here on " +
                     std::to_string(comm.size()) + " ranks), and set [suite] ranks for the runs.");
  std::int64_t jobs = 0;
  if (jobs_text) {
    std::size_t used = 0;
    try {
      jobs = std::stoll(*jobs_text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != jobs_text->size() || jobs < 1)
      throw UsageError("gravel suite: --jobs must be a whole number >= 1, got \"" + *jobs_text + "\".");
  }

  const Suite suite = load_suite(files[0]);
  if (status) {
    print_status(suite);
    return 0;
  }
  write_suite_folders(suite);
  if (summary) return write_summary(suite);
  if (slurm) {
    const std::string script = write_slurm_script(suite);
    std::printf("wrote %s: %zu runs as a Slurm job array (submit: sbatch %s)\n", script.c_str(),
                suite.runs.size(), script.c_str());
    return 0;
  }
  if (dry_run) {
    std::printf("suite %s: %zu runs in %s (base %s), from %s\n", suite.file.c_str(), suite.runs.size(),
                suite.dir.c_str(), suite.base.c_str(), suite.workdir.c_str());
    for (const SuiteRun& r : suite.runs) {
      std::printf("%s  %s/config.toml ", state_name(run_state(r)), r.folder.c_str());
      for (std::size_t a = 0; a < suite.axes.size(); ++a)
        std::printf(" %s=%s", suite.axes[a].c_str(), r.values[a].c_str());
      std::printf("\n");
    }
    return 0;
  }
  return run_suite(suite, jobs ? jobs : suite.jobs);
}

}  // namespace gravel::app

#include <cstdio>

#include "commands.hpp"
#include "gravel/cli/load_config.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/log.hpp"
#include "gravel/sim/simulation.hpp"

namespace gravel::app {

namespace {

constexpr const char* kHelp =
    R"(usage: gravel run CONFIG [--set section.key=value ...] [--restart FILE|latest]
                  [--overwrite] [--quiet | --verbose]

Runs the simulation described by CONFIG (TOML). Under MPI: mpirun -np N gravel run CONFIG.

  --set k=v        override a config key, e.g. --set run.dt="5 s" --set gravity.solver=direct
  --restart FILE   continue from a checkpoint (same or another number of ranks);
                   "latest" takes the newest intact checkpoint in <output.dir>/checkpoints
  --overwrite      a fresh run may replace the output of an earlier run in output.dir
  --quiet          only warnings and errors;  --verbose: debugging output

Exit status: 0 finished, 1 error (one sentence on stderr), 2 wrong usage,
75 stopped by SIGTERM/SIGINT/SIGUSR1 after writing a checkpoint.
)";

}  // namespace

int run_command(Arguments& args, const parallel::Communicator& comm) {
  if (args.wants_help()) {
    if (comm.is_root()) std::fputs(kHelp, stdout);
    return 0;
  }
  const auto overrides = args.options("--set");
  sim::StartOptions start;
  start.restart = args.option("--restart");
  start.overwrite = args.flag("--overwrite");
  const bool quiet = args.flag("--quiet");
  const bool verbose = args.flag("--verbose");
  const auto files = args.positional();
  if (files.size() != 1)
    throw UsageError("gravel run needs exactly one CONFIG file (see gravel run --help).");

  Log log(comm.is_root(), quiet ? LogLevel::quiet : verbose ? LogLevel::debug : LogLevel::info);
  sim::Simulation simulation(cli::load_config(files[0], overrides, comm), comm, log);
  simulation.start(start);
  return simulation.run() == sim::Outcome::finished ? 0 : kExitStoppedBySignal;
}

}  // namespace gravel::app

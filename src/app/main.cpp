#include "gravel/app/main.hpp"

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "gravel/bench/commands.hpp"
#include "gravel/core/error.hpp"
#include "gravel/parallel/communicator.hpp"

namespace gravel::app {

namespace {

constexpr const char* kVersion = "gravel 0.1.0";

constexpr const char* kHelp =
    R"(gravel — self-gravitating granular dynamics: asteroid reaccumulation after catastrophic impacts

usage: gravel <command> [options]        (under MPI: mpirun -np N gravel <command> ...)

commands:
  run CONFIG      run a simulation (TOML config); checkpoints, restarts, snapshots
  check CONFIG    validate a config; print it fully resolved and the modules it builds
  check --reference  every config key with its type, default and range (the text of docs/config.md)
  handoff CONFIG  turn an SPH end state into N-body initial conditions (-o IC.h5; the [handoff] section)
  ic KIND ...     generate initial conditions (uniform_sphere, plummer, kepler, sphere_cloud, sph-impact)
  compare A B     compare two snapshots particle by particle (e.g. a restart against a full run)
  analyse SNAP    the outcome of a snapshot or .ss: largest remnant (share, spin, shape, density),
                  satellites, binaries, escaping mass, the size distribution
  suite SUITE     a base config and axes of values: run folders, run them (resumable), --status,
                  --slurm (a job array), --summary (summary.csv, M_lr/M_tot against Q_R, SFDs)
  bench gravity   time tree gravity and measure its force error against direct summation (JSON)
  bench contacts  time SSDEM steps of a dense cluster: particle-steps/s, ns per contact (JSON)
  bench kernels   the tree kernels alone, per instruction set (JSON)
  accuracy gravity  the error-against-run-time table of tree gravity over theta and order
  accuracy contacts the error-against-run-time table of SSDEM over steps per contact
  accuracy handoff  the error-against-run-time table of the handoff stage over n_out and aggregate kind
  accuracy integrator the error-against-run-time table of the leapfrog over dt and multi-rate k
  help            this text;  gravel <command> --help for a command's options
  --version       print the version

Documentation: README.md; every config key: docs/config.md. Errors are one sentence on stderr and a non-zero exit status.
)";

int dispatch(const std::vector<std::string>& words, const parallel::Communicator& comm) {
  if (words.empty() || words[0] == "help" || words[0] == "--help" || words[0] == "-h") {
    if (comm.is_root()) std::fputs(kHelp, stdout);
    return words.empty() ? 2 : 0;
  }
  if (words[0] == "--version") {
    if (comm.is_root()) std::puts(kVersion);
    return 0;
  }
  Arguments args(words[0], std::vector<std::string>(words.begin() + 1, words.end()));
  if (words[0] == "run") return run_command(args, comm);
  if (words[0] == "check") return check_command(args, comm);
  if (words[0] == "ic") return ic_command(args, comm);
  if (words[0] == "handoff") return handoff_command(args, comm);
  if (words[0] == "compare") return compare_command(args, comm);
  if (words[0] == "analyse") return analyse_command(args, comm);
  if (words[0] == "suite") return suite_command(args, comm);
  if (words[0] == "bench") return bench::bench_command(args, comm);
  if (words[0] == "accuracy") return bench::accuracy_command(args, comm);
  throw UsageError("unknown command \"" + words[0] + "\" (gravel help lists the commands).");
}

}  // namespace

int main(int argc, char** argv) {
  parallel::Environment mpi(argc, argv);
  const parallel::Communicator world;
  const std::vector<std::string> words(argv + 1, argv + argc);
  try {
    return dispatch(words, world);
  } catch (const UsageError& e) {
    // Errors reach here on every rank alike (inputs are checked collectively): rank 0 reports once.
    if (world.is_root()) std::cerr << "error: " << e.what() << '\n';
    return 2;
  } catch (const Error& e) {
    if (world.is_root()) std::cerr << "error: " << e.what() << '\n';
    return 1;
  } catch (const std::exception& e) {
    // Unexpected and possibly on one rank only: the others may be waiting in a collective, so abort all.
    std::cerr << "[rank " << world.rank() << "] internal error: " << e.what() << '\n';
    MPI_Abort(MPI_COMM_WORLD, 3);
  }
  return 3;
}

}  // namespace gravel::app

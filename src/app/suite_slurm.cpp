// app: gravel suite --slurm — the suite as a Slurm job array, one task per run, the local runner's steps.
#include <filesystem>
#include <sstream>

#include "gravel/cli/mpirun.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/io/atomic_file.hpp"
#include "suite.hpp"

namespace gravel::app {

std::string write_slurm_script(const Suite& suite) {
  namespace fs = std::filesystem;
  const std::string path = (fs::path(suite.dir) / "suite.slurm").string();
  const std::string logs = (fs::absolute(suite.dir) / "slurm-%A_%a.out").string();
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# The runs of " << suite.file << " as a Slurm job array (written by gravel suite --slurm).\n"
    << "# Submit: sbatch " << path << "   A requeued or resubmitted task continues from its latest\n"
    << "# checkpoint; a finished one (its done file) is skipped.\n"
    << "#SBATCH --job-name=" << suite.name << "\n"
    << "#SBATCH --array=0-" << suite.runs.size() - 1 << "\n"
    << "#SBATCH --ntasks=" << suite.ranks << "\n"
    << "#SBATCH --requeue\n"
    << "#SBATCH --output=" << logs << "\n";
  for (const std::string& option : suite.sbatch) s << "#SBATCH " << option << "\n";
  s << "set -euo pipefail\n"
    << "cd " << shell_quoted(suite.workdir) << "   # relative paths of the configs are from here\n"
    << "gravel=" << shell_quoted(cli::own_executable()) << "\n"
    << "runs=(\n";
  for (const SuiteRun& r : suite.runs) s << "  " << shell_quoted(r.folder) << "\n";
  s << ")\n"
    << "run=${runs[$SLURM_ARRAY_TASK_ID]}\n"
    << "if [ -e \"$run/done\" ]; then echo \"$run: done already\"; exit 0; fi\n"
    << "how=()\n"
    << "if compgen -G \"$run/checkpoints/checkpoint_*.h5\" > /dev/null; then how=(--restart latest)\n"
    << "elif [ -e \"$run/diagnostics.csv\" ] || compgen -G \"$run/snapshot_*.h5\" > /dev/null; then "
       "how=(--overwrite)\n"
    << "fi\n"
    << "rm -f \"$run/failed\"\n"
    << "echo \"== gravel suite (Slurm job $SLURM_JOB_ID, task $SLURM_ARRAY_TASK_ID): run ${how[*]:-}\" >> "
       "\"$run/run.out\"\n"
    << "status=0\n"
    << "srun \"$gravel\" run \"$run/config.toml\" ${how[@]+\"${how[@]}\"} >> \"$run/run.out\" 2>&1 || "
       "status=$?\n"
    << "if [ \"$status\" -ne 0 ]; then\n"
    << "  # 75: stopped by a signal after a checkpoint (a preemption or the time limit): not a failure.\n"
    << "  [ \"$status\" -eq 75 ] || echo \"gravel run exited with status $status\" > \"$run/failed\"\n"
    << "  exit \"$status\"\n"
    << "fi\n"
    << "snapshot=$(ls \"$run\"/snapshot_*.h5 | sort | tail -n 1)\n"
    << "srun --ntasks=1 \"$gravel\" analyse \"$snapshot\" --json > \"$run/.analysis.json.tmp\"\n"
    << "mv \"$run/.analysis.json.tmp\" \"$run/analysis.json\"\n"
    << "echo \"$snapshot\" > \"$run/.done.tmp\" && mv \"$run/.done.tmp\" \"$run/done\"\n";
  io::create_directories(suite.dir);
  io::write_text_atomically(path, s.str());
  fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
  return path;
}

}  // namespace gravel::app

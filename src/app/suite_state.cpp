// app: the state of a suite's run, read from its folder (done, failed and suite.pid markers, checkpoints).
#include <signal.h>

#include <cerrno>
#include <filesystem>
#include <fstream>

#include "suite.hpp"

namespace gravel::app {
namespace {

namespace fs = std::filesystem;

bool pid_alive(const std::string& pid_file) {
  std::ifstream in(pid_file);
  long pid = 0;
  if (!(in >> pid) || pid <= 0) return false;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

}  // namespace

const char* state_name(RunState state) {
  switch (state) {
    case RunState::pending:
      return "pending";
    case RunState::running:
      return "running";
    case RunState::interrupted:
      return "interrupted";
    case RunState::failed:
      return "failed";
    case RunState::done:
      return "done";
  }
  return "?";
}

bool has_checkpoint(const std::string& folder) {
  const fs::path dir = fs::path(folder) / "checkpoints";
  if (!fs::is_directory(dir)) return false;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with("checkpoint_") && name.ends_with(".h5")) return true;
  }
  return false;
}

bool has_output(const std::string& folder) {
  if (!fs::is_directory(folder)) return false;
  if (has_checkpoint(folder) || fs::exists(fs::path(folder) / "diagnostics.csv")) return true;
  return !newest_snapshot(folder).empty();
}

std::string newest_snapshot(const std::string& folder) {
  std::string newest;
  if (!fs::is_directory(folder)) return newest;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    // snapshot_<9 digits>.h5: the names sort as the steps do.
    if (name.starts_with("snapshot_") && name.ends_with(".h5") && entry.path().string() > newest)
      newest = entry.path().string();
  }
  return newest;
}

RunState run_state(const SuiteRun& run) {
  const fs::path dir(run.folder);
  if (fs::exists(dir / "done")) return RunState::done;
  if (fs::exists(dir / "suite.pid") && pid_alive((dir / "suite.pid").string())) return RunState::running;
  if (fs::exists(dir / "failed")) return RunState::failed;
  if (has_output(run.folder)) return RunState::interrupted;
  return RunState::pending;
}

}  // namespace gravel::app

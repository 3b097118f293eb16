// io: running scripts/plot_handoff.py on the handoff's plot data (Debian's python3 with h5py, matplotlib).
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/io/atomic_file.hpp"
#include "gravel/io/handoff_plot_data.hpp"

#ifndef GRAVEL_SCRIPTS_DIR
#error "GRAVEL_SCRIPTS_DIR (the source tree's scripts/) is set by CMakeLists.txt"
#endif

namespace gravel::io {
namespace {

namespace fs = std::filesystem;

}  // namespace

std::string scripts_dir() {
  const char* from_env = std::getenv("GRAVEL_SCRIPTS_DIR");
  return from_env && *from_env ? std::string(from_env) : std::string(GRAVEL_SCRIPTS_DIR);
}

std::vector<std::string> draw_handoff_plots(const std::string& dir, const HandoffPlotData& data) {
  create_directories(dir);
  write_handoff_plot_data(handoff_plot_data_path(dir), data);
  const std::string script = (fs::path(scripts_dir()) / "plot_handoff.py").string();
  if (!fs::is_regular_file(script))
    throw IoError(script + " does not exist, so the handoff plots in " + dir +
                  " cannot be drawn (set GRAVEL_SCRIPTS_DIR to the folder holding plot_handoff.py).");
  const std::string log = (fs::path(dir) / "plot_handoff.log").string();
  // Debian's python3 carries h5py and matplotlib (a pyenv or conda python on PATH may not).
  const std::string command = "/usr/bin/python3 " + shell_quoted(script) + " " + shell_quoted(dir) + " > " +
                              shell_quoted(log) + " 2>&1";
  if (std::system(command.c_str()) != 0)
    throw IoError("the handoff plots in " + dir + " could not be drawn: /usr/bin/python3 " + script +
                  " failed (are python3-h5py and python3-matplotlib installed?), see " + log + ".");
  // The script names each PNG it wrote on a line "plot: PATH".
  std::vector<std::string> pngs;
  std::ifstream in(log);
  for (std::string line; std::getline(in, line);)
    if (line.starts_with("plot: ")) pngs.push_back(line.substr(6));
  return pngs;
}

}  // namespace gravel::io

// io: running scripts/plot_*.py (Debian's python3 with h5py, matplotlib).
#include "gravel/io/plot_script.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"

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

std::vector<std::string> run_plot_script(const std::string& script, const std::string& dir,
                                         const std::string& what) {
  const std::string path = (fs::path(scripts_dir()) / script).string();
  if (!fs::is_regular_file(path))
    throw IoError(path + " does not exist, so " + what + " in " + dir +
                  " cannot be drawn (set GRAVEL_SCRIPTS_DIR to the folder holding " + script + ").");
  const std::string log = (fs::path(dir) / fs::path(script).stem()).string() + ".log";
  // Debian's python3 carries h5py and matplotlib (a pyenv or conda python on PATH may not).
  const std::string command = "/usr/bin/python3 " + shell_quoted(path) + " " + shell_quoted(dir) + " > " +
                              shell_quoted(log) + " 2>&1";
  if (std::system(command.c_str()) != 0)
    throw IoError(what + " in " + dir + " could not be drawn: /usr/bin/python3 " + path +
                  " failed (are python3-h5py and python3-matplotlib installed?), see " + log + ".");
  std::vector<std::string> pngs;
  std::ifstream in(log);
  for (std::string line; std::getline(in, line);)
    if (line.starts_with("plot: ")) pngs.push_back(line.substr(6));
  return pngs;
}

}  // namespace gravel::io

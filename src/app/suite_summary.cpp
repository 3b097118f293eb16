// app: gravel suite --summary — summary.csv and the plots of the finished runs (scripts/suite_summary.py).
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "gravel/core/error.hpp"
#include "gravel/io/plot_script.hpp"
#include "suite.hpp"

namespace gravel::app {

int write_summary(const Suite& suite) {
  namespace fs = std::filesystem;
  const std::string script = (fs::path(io::scripts_dir()) / "suite_summary.py").string();
  if (!fs::is_regular_file(script))
    throw IoError(script + " does not exist, so the summary of " + suite.file +
                  " cannot be made (set GRAVEL_SCRIPTS_DIR to the folder holding suite_summary.py).");
  const std::string log = (fs::path(suite.dir) / "summary.log").string();
  // Debian's python3 carries numpy and matplotlib (a pyenv or conda python on PATH may not).
  const int status = wait_for(spawn({"/usr/bin/python3", script, suite.dir}, log, false));
  std::ifstream in(log);
  for (std::string line; std::getline(in, line);) std::printf("%s\n", line.c_str());
  if (status != 0)
    throw IoError("the summary of " + suite.file + " could not be made: /usr/bin/python3 " + script +
                  " failed (are python3-numpy and python3-matplotlib installed?), see " + log + ".");
  return 0;
}

}  // namespace gravel::app

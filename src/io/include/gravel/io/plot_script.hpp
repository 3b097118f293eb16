// io: running one of scripts/plot_*.py on data a command wrote into a folder (Debian's /usr/bin/python3,
// which carries h5py, numpy and matplotlib).
#pragma once

#include <string>
#include <vector>

namespace gravel::io {

/// Where the plot scripts are: $GRAVEL_SCRIPTS_DIR if set and not empty, else the source tree's scripts/
/// (compiled in).
[[nodiscard]] std::string scripts_dir();

/// Serial: runs /usr/bin/python3 SCRIPTS_DIR/`script` DIR, its output going to DIR/<script stem>.log.
/// Returns the PNGs' paths as the script lists them (lines "plot: PATH"). Throws IoError, one sentence
/// naming the script or the log, if the script is missing or fails; `what` names the plots in it
/// (e.g. "the handoff plots").
std::vector<std::string> run_plot_script(const std::string& script, const std::string& dir,
                                         const std::string& what);

}  // namespace gravel::io

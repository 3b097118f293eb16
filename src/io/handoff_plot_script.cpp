// io: running scripts/plot_handoff.py on the handoff's plot data.
#include "gravel/io/atomic_file.hpp"
#include "gravel/io/handoff_plot_data.hpp"
#include "gravel/io/plot_script.hpp"

namespace gravel::io {

std::vector<std::string> draw_handoff_plots(const std::string& dir, const HandoffPlotData& data) {
  create_directories(dir);
  write_handoff_plot_data(handoff_plot_data_path(dir), data);
  return run_plot_script("plot_handoff.py", dir, "the handoff plots");
}

}  // namespace gravel::io

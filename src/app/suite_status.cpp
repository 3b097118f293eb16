// app: gravel suite --status — each run's state and progress, from its diagnostics.csv and markers.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "suite.hpp"

namespace gravel::app {
namespace {

namespace fs = std::filesystem;

/// Where a run is, from the last row of its diagnostics.csv; wall: the seconds its steps took so far.
struct Progress {
  bool known = false;
  long long step = 0;
  double time = 0.0, dt = 0.0, wall = 0.0, seconds_per_step = 0.0;
};

Progress read_progress(const std::string& folder) {
  Progress p;
  std::ifstream in(fs::path(folder) / "diagnostics.csv");
  std::string line;
  if (!std::getline(in, line)) return p;
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    for (std::string h; std::getline(ss, h, ',');) header.push_back(h);
  }
  const auto column = [&](const char* name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t c_step = column("step"), c_time = column("time_s"), c_dt = column("dt_s"),
                    c_wall = column("wall_s_per_step");
  long long previous = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (cells.size() < header.size() || c_wall >= cells.size()) continue;
    p.known = true;
    p.step = std::atoll(cells[c_step].c_str());
    p.time = std::atof(cells[c_time].c_str());
    p.dt = std::atof(cells[c_dt].c_str());
    p.seconds_per_step = std::atof(cells[c_wall].c_str());
    p.wall += static_cast<double>(std::max(0LL, p.step - previous)) * p.seconds_per_step;
    previous = p.step;
  }
  return p;
}

/// "3.2 s", "14 min", "5.1 h", "2.03 d": a duration a person reads at a glance.
std::string duration(double s) {
  char out[32];
  if (!std::isfinite(s) || s < 0) return "-";
  if (s < 120)
    std::snprintf(out, sizeof out, "%.3g s", s);
  else if (s < 7200)
    std::snprintf(out, sizeof out, "%.3g min", s / 60);
  else if (s < 2 * 86400)
    std::snprintf(out, sizeof out, "%.3g h", s / 3600);
  else
    std::snprintf(out, sizeof out, "%.4g d", s / 86400);
  return out;
}

}  // namespace

void print_status(const Suite& suite) {
  std::size_t width = 4;
  for (const SuiteRun& r : suite.runs) width = std::max(width, r.name.size());
  std::printf("%-*s  %-11s  %-17s  %-21s  %-9s  %s\n", static_cast<int>(width), "name", "state", "step",
              "model time", "wall", "ETA");
  for (const SuiteRun& r : suite.runs) {
    const RunState state = run_state(r);
    const Progress p = read_progress(r.folder);
    const auto& run = r.config.run;
    // The last step: n_steps, or t_end / dt (the step the run stops at).
    long long last = -1;
    if (run.n_steps)
      last = *run.n_steps;
    else if (run.t_end && p.known && p.dt > 0)
      last = p.step + static_cast<long long>(std::ceil((*run.t_end - p.time) / p.dt - 1e-9));
    else if (run.t_end && run.dt > 0 && !run.dt_auto)
      last = static_cast<long long>(std::ceil(*run.t_end / run.dt - 1e-9));
    // The model time it ends at: t_end, or where n_steps of the current dt take it.
    double t_end = run.t_end ? *run.t_end : NAN;
    if (!run.t_end && p.known && last >= 0) t_end = p.time + static_cast<double>(last - p.step) * p.dt;
    char step[40], time[48];
    if (last >= 0)
      std::snprintf(step, sizeof step, "%lld/%lld", p.step, last);
    else
      std::snprintf(step, sizeof step, "%lld", p.step);
    std::snprintf(time, sizeof time, "%s of %s", duration(p.time).c_str(), duration(t_end).c_str());
    std::string eta = "-";
    if (state != RunState::done && state != RunState::failed && p.known && last >= 0 &&
        p.seconds_per_step > 0)
      eta = duration(static_cast<double>(std::max(0LL, last - p.step)) * p.seconds_per_step);
    std::printf("%-*s  %-11s  %-17s  %-21s  %-9s  %s\n", static_cast<int>(width), r.name.c_str(),
                state_name(state), p.known ? step : "-", p.known ? time : "-",
                p.known ? duration(p.wall).c_str() : "-", eta.c_str());
  }
}

}  // namespace gravel::app

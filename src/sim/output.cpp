#include "gravel/sim/output.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <regex>

#include "gravel/core/error.hpp"
#include "gravel/io/atomic_file.hpp"
#include "gravel/io/snapshot.hpp"
#include "gravel/io/ss.hpp"
#include "gravel/parallel/agree.hpp"

namespace gravel::sim {
namespace fs = std::filesystem;

namespace {

const std::regex kSnapshotName(R"(snapshot_(\d{9})\.(h5|xmf|ss))");

/// Output files of an earlier run in `dir`: snapshots, their sidecars and the series, checkpoints.
std::vector<fs::path> earlier_output(const std::string& dir) {
  std::vector<fs::path> found;
  if (!fs::is_directory(dir)) return found;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (std::regex_match(name, kSnapshotName) || name == "snapshots.xmf" || name == "diagnostics.csv" ||
        name == "merges.csv" || name == "analysis.csv" || name == "impact.json")
      found.push_back(entry.path());
  }
  const fs::path checkpoints = fs::path(dir) / "checkpoints";
  if (fs::is_directory(checkpoints) && !fs::is_empty(checkpoints)) found.push_back(checkpoints);
  return found;
}

/// Drops the rows of a CSV file (first column: the step) after `step`.
void drop_rows_after(const std::string& path, std::int64_t step) {
  std::FILE* in = std::fopen(path.c_str(), "r");
  if (!in) return;
  std::string kept;
  char line[4096];
  while (std::fgets(line, sizeof line, in)) {
    const bool is_header = !std::isdigit(static_cast<unsigned char>(line[0]));
    if (is_header || std::atoll(line) <= step) kept += line;
  }
  std::fclose(in);
  io::write_text_atomically(path, kept);
}

}  // namespace

void Output::drop_diagnostics_after(std::int64_t step) const {
  // Rows written after `step` by an abandoned continuation: gone before the restart writes them again.
  for (const char* file : {"diagnostics.csv", "merges.csv", "analysis.csv"})
    drop_rows_after((fs::path(dir_) / file).string(), step);
}

Output::Output(const config::Config& config, const parallel::Communicator& comm)
    : config_(config),
      comm_(comm),
      dir_(config.output.dir),
      checkpoints_((fs::path(config.output.dir) / "checkpoints").string(), config.checkpoint.keep),
      series_((fs::path(config.output.dir) / "snapshots.xmf").string()) {}

std::string Output::snapshot_path(std::int64_t step) const {
  char name[64];
  std::snprintf(name, sizeof name, "snapshot_%09lld.h5", static_cast<long long>(step));
  return (fs::path(dir_) / name).string();
}

void Output::check_fresh(bool overwrite) const {
  parallel::agree(comm_, [&] {
    if (!comm_.is_root() || overwrite) return;
    const auto earlier = earlier_output(dir_);
    if (!earlier.empty()) {
      throw ConfigError(dir_ + " already holds the output of an earlier run (" + earlier.front().string() +
                        "); continue it with --restart latest, pass --overwrite to replace it, or set "
                        "output.dir to another folder.");
    }
  });
}

void Output::prepare_fresh(bool overwrite) {
  parallel::agree(comm_, [&] {
    if (!comm_.is_root() || !overwrite) return;
    for (const auto& p : earlier_output(dir_)) fs::remove_all(p);
  });
  io::create_directories(dir_, comm_);
}

void Output::prepare_restart(std::int64_t step) {
  io::create_directories(dir_, comm_);
  if (comm_.is_root()) drop_diagnostics_after(step);
  std::vector<std::string> earlier;
  if (comm_.is_root() && fs::is_directory(dir_)) {
    for (const auto& entry : fs::directory_iterator(dir_)) {
      std::smatch m;
      const std::string name = entry.path().filename().string();
      if (std::regex_match(name, m, kSnapshotName) && m[2] == "h5" && std::stoll(m[1]) <= step)
        earlier.push_back(entry.path().string());
    }
  }
  std::string joined;
  for (const auto& e : earlier) joined += e + '\n';
  comm_.broadcast(joined);
  for (std::size_t start = 0, end; (end = joined.find('\n', start)) != std::string::npos; start = end + 1) {
    // An unreadable earlier snapshot only drops out of the series; it does not stop the run.
    try {
      series_.add(io::describe_snapshot(joined.substr(start, end - start), comm_));
    } catch (const IoError&) {
    }
  }
}

bool Output::snapshot_due(const Clock& c, bool final) const {
  const auto& o = config_.output;
  if (c.step == 0) return o.initial_snapshot;
  if (final && o.final_snapshot) return true;
  if (o.snapshot_every > 0 && c.step % o.snapshot_every == 0) return true;
  if (o.snapshot_interval) {
    // Due when this step crossed a multiple of the interval (the tiny slack absorbs accumulated round-off).
    const double slack = 1e-9 * c.dt;
    const auto index = [&](double t) { return std::floor((t + slack) / *o.snapshot_interval); };
    if (index(c.time) > index(c.time - c.dt)) return true;
  }
  return false;
}

std::string Output::write_snapshot(const particles::ParticleSet& p, const Clock& c,
                                   const analysis::EnergyBudget& budget) {
  const std::string path = snapshot_path(c.step);
  io::SnapshotMeta meta;
  meta.time = c.time;
  meta.step = c.step;
  meta.run_name = config_.run.name;
  meta.config_text = config_.text;
  meta.scalars = {{"kinetic_energy", budget.kinetic + budget.spin_kinetic},
                  {"potential_energy", budget.potential},
                  {"total_energy", budget.total()}};
  series_.add(io::write_snapshot(path, p, meta, comm_));
  series_.write(comm_);
  if (config_.output.ss_copy) {
    std::string ss_path = path;
    ss_path.replace(ss_path.size() - 3, 3, ".ss");
    io::write_ss(ss_path, p, c.time, comm_);
  }
  return path;
}

namespace {

constexpr const char* kDiagnosticsHeader =
    "step,time_s,dt_s,kinetic_J,spin_kinetic_J,potential_J,dissipated_J,total_J,energy_error,"
    "momentum_x,momentum_y,momentum_z,angular_momentum_x,angular_momentum_y,angular_momentum_z,"
    "angular_momentum_error,wall_s_per_step";

}  // namespace

void Output::append_diagnostics(const DiagnosticsRow& r) {
  if (!comm_.is_root()) return;
  const std::string path = (fs::path(dir_) / "diagnostics.csv").string();
  const bool header = !fs::exists(path);
  std::FILE* f = std::fopen(path.c_str(), "a");
  if (!f) return;  // diagnostics are a convenience: a full disk shows up at the next snapshot
  if (header) {
    std::fprintf(f, "%s", kDiagnosticsHeader);
    for (const auto& c : r.counters) std::fprintf(f, ",%s", c.name.c_str());
    for (const auto& g : r.gauges) std::fprintf(f, ",%s", g.name.c_str());
    std::fprintf(f, "\n");
  }
  const auto& b = r.budget;
  const Vec3 L = analysis::angular_momentum_about_com(b);
  std::fprintf(
      f, "%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.6e,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.6e,%.6e",
      static_cast<long long>(r.step), r.time, r.dt, b.kinetic, b.spin_kinetic, b.potential,
      r.dissipated_energy, b.total() + r.dissipated_energy, r.energy_error, b.momentum.x(), b.momentum.y(),
      b.momentum.z(), L.x(), L.y(), L.z(), r.angular_momentum_error, r.seconds_per_step);
  for (const auto& c : r.counters) std::fprintf(f, ",%llu", static_cast<unsigned long long>(c.value));
  for (const auto& g : r.gauges) std::fprintf(f, ",%.6e", g.value);
  std::fprintf(f, "\n");
  std::fclose(f);
}

void Output::append_events(const contact::EventLog& log) {
  if (!comm_.is_root() || log.rows.empty()) return;
  const std::string path = (fs::path(dir_) / log.file).string();
  const bool header = !fs::exists(path);
  std::FILE* f = std::fopen(path.c_str(), "a");
  if (!f) throw IoError(path + ": cannot append to it (" + std::strerror(errno) + ").");
  if (header) std::fprintf(f, "%s\n", log.header.c_str());
  for (const std::string& row : log.rows) std::fprintf(f, "%s\n", row.c_str());
  std::fclose(f);
}

bool Output::checkpoint_due_by_step(const Clock& c) const {
  return config_.checkpoint.every > 0 && c.step > 0 && c.step % config_.checkpoint.every == 0;
}

}  // namespace gravel::sim

// sim: when and what to write — snapshots (HDF5 + XDMF series, optional .ss copies) and checkpoints.
#pragma once

#include <optional>
#include <string>

#include "gravel/analysis/energy_budget.hpp"
#include "gravel/config/config.hpp"
#include "gravel/contact/collisions.hpp"
#include "gravel/io/checkpoint_series.hpp"
#include "gravel/io/xdmf.hpp"
#include "gravel/sim/clock.hpp"

namespace gravel::sim {

/// One line of <output.dir>/diagnostics.csv.
struct DiagnosticsRow {
  std::int64_t step = 0;
  double time = 0.0, dt = 0.0;
  analysis::EnergyBudget budget;
  double dissipated_energy = 0.0;
  double energy_error = 0.0;               // (E + dissipated - E0) / |E0|
  double angular_momentum_error = 0.0;     // |L - L0| / reference
  double seconds_per_step = 0.0;           // wall clock
  std::vector<contact::Counter> counters;  // the collision model's run totals, as extra columns
  std::vector<contact::Gauge> gauges;      // its guards over the interval (largest overlap ...), after them
};

class Output {
 public:
  Output(const config::Config& config, const parallel::Communicator& comm);

  /// Collective, before a fresh run reads anything: refuses (ConfigError) if the output folder already
  /// holds gravel snapshots or checkpoints, unless `overwrite`. Writes nothing.
  void check_fresh(bool overwrite) const;
  /// Collective, once the initial state is known to be good: creates the output folder (deleting an
  /// earlier run's snapshots and checkpoints if `overwrite`).
  void prepare_fresh(bool overwrite);
  /// Collective, at a restart from step `step`: lists the earlier snapshots (step <= `step`) in the series.
  void prepare_restart(std::int64_t step);

  /// Whether the step that ends at `c` gets a snapshot (`final`: it is the last step of the run).
  [[nodiscard]] bool snapshot_due(const Clock& c, bool final) const;
  /// Collective: writes the snapshot of step c.step and updates the XDMF series. Returns its path.
  std::string write_snapshot(const particles::ParticleSet& p, const Clock& c,
                             const analysis::EnergyBudget& budget);

  /// Rank 0 appends a row to diagnostics.csv (created with a header by the first row of a fresh run).
  void append_diagnostics(const DiagnosticsRow& row);
  /// Appends the rows of a collision model's event file (merges.csv) in the output directory, with its
  /// header when the file is new. Root rank; nothing for an empty log.
  void append_events(const contact::EventLog& log);

  /// Whether a checkpoint is due by step count.
  [[nodiscard]] bool checkpoint_due_by_step(const Clock& c) const;
  [[nodiscard]] const io::CheckpointSeries& checkpoints() const { return checkpoints_; }
  [[nodiscard]] const std::string& dir() const { return dir_; }
  [[nodiscard]] std::string snapshot_path(std::int64_t step) const;

 private:
  void drop_diagnostics_after(std::int64_t step) const;

  const config::Config& config_;
  const parallel::Communicator& comm_;
  std::string dir_;
  io::CheckpointSeries checkpoints_;
  io::XdmfSeries series_;
};

}  // namespace gravel::sim

// sim: the Simulation — owns the particles, the modules the config asks for and the clock; runs the steps.
#pragma once

#include <map>
#include <optional>
#include <string>

#include "gravel/analysis/energy_budget.hpp"
#include "gravel/config/config.hpp"
#include "gravel/core/log.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/domain/balancer.hpp"
#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"
#include "gravel/sim/clock.hpp"
#include "gravel/sim/escapers.hpp"
#include "gravel/sim/forces.hpp"
#include "gravel/sim/outcome_series.hpp"
#include "gravel/sim/output.hpp"
#include "gravel/sim/progress.hpp"

namespace gravel::sim {

/// How a start was asked for on the command line.
struct StartOptions {
  std::optional<std::string> restart;  // checkpoint path, or "latest"
  bool overwrite = false;              // a fresh run may replace an earlier run's output
};

enum class Outcome { finished, stopped_by_signal };

/// The conservation errors a report prints: energy (with the dissipated energy counted back) relative to
/// |E_0|, and angular momentum relative to |L_0| (or to sum m |x| |v| when L_0 is ~0).
struct Conservation {
  double energy_error = 0.0;
  double angular_error = 0.0;
  double worst_energy_error = 0.0;  // the largest |energy_error| of any report so far
};

class Simulation {
 public:
  Simulation(config::Config config, const parallel::Communicator& comm, Log& log);

  /// Collective: builds the state at the first step — from a checkpoint, or from [initial] followed by a
  /// force evaluation — and prepares the output folder.
  void start(const StartOptions& options);

  /// Collective: steps until the end of the run or a stop signal, writing snapshots, checkpoints and
  /// diagnostics as configured. After a signal, a checkpoint has been written.
  Outcome run();

  /// One kick-drift-kick step (PHYSICS.md §1): kick and drift, domain sync, forces, kick, diagnostics.
  void step();

  [[nodiscard]] const particles::ParticleSet& particles() const { return particles_; }
  [[nodiscard]] const Clock& clock() const { return clock_; }
  [[nodiscard]] const config::Config& config() const { return config_; }
  [[nodiscard]] const Output& output() const { return output_; }
  /// Collective: the errors at the current step.
  [[nodiscard]] Conservation conservation() const;
  /// Gravity's force evaluations in this process's steps (one a step single-rate, one a k-step multi-rate).
  [[nodiscard]] std::int64_t gravity_evaluations() const { return gravity_evaluations_; }
  /// Wall seconds per phase of the step (integrate, domain, forces or contacts and gravity, output ...).
  [[nodiscard]] const std::map<std::string, double>& phase_seconds() const { return timers_.totals(); }
  /// The largest remnant's share of the whole mass at the last [analysis] sample (0 before any).
  [[nodiscard]] double largest_fraction() const { return outcomes_.last_fraction(); }
  [[nodiscard]] const Escapers& escapers() const { return escapers_; }
  /// Whether run() stopped because the largest remnant was steady (run.stop_when).
  [[nodiscard]] bool stopped_steady() const { return steady_; }
  /// The collision model's counters now (contacts, merges ...).
  [[nodiscard]] std::vector<contact::Counter> counters() const { return forces_.collisions().counters(); }

 private:
  void start_fresh(bool overwrite);
  void start_from_checkpoint(const std::string& which);
  /// Whether the force pass after the next drift must also compute potentials (report or snapshot).
  [[nodiscard]] bool potential_wanted(const Clock& next) const;
  [[nodiscard]] bool report_due(const Clock& c) const;
  void report(const analysis::EnergyBudget& budget);
  [[nodiscard]] Conservation errors_of(const analysis::EnergyBudget& budget) const;
  /// Collective: the energy budget of the whole system (with the retired escapers), with the uniform field's
  /// potential and the contact springs' energy.
  [[nodiscard]] analysis::EnergyBudget measure_budget() const;
  /// Collective, at a step with fresh potentials: retires the escapers (run.escape_radius) and logs them.
  void retire_escapers();
  /// Collective, after a step: the collision model's guards, the dissipated energy, and the NaN check (which
  /// stops the run naming the step, the time and the particle).
  void diagnose();
  /// Collective: a row of analysis.csv ([analysis] every) and the stopping rule of run.stop_when.
  void sample_outcome();
  /// Collective, after the drift: the domain sync, when the collision model asks for it (with contacts,
  /// only when the pair list is rebuilt), with the model's state carried through it.
  void sync_domain(std::int64_t step, double dt);
  /// Collective, before the first force evaluation: builds the collision model the config asks for, and
  /// checks or chooses the step. `checkpoint_dt`: the step a restarted run was using.
  void setup_collisions(std::optional<double> checkpoint_dt);
  /// One step of the contacts' dt: half kick and drift, domain sync, force_pass(next clock), half kick,
  /// the step's diagnostics and events.
  template <class ForcePass>
  void contact_step(ForcePass&& force_pass);
  /// Times work() under a phase of the wall-time split.
  template <class Work>
  void timed(const char* phase, Work&& work) {
    auto t = timers_.scope(phase);
    work();
  }
  /// One step of the contacts' dt, gravity with it (single-rate, gravity.max_substeps = 1).
  void single_rate_step();
  /// Multi-rate: k contact steps between gravity's kicks of k dt / 2 (impulse splitting).
  void multi_rate_step();
  /// Multi-rate: how many contact steps the next gravity step spans — k dt <= substep_eta x the shortest
  /// sqrt(R / |a_gravity|), at most gravity.max_substeps, and ending at the first step where a report,
  /// sample, snapshot, checkpoint or the end is due (they see synchronised velocities).
  [[nodiscard]] std::int64_t choose_substeps();
  /// Whether anything is written or decided after the step ending at `c`.
  [[nodiscard]] bool boundary_due(const Clock& c) const;
  /// The first force evaluation (before step 1, or converting a checkpoint of the other rate).
  void evaluate_forces(double dt, bool with_potential);
  /// After a restart: a checkpoint of the other rate continues at this one (single-rate checkpoints hold
  /// gravity inside p.acceleration, multi-rate ones beside it in p.slow_acceleration).
  void convert_rate(bool checkpoint_was_multi_rate);
  /// Fields every run needs beyond those of the force modules.
  void require_fields();
  std::string write_checkpoint(const char* why);

  config::Config config_;
  const parallel::Communicator& comm_;
  Log& log_;
  particles::ParticleSet particles_;
  domain::Balancer balancer_;
  Forces forces_;
  Output output_;
  OutcomeSeries outcomes_;
  Escapers escapers_;
  bool steady_ = false;  // the stopping rule of run.stop_when found the largest remnant steady
  Clock clock_;
  std::int64_t last_substeps_ = 1;  // contact steps of the last gravity step (multi-rate)
  std::int64_t substep_rule_ = 1;
  std::int64_t gravity_evaluations_ =
      0;  // the k of the time-scale rule and the cap, before a due step cut it
  Rng rng_;
  PhaseTimers timers_;
  ProgressBar progress_;
  // Conservation baselines (step 0 of the run, carried through restarts).
  double initial_energy_ = 0.0;
  Vec3 initial_angular_momentum_ = Vec3::Zero();
  double dissipated_energy_ = 0.0;
  double worst_energy_error_ = 0.0;
  // Wall-clock bookkeeping for the log.
  Stopwatch since_report_;
  std::int64_t steps_since_report_ = 0;
  double seconds_per_step_ = 0.0;
  Stopwatch since_checkpoint_;
};

}  // namespace gravel::sim

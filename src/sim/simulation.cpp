#include "gravel/sim/simulation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "gravel/analysis/finite_check.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/core/units.hpp"
#include "gravel/integrate/leapfrog.hpp"
#include "gravel/sim/stop_signal.hpp"

namespace gravel::sim {

namespace {

/// The gravity solver of the config; domain.reproducible replicates the tree on every rank.
gravity::Solver solver_of(const config::Config& c) {
  gravity::Solver solver = gravity::make_solver(c.gravity);
  if (auto* tree = std::get_if<gravity::TreeGravity>(&solver)) tree->set_replicated(c.domain.reproducible);
  return solver;
}

bool progress_enabled(const config::Diagnostics& d, bool root) {
  if (!root) return false;
  if (d.progress == config::Diagnostics::Progress::on) return true;
  if (d.progress == config::Diagnostics::Progress::off) return false;
  // mpirun hands the ranks a pseudo-terminal even when its own output goes to a file, so under a launcher
  // "a terminal" cannot be trusted: the bar is then only drawn when asked for.
  for (const char* launcher : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "SLURM_PROCID"})
    if (std::getenv(launcher)) return false;
  return stdout_is_terminal();
}

}  // namespace

Simulation::Simulation(config::Config config, const parallel::Communicator& comm, Log& log)
    : config_(std::move(config)),
      comm_(comm),
      log_(log),
      balancer_(config_.domain, comm.size()),
      forces_(solver_of(config_),
              Vec3(config_.uniform_gravity[0], config_.uniform_gravity[1], config_.uniform_gravity[2])),
      output_(config_, comm_),
      outcomes_(config_, config_.output.dir + "/analysis.csv"),
      escapers_(config_, config_.output.dir + "/escapers.h5"),
      rng_(config_.run.seed),
      progress_(progress_enabled(config_.diagnostics, comm.is_root())) {}

void Simulation::step() {
  if (config_.substeps.max > 1)
    multi_rate_step();
  else
    single_rate_step();
}

template <class ForcePass>
void Simulation::contact_step(ForcePass&& force_pass) {
  const double dt = clock_.dt;
  Clock next = clock_;
  next.advance();
  contact::Collisions& collisions = forces_.collisions();
  // Half kick and drift, as the collision model moves the particles (the contacts watch the one pass and
  // predict; hard spheres collide within the drift).
  timed("integrate", [&] { collisions.kick_drift(particles_, dt, comm_); });
  timed("domain", [&] { sync_domain(next.step, dt); });
  force_pass(next);
  timed("integrate", [&] { integrate::kick(particles_, 0.5 * dt); });
  const double start_time = clock_.time;
  clock_ = next;
  diagnose();
  output_.append_events(collisions.take_events(clock_.step, start_time));
}

void Simulation::single_rate_step() {
  contact_step([&](const Clock& next) {
    timed("forces", [&] { forces_.compute(particles_, comm_, potential_wanted(next), clock_.dt); });
  });
  ++gravity_evaluations_;
}

void Simulation::multi_rate_step() {
  const std::int64_t k = choose_substeps();
  const double outer_kick = 0.5 * static_cast<double>(k) * clock_.dt;
  timed("integrate", [&] { integrate::kick_slow(particles_, outer_kick); });
  for (std::int64_t j = 1; j <= k; ++j) {
    contact_step([&](const Clock& next) {
      timed("contacts", [&] { forces_.compute_fast(particles_, comm_, clock_.dt, j == k); });
      if (j == k)
        timed("gravity", [&] { forces_.compute_slow(particles_, comm_, potential_wanted(next), k); });
    });
  }
  timed("integrate", [&] { integrate::kick_slow(particles_, outer_kick); });
  last_substeps_ = k;
  ++gravity_evaluations_;
}

std::int64_t Simulation::choose_substeps() {
  double shortest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    const double a = particles_.slow_acceleration[i].norm();
    if (a > 0.0) shortest = std::min(shortest, std::sqrt(particles_.radius[i] / a));
  }
  shortest = comm_.min(shortest);
  const double by_time = std::floor(config_.substeps.eta * shortest / clock_.dt);
  const std::int64_t k = by_time >= static_cast<double>(config_.substeps.max)
                             ? config_.substeps.max
                             : std::max<std::int64_t>(1, static_cast<std::int64_t>(by_time));
  substep_rule_ = k;
  Clock c = clock_;
  for (std::int64_t j = 1; j < k; ++j) {
    c.advance();
    if (boundary_due(c)) return j;
  }
  return k;
}

bool Simulation::boundary_due(const Clock& c) const {
  const bool final = run_complete(c, config_.run);
  return final || report_due(c) || outcomes_.due(c.step) || output_.snapshot_due(c, final) ||
         output_.checkpoint_due_by_step(c);
}

void Simulation::evaluate_forces(double dt, bool with_potential) {
  if (config_.substeps.max > 1) {
    forces_.compute_fast(particles_, comm_, dt, true);
    forces_.compute_slow(particles_, comm_, with_potential, std::max<std::int64_t>(1, last_substeps_));
  } else {
    forces_.compute(particles_, comm_, with_potential, dt);
  }
}

void Simulation::diagnose() {
  forces_.collisions().check(clock_.step, clock_.time);
  dissipated_energy_ += forces_.collisions().tally().dissipated;
  analysis::require_finite(particles_, comm_, clock_.step, clock_.time);
}

void Simulation::sample_outcome() {
  auto t = timers_.scope("analysis");
  const OutcomeSeries::Sample sample =
      outcomes_.sample(particles_, comm_, clock_.step, clock_.time, escapers_.ledger());
  output_.append_events(sample.row);
  steady_ = sample.steady;
  progress_.clear();
  log_.info(outcomes_.last_line());
}

void Simulation::sync_domain(std::int64_t step, double dt) {
  contact::Collisions& collisions = forces_.collisions();
  if (!collisions.sync_due(particles_, dt, comm_)) return;
  collisions.before_sync();
  balancer_.sync(particles_, comm_, step);
  collisions.after_sync(particles_, dt, comm_, [&] { return forces_.sort_particles(particles_); });
}

bool Simulation::report_due(const Clock& c) const {
  return c.step % config_.diagnostics.every == 0;
}

bool Simulation::potential_wanted(const Clock& next) const {
  // The last step always reports: without its potentials the final energy would be a stale one's.
  const bool final = run_complete(next, config_.run);
  return final || report_due(next) || output_.snapshot_due(next, final);
}

Outcome Simulation::run() {
  install_stop_handlers();
  since_report_.reset();
  since_checkpoint_.reset();
  const Clock first = clock_;
  while (!run_complete(clock_, config_.run) && !steady_) {
    step();
    steps_since_report_ += last_substeps_;  // contact steps (one, single-rate)
    if (outcomes_.due(clock_.step)) sample_outcome();

    const bool final = run_complete(clock_, config_.run) || steady_;
    const bool snapshot = output_.snapshot_due(clock_, final);
    if (report_due(clock_) || snapshot || final) {
      retire_escapers();  // the potentials are fresh; before the snapshot, which then no longer holds them
      const auto budget = measure_budget();
      if (report_due(clock_) || final) report(budget);
      if (snapshot) {
        auto t = timers_.scope("output");
        output_.write_snapshot(particles_, clock_, budget);
      }
    }
    // One small reduction decides, identically on every rank, whether to stop or checkpoint now.
    std::array<int, 2> control = {stop_requested(),
                                  comm_.is_root() && config_.checkpoint.wall_interval > 0 &&
                                      since_checkpoint_.seconds() >= config_.checkpoint.wall_interval};
    comm_.max_in_place(std::span<int>(control));
    if (control[0] != 0) {
      const std::string path = write_checkpoint("stop signal");
      progress_.clear();
      log_.info("stopped by signal " + std::to_string(control[0]) + " at step " +
                std::to_string(clock_.step) + "; continue with: gravel run " + config_.file + " --restart " +
                path);
      return Outcome::stopped_by_signal;
    }
    if (final && config_.checkpoint.at_end) {
      write_checkpoint("end of run");
    } else if (output_.checkpoint_due_by_step(clock_) || control[1] != 0) {
      write_checkpoint(control[1] != 0 ? "wall-clock interval" : "step interval");
    }
    if (progress_.enabled()) {
      const double done = static_cast<double>(clock_.step - first.step);
      const double left = steps_remaining(clock_, config_.run);
      progress_.update(done / (done + left), "step " + std::to_string(clock_.step) + "  ETA " +
                                                 format_duration(left * seconds_per_step_));
    }
  }
  progress_.clear();
  std::string phases;
  for (const auto& [phase, seconds] : timers_.totals()) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "  %s %.3g s", phase.c_str(), seconds);
    phases += buf;
  }
  if (const std::string guards = forces_.collisions().guard_summary(); !guards.empty()) log_.info(guards);
  if (escapers_.enabled()) {
    const analysis::RetiredLedger& gone = escapers_.ledger();
    log_.info("escapers: " + std::to_string(gone.count) + " retired beyond " +
              format_sig(escapers_.radius(), 4) + " m, " + format_sig(gone.mass, 4) + " kg (" +
              format_sig(100.0 * gone.mass / measure_budget().mass, 3) + " % of the mass), in " +
              config_.output.dir + "/escapers.h5");
  }
  log_.info("finished at step " + std::to_string(clock_.step) + ", t = " + units::format_time(clock_.time) +
            "; wall time:" + phases);
  return Outcome::finished;
}

analysis::EnergyBudget Simulation::measure_budget() const {
  analysis::EnergyBudget b = analysis::measure(particles_, comm_);
  b.external = -forces_.uniform_gravity().dot(b.mass * b.centre_of_mass);
  b.contact = forces_.collisions().tally().stored;
  return escapers_.whole(b, clock_.time);
}

void Simulation::retire_escapers() {
  if (!escapers_.enabled()) return;
  auto t = timers_.scope("escapers");
  std::vector<Vec3>& gravity_acceleration =
      config_.substeps.max > 1 ? particles_.slow_acceleration : particles_.acceleration;
  const analysis::EnergyBudget now = analysis::measure(particles_, comm_);
  const double total = now.mass + escapers_.ledger().mass;  // the whole mass, the same after as before
  const Escapers::Retired r =
      escapers_.retire(particles_, gravity_acceleration, now, config_.gravity, clock_, comm_);
  if (r.count == 0) return;
  const analysis::RetiredLedger& all = escapers_.ledger();
  progress_.clear();
  log_.info("retired " + std::to_string(r.count) + " escaper(s) beyond " + format_sig(escapers_.radius(), 4) +
            " m (" + format_sig(100.0 * r.mass / total, 3) + " % of the mass); " + std::to_string(all.count) +
            " in all, " + format_sig(100.0 * all.mass / total, 3) + " % of the mass, in escapers.h5");
}

void Simulation::require_fields() {
  forces_.require_fields(particles_);
  if (config_.substeps.max > 1) particles_.require(particles::Field::slow_acceleration);
  // Several ranks: each particle's measured cost travels with it (and into checkpoints), so the domains
  // can be balanced by work.
  if (comm_.size() > 1) particles_.require(particles::Field::work);
}

}  // namespace gravel::sim

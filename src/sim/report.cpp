// Simulation::report — the diagnostics line: energy error, angular momentum, speed, ETA.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gravel/core/units.hpp"
#include "gravel/sim/simulation.hpp"

namespace gravel::sim {

Conservation Simulation::errors_of(const analysis::EnergyBudget& budget) const {
  Conservation c;
  const double energy = budget.total() + dissipated_energy_;
  c.energy_error = initial_energy_ != 0.0 ? (energy - initial_energy_) / std::abs(initial_energy_) : 0.0;
  const Vec3 L = analysis::angular_momentum_about_com(budget);
  // Relative to |L0|, or to sum m|x||v| when the body does not rotate (a cold collapse has L0 ~ 0).
  const double L0 = initial_angular_momentum_.norm();
  const double L_ref = L0 > 1e-3 * budget.angular_momentum_scale ? L0 : budget.angular_momentum_scale;
  c.angular_error = L_ref > 0.0 ? (L - initial_angular_momentum_).norm() / L_ref : 0.0;
  c.worst_energy_error = std::max(worst_energy_error_, std::abs(c.energy_error));
  return c;
}

Conservation Simulation::conservation() const {
  return errors_of(measure_budget());
}

void Simulation::report(const analysis::EnergyBudget& budget) {
  if (steps_since_report_ > 0) {
    seconds_per_step_ = since_report_.seconds() / static_cast<double>(steps_since_report_);
    steps_since_report_ = 0;
    since_report_.reset();
  }
  const Conservation c = errors_of(budget);
  const double energy_error = c.energy_error, angular_error = c.angular_error;
  worst_energy_error_ = std::max(worst_energy_error_, std::abs(energy_error));
  const double left = steps_remaining(clock_, config_.run);
  char line[256];
  std::snprintf(line, sizeof line,
                "step %8lld  t %-10s dt %-9s dE/E %10.3e  dL/L %9.2e  %8.3g ms/step  ETA %s",
                static_cast<long long>(clock_.step), units::format_time(clock_.time).c_str(),
                units::format_time(clock_.dt).c_str(), energy_error, angular_error, 1e3 * seconds_per_step_,
                seconds_per_step_ > 0 ? format_duration(left * seconds_per_step_).c_str() : "?");
  std::string text = line;
  if (config_.substeps.max > 1) text += "  gravity every k = " + std::to_string(substep_rule_) + " steps";
  if (comm_.size() > 1) {
    // Several ranks: how evenly the work is shared, and how many particles each rank holds.
    const auto& d = balancer_.stats();
    char domains[160];
    std::snprintf(domains, sizeof domains, "  imbalance %.1f %%  particles/rank %llu-%llu%s",
                  100.0 * d.work_imbalance, static_cast<unsigned long long>(d.particles_min),
                  static_cast<unsigned long long>(d.particles_max), d.rebalanced ? "  (rebalanced)" : "");
    text += domains;
  }
  std::vector<contact::Counter> counters = forces_.collisions().counters();
  if (escapers_.enabled()) counters.push_back({"escaped", escapers_.ledger().count});
  for (const auto& c : counters) text += "  " + c.name + " " + std::to_string(c.value);
  progress_.clear();
  log_.info(text);
  // The guards' warnings, once per interval, naming the pair (the same on every rank).
  const contact::GuardReport guards = forces_.collisions().take_guard_report();
  for (const std::string& w : guards.warnings) log_.warn(w);

  DiagnosticsRow row;
  row.step = clock_.step;
  row.time = clock_.time;
  row.dt = clock_.dt;
  row.budget = budget;
  row.dissipated_energy = dissipated_energy_;
  row.energy_error = energy_error;
  row.angular_momentum_error = angular_error;
  row.seconds_per_step = seconds_per_step_;
  row.counters = counters;
  row.gauges = guards.gauges;
  if (escapers_.enabled()) row.gauges.push_back({"escaped_mass_kg", escapers_.ledger().mass});
  output_.append_diagnostics(row);
}

}  // namespace gravel::sim

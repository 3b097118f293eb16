// sim: escapers retired from the run (run.escape_radius). At a diagnostics step, when the potentials are
// fresh, a particle leaves the run if it is
//   - beyond escape_radius x the initial system radius from the centre of mass (the initial radius: the
//     farthest sphere surface from the centre of mass at step 0),
//   - moving outward (relative to the centre of mass's velocity),
//   - unbound: 1/2 |v - V|^2 + phi > 0 with phi its potential from all the others,
//   - touching no other sphere (a pair or a pile leaving together stays in the run, whole).
// It is written with its state and the time to escapers.h5; its pull is taken out of the others'
// accelerations and potentials; its energy, momentum, angular momentum and mass go to a ledger that the
// conservation checks add back (analysis::with_retired). It then no longer stretches the tree, the domains
// or the ghost exchange.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gravel/analysis/energy_budget.hpp"
#include "gravel/analysis/retired_ledger.hpp"
#include "gravel/config/config.hpp"
#include "gravel/io/escapers.hpp"
#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"
#include "gravel/sim/clock.hpp"

namespace gravel::sim {

class Escapers {
 public:
  Escapers(const config::Config& config, std::string path);

  [[nodiscard]] bool enabled() const { return factor_ > 0.0; }
  /// Collective, at a fresh start: the initial system radius from the particles at step 0.
  void measure_initial_radius(const particles::ParticleSet& p, const parallel::Communicator& comm);
  /// The radius beyond which particles may leave [m].
  [[nodiscard]] double radius() const { return factor_ * initial_radius_; }

  /// What one call of retire() removed (the same on every rank).
  struct Retired {
    std::uint64_t count = 0;
    double mass = 0.0;  // kg
  };
  /// Collective, at a step whose potentials are fresh (a diagnostics step): removes the escapers from `p`,
  /// with their pull from `gravity_acceleration` (p.acceleration single-rate, p.slow_acceleration
  /// multi-rate) and p.potential, records them, and rewrites escapers.h5. `budget`: p's budget now.
  Retired retire(particles::ParticleSet& p, std::vector<Vec3>& gravity_acceleration,
                 const analysis::EnergyBudget& budget, const config::Gravity& gravity, const Clock& clock,
                 const parallel::Communicator& comm);

  /// The whole system's budget: the particles still in the run and those retired, flying free.
  [[nodiscard]] analysis::EnergyBudget whole(const analysis::EnergyBudget& remaining, double time) const {
    return analysis::with_retired(remaining, ledger_, time);
  }
  [[nodiscard]] const analysis::RetiredLedger& ledger() const { return ledger_; }

  /// The state a restart needs, as named doubles for the checkpoint.
  [[nodiscard]] std::vector<std::pair<std::string, double>> checkpoint_values() const;
  /// Collective, at a restart at `clock`: the ledger from the checkpoint's doubles, and escapers.h5 cut
  /// back to the particles retired up to its step (a run continued from an earlier checkpoint retires the
  /// later ones again). `checkpoint`: for errors.
  void restore(const std::vector<std::pair<std::string, double>>& values, const Clock& clock,
               const std::string& checkpoint, const parallel::Communicator& comm);
  /// Collective, at a fresh start: removes an earlier run's escapers.h5.
  void start_fresh(const parallel::Communicator& comm);

 private:
  void write(const Clock& clock, const parallel::Communicator& comm) const;

  double factor_ = 0.0;  // run.escape_radius (0: off)
  double initial_radius_ = 0.0;
  std::string path_;
  std::string run_name_, config_text_;
  analysis::RetiredLedger ledger_;
  io::Escapers records_;  // this rank's retired particles
};

}  // namespace gravel::sim

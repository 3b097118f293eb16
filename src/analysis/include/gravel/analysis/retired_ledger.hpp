// analysis: what the particles retired from a run (escapers) carried away, so the conservation checks of
// the run still close. After retirement they fly free: their momentum and their angular momentum about the
// origin stay constant, and their centre of mass moves uniformly.
#pragma once

#include <cstdint>
#include <vector>

#include "gravel/analysis/energy_budget.hpp"

namespace gravel::analysis {

struct RetiredLedger {
  std::uint64_t count = 0;
  double mass = 0.0;  // kg
  /// J: their kinetic (and spin) energy at retirement plus their potential energy with the particles that
  /// stayed (sum m_e phi_e minus their mutual energy, which the run no longer counts either).
  double energy = 0.0;
  Vec3 momentum = Vec3::Zero();             // kg m/s
  Vec3 angular_momentum = Vec3::Zero();     // kg m^2/s about the origin, orbital + spin
  Vec3 moment_at_time_zero = Vec3::Zero();  // sum m (x - v t_retired): sum m x(t) = this + momentum t
  double angular_momentum_scale = 0.0;      // sum m |x| |v| + I |spin| at retirement

  /// The names and values a checkpoint keeps, in a fixed order.
  [[nodiscard]] std::vector<double> values() const;
  void set_values(const std::vector<double>& values);
  [[nodiscard]] static const std::vector<const char*>& names();
};

/// The ledger of particles leaving at `time`: `leaving` is their budget (analysis::measure of them alone,
/// with potential = 1/2 sum m phi from the whole system), `mutual` their potential energy among themselves.
[[nodiscard]] RetiredLedger ledger_of_leaving(const EnergyBudget& leaving, double mutual, double time);

/// `a` and `b` together.
[[nodiscard]] RetiredLedger combined(const RetiredLedger& a, const RetiredLedger& b);

/// The budget of the whole system at `time`: the particles still in the run (`remaining`) and the retired
/// ones flying free. Its energy holds the retired energy in `escaped`.
[[nodiscard]] EnergyBudget with_retired(const EnergyBudget& remaining, const RetiredLedger& retired,
                                        double time);

}  // namespace gravel::analysis

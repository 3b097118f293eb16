#include "gravel/analysis/retired_ledger.hpp"

#include <stdexcept>

namespace gravel::analysis {

const std::vector<const char*>& RetiredLedger::names() {
  static const std::vector<const char*> n = {"retired_count",
                                             "retired_mass",
                                             "retired_energy",
                                             "retired_momentum_x",
                                             "retired_momentum_y",
                                             "retired_momentum_z",
                                             "retired_angular_momentum_x",
                                             "retired_angular_momentum_y",
                                             "retired_angular_momentum_z",
                                             "retired_moment_x",
                                             "retired_moment_y",
                                             "retired_moment_z",
                                             "retired_angular_momentum_scale"};
  return n;
}

std::vector<double> RetiredLedger::values() const {
  return {static_cast<double>(count),
          mass,
          energy,
          momentum.x(),
          momentum.y(),
          momentum.z(),
          angular_momentum.x(),
          angular_momentum.y(),
          angular_momentum.z(),
          moment_at_time_zero.x(),
          moment_at_time_zero.y(),
          moment_at_time_zero.z(),
          angular_momentum_scale};
}

void RetiredLedger::set_values(const std::vector<double>& v) {
  if (v.size() != names().size()) throw std::invalid_argument("RetiredLedger: wrong number of values");
  count = static_cast<std::uint64_t>(v[0]);
  mass = v[1];
  energy = v[2];
  momentum = {v[3], v[4], v[5]};
  angular_momentum = {v[6], v[7], v[8]};
  moment_at_time_zero = {v[9], v[10], v[11]};
  angular_momentum_scale = v[12];
}

RetiredLedger ledger_of_leaving(const EnergyBudget& leaving, double mutual, double time) {
  RetiredLedger r;
  r.mass = leaving.mass;
  // leaving.potential is 1/2 sum m phi: the pairs with the others count half there and wholly here.
  r.energy = leaving.kinetic + leaving.spin_kinetic + 2.0 * leaving.potential - mutual;
  r.momentum = leaving.momentum;
  r.angular_momentum = leaving.angular_momentum;
  r.moment_at_time_zero = leaving.mass * leaving.centre_of_mass - leaving.momentum * time;
  r.angular_momentum_scale = leaving.angular_momentum_scale;
  return r;
}

RetiredLedger combined(const RetiredLedger& a, const RetiredLedger& b) {
  RetiredLedger r;
  r.count = a.count + b.count;
  r.mass = a.mass + b.mass;
  r.energy = a.energy + b.energy;
  r.momentum = a.momentum + b.momentum;
  r.angular_momentum = a.angular_momentum + b.angular_momentum;
  r.moment_at_time_zero = a.moment_at_time_zero + b.moment_at_time_zero;
  r.angular_momentum_scale = a.angular_momentum_scale + b.angular_momentum_scale;
  return r;
}

EnergyBudget with_retired(const EnergyBudget& remaining, const RetiredLedger& retired, double time) {
  if (retired.count == 0) return remaining;
  EnergyBudget b = remaining;
  b.mass = remaining.mass + retired.mass;
  b.escaped = remaining.escaped + retired.energy;
  b.momentum = remaining.momentum + retired.momentum;
  b.angular_momentum = remaining.angular_momentum + retired.angular_momentum;
  b.angular_momentum_scale = remaining.angular_momentum_scale + retired.angular_momentum_scale;
  const Vec3 moment =
      remaining.mass * remaining.centre_of_mass + retired.moment_at_time_zero + retired.momentum * time;
  b.centre_of_mass = b.mass > 0.0 ? Vec3(moment / b.mass) : Vec3::Zero();
  return b;
}

}  // namespace gravel::analysis

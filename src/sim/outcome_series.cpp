#include "gravel/sim/outcome_series.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "gravel/analysis/outcome.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/core/units.hpp"

namespace gravel::sim {
namespace {

constexpr const char* kHeader =
    "step,time_s,n_aggregates,largest_fraction,largest_mass_kg,spin_period_s,b_over_a,c_over_a,"
    "n_satellites,second_fraction,escaping_fraction";

}  // namespace

OutcomeSeries::OutcomeSeries(const config::Config& config, std::string path)
    : every_(config.analysis.every),
      gap_(config.analysis.gap),
      G_(config::gravitational_constant(config)),
      join_(config.analysis.join_bound),
      stop_when_steady_(config.run.stop_when_steady),
      tolerance_(config.run.steady_tolerance),
      window_(config.run.steady_window),
      path_(std::move(path)) {}

OutcomeSeries::Sample OutcomeSeries::sample(const particles::ParticleSet& p,
                                            const parallel::Communicator& comm, std::int64_t step,
                                            double time, const analysis::RetiredLedger& retired) {
  analysis::Outcome o = analysis::analyse_outcome(p, comm, {gap_, join_, G_});
  // The shares are of the whole system's mass: the retired escapers are escaping mass too.
  analysis::count_retired(o, retired.count, retired.mass);
  const analysis::LargestRemnant& lr = o.largest;
  const double b_over_a = lr.semi_axes[0] > 0 ? lr.semi_axes[1] / lr.semi_axes[0] : 0.0;
  const double c_over_a = lr.semi_axes[0] > 0 ? lr.semi_axes[2] / lr.semi_axes[0] : 0.0;
  char row[512];
  std::snprintf(row, sizeof row, "%lld,%.17g,%zu,%.17g,%.17g,%.17g,%.17g,%.17g,%zu,%.17g,%.17g",
                static_cast<long long>(step), time, o.aggregates.size(), lr.mass_fraction,
                lr.mass_fraction * o.total_mass, lr.spin_period, b_over_a, c_over_a, o.satellites.size(),
                o.second_fraction, o.escaping_fraction);
  times_.push_back(time);
  fractions_.push_back(lr.mass_fraction);
  last_line_ = "outcome at step " + std::to_string(step) + ": " + std::to_string(o.aggregates.size()) +
               " aggregates, largest remnant " + format_sig(lr.mass_fraction, 4) + " of the mass" +
               (std::isfinite(lr.spin_period) ? ", spin period " + units::format_time(lr.spin_period) : "") +
               ", " + std::to_string(o.satellites.size()) + " satellites, escaping " +
               format_sig(o.escaping_fraction, 3);
  const bool stop = steady(time);
  if (stop)
    last_line_ += "; steady: M_lr / M_tot changed by less than " + format_sig(tolerance_) +
                  " over the last " + units::format_time(window_) +
                  " (run.stop_when = \"largest_remnant_steady\")";
  return {contact::EventLog{std::filesystem::path(path_).filename().string(), kHeader, {row}}, stop};
}

bool OutcomeSeries::steady(double time) const {
  if (!stop_when_steady_ || times_.empty() || time - times_.front() < window_) return false;
  const double now = fractions_.back();
  for (std::size_t k = times_.size(); k-- > 0 && times_[k] >= time - window_;)
    if (std::abs(fractions_[k] - now) > tolerance_ * now) return false;
  return true;
}

void OutcomeSeries::resume(const parallel::Communicator& comm, std::int64_t step) {
  std::vector<double> rows;  // time, fraction pairs
  if (comm.is_root()) {
    if (std::FILE* f = std::fopen(path_.c_str(), "r")) {
      char line[1024];
      while (std::fgets(line, sizeof line, f)) {
        if (!std::isdigit(static_cast<unsigned char>(line[0])) || std::atoll(line) > step) continue;
        long long s = 0;
        std::size_t n = 0;
        double t = 0.0, fraction = 0.0;
        if (std::sscanf(line, "%lld,%lf,%zu,%lf", &s, &t, &n, &fraction) == 4) {
          rows.push_back(t);
          rows.push_back(fraction);
        }
      }
      std::fclose(f);
    }
  }
  comm.broadcast(rows);
  times_.clear();
  fractions_.clear();
  for (std::size_t k = 0; k + 1 < rows.size(); k += 2) {
    times_.push_back(rows[k]);
    fractions_.push_back(rows[k + 1]);
  }
}

}  // namespace gravel::sim

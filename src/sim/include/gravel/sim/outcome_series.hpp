// sim: the outcome's time series of a run ([analysis] every): every few steps the aggregates of
// analysis::analyse_outcome, a row of analysis.csv (the largest remnant's share of the mass, its spin and
// shape, the number of aggregates, satellites, the escaping share), and the stopping rule
// [run] stop_when = "largest_remnant_steady": the largest remnant's share has changed by less than
// steady_tolerance (relative) over the last steady_window of simulated time.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gravel/analysis/retired_ledger.hpp"
#include "gravel/config/config.hpp"
#include "gravel/contact/collisions.hpp"
#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::sim {

class OutcomeSeries {
 public:
  OutcomeSeries(const config::Config& config, std::string path);

  [[nodiscard]] bool enabled() const { return every_ > 0; }
  [[nodiscard]] bool due(std::int64_t step) const { return every_ > 0 && step % every_ == 0; }

  /// A sample: its row of analysis.csv, and whether the largest remnant is now steady by the stopping rule
  /// (false without one; the same on every rank).
  struct Sample {
    contact::EventLog row;
    bool steady = false;
  };
  /// Collective: analyses the particles; the `retired` escapers (no longer in the run) count in the whole
  /// mass and in the escaping share.
  Sample sample(const particles::ParticleSet& p, const parallel::Communicator& comm, std::int64_t step,
                double time, const analysis::RetiredLedger& retired = {});

  /// After a restart at `step`: the samples the stopping rule needs, from analysis.csv's rows up to it
  /// (rank 0 reads, every rank gets them).
  void resume(const parallel::Communicator& comm, std::int64_t step);

  /// The largest remnant's share of the mass at the last sample (0 before any).
  [[nodiscard]] double last_fraction() const { return fractions_.empty() ? 0.0 : fractions_.back(); }
  /// One line for the log: the last sample, and when the rule stopped the run, why.
  [[nodiscard]] const std::string& last_line() const { return last_line_; }

 private:
  [[nodiscard]] bool steady(double time) const;

  std::int64_t every_ = 0;
  double gap_ = 0.0, G_ = 0.0;
  bool join_ = true;
  bool stop_when_steady_ = false;
  double tolerance_ = 0.0, window_ = 0.0;
  std::string path_;
  std::vector<double> times_, fractions_;  // the samples so far
  std::string last_line_;
};

}  // namespace gravel::sim

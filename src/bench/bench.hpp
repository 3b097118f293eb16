// bench (internal): shared pieces of the benchmark and accuracy commands — option parsing, medians.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gravel/bench/commands.hpp"
#include "gravel/bench/report.hpp"
#include "gravel/cli/arguments.hpp"
#include "gravel/config/keys.hpp"
#include "gravel/ic/range.hpp"
#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::bench {

using cli::Arguments;

/// Numeric options with UsageErrors naming the option.
class BenchOptions {
 public:
  explicit BenchOptions(Arguments& args) : args_(args) {}
  std::int64_t integer(const std::string& name, std::int64_t fallback);
  double number(const std::string& name, double fallback);
  /// No positional words may remain.
  void finish();

 private:
  Arguments& args_;
};

[[nodiscard]] double median(std::vector<double> values);

/// "a,b,c" -> {"a", "b", "c"}; an empty item is a UsageError "<command>: <option> needs a
/// comma-separated list, got ...".
[[nodiscard]] std::vector<std::string> comma_list(const std::string& command, const std::string& option,
                                                  const std::string& text);
/// Such a list of whole numbers >= 1 (1e5 accepted); anything else a UsageError naming the item.
[[nodiscard]] std::vector<std::int64_t> whole_numbers(const std::string& command, const std::string& option,
                                                      const std::string& text);

/// A help text with "{name}" replaced by each value: the defaults a bench takes from the config's key
/// tables (keys.hpp) are printed from there, not written again.
[[nodiscard]] std::string fill_in(std::string text,
                                  std::initializer_list<std::pair<std::string_view, std::string>> values);

struct ForceErrors {
  double rms = 0.0, p99 = 0.0, max = 0.0;  // relative force error |a - a_exact| / |a_exact|
  std::int64_t sample = 0;
};

/// Collective: the relative error of the accelerations in `p` against direct summation, on `sample`
/// random particles (the same sample for the same particles).
[[nodiscard]] ForceErrors force_errors(const particles::ParticleSet& p, double G, std::int64_t sample,
                                       const parallel::Communicator& comm);

/// The benchmark particle distributions: uniform sphere, Plummer sphere, clumpy cloud (point masses).
[[nodiscard]] particles::ParticleSet bench_distribution(const std::string& dist, std::int64_t n,
                                                        std::uint64_t seed, ic::Range range);

/// Exact accelerations of a random sample of particles, by id: computed once, compared with many runs.
struct ReferenceSample {
  std::vector<std::uint64_t> ids;
  std::vector<Vec3> exact;
};
[[nodiscard]] ReferenceSample reference_sample(const particles::ParticleSet& p, double G,
                                               std::int64_t sample);
/// The errors of p's accelerations (any order; particles found by id) against the reference.
[[nodiscard]] ForceErrors errors_against(const ReferenceSample& reference, const particles::ParticleSet& p);

/// The start of a shell command that runs this gravel binary under mpirun with `ranks` ranks
/// (oversubscribed, and allowed as root when we are root).
[[nodiscard]] std::string relaunch_under_mpirun(std::int64_t ranks);

/// The dense-cluster contact scene of `gravel bench contacts`, stepped and timed.
struct DenseClusterRun {
  std::int64_t n = 100000;
  std::int64_t steps = 500, warmup = 50;
  int threads = 1;
  bool gravity = false;
  double steps_per_contact = config::keys::ssdem["steps_per_contact"].number;  // contacts.ssdem's default
};
struct DenseClusterResult {
  std::uint64_t n = 0;
  double dt = 0.0, k_n = 0.0, s_per_step = 0.0, particle_steps_per_s = 0.0;
  double contacts_per_particle = 0.0, candidates_per_particle = 0.0, tested_per_particle = 0.0;
  double ns_per_contact_step = 0.0;
  double broad_phase_fraction = 0.0, pair_loop_fraction = 0.0, exchange_fraction = 0.0;
  std::uint64_t rebuilds = 0;
  double max_overlap = 0.0;
};
/// Collective.
[[nodiscard]] DenseClusterResult run_dense_cluster(const DenseClusterRun& run,
                                                   const parallel::Communicator& comm);

int bench_gravity(Arguments& args, const parallel::Communicator& comm);
int bench_kernels(Arguments& args, const parallel::Communicator& comm);
int bench_contacts(Arguments& args, const parallel::Communicator& comm);
int bench_collisions(Arguments& args, const parallel::Communicator& comm);
int bench_reaccumulation(Arguments& args, const parallel::Communicator& comm);
int accuracy_gravity(Arguments& args, const parallel::Communicator& comm);
int accuracy_contacts(Arguments& args, const parallel::Communicator& comm);
int accuracy_handoff(Arguments& args, const parallel::Communicator& comm);
int accuracy_integrator(Arguments& args, const parallel::Communicator& comm);

}  // namespace gravel::bench

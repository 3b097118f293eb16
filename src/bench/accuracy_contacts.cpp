// gravel accuracy contacts: the error-against-run-time table of SSDEM — the head-on collision's
// restitution, duration and largest overlap against the analytic solution as a function of steps per
// contact, beside what a step costs on the dense-cluster benchmark scene at that dt.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "bench.hpp"
#include "gravel/bench/head_on.hpp"
#include "gravel/core/error.hpp"
#include "gravel/io/atomic_file.hpp"

namespace gravel::bench {
namespace {

constexpr const char* kHelp =
    R"(usage: gravel accuracy contacts [--n N] [--steps S] [--threads K] [--csv FILE] [--json]

The error of the SSDEM integration against its run time. For 5 to 200 steps per contact duration:
  errors: the two-sphere head-on collision of PHYSICS.md §9.1 (k_n = 1e4 N/m, eps_n in {0.2, 0.5, 0.8,
    0.95}) through the whole contact module, against the analytic damped spring: restitution, contact
    duration and largest overlap, as the largest |relative error| over eps_n for a contact that starts
    mid-step ("mid") and over contact starts at 0, 1/4, 1/2 and 3/4 of a step ("any");
  cost: S steps (after S/5 warm-up) of the dense-cluster scene of `gravel bench contacts` with N spheres
    and dt = contact duration / (steps per contact): seconds per step, and the time to follow one
    particle through one contact duration (= steps per contact x s_per_step / N).
Defaults: N = 20000, S = 100, all threads. With --json, one JSON array of rows.
)";

constexpr double kSteps[] = {5, 10, 15, 20, 30, 50, 100, 200};
constexpr double kEps[] = {0.2, 0.5, 0.8, 0.95};
constexpr double kPhases[] = {0.0, 0.25, 0.5, 0.75};

struct Row {
  double steps_per_contact;
  double eps_mid = 0, eps_any = 0, duration_mid = 0, duration_any = 0, overlap_mid = 0, overlap_any = 0;
  double s_per_step = 0, s_per_particle_contact = 0;
};

Row errors_at(double steps) {
  Row row{steps};
  for (double eps : kEps) {
    const HeadOnAnalytic exact = head_on_analytic(eps);
    for (double phase : kPhases) {
      const HeadOnResult r = head_on_collision({eps, steps, phase});
      const double e = std::abs(r.eps_n / eps - 1), d = std::abs(r.duration / exact.duration - 1),
                   x = std::abs(r.max_overlap / exact.max_overlap - 1);
      row.eps_any = std::max(row.eps_any, e);
      row.duration_any = std::max(row.duration_any, d);
      row.overlap_any = std::max(row.overlap_any, x);
      if (phase == 0.5) {
        row.eps_mid = std::max(row.eps_mid, e);
        row.duration_mid = std::max(row.duration_mid, d);
        row.overlap_mid = std::max(row.overlap_mid, x);
      }
    }
  }
  return row;
}

std::string csv_of(const std::vector<Row>& rows) {
  std::string out =
      "steps_per_contact,eps_err_mid,eps_err_any,duration_err_mid,duration_err_any,"
      "overlap_err_mid,overlap_err_any,s_per_step,s_per_particle_contact\n";
  for (const Row& r : rows) {
    char line[320];
    std::snprintf(line, sizeof line, "%g,%.4g,%.4g,%.4g,%.4g,%.4g,%.4g,%.6g,%.6g\n", r.steps_per_contact,
                  r.eps_mid, r.eps_any, r.duration_mid, r.duration_any, r.overlap_mid, r.overlap_any,
                  r.s_per_step, r.s_per_particle_contact);
    out += line;
  }
  return out;
}

}  // namespace

int accuracy_contacts(Arguments& args, const parallel::Communicator& comm) {
  if (args.wants_help()) {
    if (comm.is_root()) std::fputs(kHelp, stdout);
    return 0;
  }
  BenchOptions o(args);
  DenseClusterRun run;
  run.n = o.integer("--n", 20000);
  run.steps = o.integer("--steps", 100);
  run.warmup = std::max<std::int64_t>(run.steps / 5, 1);
  run.threads = static_cast<int>(o.integer("--threads", omp_get_max_threads()));
  const auto csv = args.option("--csv");
  const bool json = args.flag("--json");
  o.finish();
  if (run.n < 10 || run.steps < 1 || run.threads < 1)
    throw UsageError("gravel accuracy contacts: need n >= 10, steps >= 1, threads >= 1.");

  std::vector<Row> rows;
  if (!json && comm.is_root())
    std::printf("%6s | %8s %8s | %8s %8s | %8s %8s | %10s %13s\n", "steps", "eps mid", "eps any", "t_c mid",
                "t_c any", "x_max mid", "any", "s/step", "s/(N t_c)");
  for (double steps : kSteps) {
    Row row = errors_at(steps);
    run.steps_per_contact = steps;
    const DenseClusterResult cost = run_dense_cluster(run, comm);
    row.s_per_step = cost.s_per_step;
    row.s_per_particle_contact = steps * cost.s_per_step / static_cast<double>(cost.n);
    rows.push_back(row);
    if (!json && comm.is_root())
      std::printf("%6.0f | %7.3f%% %7.3f%% | %7.3f%% %7.3f%% | %7.3f%% %7.3f%% | %10.3e %13.3e\n", steps,
                  100 * row.eps_mid, 100 * row.eps_any, 100 * row.duration_mid, 100 * row.duration_any,
                  100 * row.overlap_mid, 100 * row.overlap_any, row.s_per_step, row.s_per_particle_contact),
          std::fflush(stdout);
  }
  if (json && comm.is_root()) {
    std::string out = "[";
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const Row& r = rows[k];
      BenchReport b;
      b.add("n", run.n)
          .add("threads", run.threads)
          .add("ranks", comm.size())
          .add("steps_per_contact", r.steps_per_contact);
      b.add("eps_rel_error_mid", r.eps_mid).add("eps_rel_error_any", r.eps_any);
      b.add("duration_rel_error_mid", r.duration_mid).add("duration_rel_error_any", r.duration_any);
      b.add("overlap_rel_error_mid", r.overlap_mid).add("overlap_rel_error_any", r.overlap_any);
      b.add("s_per_step", r.s_per_step).add("s_per_particle_contact", r.s_per_particle_contact);
      out += (k ? ", " : "") + b.json();
    }
    std::printf("%s]\n", out.c_str());
  }
  if (csv && comm.is_root()) io::write_text_atomically(*csv, csv_of(rows));
  return 0;
}

}  // namespace gravel::bench

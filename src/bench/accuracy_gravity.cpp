// gravel accuracy gravity: the error-against-run-time table of tree gravity over theta and multipole order.
#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numeric>

#include "bench.hpp"
#include "gravel/core/constants.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/gravity/direct_sum.hpp"
#include "gravel/gravity/tree_gravity.hpp"
#include "gravel/io/atomic_file.hpp"

namespace gravel::bench {

namespace {

/// The opening angles of the table (its rows, and the list in the help).
constexpr double kOpeningAngles[] = {0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 1.0};

constexpr const char* kHelp =
    R"(usage: gravel accuracy gravity [--n N] [--dist uniform|plummer|clumpy] [--repeat R] [--sample S]
                              [--threads K] [--plot FILE.png] [--csv FILE] [--json]

The error of tree gravity against its run time: for theta in {{angles}} and
multipole order 1..4, one complete force evaluation on N particles (median of R runs), with its rms, 99th
percentile and largest relative force error against exact direct summation on S random particles.
Defaults: N = 100000, uniform sphere, R = 3, S = 2000, all threads. --plot draws error (log) against
time, one curve per order (needs Debian's python3-matplotlib).
)";

struct Row {
  double theta;
  int order;
  double seconds;
  ForceErrors errors;
  double pp, pc;
};

std::string csv_of(const std::vector<Row>& rows) {
  std::string out =
      "theta,order,total_s,rms_rel_error,p99_rel_error,max_rel_error,pp_per_particle,pc_per_particle\n";
  for (const auto& r : rows) {
    char line[256];
    std::snprintf(line, sizeof line, "%.2f,%d,%.6g,%.6g,%.6g,%.6g,%.2f,%.2f\n", r.theta, r.order, r.seconds,
                  r.errors.rms, r.errors.p99, r.errors.max, r.pp, r.pc);
    out += line;
  }
  return out;
}

}  // namespace

int accuracy_gravity(Arguments& args, const parallel::Communicator& comm) {
  if (args.wants_help()) {
    std::vector<std::string> angles;
    for (double theta : kOpeningAngles) angles.push_back(format_double(theta));
    const std::string help = fill_in(kHelp, {{"angles", join(angles, ", ")}});
    if (comm.is_root()) std::fputs(help.c_str(), stdout);
    return 0;
  }
  BenchOptions o(args);
  const std::int64_t n = o.integer("--n", 100000);
  const std::string dist = args.option("--dist").value_or("uniform");
  const int repeat = static_cast<int>(o.integer("--repeat", 3));
  const std::int64_t sample = o.integer("--sample", 2000);
  const int threads = static_cast<int>(o.integer("--threads", omp_get_max_threads()));
  const auto plot = args.option("--plot");
  const auto csv = args.option("--csv");
  const bool json = args.flag("--json");
  o.finish();
  if (comm.size() != 1)
    throw UsageError("gravel accuracy gravity runs on one rank (use bench gravity under mpirun).");
  omp_set_num_threads(threads);

  const ic::Range all = ic::whole(static_cast<std::uint64_t>(n));
  const ReferenceSample reference =
      reference_sample(bench_distribution(dist, n, 12345, all), constants::G, sample);
  std::vector<Row> rows;
  if (!json)
    std::printf("%6s %5s %10s %11s %11s %11s %8s %8s\n", "theta", "order", "time [s]", "rms err", "p99 err",
                "max err", "pp/N", "pc/N");
  for (double theta : kOpeningAngles) {
    for (int order = 1; order <= 4; ++order) {
      config::GravityTree params;
      params.theta = theta;
      params.order = order;
      gravity::TreeGravity solver(params);
      std::vector<double> times;
      particles::ParticleSet p;
      for (int r = 0; r < repeat; ++r) {
        p = particles::ParticleSet{};
        p = bench_distribution(dist, n, 12345, all);
        Stopwatch clock;
        solver.add_accelerations(p, comm, false);
        times.push_back(clock.seconds());
      }
      Row row{theta,
              order,
              median(times),
              errors_against(reference, p),
              double(solver.stats().particle_interactions) / double(n),
              double(solver.stats().cell_interactions) / double(n)};
      rows.push_back(row);
      if (!json)
        std::printf("%6.2f %5d %10.4f %11.3e %11.3e %11.3e %8.1f %8.1f\n", theta, order, row.seconds,
                    row.errors.rms, row.errors.p99, row.errors.max, row.pp, row.pc),
            std::fflush(stdout);
    }
  }
  if (json) {
    std::string out = "[";
    for (std::size_t k = 0; k < rows.size(); ++k) {
      BenchReport r;
      r.add("n", n).add("dist", dist).add("theta", rows[k].theta).add("order", rows[k].order);
      r.add("total_s", rows[k].seconds).add("rms_rel_error", rows[k].errors.rms);
      r.add("p99_rel_error", rows[k].errors.p99).add("max_rel_error", rows[k].errors.max);
      r.add("pp_per_particle", rows[k].pp).add("pc_per_particle", rows[k].pc);
      out += (k ? ", " : "") + r.json();
    }
    std::printf("%s]\n", out.c_str());
  }
  const std::string table = csv_of(rows);
  if (csv) io::write_text_atomically(*csv, table);
  if (plot) {
    const std::string data = *plot + ".csv";
    io::write_text_atomically(data, table);
    const std::string command = "/usr/bin/python3 \"" GRAVEL_SOURCE_DIR "/scripts/plot_accuracy.py\" \"" +
                                data + "\" \"" + *plot + "\" \"N = " + std::to_string(n) + ", " + dist + "\"";
    if (std::system(command.c_str()) != 0)
      throw IoError(*plot +
                    ": the plot could not be drawn (is python3-matplotlib installed?); the table is in " +
                    data + ".");
    std::printf("plot: %s (table: %s)\n", plot->c_str(), data.c_str());
  }
  return 0;
}

ReferenceSample reference_sample(const particles::ParticleSet& p, double G, std::int64_t sample) {
  ReferenceSample ref;
  const std::size_t n = p.size();
  std::vector<std::size_t> picks(n);
  std::iota(picks.begin(), picks.end(), std::size_t{0});
  Rng rng(2024);
  const std::size_t k = std::min<std::size_t>(n, static_cast<std::size_t>(std::max<std::int64_t>(sample, 1)));
  for (std::size_t i = 0; i < k; ++i) std::swap(picks[i], picks[i + rng.next() % (n - i)]);
  picks.resize(k);
  config::GravityDirect direct;
  direct.G = G;
  ref.exact = gravity::direct_accelerations(p, picks, direct);
  for (std::size_t i : picks) ref.ids.push_back(p.id[i]);
  return ref;
}

ForceErrors errors_against(const ReferenceSample& ref, const particles::ParticleSet& p) {
  std::uint64_t max_id = 0;
  for (auto id : p.id) max_id = std::max(max_id, id);
  std::vector<std::int64_t> index(max_id + 1, -1);
  for (std::size_t i = 0; i < p.size(); ++i) index[p.id[i]] = static_cast<std::int64_t>(i);
  std::vector<double> rel;
  for (std::size_t k = 0; k < ref.ids.size(); ++k) {
    const std::int64_t i = ref.ids[k] <= max_id ? index[ref.ids[k]] : -1;
    if (i < 0) throw Error("accuracy: particle " + std::to_string(ref.ids[k]) + " of the sample is missing.");
    rel.push_back((p.acceleration[i] - ref.exact[k]).norm() / ref.exact[k].norm());
  }
  ForceErrors e;
  double sum2 = 0.0;
  for (double r : rel) sum2 += r * r;
  std::sort(rel.begin(), rel.end());
  const std::size_t k = rel.size();
  e.rms = std::sqrt(sum2 / double(k));
  e.p99 = rel[std::min(k - 1, static_cast<std::size_t>(0.99 * double(k)))];
  e.max = rel.back();
  e.sample = static_cast<std::int64_t>(k);
  return e;
}

int accuracy_command(Arguments& args, const parallel::Communicator& comm) {
  const auto what = args.positional_first();
  if (what == "gravity") return accuracy_gravity(args, comm);
  if (what == "contacts") return accuracy_contacts(args, comm);
  if (what == "handoff") return accuracy_handoff(args, comm);
  if (what == "integrator") return accuracy_integrator(args, comm);
  if (args.wants_help() || what.empty()) {
    if (comm.is_root())
      std::puts(
          "usage: gravel accuracy gravity|contacts|handoff|integrator [options]   (gravel accuracy gravity "
          "--help for "
          "the options)");
    return what.empty() && !args.wants_help() ? 2 : 0;
  }
  throw UsageError("gravel accuracy: unknown table \"" + what +
                   "\" (available: gravity, contacts, handoff, integrator).");
}

}  // namespace gravel::bench

// gravel bench reaccumulation: the time to solution of a whole reaccumulation — a synthetic SPH end state
// (gravel ic sph-impact, coherent style) through the handoff to N spheres, then SSDEM contacts and tree
// gravity until the largest remnant is steady — once single-rate and once multi-rate, on the same scene.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "bench.hpp"
#include "gravel/cli/mpirun.hpp"
#include "gravel/config/load.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/log.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/core/units.hpp"
#include "gravel/ic/sph_impact.hpp"
#include "gravel/io/sph_output.hpp"
#include "gravel/parallel/agree.hpp"
#include "gravel/sim/simulation.hpp"

namespace gravel::bench {
namespace {

constexpr const char* kHelp =
    R"(usage: gravel bench reaccumulation [--n N] [--sph M] [--ranks R] [--k K] [--rates single,multi]
                                    [--cap TIME] [--window TIME] [--seed S] [--json]

The time to solution of a reaccumulation. A synthetic SPH end state of M particles (default 5 N, at least 10000; gravel ic
sph-impact, coherent style: a cratered, rotating 25 km basalt body with an iron heart, ejecta sheets,
clumps, groups and a spray up to 1 km/s) goes through the handoff to N spheres (default 20000; carved HCP
aggregates), then runs with SSDEM contacts (the demo's: max_speed 5 m/s, max_overlap 0.02, eps 0.5,
mu_s 0.5, mu_r = mu_t 0.1), tree gravity (theta 0.7) and escapers retired beyond 3 initial radii, until
the largest remnant's share of the mass has changed by less than 0.1 % over the window (default 2 t_dyn,
t_dyn = 1 / sqrt(G rho) = 39.3 min at the basalt's 2700 kg/m^3) or the model time reaches the cap
(default 12 h). The largest remnant here is the largest aggregate of touching spheres (analysis.join =
"none"): the body formed so far. (With join = "bound", the default of the analysis, it counts the bound
fragments that will land on it too, and is already at its final mass at step 0.) Once single-rate
(gravity every step) and once multi-rate (gravity.max_substeps = K, default 20), the same scene and seed. The runs write to a scratch folder, removed at the end.

Per run: wall_s (the run, after the handoff), handoff_s, model_s, steps (contact steps), substeps (contact
steps per gravity evaluation), wall_s_per_model_hour, largest_fraction (M_lr / M_tot at the last sample),
steady (1 if it stopped steady, 0 at the cap), energy_error (at the end, dissipation counted back) and
worst_energy_error, escaped (particles retired), and the phase split phase_<name>_s (integrate, domain,
contacts, gravity, analysis, escapers, ...). Keys are prefixed single_ and multi_, and
speedup_per_model_hour = single / multi. --cap with a short TIME gives a partial run: its
wall_s_per_model_hour times the model time a full run needed estimates a larger N.
)";

struct Options {
  std::int64_t n = 20000, sph = 0, ranks = 1, k = 20;
  std::uint64_t seed = 1;
  double cap_s = 12 * 3600.0, window_s = 0.0;
  std::vector<std::string> rates = {"single", "multi"};
};

constexpr double kBasaltDensity = 2700.0;  // kg/m^3: ic::SphImpact's material 0

std::string scene_text(const Options& o, const std::string& sph, const std::string& out, std::int64_t k) {
  const std::string substeps = k > 1 ? "max_substeps = " + std::to_string(k) + "\n" : "";
  return "[run]\nname = \"reaccumulation\"\nt_end = " + format_double(o.cap_s) +
         "\ndt = \"auto\"\nseed = " + std::to_string(o.seed) +
         "\nescape_radius = 3\nstop_when = \"largest_remnant_steady\"\nsteady_tolerance = 1e-3\n"
         "steady_window = " +
         format_double(o.window_s) + "\n[initial]\nkind = \"handoff\"\n[handoff]\ninput = \"" + sph +
         "\"\n[handoff.aggregate]\nn_out = " + std::to_string(o.n) +
         "\nkind = \"hcp\"\n[handoff.remap]\ninterpolation = \"linear\"\nspins = \"curl\"\n"
         "[gravity]\nsolver = \"tree\"\ntheta = 0.7\n" +
         substeps +
         "[contacts]\nmodel = \"ssdem\"\n[contacts.ssdem]\nmax_speed = \"5 m/s\"\nmax_overlap = 0.02\n"
         "eps_n = 0.5\neps_t = 0.5\nmu_s = 0.5\nmu_r = 0.1\nmu_t = 0.1\nbeta = 0.5\n"
         "[analysis]\nevery = 5000\njoin = \"none\"\n[output]\ndir = \"" +
         out +
         "\"\ninitial_snapshot = false\nfinal_snapshot = false\n[checkpoint]\nat_end = false\n"
         "wall_interval = 0\n[diagnostics]\nevery = 5000\nprogress = \"off\"\n";
}

void run_one(const Options& o, const std::string& sph, const std::string& dir, const std::string& rate,
             BenchReport& report, double& per_hour, const parallel::Communicator& comm, Log& log) {
  const std::int64_t k = rate == "multi" ? o.k : 1;
  const std::string text = scene_text(o, sph, dir + "/" + rate, k);
  sim::Simulation s(config::parse(text, "bench reaccumulation (" + rate + "-rate)"), comm, log);
  Stopwatch handoff;
  s.start({.restart = std::nullopt, .overwrite = true});
  const double handoff_s = comm.max(handoff.seconds());
  Stopwatch wall;
  s.run();
  const double wall_s = comm.max(wall.seconds());
  const sim::Conservation c = s.conservation();
  const double model_s = s.clock().time;
  const std::int64_t steps = s.clock().step;
  const std::int64_t evaluations = comm.sum(s.gravity_evaluations()) / comm.size();
  per_hour = model_s > 0 ? wall_s * 3600.0 / model_s : 0.0;
  const std::string p = rate + "_";
  report.add(p + "wall_s", wall_s)
      .add(p + "handoff_s", handoff_s)
      .add(p + "model_s", model_s)
      .add(p + "steps", steps)
      .add(p + "substeps",
           evaluations > 0 ? static_cast<double>(steps) / static_cast<double>(evaluations) : 0.0)
      .add(p + "wall_s_per_model_hour", per_hour)
      .add(p + "largest_fraction", s.largest_fraction())
      .add(p + "steady", s.stopped_steady() ? 1 : 0)
      .add(p + "energy_error", c.energy_error)
      .add(p + "worst_energy_error", c.worst_energy_error)
      .add(p + "escaped", s.escapers().ledger().count);
  for (const auto& [phase, seconds] : s.phase_seconds())
    report.add(p + "phase_" + phase + "_s", comm.max(seconds));
}

}  // namespace

int bench_reaccumulation(Arguments& args, const parallel::Communicator& comm) {
  if (args.wants_help()) {
    if (comm.is_root()) std::fputs(kHelp, stdout);
    return 0;
  }
  BenchOptions b(args);
  Options o;
  o.n = b.integer("--n", o.n);
  o.sph = b.integer("--sph", std::max<std::int64_t>(5 * o.n, 10000));  // the coherent style needs 10^4
  o.ranks = b.integer("--ranks", comm.size());
  o.k = b.integer("--k", o.k);
  o.seed = static_cast<std::uint64_t>(b.integer("--seed", 1));
  const auto duration = [&](const char* name, double fallback) {
    const auto text = args.option(name);
    if (!text) return fallback;
    try {
      return units::parse_as(*text, units::time);
    } catch (const std::exception&) {
      throw UsageError(std::string("gravel bench reaccumulation: ") + name +
                       " needs a time such as \"3 h\", got \"" + *text + "\".");
    }
  };
  o.cap_s = duration("--cap", o.cap_s);
  o.window_s = duration("--window", 2.0 / std::sqrt(6.674e-11 * kBasaltDensity));
  if (const auto rates = args.option("--rates"))
    o.rates = comma_list("gravel bench reaccumulation", "--rates", *rates);
  const bool json = args.flag("--json");
  b.finish();
  for (const std::string& r : o.rates)
    if (r != "single" && r != "multi")
      throw UsageError("gravel bench reaccumulation: --rates takes single and multi, got \"" + r + "\".");
  if (o.n < 100 || o.sph < o.n || o.k < 2 || !(o.cap_s > 0) || !(o.window_s > 0))
    throw UsageError("gravel bench reaccumulation: need n >= 100, sph >= n, k >= 2, cap and window > 0.");
  if (o.ranks != comm.size()) {
    if (comm.size() != 1 || o.ranks < 1)
      throw UsageError("gravel bench reaccumulation: --ranks " + std::to_string(o.ranks) +
                       " under mpirun -np " + std::to_string(comm.size()) + " (give one or the other).");
    std::string command = relaunch_under_mpirun(o.ranks) + " bench reaccumulation --n " +
                          std::to_string(o.n) + " --sph " + std::to_string(o.sph) + " --k " +
                          std::to_string(o.k) + " --seed " + std::to_string(o.seed) + " --cap " +
                          format_double(o.cap_s) + " --window " + format_double(o.window_s) + " --rates ";
    for (std::size_t i = 0; i < o.rates.size(); ++i) command += (i ? "," : "") + o.rates[i];
    if (json) command += " --json";
    return std::system(command.c_str()) == 0 ? 0 : 1;
  }

  std::string dir = comm.is_root() ? (std::filesystem::temp_directory_path() /
                                      ("gravel_bench_reaccumulation_" + std::to_string(::getpid())))
                                         .string()
                                   : "";
  comm.broadcast(dir);
  const std::string sph = dir + "/sph.h5";
  parallel::agree(comm, [&] {
    if (!comm.is_root()) return;
    std::filesystem::create_directories(dir);
    ic::SphImpact impact;
    impact.n = static_cast<std::uint64_t>(o.sph);
    impact.style = ic::SphImpactStyle::coherent;
    io::write_miluphcuda(sph, ic::sph_impact(impact, o.seed).state);
  });
  Log log(comm.is_root(), LogLevel::info);
  log.info_to_stderr(json);  // the runs' logs show the progress; stdout holds the JSON alone
  BenchReport report;
  report.add("n", o.n).add("sph", o.sph).add("ranks", comm.size()).add("k", o.k);
  report.add("cap_s", o.cap_s).add("window_s", o.window_s);
  double single = 0.0, multi = 0.0;
  for (const std::string& rate : o.rates)
    run_one(o, sph, dir, rate, report, rate == "single" ? single : multi, comm, log);
  if (single > 0 && multi > 0) report.add("speedup_per_model_hour", single / multi);
  if (comm.is_root()) {
    std::filesystem::remove_all(dir);
    report.print(json);
  }
  return 0;
}

}  // namespace gravel::bench

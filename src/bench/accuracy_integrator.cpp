// gravel accuracy integrator: the error-against-run-time table of the time integration — the leapfrog at
// dt / 2, dt and 2 dt, and multi-rate stepping with gravity every k = 2 ... 50 steps — on a Kepler orbit,
// a cold collapse and a rubble pile settling under its own gravity, or on the scene of a config.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <variant>

#include "bench.hpp"
#include "gravel/analysis/decomposed_aggregates.hpp"
#include "gravel/config/load.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/log.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/sim/simulation.hpp"

namespace gravel::bench {
namespace {

constexpr const char* kHelp =
    R"(usage: gravel accuracy integrator [CONFIG] [--k LIST] [--json]

The error of the time integration against its run time. For each scene, one run single-rate at dt / 2,
dt and 2 dt (dt as given; with dt = "auto" only dt), and one multi-rate at each k of LIST (default
2,5,10,20,50: gravity.max_substeps = k, substep_eta = 1, so k is the cap unless sqrt(R / |a|) is
shorter). Each row: the scene, dt, the mean k (steps per gravity evaluation), the wall time (the start
too: initial conditions, a handoff) and the wall time per model hour (of the run, after the start: what
a longer run pays for each hour), the energy error at the end and the largest over the reports
(dissipation counted back), the angular momentum error at the end, and the outcome: the largest
aggregate of touching spheres (its share of the mass) and the contacts at the end.

Scenes without CONFIG: "kepler" (configs/examples/kepler.toml's binary, 5 orbits at 7.5 s), "collapse"
(a cold uniform sphere of 3000 to 0.8 of its free-fall time, direct summation, 4 s) and "pile" (1000
spheres of a cloud at packing 0.5 settling onto SSDEM contacts under tree gravity for an hour, dt auto).
With CONFIG, its scene as configured, its output written to a scratch folder removed at the end, and
the handoff's plots off. Runs on any number of ranks (under mpirun).
)";

struct Scene {
  std::string name;
  std::string text;
  std::string file;  // for messages
};

const std::string kQuiet =
    "[output]\ninitial_snapshot = false\nfinal_snapshot = false\n"
    "[checkpoint]\nat_end = false\nwall_interval = 0\n[diagnostics]\nevery = 100\nprogress = \"off\"\n";

std::vector<Scene> builtin_scenes() {
  return {
      {"kepler",
       "[run]\nt_end = \"15085 s\"\ndt = \"7.5 s\"\n[initial]\nkind = \"kepler\"\nprimary_mass = \"5e17 "
       "kg\"\n"
       "secondary_mass = \"2e16 kg\"\nsemi_major_axis = \"20 km\"\neccentricity = 0.5\n"
       "particle_radius = \"1 km\"\n[gravity]\nsolver = \"direct\"\n" +
           kQuiet,
       "kepler"},
      {"collapse",
       "[run]\nt_end = \"1200 s\"\ndt = \"4 s\"\n[initial]\nkind = \"uniform_sphere\"\nn = 3000\n"
       "total_mass = \"8.4e15 kg\"\nradius = \"10 km\"\nparticle_radius = \"60 m\"\n[gravity]\n"
       "solver = \"direct\"\n" +
           kQuiet,
       "collapse"},
      {"pile",
       "[run]\nt_end = \"1 h\"\ndt = \"auto\"\n[initial]\nkind = \"sphere_cloud\"\nn = 1000\n"
       "radius = \"50 m\"\ndensity = \"2500 kg/m^3\"\npacking_fraction = 0.5\n[gravity]\nsolver = \"tree\"\n"
       "[contacts]\nmodel = \"ssdem\"\n[contacts.ssdem]\nmax_speed = \"0.8 m/s\"\nmax_overlap = 0.01\n"
       "eps_n = 0.5\neps_t = 0.5\nmu_s = 0.5\nmu_r = 0.1\nmu_t = 0.1\nbeta = 0.5\n" +
           kQuiet,
       "pile"},
  };
}

struct Row {
  std::string scene;
  double dt = 0, k = 0, wall_s = 0, run_s = 0, model_s = 0, energy_error = 0, worst_energy_error = 0,
         angular_error = 0;
  double largest_fraction = 0;
  std::uint64_t contacts = 0;
};

/// One run of the scene with these overrides, in a scratch folder of its own.
Row run_once(const Scene& scene, std::vector<std::string> overrides, const std::string& dir,
             const parallel::Communicator& comm) {
  overrides.push_back("output.dir=\"" + dir + "\"");
  overrides.push_back("analysis.every=0");
  config::Config c = config::parse(scene.text, scene.file, overrides);
  if (c.handoff) c.handoff->plot_dir.clear();  // matplotlib's seconds, not the integrator's
  Log quiet(false, LogLevel::quiet);
  sim::Simulation s(std::move(c), comm, quiet);
  comm.barrier();
  Stopwatch clock;
  s.start({.restart = std::nullopt, .overwrite = true});
  comm.barrier();
  Stopwatch run_clock;
  s.run();
  Row r;
  r.scene = scene.name;
  r.run_s = comm.max(run_clock.seconds());
  r.wall_s = comm.max(clock.seconds());
  r.dt = s.clock().dt;
  r.model_s = s.clock().time;
  r.k = static_cast<double>(s.clock().step) /
        static_cast<double>(std::max<std::int64_t>(1, s.gravity_evaluations()));
  const sim::Conservation e = s.conservation();
  r.energy_error = e.energy_error, r.worst_energy_error = e.worst_energy_error,
  r.angular_error = e.angular_error;
  const analysis::DecomposedAggregates found = analysis::find_aggregates(s.particles(), 0.1, comm);
  double total = s.escapers().ledger().mass;  // a share of the whole mass, retired escapers too
  for (const auto& a : found.aggregates) total += a.mass;
  r.largest_fraction = found.aggregates.empty() ? 0.0 : found.aggregates.front().mass / total;
  for (const auto& counter : s.counters())
    if (counter.name == "contacts") r.contacts = counter.value;
  return r;
}

}  // namespace

int accuracy_integrator(Arguments& args, const parallel::Communicator& comm) {
  if (args.wants_help()) {
    if (comm.is_root()) std::fputs(kHelp, stdout);
    return 0;
  }
  const std::vector<std::int64_t> ks =
      whole_numbers("gravel accuracy integrator", "--k", args.option("--k").value_or("2,5,10,20,50"));
  const bool json = args.flag("--json");
  const std::vector<std::string> words = args.positional();
  if (words.size() > 1) throw UsageError("gravel accuracy integrator takes at most one config file.");
  const std::optional<std::string> file = words.empty() ? std::nullopt : std::optional(words.front());
  std::vector<Scene> scenes;
  if (file)
    scenes.push_back({std::filesystem::path(*file).stem().string(), config::read_text_file(*file), *file});
  else
    scenes = builtin_scenes();

  std::string scratch = comm.is_root() ? (std::filesystem::temp_directory_path() /
                                          ("gravel_accuracy_integrator_" + std::to_string(::getpid())))
                                             .string()
                                       : "";
  comm.broadcast(scratch);
  std::vector<Row> rows;
  int index = 0;
  for (const Scene& scene : scenes) {
    const auto dir = [&] { return scratch + "/" + std::to_string(index++); };
    const config::Config parsed = config::parse(scene.text, scene.file);
    // The single-rate rows are single-rate even when the scene's config asks for multi-rate stepping.
    const std::vector<std::string> single = std::holds_alternative<config::GravityNone>(parsed.gravity)
                                                ? std::vector<std::string>{}
                                                : std::vector<std::string>{"gravity.max_substeps=1"};
    const auto with = [&](std::string extra) {
      std::vector<std::string> o = single;
      o.push_back(std::move(extra));
      return o;
    };
    const Row base = run_once(scene, single, dir(), comm);
    const bool auto_dt = parsed.run.dt_auto;
    if (!auto_dt)
      rows.push_back(run_once(scene, with("run.dt=" + format_double(0.5 * base.dt)), dir(), comm));
    rows.push_back(base);
    if (!auto_dt)
      rows.push_back(run_once(scene, with("run.dt=" + format_double(2.0 * base.dt)), dir(), comm));
    for (const std::int64_t k : ks)
      rows.push_back(run_once(scene, {"gravity.max_substeps=" + std::to_string(k), "gravity.substep_eta=1"},
                              dir(), comm));
    if (!json && comm.is_root()) std::fprintf(stderr, "%s: %zu runs done\n", scene.name.c_str(), rows.size());
  }
  if (comm.is_root()) std::filesystem::remove_all(scratch);
  if (!comm.is_root()) return 0;
  if (json) {
    std::string out = "[";
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      char line[768];
      std::snprintf(line, sizeof line,
                    "%s{\"scene\": \"%s\", \"dt_s\": %s, \"k\": %s, \"wall_s\": %s, \"run_s\": %s, "
                    "\"model_s\": %s, "
                    "\"wall_s_per_model_hour\": %s, \"energy_error\": %s, \"worst_energy_error\": %s, "
                    "\"angular_error\": %s, \"largest_fraction\": %s, \"contacts\": %llu}",
                    i ? ", " : "", r.scene.c_str(), format_double(r.dt).c_str(), format_double(r.k).c_str(),
                    format_double(r.wall_s).c_str(), format_double(r.run_s).c_str(),
                    format_double(r.model_s).c_str(), format_double(3600.0 * r.run_s / r.model_s).c_str(),
                    format_double(r.energy_error).c_str(), format_double(r.worst_energy_error).c_str(),
                    format_double(r.angular_error).c_str(), format_double(r.largest_fraction).c_str(),
                    static_cast<unsigned long long>(r.contacts));
      out += line;
    }
    std::puts((out + "]").c_str());
    return 0;
  }
  std::printf("%-10s %10s %6s %9s %12s %11s %11s %10s %8s %8s\n", "scene", "dt [s]", "k", "wall [s]",
              "wall/model h", "dE/E end", "|dE/E| max", "dL/L end", "M_lr", "contacts");
  for (const Row& r : rows)
    std::printf("%-10s %10.4g %6.2f %9.3g %12.3g %11.2e %11.2e %10.2e %8.4f %8llu\n", r.scene.c_str(), r.dt,
                r.k, r.wall_s, 3600.0 * r.run_s / r.model_s, r.energy_error, r.worst_energy_error,
                r.angular_error, r.largest_fraction, static_cast<unsigned long long>(r.contacts));
  return 0;
}

}  // namespace gravel::bench

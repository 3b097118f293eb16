#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <variant>

#include "commands.hpp"
#include "gravel/analysis/outcome.hpp"
#include "gravel/config/load.hpp"
#include "gravel/core/constants.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/io/atomic_file.hpp"
#include "gravel/io/escapers.hpp"
#include "gravel/io/plot_script.hpp"
#include "gravel/io/snapshot.hpp"
#include "gravel/io/ss.hpp"
#include "gravel/parallel/agree.hpp"

namespace gravel::app {

namespace {

constexpr const char* kHelp =
    R"(usage: gravel analyse SNAPSHOT [--gap E] [--join bound|none] [--escapers FILE|none] [--json]
                              [--plot DIR]

The outcome of a reaccumulation in a gravel snapshot or checkpoint (.h5) or a pkdgrav .ss file (told
apart by the file's first bytes). Aggregates: spheres linked by touching (friends of friends within
R_i + R_j + E min(R_i, R_j); default E = 0.1), the heaviest first. With --join bound (the default), two
aggregates gravitationally bound as a two-body pair whose orbit's pericentre lies inside the sum of their
bounding radii (max over members of |x - centre| + R; after a join, max over its parts of their
distance from the new centre plus their bounding radius) will collide and are joined into one, heaviest
first, until nothing joins; bound pairs whose pericentre is outside stay apart (satellites, binaries).
--join none keeps the touching aggregates as they are.

Prints their count; for the largest remnant its share of the mass (what joined it included), and of its
body (the heaviest aggregate of touching spheres in it) the share, spin period, obliquity (the angle
between its spin vector and the total angular momentum of all particles about their centre of mass), the
semi-axes of the uniform ellipsoid of its principal moments (a >= b >= c) and their ratios, its bulk
density and porosity over its convex hull (the hull of its spheres' centres inflated by the mean radius
of the spheres on it: exact for spheres of one radius; the density over the ellipsoid too) and its
equivalent diameter; the second largest's share; its satellites (bound to it: semi-major axis,
eccentricity, pericentre); binaries among the unbound bodies (pairs each other's most bound partner); the
escaping mass (unbound from the largest remnant) and its speeds at infinity relative to it; and the
cumulative size-frequency distribution (equivalent diameters, largest first).

Escapers a run retired (run.escape_radius) are no longer in its snapshots: they are in escapers.h5, which
is read from the snapshot's folder (the run's output.dir; for a checkpoint, the folder above
checkpoints/) or from --escapers FILE (--escapers none: not read). Those retired at or before the
snapshot's step count in the whole mass: every share above is of the whole system, they are escaping
mass, and their diameters are in the size distribution; their speeds are not in the escapers' speeds
(they left from beyond the escape radius, where no remnant's pull is measured). G is the snapshot's
[gravity] G if its stored config has one, else gravel's 6.674e-11 m^3 kg^-1 s^-2 (pkdgrav's .ss units
are converted with that G too).

--json: one JSON object with the keys n_particles, n_aggregates, gap, join, G, largest_fraction,
body_fraction (the share of the remnant's body of touching spheres, which the spin, axes, density and
porosity describe), second_fraction, spin_period_s (null without spin), obliquity_deg, semi_axes_m, b_over_a, c_over_a,
bulk_density_kg_m3 (over the hull), bulk_density_method ("convex_hull"), ellipsoid_density_kg_m3,
porosity, equivalent_diameter_m, n_joined, n_satellites, satellites (mass_fraction, semi_major_axis_m,
eccentricity, pericentre_m), n_binaries, binaries (mass_fractions, semi_major_axis_m, eccentricity),
escaping_fraction, escaping_speeds_m_s, escaping_masses_kg, n_retired, retired_fraction (the retired
escapers' share of the whole mass), escapers_file (null if none was read), sizes_m.
--plot DIR: writes DIR/analyse_plot.json and draws DIR/analyse_sfd.png (the cumulative size-frequency
distribution, log-log) and DIR/analyse_escapers.png (the escapers' speeds, mass-weighted) with
/usr/bin/python3 scripts/plot_analyse.py.

Runs on any number of ranks with the same result (to the rounding of sums): each reads its share of the
file; the aggregates are found on an ORB decomposition of the spheres (each rank its share and the
ghosts near it), and only the aggregates' records are gathered.
)";

/// A JSON number; NaN and infinities (no spin, no obliquity) as null.
std::string number(double x) {
  return std::isfinite(x) ? format_double(x) : "null";
}

template <class T, class F>
std::string list(const std::vector<T>& items, F&& each) {
  std::string out = "[";
  for (std::size_t k = 0; k < items.size(); ++k) out += (k ? ", " : "") + each(items[k]);
  return out + "]";
}

/// A JSON string: its quotes and backslashes escaped.
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) out += c == '"' || c == '\\' ? std::string("\\") + c : std::string(1, c);
  return out + "\"";
}

std::string numbers(const std::vector<double>& xs) {
  return list(xs, [](double x) { return number(x); });
}

bool is_hdf5(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[8] = {};
  in.read(magic, sizeof magic);
  return in && std::string(magic, 8) == std::string("\x89HDF\r\n\x1a\n", 8);
}

struct Input {
  particles::ParticleSet local;
  double G = constants::G;
  std::string G_source = "gravel's constants::G";
  bool snapshot = false;  // a gravel snapshot or checkpoint (not .ss): it has a step
  std::int64_t step = 0;
};

/// Collective: this rank's share of the file, and the G of the run that wrote it.
Input read_input(const std::string& path, const parallel::Communicator& comm) {
  int hdf5 = 0;
  parallel::agree(comm, [&] {
    if (!comm.is_root()) return;
    if (!std::filesystem::is_regular_file(path)) throw IoError(path + " does not exist or is not a file.");
    hdf5 = is_hdf5(path) ? 1 : 0;
  });
  comm.broadcast(hdf5);
  Input in;
  if (!hdf5) {
    in.local = io::read_ss(path, comm).particles;
    in.G_source = "gravel's constants::G (.ss units)";
    return in;
  }
  io::Snapshot snapshot = io::read_snapshot(path, comm);
  in.local = std::move(snapshot.particles);
  in.snapshot = true;
  in.step = snapshot.meta.step;
  comm.broadcast(in.step);
  if (!snapshot.meta.config_text.empty()) {
    try {  // the same text on every rank (rank 0's metadata), so every rank takes the same branch
      const config::Config c = config::parse(snapshot.meta.config_text, path + " (stored config)");
      std::visit(
          [&](const auto& g) {
            if constexpr (requires { g.G; }) in.G = g.G, in.G_source = "the snapshot's [gravity] G";
          },
          c.gravity);
    } catch (const Error&) {
      in.G_source = "gravel's constants::G (the snapshot's stored config does not parse)";
    }
  }
  comm.broadcast(in.G);  // rank 0's reading, in case the ranks' metadata ever differ
  return in;
}

/// The escapers.h5 that goes with a snapshot: `option` if given ("none": none), else the one in the
/// snapshot's folder, or in the folder above for a checkpoint in checkpoints/; "" if there is none.
std::string escapers_file(const std::string& snapshot, const std::optional<std::string>& option,
                          const parallel::Communicator& comm) {
  if (option) {
    if (*option == "none") return "";
    parallel::agree(comm, [&] {
      if (comm.is_root() && !std::filesystem::is_regular_file(*option))
        throw IoError("gravel analyse: --escapers " + *option + " does not exist or is not a file.");
    });
    return *option;
  }
  const std::filesystem::path folder = std::filesystem::path(snapshot).parent_path();
  std::filesystem::path found = folder / "escapers.h5";
  if (!std::filesystem::is_regular_file(found) && folder.filename() == "checkpoints")
    found = folder.parent_path() / "escapers.h5";
  int exists = comm.is_root() && std::filesystem::is_regular_file(found) ? 1 : 0;
  comm.broadcast(exists);
  return exists ? found.string() : "";
}

/// Collective: counts in `o` the escapers of `path` retired at or before `step`.
void count_retired_escapers(analysis::Outcome& o, const std::string& path, std::int64_t step,
                            const parallel::Communicator& comm) {
  const io::Escapers gone = io::read_escapers(path, comm);
  std::vector<double> masses, radii;
  for (std::size_t i = 0; i < gone.particles.size(); ++i) {
    if (gone.step[i] > step) continue;  // retired after the snapshot was written: still in it
    masses.push_back(gone.particles.mass[i]);
    radii.push_back(gone.particles.radius[i]);
  }
  analysis::count_retired(o, comm.all_gather_v<double>(masses), comm.all_gather_v<double>(radii));
}

std::string to_json(const analysis::Outcome& o, const std::string& join, const std::string& escapers) {
  const analysis::LargestRemnant& lr = o.largest;
  const auto& aggregates = o.aggregates;
  std::vector<double> speeds, masses;
  for (const auto& e : o.escapers) speeds.push_back(e.speed_at_infinity), masses.push_back(e.mass);
  const Vec3 s = lr.semi_axes;
  std::string j = "{";
  const auto key = [&](const char* name, const std::string& value) {
    j += (j.size() > 1 ? ", \"" : "\"") + std::string(name) + "\": " + value;
  };
  key("n_particles", std::to_string(o.n_particles));
  key("n_aggregates", std::to_string(aggregates.size()));
  key("gap", number(o.options.gap));
  key("join", "\"" + join + "\"");
  key("G", number(o.options.G));
  key("largest_fraction", number(lr.mass_fraction));
  key("body_fraction", number(lr.body_fraction));
  key("second_fraction", number(o.second_fraction));
  key("spin_period_s", number(lr.spin_period));
  key("obliquity_deg", number(lr.obliquity * 180.0 / constants::pi));
  key("semi_axes_m", numbers({s[0], s[1], s[2]}));
  key("b_over_a", number(s[1] / s[0]));
  key("c_over_a", number(s[2] / s[0]));
  key("bulk_density_kg_m3", number(lr.hull_density));
  key("bulk_density_method", "\"convex_hull\"");
  key("ellipsoid_density_kg_m3", number(lr.ellipsoid_density));
  key("porosity", number(lr.porosity));
  key("equivalent_diameter_m", number(lr.equivalent_diameter));
  key("n_joined", std::to_string(o.n_joined));
  key("n_satellites", std::to_string(o.satellites.size()));
  key("satellites", list(o.satellites, [](const analysis::Satellite& x) {
        return "{\"mass_fraction\": " + number(x.mass_fraction) +
               ", \"semi_major_axis_m\": " + number(x.semi_major_axis) +
               ", \"eccentricity\": " + number(x.eccentricity) +
               ", \"pericentre_m\": " + number(x.pericentre) + "}";
      }));
  key("n_binaries", std::to_string(o.binaries.size()));
  key("binaries", list(o.binaries, [](const analysis::Binary& x) {
        return "{\"mass_fractions\": " + numbers({x.mass_fractions[0], x.mass_fractions[1]}) +
               ", \"semi_major_axis_m\": " + number(x.semi_major_axis) +
               ", \"eccentricity\": " + number(x.eccentricity) + "}";
      }));
  key("escaping_fraction", number(o.escaping_fraction));
  key("escaping_speeds_m_s", numbers(speeds));
  key("escaping_masses_kg", numbers(masses));
  key("n_retired", std::to_string(o.n_retired));
  key("retired_fraction", number(o.total_mass > 0.0 ? o.retired_mass / o.total_mass : 0.0));
  key("escapers_file", escapers.empty() ? "null" : quoted(escapers));
  key("sizes_m", numbers(analysis::cumulative_sizes(o)));
  return j + "}\n";
}

void print_text(const std::string& file, const analysis::Outcome& o, const std::string& join,
                const std::string& G_source) {
  const analysis::LargestRemnant& lr = o.largest;
  const Vec3 s = lr.semi_axes;
  std::printf(
      "%s: %zu particles in %zu aggregates (gap %.3g of the smaller radius; join %s: %zu joined; "
      "G %.6g from %s)\n",
      file.c_str(), o.n_particles, o.aggregates.size(), o.options.gap, join.c_str(), o.n_joined, o.options.G,
      G_source.c_str());
  std::printf(
      "largest remnant: %.6g of the mass (%zu spheres); its body of touching spheres %.6g (%zu spheres): "
      "spin period %.6g h, obliquity %.4g deg, semi-axes "
      "%.4g %.4g %.4g m (b/a %.4f, c/a %.4f), bulk density %.5g kg/m^3 and porosity %.4f over its convex "
      "hull (%.5g kg/m^3 over the ellipsoid), equivalent diameter %.5g m\n",
      lr.mass_fraction, lr.n_members, lr.body_fraction, lr.body_members, lr.spin_period / 3600.0,
      lr.obliquity * 180.0 / constants::pi, s[0], s[1], s[2], s[1] / s[0], s[2] / s[0], lr.hull_density,
      lr.porosity, lr.ellipsoid_density, lr.equivalent_diameter);
  std::printf("second largest: %.6g of the mass\n", o.second_fraction);
  std::printf("satellites: %zu\n", o.satellites.size());
  for (const auto& x : o.satellites)
    std::printf("  %.4g of the mass: a %.5g m, e %.4f, pericentre %.5g m\n", x.mass_fraction,
                x.semi_major_axis, x.eccentricity, x.pericentre);
  std::printf("binaries: %zu\n", o.binaries.size());
  for (const auto& x : o.binaries)
    std::printf("  %.4g + %.4g of the mass: a %.5g m, e %.4f\n", x.mass_fractions[0], x.mass_fractions[1],
                x.semi_major_axis, x.eccentricity);
  double fastest = 0.0;
  for (const auto& e : o.escapers) fastest = std::max(fastest, e.speed_at_infinity);
  std::printf("escaping: %.6g of the mass in %zu bodies (fastest %.4g m/s at infinity)", o.escaping_fraction,
              o.escapers.size(), fastest);
  if (o.n_retired > 0)
    std::printf(", and %zu retired from the run (%.6g of the mass)", o.n_retired,
                o.retired_mass / o.total_mass);
  std::printf("\n");
  const std::vector<double> sizes = analysis::cumulative_sizes(o);
  std::printf("cumulative sizes (equivalent diameter [m]: number at least as large):");
  for (std::size_t k = 0; k < sizes.size() && k < 20; ++k) std::printf(" %.4g:%zu", sizes[k], k + 1);
  std::printf(sizes.size() > 20 ? " ... (--json for all)\n" : "\n");
}

/// Rank 0: the plot data and the PNGs in dir.
void draw_plots(const std::string& dir, const std::string& file, const analysis::Outcome& o) {
  io::create_directories(dir);
  std::vector<double> speeds, masses;
  for (const auto& e : o.escapers) speeds.push_back(e.speed_at_infinity), masses.push_back(e.mass);
  io::write_text_atomically(
      (std::filesystem::path(dir) / "analyse_plot.json").string(),
      "{\"source\": " + quoted(file) + ", \"sizes_m\": " + numbers(analysis::cumulative_sizes(o)) +
          ", \"escaping_speeds_m_s\": " + numbers(speeds) + ", \"escaping_masses_kg\": " + numbers(masses) +
          ", \"total_mass_kg\": " + number(o.total_mass) + "}\n");
  for (const std::string& png : io::run_plot_script("plot_analyse.py", dir, "the analysis plots"))
    std::fprintf(stderr, "plot: %s\n", png.c_str());
}

}  // namespace

int analyse_command(Arguments& args, const parallel::Communicator& comm) {
  if (args.wants_help()) {
    if (comm.is_root()) std::fputs(kHelp, stdout);
    return 0;
  }
  const std::string gap_text = args.option("--gap").value_or("0.1");
  const std::string join = args.option("--join").value_or("bound");
  const std::optional<std::string> plot_dir = args.option("--plot");
  const std::optional<std::string> escapers_option = args.option("--escapers");
  const bool json = args.flag("--json");
  const auto files = args.positional();
  if (files.size() != 1) throw UsageError("gravel analyse needs one snapshot (see gravel analyse --help).");
  std::size_t used = 0;
  double gap = 0.0;
  try {
    gap = std::stod(gap_text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != gap_text.size() || !(gap >= 0.0))
    throw UsageError("gravel analyse: --gap must be a number >= 0, got \"" + gap_text + "\".");
  if (join != "bound" && join != "none")
    throw UsageError("gravel analyse: --join must be bound or none, got \"" + join + "\".");
  if (plot_dir && plot_dir->empty()) throw UsageError("gravel analyse: --plot needs a folder.");

  const Input in = read_input(files[0], comm);
  if (comm.sum(in.local.size()) == 0) throw IoError(files[0] + " holds no particles.");
  analysis::Outcome outcome =
      analysis::analyse_outcome(in.local, comm, {.gap = gap, .join_bound = join == "bound", .G = in.G});
  if (!in.snapshot && escapers_option && *escapers_option != "none")
    throw UsageError("gravel analyse: --escapers needs a gravel snapshot (" + files[0] +
                     " is a .ss file, which has no step to match the escapers' against).");
  const std::string escapers = in.snapshot ? escapers_file(files[0], escapers_option, comm) : "";
  if (!escapers.empty()) count_retired_escapers(outcome, escapers, in.step, comm);
  parallel::agree(comm, [&] {
    if (!comm.is_root()) return;
    if (json)
      std::fputs(to_json(outcome, join, escapers).c_str(), stdout);
    else
      print_text(files[0], outcome, join, in.G_source);
    std::fflush(stdout);
    if (plot_dir) draw_plots(*plot_dir, files[0], outcome);
  });
  return 0;
}

}  // namespace gravel::app

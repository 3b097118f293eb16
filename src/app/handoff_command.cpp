// app: `gravel handoff CONFIG -o IC.h5` — the SPH end state of [handoff] turned into N-body initial
// conditions (handoff/pipeline.hpp), written as a gravel snapshot with the report as its attributes.
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "gravel/bench/handoff_report.hpp"
#include "gravel/bench/report.hpp"
#include "gravel/cli/load_config.hpp"
#include "gravel/config/load.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/handoff/pipeline.hpp"
#include "gravel/handoff/plot_data.hpp"
#include "gravel/io/handoff_plot_data.hpp"
#include "gravel/io/snapshot.hpp"
#include "gravel/io/sph_input.hpp"
#include "gravel/parallel/agree.hpp"

namespace gravel::app {

namespace {

constexpr const char* kHelp =
    R"(usage: gravel handoff CONFIG -o IC.h5 [--json] [--shape-out FILE.off|FILE.ply] [--plot DIR] [--set key=value ...]

Turns the SPH end state named in CONFIG's [handoff] section into N-body initial conditions
(PHYSICS.md §5.3): core/ejecta split; the coherent fragments of the rest found by friends-of-friends; the
core and every fragment resampled (alpha shape, a fresh non-overlapping aggregate carved from it, masses
from the SPH mass around each sphere, velocities from the SPH particles, each fragment's mass per
material, centre of mass, momentum and angular momentum kept exactly); the rest, the spray, one sphere per
SPH particle at its material's density (thinned if n_out asks for it), overlaps resolved. Writes IC.h5 (a
gravel snapshot, with an XDMF sidecar; ids 0..n_core-1 are the core; colour = material, origin = the SPH
row labelling the group a sphere came from) and prints the report: counts, overlaps, the ledgers about the
centre of mass and per material, the KS distances of the speeds, densities, the fragment spectrum,
timings. The report values are also root attributes of IC.h5, named handoff_<key>. Only [handoff] is read
(docs/handoff.md).

  --json           print the report as one JSON object
  --shape-out F    write the core's surface mesh (overrides handoff.shape.out)
  --plot DIR       draw the speed distributions (histogram + CDF, input vs output, KS distance; and per
                   material), the fragment spectrum and views of input and output coloured by speed into
                   DIR/*.png (overrides handoff.plot_dir; needs Debian's python3-matplotlib and python3-h5py)
  --set k=v        override a config key, e.g. --set handoff.aggregate.n_out=20000

The stages run on rank 0 (the others wait); the snapshot is written by every rank.
)";

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bench::BenchReport report_of(const handoff::PipelineReport& r, const std::string& input,
                             const std::string& output) {
  bench::BenchReport out;
  out.add("input", input).add("output", output);
  bench::add_handoff_report(out, r);
  return out;
}

/// The numeric report values as snapshot attributes handoff_<key> (float64).
std::vector<std::pair<std::string, double>> attributes_of(const handoff::PipelineReport& r) {
  const auto d = [](auto v) { return static_cast<double>(v); };
  return {{"handoff_n_sph", d(r.n_sph)},
          {"handoff_n_core_sph", d(r.n_core_sph)},
          {"handoff_n_ejecta_sph", d(r.n_ejecta_sph)},
          {"handoff_n_fragments", d(r.n_fragments)},
          {"handoff_n_spray_sph", d(r.n_spray_sph)},
          {"handoff_n_core", d(r.n_core)},
          {"handoff_n_fragment", d(r.n_fragment)},
          {"handoff_n_spray", d(r.n_spray)},
          {"handoff_n_ejecta", d(r.n_ejecta)},
          {"handoff_n_out", d(r.n_out)},
          {"handoff_n_thinned", d(r.n_thinned)},
          {"handoff_n_merges", d(r.n_merges)},
          {"handoff_n_overlaps", d(r.n_overlaps)},
          {"handoff_min_gap", r.min_gap},
          {"handoff_mass_rel_error", r.mass_rel_error},
          {"handoff_material_mass_rel_error", r.material_mass_rel_error},
          {"handoff_momentum_rel_error", r.momentum_rel_error},
          {"handoff_com_shift", r.com_shift},
          {"handoff_angular_momentum_com_rel_error", r.angular_momentum_com_rel_error},
          {"handoff_angular_momentum_rel_error", r.angular_momentum_rel_error},
          {"handoff_ks_speed", r.ks_speed},
          {"handoff_ks_speed_core", r.ks_speed_core},
          {"handoff_max_density_ratio", r.max_density_ratio},
          {"handoff_largest_body_mass_fraction", r.largest_body_mass_fraction},
          {"handoff_heaviest_sphere_mass_fraction", r.heaviest_sphere_mass_fraction},
          {"handoff_spacing", r.spacing},
          {"handoff_alpha_radius", r.alpha_radius},
          {"handoff_shape_volume", r.shape_volume},
          {"handoff_packing_fraction", r.packing_fraction},
          {"handoff_sphere_radius", r.sphere_radius},
          {"handoff_total_s", r.total_s}};
}

}  // namespace

int handoff_command(Arguments& args, const parallel::Communicator& comm) {
  if (args.wants_help()) {
    if (comm.is_root()) std::fputs(kHelp, stdout);
    return 0;
  }
  Stopwatch total;
  const bool json = args.flag("--json");
  const auto output = args.option("-o");
  const auto shape_option = args.option("--shape-out");
  const auto plot_option = args.option("--plot");
  const auto overrides = args.options("--set");
  const auto words = args.positional();
  if (words.size() != 1)
    throw UsageError("gravel handoff needs one CONFIG file (see gravel handoff --help).");
  if (!output) throw UsageError("gravel handoff needs an output file: -o IC.h5.");
  if (ends_with(*output, ".ss")) throw UsageError("gravel handoff writes HDF5 snapshots only: -o IC.h5.");
  if (shape_option && !ends_with(*shape_option, ".off") && !ends_with(*shape_option, ".ply"))
    throw UsageError("gravel handoff: --shape-out must end in .off or .ply, got \"" + *shape_option + "\".");
  const std::string& path = words[0];

  const std::string text = cli::shared_text(path, comm);
  config::Handoff h;
  parallel::agree(comm, [&] { h = config::parse_handoff(text, path, overrides); });
  const std::string shape_out = shape_option.value_or(h.shape_out);
  const std::string plot_dir = plot_option.value_or(h.plot_dir);

  Stopwatch clock;
  const io::SphState sph = io::read_sph(h.input, handoff::sph_read_options(h), comm);
  const double read_s = clock.seconds();

  handoff::PipelineResult result;
  parallel::agree(comm, [&] {
    if (comm.is_root()) result = handoff::run_pipeline(sph, handoff::pipeline_params(h));
  });
  handoff::PipelineReport& report = result.report;
  report.read_s = read_s;

  clock.reset();
  if (!shape_out.empty())
    parallel::agree(comm, [&] {
      if (comm.is_root()) result.shape->write_shape(shape_out);
    });
  io::SnapshotMeta meta;
  meta.run_name = "handoff " + path;
  meta.config_text = text;
  meta.scalars = attributes_of(report);
  meta.scalars.emplace_back("handoff_sph_time", sph.time);
  particles::ParticleSet& local = result.particles;
  if (!comm.is_root())
    local.require({particles::Field::spin, particles::Field::color, particles::Field::origin});
  try {
    io::write_snapshot(*output, local, meta, comm);
  } catch (...) {
    if (comm.is_root() && !shape_out.empty()) {
      std::error_code ignored;
      std::filesystem::remove(shape_out, ignored);
    }
    throw;
  }
  report.write_s = clock.seconds();
  report.total_s = total.seconds();
  // After the snapshot, so that IC.h5 is complete even if python cannot draw the plots; not in total_s.
  clock.reset();
  std::vector<std::string> plots;
  if (!plot_dir.empty())
    parallel::agree(comm, [&] {
      if (!comm.is_root()) return;
      try {
        plots = io::draw_handoff_plots(plot_dir, handoff::plot_data(sph, result));
      } catch (const IoError& e) {
        throw IoError(*output + " is complete, but " + e.what());
      }
    });
  const double plot_s = clock.seconds();
  if (comm.is_root()) {
    if (!json) std::printf("gravel handoff: wrote %zu particles to %s\n", report.n_out, output->c_str());
    bench::BenchReport printed = report_of(report, h.input, *output);
    if (!plot_dir.empty()) printed.add("plot_dir", plot_dir).add("plot_s", plot_s);
    printed.print(json);
    if (!json) {
      bench::print_handoff_spectrum(report);
      for (const std::string& png : plots) std::printf("plot: %s\n", png.c_str());
    }
    for (const std::string& note : report.notes)
      std::fprintf(stderr, "gravel handoff: note: %s\n", note.c_str());
  }
  return 0;
}

}  // namespace gravel::app

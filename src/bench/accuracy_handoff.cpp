// gravel accuracy handoff: the error-against-run-time table of the handoff stage — the whole stage
// (handoff::run_pipeline, as `gravel handoff` runs it) repeated for several output counts and aggregate
// kinds on one SPH end state read once, so a user can choose the resolution.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "bench.hpp"
#include "gravel/bench/handoff_report.hpp"
#include "gravel/cli/load_config.hpp"
#include "gravel/config/load.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/handoff/pipeline.hpp"
#include "gravel/io/sph_input.hpp"
#include "gravel/parallel/agree.hpp"

namespace gravel::bench {
namespace {

constexpr const char* kHelp =
    R"(usage: gravel accuracy handoff CONFIG [--n-out N1,N2,...] [--kinds K1,K2,...] [--json] [--set key=value ...]

The error of the handoff stage against its run time. The SPH end state of CONFIG's [handoff] section is
read once; then the whole stage of `gravel handoff` (split, alpha shape, aggregate, momentum remap,
ejecta merging, verification) runs once per aggregate kind and output count, with
handoff.aggregate.kind and handoff.aggregate.n_out replaced (an n_core in CONFIG is dropped) and every
other key as CONFIG and --set give it. Each row equals `gravel handoff CONFIG --set
handoff.aggregate.kind=K --set handoff.aggregate.n_out=N` (times aside). Per row:
  n_out wanted and obtained, kind;
  KS distance of the mass-weighted speed distributions about the centre of mass, SPH input against
    output: all particles, the worst material, and the core alone (in its own frame);
  the largest relative error of a material's mass, the centre of mass's shift over the rms radius, the
    relative error of the angular momentum about the centre of mass (spins included);
  the densest sphere over its material's median SPH density, and the overlapping pairs (must be 0);
  shape-volume error |V_shape - V_sph| / V_sph, V_sph = sum m / rho of the SPH core, and phi_eff, the
    packing fraction of the carved core (sum of sphere volumes / V_shape);
  seconds per stage (split and groups, shapes, aggregate and spray, masses and remap, verify) and their
    total (reading excluded: it is done once and printed above the table).

  --n-out LIST   output counts, default 10000,25000,50000,100000
  --kinds LIST   aggregate kinds: hcp, random, settled; default hcp,random
  --json         one JSON object: the input's numbers and "rows", an array with one object per row
  --set k=v      override a config key, e.g. --set handoff.input=sph.h5

A row whose parameters the stage refuses for this input (n_out not above the number of spray spheres,
a kind's size limit) is skipped: the table says why, and so do one line each on stderr at the end and,
with --json, the array "skipped". If no row can be run, that is an error.

The stages run on rank 0 (the others wait), as in gravel handoff.
)";

constexpr std::int64_t kDefaultNOut[] = {10000, 25000, 50000, 100000};
// The kinds a config can ask the stage for; the default --kinds leaves out "settled" (it settles a ball
// of spheres first: a minute or more at 5e4 core spheres).
const std::vector<std::string> kBuiltKinds = {"hcp", "random", "settled"};
const std::vector<std::string> kDefaultKinds = {"hcp", "random"};

struct Row {
  std::string kind;
  std::int64_t n_out_requested = 0;
  handoff::PipelineReport report;
};

struct Skipped {
  std::string kind;
  std::int64_t n_out_requested = 0;
  std::string reason;  // the stage's ConfigError
};

std::vector<std::int64_t> n_out_list(const std::optional<std::string>& text) {
  if (!text) return {std::begin(kDefaultNOut), std::end(kDefaultNOut)};
  return whole_numbers("gravel accuracy handoff", "--n-out", *text);
}

std::vector<std::string> kind_list(const std::optional<std::string>& text) {
  if (!text) return kDefaultKinds;
  std::vector<std::string> kinds = comma_list("gravel accuracy handoff", "--kinds", *text);
  for (const std::string& kind : kinds) {
    bool built = false;
    for (const std::string& k : kBuiltKinds) built = built || k == kind;
    if (!built)
      throw UsageError("gravel accuracy handoff: --kinds: \"" + kind +
                       "\" is not an aggregate kind that is built (" + join(kBuiltKinds, ", ") + ").");
  }
  return kinds;
}

double shape_volume_error(const handoff::PipelineReport& r) {
  return std::abs(r.shape_volume - r.sph_core_volume) / r.sph_core_volume;
}

/// One row as JSON: the report of `gravel handoff --json` (the same keys and values; read and write
/// times 0, the table reads once and writes nothing) and the row's own keys.
std::string json_of(const Row& row) {
  BenchReport b;
  b.add("kind", row.kind).add("n_out_requested", row.n_out_requested);
  add_handoff_report(b, row.report);
  b.add("shape_volume_rel_error", shape_volume_error(row.report));
  return b.json();
}

double worst_material_ks(const handoff::PipelineReport& r) {
  double worst = 0.0;
  for (const handoff::MaterialReport& m : r.materials) worst = std::max(worst, m.ks_speed);
  return worst;
}

void print_header() {
  std::printf("%8s %8s %-7s | %7s %7s %7s | %8s %8s %8s | %5s %4s | %8s %6s | %6s %6s %6s %6s %6s %7s\n",
              "n_out", "got", "kind", "KS all", "KS mat", "KS core", "M_mat", "COM", "L_com", "dens", "ovl",
              "V err", "phi", "split", "shape", "aggr", "remap", "verify", "total");
  std::printf("%8s %8s %-7s | %7s %7s %7s | %8s %8s %8s | %5s %4s | %8s %6s |", "", "", "", "", "worst", "",
              "err", "shift", "err", "max", "", "", "");
  for (int k = 0; k < 5; ++k) std::printf(" %6s", "[s]");
  std::printf(" %7s\n", "[s]");
}

void print_row(const Row& row) {
  const handoff::PipelineReport& r = row.report;
  std::printf(
      "%8lld %8zu %-7s | %7.4f %7.4f %7.4f | %8.1e %8.1e %8.1e | %5.2f %4zu | %8.2e %6.4f | "
      "%6.2f %6.2f %6.2f %6.2f %6.2f %7.2f\n",
      static_cast<long long>(row.n_out_requested), r.n_out, row.kind.c_str(), r.ks_speed,
      worst_material_ks(r), r.ks_speed_core, r.material_mass_rel_error, r.com_shift,
      r.angular_momentum_com_rel_error, r.max_density_ratio, r.n_overlaps, shape_volume_error(r),
      r.packing_fraction, r.split_s, r.shape_s, r.aggregate_s, r.remap_s, r.verify_s, r.total_s);
  std::fflush(stdout);  // rows take seconds to minutes each: show them as they come
}

}  // namespace

int accuracy_handoff(Arguments& args, const parallel::Communicator& comm) {
  if (args.wants_help()) {
    if (comm.is_root()) std::fputs(kHelp, stdout);
    return 0;
  }
  const bool json = args.flag("--json");
  const auto overrides = args.options("--set");
  const std::vector<std::int64_t> counts = n_out_list(args.option("--n-out"));
  const std::vector<std::string> kinds = kind_list(args.option("--kinds"));
  const auto words = args.positional();
  if (words.size() != 1)
    throw UsageError("gravel accuracy handoff needs one CONFIG file (see gravel accuracy handoff --help).");
  const std::string& path = words[0];

  const config::Handoff base = cli::load_handoff_config(path, overrides, comm);

  Stopwatch clock;
  const io::SphState sph = io::read_sph(base.input, handoff::sph_read_options(base), comm);
  const double read_s = clock.seconds();
  if (!json && comm.is_root()) {
    std::printf("gravel accuracy handoff: %s, %zu SPH particles (read in %.2f s)\n", base.input.c_str(),
                sph.size(), read_s);
    print_header();
  }

  std::vector<Row> rows;
  std::vector<Skipped> skipped;  // rank 0 only
  for (const std::string& kind : kinds)
    for (const std::int64_t n_out : counts) {
      // The config as `gravel handoff --set handoff.aggregate.kind=K --set ...n_out=N` reads it.
      config::Handoff h = base;
      h.aggregate_kind = kind;
      h.n_core.reset();
      h.n_out = n_out;
      Row row{kind, n_out, {}};
      std::optional<std::string> skip_reason;  // set on rank 0 only, like row.report
      parallel::agree(comm, [&] {
        if (!comm.is_root()) return;
        try {
          row.report = handoff::run_pipeline(sph, handoff::pipeline_params(h)).report;
        } catch (const ConfigError& e) {
          // This row's parameters do not fit this input (n_out not above the ejecta count, a size limit
          // of the kind): the other rows are still worth having.
          skip_reason = e.what();
        } catch (const Error& e) {
          // Which row failed, then the stage's own sentence (which names the key or particle).
          throw Error("gravel accuracy handoff: kind " + kind + ", n_out " + std::to_string(n_out) + ": " +
                      e.what());
        }
      });
      if (skip_reason) {
        if (!json)
          std::printf("%8lld %8s %-6s | skipped: %s\n", static_cast<long long>(n_out), "-", kind.c_str(),
                      skip_reason->c_str());
        skipped.push_back({kind, n_out, *skip_reason});
        continue;
      }
      rows.push_back(row);
      if (!json && comm.is_root()) print_row(row);
    }
  parallel::agree(comm, [&] {
    if (comm.is_root() && rows.empty())
      throw ConfigError("gravel accuracy handoff: no row could be run; the first reason: " +
                        skipped.front().reason);
  });
  // Warnings, after the table (when nothing could run, the error above is the one sentence).
  for (const Skipped& k : skipped)
    std::fprintf(stderr, "gravel accuracy handoff: kind %s, n_out %lld skipped: %s\n", k.kind.c_str(),
                 static_cast<long long>(k.n_out_requested), k.reason.c_str());

  if (json && comm.is_root()) {
    BenchReport input;
    input.add("config", path).add("input", base.input).add("ranks", comm.size());
    input.add("n_sph", sph.size()).add("read_s", read_s);
    if (!rows.empty()) {
      input.add("n_core_sph", rows.front().report.n_core_sph)
          .add("n_ejecta_sph", rows.front().report.n_ejecta_sph);
      input.add("spacing", rows.front().report.spacing).add("alpha_radius", rows.front().report.alpha_radius);
    }
    // BenchReport writes flat objects: close it with the array of rows ourselves.
    std::string out = input.json();
    out.pop_back();
    out += ", \"rows\": [";
    for (std::size_t k = 0; k < rows.size(); ++k) out += (k ? ", " : "") + json_of(rows[k]);
    out += "], \"skipped\": [";
    for (std::size_t k = 0; k < skipped.size(); ++k) {
      BenchReport b;
      b.add("kind", skipped[k].kind)
          .add("n_out_requested", skipped[k].n_out_requested)
          .add("reason", skipped[k].reason);
      out += (k ? ", " : "") + b.json();
    }
    std::printf("%s]}\n", out.c_str());
  }
  return 0;
}

}  // namespace gravel::bench

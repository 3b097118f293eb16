#include <array>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "gravel/config/load.hpp"
#include "gravel/core/constants.hpp"
#include "gravel/core/error.hpp"
#include "gravel/ic/generate.hpp"
#include "gravel/ic/sph_impact.hpp"
#include "gravel/io/snapshot.hpp"
#include "gravel/io/sph_output.hpp"
#include "gravel/io/ss.hpp"
#include "gravel/parallel/agree.hpp"

namespace gravel::app {

namespace {

constexpr const char* kHelp = R"(usage: gravel ic KIND key=value ... -o FILE [--seed N]
       gravel ic sph-impact [--n N] [--seed N] [--style coherent|sparse] [--format miluphcuda|swift|text]
                            -o FILE

Generates initial conditions and writes them as a gravel HDF5 snapshot (FILE.h5, with an XDMF
sidecar for ParaView) or a pkdgrav .ss file (FILE.ss). The keys are those of the [initial] section:

  uniform_sphere  n, total_mass, radius, [particle_radius], [spin_period]
  plummer         n, total_mass, scale_radius, [particle_radius], [cutoff]
  kepler          primary_mass, secondary_mass, semi_major_axis, [eccentricity], [start], [particle_radius]
  sphere_cloud    n, radius, density, [packing_fraction], [velocity_dispersion], [spin_period]
                  (equal spheres that do not overlap, at random in a ball: settling and collision scenes)

Values may carry units: gravel ic plummer n=10000 total_mass="1e18 kg" scale_radius="5 km" -o p.h5
The particles are in the centre-of-mass frame and identical for any number of MPI ranks.

sph-impact writes a synthetic SPH end state of a cratering impact on a cratered, rotating 25 km target
(N particles, default 400000) for the handoff, in miluphcuda or SWIFT HDF5 (SI; SWIFT in cgs) or as a
text table (gzip-compressed if FILE ends in .gz). The default format is text for names ending in .txt,
.dat, .csv or .gz, else miluphcuda. --style chooses what it holds (default coherent, N >= 10000):
  coherent  what real end states hold: basalt with an iron inner core, impactor lining the crater,
            unequal masses (equal volumes), a compressed, damaged core; ejecta in curved sheets at
            material density that touch the core (20 %), three bound clumps (one touching the core,
            one 2.2 spacings from it, one farther out; 3 % each), 40 small coherent groups, and a
            sparse spray (5 %)
  sparse    one basalt body of equal masses; ejecta (5 %) all isolated particles in jets up to 1 km/s
            and a slow curtain, at least 1.3 spacings apart and 2.5 from the core
)";

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// "400000 SPH particles (263103 core, 136897 ejecta: 36000 in 3 clumps, ..., 20000 spray)"; for the sparse
/// style the line it always printed, without the list.
std::string describe(const ic::SphImpactState& impact) {
  using Kind = ic::SphComponent::Kind;
  const auto text = [](std::uint64_t v) { return std::to_string(v); };
  struct Tally {
    Kind kind;
    const char* name;
    std::uint64_t pieces = 0;
    std::uint64_t rows = 0;
  };
  std::array<Tally, 3> tallies{{{Kind::clump, "clumps"}, {Kind::sheet, "sheets"}, {Kind::group, "groups"}}};
  std::uint64_t spray = 0;
  for (const ic::SphComponent& c : impact.components) {
    if (c.kind == Kind::spray) spray += c.count;
    for (Tally& t : tallies)
      if (c.kind == t.kind) {
        ++t.pieces;
        t.rows += c.count;
      }
  }
  std::string pieces;
  for (const Tally& t : tallies)
    if (t.pieces > 0)
      pieces += (pieces.empty() ? "" : ", ") + text(t.rows) + " in " + text(t.pieces) + " " + t.name;
  std::string line = text(impact.n_core + impact.n_ejecta) + " SPH particles (" + text(impact.n_core) +
                     " core, " + text(impact.n_ejecta) + " ejecta";
  if (!pieces.empty()) line += ": " + pieces + ", " + text(spray) + " spray";
  return line + ")";
}

/// gravel ic sph-impact: generated and written on rank 0 (the writers are serial).
int sph_impact_command(const std::string& output, const std::optional<std::string>& n_text,
                       const std::optional<std::string>& seed_text,
                       const std::optional<std::string>& style_text,
                       const std::optional<std::string>& format_text, const parallel::Communicator& comm) {
  const auto number = [](const std::optional<std::string>& text, const char* option, std::uint64_t fallback) {
    if (!text) return fallback;
    std::size_t used = 0;
    unsigned long long value = 0;
    try {
      value = std::stoull(*text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != text->size() || text->front() == '-')
      throw UsageError(std::string("gravel ic sph-impact: ") + option + " needs a whole number, got \"" +
                       *text + "\".");
    return static_cast<std::uint64_t>(value);
  };
  ic::SphImpact parameters;
  parameters.n = number(n_text, "--n", parameters.n);
  const std::uint64_t seed = number(seed_text, "--seed", 1);
  const std::string style = style_text.value_or("coherent");
  if (style == "coherent")
    parameters.style = ic::SphImpactStyle::coherent;
  else if (style != "sparse")
    throw UsageError("gravel ic sph-impact: --style must be coherent or sparse, got \"" + style + "\".");
  bool text_name = false;
  for (const char* suffix : {".txt", ".dat", ".csv", ".gz"})
    text_name = text_name || ends_with(output, suffix);
  const std::string format = format_text.value_or(text_name ? "text" : "miluphcuda");
  if (format != "miluphcuda" && format != "swift" && format != "text")
    throw UsageError("gravel ic sph-impact: --format must be miluphcuda, swift or text, got \"" + format +
                     "\".");
  std::string summary;  // what was made, per kind of component
  parallel::agree(comm, [&] {
    if (!comm.is_root()) return;
    const ic::SphImpactState impact = ic::sph_impact(parameters, seed);
    summary = describe(impact);
    if (format == "miluphcuda")
      io::write_miluphcuda(output, impact.state);
    else if (format == "swift")
      io::write_swift(output, impact.state);
    else
      io::write_sph_text(output, impact.state);
  });
  if (comm.is_root()) std::printf("wrote %s to %s\n", summary.c_str(), output.c_str());
  return 0;
}

}  // namespace

int ic_command(Arguments& args, const parallel::Communicator& comm) {
  if (args.wants_help()) {
    if (comm.is_root()) std::fputs(kHelp, stdout);
    return 0;
  }
  const auto output = args.option("-o");
  const auto seed_text = args.option("--seed");
  const auto n_text = args.option("--n");
  const auto format_text = args.option("--format");
  const auto style_text = args.option("--style");
  auto words = args.positional();
  if (words.empty()) throw UsageError("gravel ic needs a KIND (see gravel ic --help).");
  if (!output) throw UsageError("gravel ic needs an output file: -o FILE.h5 or -o FILE.ss.");
  std::string kind = words[0];
  for (char& c : kind)
    if (c == '-') c = '_';
  if (kind == "sph_impact") {
    if (words.size() > 1)
      throw UsageError("gravel ic sph-impact takes no key=value words (see gravel ic --help).");
    return sph_impact_command(*output, n_text, seed_text, style_text, format_text, comm);
  }
  if (n_text || format_text || style_text)
    throw UsageError("gravel ic: --n, --style and --format are options of sph-impact only.");

  // The generator parameters go through the config reader, so they get the same units and checks.
  std::vector<std::string> overrides;
  for (std::size_t i = 1; i < words.size(); ++i) {
    if (words[i].find('=') == std::string::npos)
      throw UsageError("gravel ic: expected key=value, got \"" + words[i] + "\" (see gravel ic --help).");
    overrides.push_back("initial." + words[i]);
  }
  overrides.push_back("run.seed=" + seed_text.value_or("1"));
  const std::string text = "[run]\ndt = 1.0\nn_steps = 0\n[initial]\nkind = \"" + kind + "\"\n";
  config::Config c;
  parallel::agree(comm, [&] { c = config::parse(text, "gravel ic " + kind, overrides); });

  const auto particles = ic::generate(c.initial, constants::G, c.run.seed, comm);
  if (ends_with(*output, ".ss")) {
    io::write_ss(*output, particles, 0.0, comm);
  } else {
    io::SnapshotMeta meta;
    meta.run_name = "ic " + kind;
    meta.config_text = config::to_toml(c);
    io::write_snapshot(*output, particles, meta, comm);
  }
  const auto n = comm.sum<std::uint64_t>(particles.size());
  if (comm.is_root())
    std::printf("wrote %llu particles to %s\n", static_cast<unsigned long long>(n), output->c_str());
  return 0;
}

}  // namespace gravel::app

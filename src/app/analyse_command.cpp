#include <cmath>
#include <cstdio>
#include <string>

#include "commands.hpp"
#include "gravel/analysis/aggregates.hpp"
#include "gravel/core/constants.hpp"
#include "gravel/core/error.hpp"
#include "gravel/io/snapshot.hpp"
#include "gravel/parallel/agree.hpp"

namespace gravel::app {

namespace {

constexpr const char* kHelp = R"(usage: gravel analyse SNAPSHOT [--gap E] [--json]

The aggregates of a snapshot or checkpoint: spheres linked by touching (friends of friends within
R_i + R_j + E min(R_i, R_j); default E = 0.1), the heaviest first. Prints their count; for the largest
remnant its share of the mass, spin period, the semi-axes of the uniform ellipsoid of its principal
moments (a >= b >= c) and their ratios, its bulk density over that ellipsoid and its equivalent
diameter; the second largest's share; and the cumulative size-frequency distribution (equivalent
diameters, largest first). With --json, one JSON object: n_particles, n_aggregates, gap,
largest_fraction, second_fraction, spin_period_s, semi_axes_m, b_over_a, c_over_a, bulk_density_kg_m3,
equivalent_diameter_m, sizes_m. Read on rank 0 (the snapshot whole).
)";

}  // namespace

int analyse_command(Arguments& args, const parallel::Communicator& comm) {
  if (args.wants_help()) {
    if (comm.is_root()) std::fputs(kHelp, stdout);
    return 0;
  }
  const std::string gap_text = args.option("--gap").value_or("0.1");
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

  parallel::agree(comm, [&] {
    if (!comm.is_root()) return;
    const parallel::Communicator self(MPI_COMM_SELF);
    const particles::ParticleSet p = io::read_snapshot(files[0], self).particles;
    if (p.empty()) throw IoError(files[0] + " holds no particles.");
    const auto aggregates = analysis::find_aggregates(p, gap);
    double total = 0.0;
    for (const double m : p.mass) total += m;
    const analysis::Aggregate& lr = aggregates.front();
    const Vec3 s = lr.semi_axes;
    const double density = lr.mass / (4.0 / 3.0 * constants::pi * s[0] * s[1] * s[2]);
    const double second = aggregates.size() > 1 ? aggregates[1].mass / total : 0.0;
    const std::vector<double> sizes = analysis::cumulative_sizes(aggregates);
    if (json) {
      char buffer[32] = "null";  // JSON has no infinity: a body without spin has no period
      if (std::isfinite(lr.spin_period)) std::snprintf(buffer, sizeof buffer, "%.17g", lr.spin_period);
      const std::string period = buffer;
      std::printf(
          "{\"n_particles\": %zu, \"n_aggregates\": %zu, \"gap\": %.17g, \"largest_fraction\": %.17g, "
          "\"second_fraction\": %.17g, \"spin_period_s\": %s, \"semi_axes_m\": [%.17g, %.17g, %.17g], "
          "\"b_over_a\": %.17g, \"c_over_a\": %.17g, \"bulk_density_kg_m3\": %.17g, "
          "\"equivalent_diameter_m\": %.17g, \"sizes_m\": [",
          p.size(), aggregates.size(), gap, lr.mass / total, second, period.c_str(), s[0], s[1], s[2],
          s[1] / s[0], s[2] / s[0], density, lr.equivalent_diameter);
      for (std::size_t k = 0; k < sizes.size(); ++k) std::printf("%s%.17g", k ? ", " : "", sizes[k]);
      std::printf("]}\n");
      return;
    }
    std::printf("%s: %zu particles in %zu aggregates (gap %.3g of the smaller radius)\n", files[0].c_str(),
                p.size(), aggregates.size(), gap);
    std::printf(
        "largest remnant: %.6g of the mass (%zu spheres), spin period %.6g h, semi-axes %.4g %.4g %.4g m "
        "(b/a %.4f, c/a %.4f), bulk density %.5g kg/m^3 over that ellipsoid, equivalent diameter "
        "%.5g m\n",
        lr.mass / total, lr.members.size(), lr.spin_period / 3600.0, s[0], s[1], s[2], s[1] / s[0],
        s[2] / s[0], density, lr.equivalent_diameter);
    std::printf("second largest: %.6g of the mass\n", second);
    std::printf("cumulative sizes (equivalent diameter [m]: number at least as large):");
    for (std::size_t k = 0; k < sizes.size() && k < 20; ++k) std::printf(" %.4g:%zu", sizes[k], k + 1);
    std::printf(sizes.size() > 20 ? " ... (--json for all)\n" : "\n");
  });
  return 0;
}

}  // namespace gravel::app

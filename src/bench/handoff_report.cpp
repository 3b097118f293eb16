#include "gravel/bench/handoff_report.hpp"

#include <cstdio>

#include <algorithm>
#include <string>

namespace gravel::bench {

void add_handoff_report(BenchReport& out, const handoff::PipelineReport& r) {
  out.add("n_sph", r.n_sph).add("n_core_sph", r.n_core_sph).add("n_ejecta_sph", r.n_ejecta_sph);
  out.add("n_fragments", r.n_fragments).add("n_fragment_sph", r.n_fragment_sph);
  out.add("n_fallback_fragments", r.n_fallback_fragments).add("n_spray_sph", r.n_spray_sph);
  out.add("n_core", r.n_core).add("n_fragment", r.n_fragment).add("n_spray", r.n_spray);
  out.add("n_ejecta", r.n_ejecta).add("n_out", r.n_out);
  out.add("n_thinned", r.n_thinned).add("n_merges", r.n_merges);
  out.add("n_pushed", r.n_pushed).add("n_shrunk", r.n_shrunk);
  out.add("n_dropped_fragment", r.n_dropped_fragment).add("n_dropped_spray", r.n_dropped_spray);
  out.add("n_shifted_fragments", r.n_shifted_fragments);
  out.add("target_mass", r.target_mass);
  out.add("n_overlaps", r.n_overlaps).add("min_gap", r.min_gap);
  out.add("min_radius", r.min_radius).add("max_radius", r.max_radius).add("sphere_radius", r.sphere_radius);
  out.add("mass_rel_error", r.mass_rel_error).add("material_mass_rel_error", r.material_mass_rel_error);
  out.add("momentum_rel_error", r.momentum_rel_error).add("com_shift", r.com_shift);
  out.add("angular_momentum_com_rel_error", r.angular_momentum_com_rel_error);
  out.add("angular_momentum_rel_error", r.angular_momentum_rel_error);
  out.add("ks_speed", r.ks_speed).add("ks_speed_core", r.ks_speed_core);
  out.add("max_density_ratio", r.max_density_ratio);
  for (const handoff::MaterialReport& m : r.materials) {
    const std::string p = "material_" + std::to_string(m.id) + "_";
    out.add(p + "n_sph", m.n_sph).add(p + "n_out", m.n_out);
    out.add(p + "mass_rel_error", m.mass_rel_error).add(p + "ks_speed", m.ks_speed);
    out.add(p + "median_sph_density", m.median_sph_density).add(p + "max_density_ratio", m.max_density_ratio);
  }
  out.add("largest_body_mass_fraction", r.largest_body_mass_fraction);
  out.add("sph_largest_group_mass_fraction", r.sph_largest_group_mass_fraction);
  out.add("heaviest_sphere_mass_fraction", r.heaviest_sphere_mass_fraction);
  out.add("spectrum_top10_rel_error", r.spectrum_top10_rel_error);
  out.add("fragments_mass_rel_error", r.fragments_mass_rel_error);
  out.add("n_sph_groups", r.sph_group_masses.size()).add("n_bodies", r.body_masses.size());
  for (std::size_t k = 0; k < std::min<std::size_t>(10, r.sph_group_masses.size()); ++k) {
    out.add("spectrum_sph_" + std::to_string(k + 1), r.sph_group_masses[k]);
    out.add("spectrum_body_" + std::to_string(k + 1), k < r.body_masses.size() ? r.body_masses[k] : 0.0);
  }
  out.add("max_mass_correction", r.max_mass_correction).add("n_limited_corrections", r.n_limited_corrections);
  out.add("spacing", r.spacing).add("alpha_radius", r.alpha_radius);
  out.add("shape_volume", r.shape_volume).add("sph_core_volume", r.sph_core_volume);
  out.add("packing_fraction", r.packing_fraction);
  if (r.n_settled > 0) out.add("n_settled", r.n_settled).add("settle_s", r.settle_s);
  out.add("split_iterations", r.split_iterations).add("split_converged", r.split_converged ? 1 : 0);
  out.add("remap_fallbacks", r.remap_fallbacks);
  out.add("read_s", r.read_s).add("split_s", r.split_s).add("shape_s", r.shape_s);
  out.add("aggregate_s", r.aggregate_s).add("remap_s", r.remap_s).add("ejecta_s", r.ejecta_s);
  out.add("verify_s", r.verify_s).add("write_s", r.write_s).add("total_s", r.total_s);
}

void print_handoff_spectrum(const handoff::PipelineReport& r) {
  double total = 0.0;
  for (const double m : r.sph_group_masses) total += m;
  std::printf(
      "fragment spectrum, heaviest first: SPH groups (the core, the friends-of-friends groups of the rest) "
      "against output bodies (spheres by the group they came from)\n");
  std::printf("  %3s  %14s %9s  %14s %9s  %9s\n", "#", "SPH group [kg]", "share", "body [kg]", "share",
              "diff");
  for (std::size_t k = 0; k < std::min<std::size_t>(10, r.sph_group_masses.size()); ++k) {
    const double g = r.sph_group_masses[k], b = k < r.body_masses.size() ? r.body_masses[k] : 0.0;
    std::printf("  %3zu  %14.6e %8.4f%%  %14.6e %8.4f%%  %+8.2e\n", k + 1, g, 100.0 * g / total, b,
                100.0 * b / total, (b - g) / g);
  }
}

}  // namespace gravel::bench

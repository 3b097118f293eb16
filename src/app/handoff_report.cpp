#include "handoff_report.hpp"

namespace gravel::app {

void add_handoff_report(BenchReport& out, const handoff::PipelineReport& r) {
  out.add("n_sph", r.n_sph).add("n_core_sph", r.n_core_sph).add("n_ejecta_sph", r.n_ejecta_sph);
  out.add("n_core", r.n_core).add("n_ejecta", r.n_ejecta).add("n_out", r.n_out);
  out.add("n_merges", r.n_merges).add("n_absorbed", r.n_absorbed);
  out.add("n_overlaps", r.n_overlaps).add("min_gap", r.min_gap);
  out.add("min_radius", r.min_radius).add("max_radius", r.max_radius);
  out.add("mass_rel_error", r.mass_rel_error).add("momentum_rel_error", r.momentum_rel_error);
  out.add("angular_momentum_rel_error", r.angular_momentum_rel_error);
  out.add("ks_speed", r.ks_speed).add("ks_speed_core", r.ks_speed_core);
  out.add("spacing", r.spacing).add("alpha_radius", r.alpha_radius);
  out.add("shape_volume", r.shape_volume).add("sph_core_volume", r.sph_core_volume);
  out.add("packing_fraction", r.packing_fraction).add("particle_density", r.particle_density);
  out.add("split_iterations", r.split_iterations).add("split_converged", r.split_converged ? 1 : 0);
  out.add("remap_fallbacks", r.remap_fallbacks);
  out.add("read_s", r.read_s).add("split_s", r.split_s).add("shape_s", r.shape_s);
  out.add("aggregate_s", r.aggregate_s).add("remap_s", r.remap_s).add("ejecta_s", r.ejecta_s);
  out.add("verify_s", r.verify_s).add("write_s", r.write_s).add("total_s", r.total_s);
}

}  // namespace gravel::app

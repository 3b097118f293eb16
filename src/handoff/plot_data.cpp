// handoff: the SPH input and the pipeline's output as the plots' tables.
#include "gravel/handoff/plot_data.hpp"

#include <cmath>
#include <numbers>

namespace gravel::handoff {

io::HandoffPlotData plot_data(const particles::SphState& sph, const PipelineResult& result) {
  io::HandoffPlotData data;
  const PipelineReport& r = result.report;
  data.frame_velocity = result.frame_velocity;
  data.ks_speed = r.ks_speed;
  data.ks_speed_core = r.ks_speed_core;
  for (const MaterialReport& m : r.materials) {
    data.material_ids.push_back(m.id);
    data.material_ks.push_back(m.ks_speed);
  }
  data.sph_group_masses = r.sph_group_masses;
  data.body_masses = r.body_masses;
  data.source = sph.source;

  io::HandoffPlotSample& in = data.input;
  in.position = sph.position;
  in.mass = sph.mass;
  in.is_core = result.sph_is_core;
  in.material = sph.material;
  in.speed.resize(sph.size());
  in.radius.resize(sph.size());
  for (std::size_t i = 0; i < sph.size(); ++i) {
    // The same expression as the pipeline's, so the data file's speeds give its KS distance exactly.
    in.speed[i] = (sph.velocity[i] - result.frame_velocity).norm();
    in.radius[i] = std::cbrt(3.0 * sph.mass[i] / (4.0 * std::numbers::pi * sph.density[i]));
  }

  const particles::ParticleSet& p = result.particles;
  io::HandoffPlotSample& out = data.output;
  out.position = p.position;
  out.mass = p.mass;
  out.radius = p.radius;
  out.material = p.color;
  out.speed.resize(p.size());
  out.is_core.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    out.speed[i] = (p.velocity[i] - result.frame_velocity).norm();
    out.is_core[i] = p.id[i] < result.report.n_core ? 1 : 0;
  }
  return data;
}

}  // namespace gravel::handoff

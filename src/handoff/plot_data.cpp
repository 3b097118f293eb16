// handoff: the SPH input and the pipeline's output as the plots' tables.
#include "gravel/handoff/plot_data.hpp"

#include <cmath>
#include <numbers>

namespace gravel::handoff {

io::HandoffPlotData plot_data(const ic::SphState& sph, const PipelineResult& result) {
  io::HandoffPlotData data;
  data.core_velocity = result.core_velocity;
  data.ks_speed = result.report.ks_speed;
  data.ks_speed_core = result.report.ks_speed_core;
  data.source = sph.source;

  io::HandoffPlotSample& in = data.input;
  in.position = sph.position;
  in.mass = sph.mass;
  in.is_core = result.sph_is_core;
  in.speed.resize(sph.size());
  in.radius.resize(sph.size());
  for (std::size_t i = 0; i < sph.size(); ++i) {
    // The same expression as the pipeline's, so the data file's speeds give its KS distance exactly.
    in.speed[i] = (sph.velocity[i] - result.core_velocity).norm();
    in.radius[i] = std::cbrt(3.0 * sph.mass[i] / (4.0 * std::numbers::pi * sph.density[i]));
  }

  const particles::ParticleSet& p = result.particles;
  io::HandoffPlotSample& out = data.output;
  out.position = p.position;
  out.mass = p.mass;
  out.radius = p.radius;
  out.speed.resize(p.size());
  out.is_core.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    out.speed[i] = (p.velocity[i] - result.core_velocity).norm();
    out.is_core[i] = p.id[i] < result.report.n_core ? 1 : 0;
  }
  return data;
}

}  // namespace gravel::handoff

// handoff: the config's [handoff] section as the stages' parameters, and how to read its SPH file.
#include <cstdint>

#include "gravel/handoff/pipeline.hpp"

namespace gravel::handoff {

PipelineParams pipeline_params(const config::Handoff& h) {
  PipelineParams p;
  p.split.scale =
      h.split_scale == "smoothing_length" ? LinkingScale::smoothing_length : LinkingScale::spacing;
  p.split.linking_factor = h.linking_factor;
  p.split.rule = h.split_rule == "add_only" ? BoundnessRule::add_only : BoundnessRule::add_remove;
  p.split.connected_only = h.connected_only;
  p.split.density_fraction = h.density_fraction;
  p.split.reference_density = h.reference_density;
  p.split.max_damage = h.max_damage;
  p.alpha_multiple = h.alpha_multiple;
  p.aggregate.kind = h.aggregate_kind == "random"    ? AggregateKind::random
                     : h.aggregate_kind == "settled" ? AggregateKind::settled
                                                     : AggregateKind::hcp;
  p.aggregate.settle.mu_s = h.settle_mu_s;
  p.aggregate.settle.mu_r = h.settle_mu_r;
  p.aggregate.settle.eps_n = p.aggregate.settle.eps_t = h.settle_eps_n;
  p.aggregate.settle.max_steps = h.settle_max_steps;
  p.aggregate.settle_max_n = h.settle_max_n;
  p.aggregate.packing_fraction = h.packing_fraction;
  p.aggregate.density_rule =
      h.density_rule == "grain_density" ? BulkDensityRule::grain_density : BulkDensityRule::mass_consistent;
  p.aggregate.grain_density = h.grain_density;
  p.n_core = h.n_core.value_or(0);
  p.n_out = h.n_out.value_or(0);
  p.remap.interpolation = h.interpolation == "nearest"  ? VelocityInterpolation::nearest
                          : h.interpolation == "linear" ? VelocityInterpolation::linear
                                                        : VelocityInterpolation::shepard;
  p.remap.spin = h.spins == "curl" ? SpinEstimate::curl : SpinEstimate::none;
  p.remap.n_neighbours = static_cast<int>(h.neighbours);
  p.remap.kernel_support = h.kernel_support;
  p.min_fragment_sph = static_cast<std::size_t>(h.min_fragment_sph);
  p.thin = h.spray_thin == "always"  ? SprayThinning::always
           : h.spray_thin == "never" ? SprayThinning::never
                                     : SprayThinning::automatic;
  p.spray_density = h.spray_density;
  p.seed = h.seed;
  return p;
}

io::SphReadOptions sph_read_options(const config::Handoff& h) {
  io::SphReadOptions o;
  o.format = io::sph_format_from_name(h.format).value_or(io::SphFormat::automatic);
  o.units = {h.length_unit, h.mass_unit, h.time_unit};
  if (h.columns) {
    const auto& c = *h.columns;
    const auto u = [](std::int64_t k) { return static_cast<std::size_t>(k); };
    io::SphColumnNumbers n;
    n.x = u(c.x), n.y = u(c.y), n.z = u(c.z), n.vx = u(c.vx), n.vy = u(c.vy), n.vz = u(c.vz);
    n.mass = u(c.mass), n.density = u(c.density), n.smoothing_length = u(c.smoothing_length);
    if (c.material) n.material = u(*c.material);
    if (c.damage) n.damage = u(*c.damage);
    o.columns = n;
  }
  return o;
}

}  // namespace gravel::handoff

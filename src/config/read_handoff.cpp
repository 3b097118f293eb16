// config: [handoff] — the SPH file and the choices of every handoff stage (docs/handoff.md).
#include <string>

#include "readers.hpp"

namespace gravel::config {
namespace {

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void read_columns(Section& c, Handoff& h) {
  constexpr const Table& K = keys::handoff_columns;
  HandoffColumns k;
  k.x = c.integer(K["x"]), k.y = c.integer(K["y"]), k.z = c.integer(K["z"]);
  k.vx = c.integer(K["vx"]), k.vy = c.integer(K["vy"]), k.vz = c.integer(K["vz"]);
  k.mass = c.integer(K["mass"]);
  k.density = c.integer(K["density"]);
  k.smoothing_length = c.integer(K["smoothing_length"]);
  k.material = c.optional_integer(K["material"]);
  k.damage = c.optional_integer(K["damage"]);
  c.reject_unknown_keys();
  h.columns = k;
}

void read_split(Section& s, Handoff& h) {
  constexpr const Table& K = keys::handoff_split;
  h.split_scale = s.choice(K["scale"]);
  h.linking_factor = s.number(K["linking_factor"]);
  h.split_rule = s.choice(K["rule"]);
  h.connected_only = s.boolean(K["connected_only"]);
  h.density_fraction = s.number(K["density_fraction"]);
  h.reference_density = s.quantity(K["reference_density"]);
  h.max_damage = s.number(K["max_damage"]);
  h.min_fragment_sph = s.integer(K["min_fragment_sph"]);
  s.reject_unknown_keys();
}

void read_shape(Section& s, Handoff& h) {
  constexpr const Table& K = keys::handoff_shape;
  h.alpha_multiple = s.number(K["alpha_multiple"]);
  h.shape_out = s.text(K["out"]);
  if (!h.shape_out.empty() && !ends_with(h.shape_out, ".off") && !ends_with(h.shape_out, ".ply"))
    s.fail("out", "must end in .off or .ply, got \"" + h.shape_out + "\"");
  s.reject_unknown_keys();
}

void read_aggregate(Section& s, Handoff& h) {
  constexpr const Table& K = keys::handoff_aggregate;
  h.aggregate_kind = s.choice(K["kind"]);
  h.n_core = s.optional_integer(K["n_core"]);
  h.n_out = s.optional_integer(K["n_out"]);
  if (h.n_core && h.n_out) s.fail("n_out", "contradicts handoff.aggregate.n_core: give one of them");
  if (!h.n_core && !h.n_out)
    s.fail("n_out", "is required: the number of particles wanted (or n_core, the number in the core)");
  forbid_unless(s, "packing_fraction", h.aggregate_kind == "random",
                "handoff.aggregate.kind is not \"random\"");
  h.packing_fraction = s.number(K["packing_fraction"]);
  const bool settled = h.aggregate_kind == "settled";
  for (const char* key : {"mu_s", "mu_r", "eps_n", "settle_max_n", "settle_max_steps"})
    forbid_unless(s, key, settled, "handoff.aggregate.kind is not \"settled\"");
  if (settled) {
    h.settle_mu_s = s.number(K["mu_s"]);
    h.settle_mu_r = s.number(K["mu_r"]);
    h.settle_eps_n = s.number(K["eps_n"]);
    h.settle_max_n = s.integer(K["settle_max_n"]);
    h.settle_max_steps = s.integer(K["settle_max_steps"]);
  }
  h.density_rule = s.choice(K["density_rule"]);
  forbid_unless(s, "grain_density", h.density_rule == "grain_density",
                "handoff.aggregate.density_rule is not \"grain_density\"");
  if (h.density_rule == "grain_density") h.grain_density = s.quantity(K["grain_density"]);
  s.reject_unknown_keys();
}

void read_remap(Section& s, Handoff& h) {
  constexpr const Table& K = keys::handoff_remap;
  h.interpolation = s.choice(K["interpolation"]);
  h.neighbours = s.integer(K["neighbours"]);
  h.kernel_support = s.number(K["kernel_support"]);
  h.spins = s.choice(K["spins"]);
  s.reject_unknown_keys();
}

}  // namespace

void read_handoff(Section& s, Handoff& h) {
  constexpr const Table& K = keys::handoff;
  h.input = s.text(K["input"]);
  if (h.input.empty()) s.fail("input", "must name the SPH file");
  h.format = s.choice(K["format"]);
  h.seed = static_cast<std::uint64_t>(s.integer(K["seed"]));
  h.plot_dir = s.text(K["plot_dir"]);  // `gravel handoff --plot DIR` overrides it
  Section u = s.sub(keys::handoff_units);
  h.length_unit = u.quantity(keys::handoff_units["length"]);
  h.mass_unit = u.quantity(keys::handoff_units["mass"]);
  h.time_unit = u.quantity(keys::handoff_units["time"]);
  u.reject_unknown_keys();
  Section c = s.sub(keys::handoff_columns);
  if (c.present()) {
    if (h.format != "text" && h.format != "auto")
      s.fail("columns", "is given but handoff.format = \"" + h.format + "\" (columns are for text tables)");
    read_columns(c, h);
  }
  Section split = s.sub(keys::handoff_split);
  read_split(split, h);
  Section shape = s.sub(keys::handoff_shape);
  read_shape(shape, h);
  Section aggregate = s.sub(keys::handoff_aggregate);
  if (!aggregate.present())
    aggregate.fail("n_out", "is required: add a [handoff.aggregate] section with n_out (or n_core)");
  read_aggregate(aggregate, h);
  Section remap = s.sub(keys::handoff_remap);
  read_remap(remap, h);
  Section spray = s.sub(keys::handoff_spray);
  h.spray_density = spray.optional_quantity(keys::handoff_spray["density"]);
  h.spray_thin = spray.choice(keys::handoff_spray["thin"]);
  spray.reject_unknown_keys();
}

}  // namespace gravel::config

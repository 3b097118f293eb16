// config: [handoff] — the SPH file and the choices of every handoff stage (docs/handoff.md).
#include <string>

#include "gravel/core/strings.hpp"
#include "readers.hpp"

namespace gravel::config {
namespace {

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

double positive(Section& s, std::string_view key, units::Dimension d, double fallback) {
  const double v = s.quantity(key, d, fallback);
  if (!(v > 0.0)) s.fail(key, "must be > 0, got " + with_unit(v, d));
  return v;
}

std::int64_t column(Section& s, std::string_view key, std::int64_t fallback) {
  const std::int64_t c = s.integer(key, fallback);
  if (c < 0) s.fail(key, "must be a column number >= 0 (the first column is 0), got " + std::to_string(c));
  return c;
}

void read_columns(Section& c, Handoff& h) {
  HandoffColumns k;
  k.x = column(c, "x", k.x), k.y = column(c, "y", k.y), k.z = column(c, "z", k.z);
  k.vx = column(c, "vx", k.vx), k.vy = column(c, "vy", k.vy), k.vz = column(c, "vz", k.vz);
  k.mass = column(c, "mass", k.mass);
  k.density = column(c, "density", k.density);
  k.smoothing_length = column(c, "smoothing_length", k.smoothing_length);
  if (c.has("material"))
    k.material = column(c, "material", 0);
  else
    c.allow("material");
  if (c.has("damage"))
    k.damage = column(c, "damage", 0);
  else
    c.allow("damage");
  c.reject_unknown_keys();
  h.columns = k;
}

void read_split(Section& s, Handoff& h) {
  h.split_scale = s.choice("scale", {"spacing", "smoothing_length"}, h.split_scale);
  h.linking_factor = s.number("linking_factor", h.linking_factor);
  if (!(h.linking_factor > 0.0))
    s.fail("linking_factor", "must be > 0, got " + format_double(h.linking_factor));
  h.split_rule = s.choice("rule", {"add_remove", "add_only"}, h.split_rule);
  h.connected_only = s.boolean("connected_only", h.connected_only);
  h.density_fraction = s.number("density_fraction", h.density_fraction);
  if (!(h.density_fraction >= 0.0 && h.density_fraction < 1.0))
    s.fail("density_fraction",
           "must be in [0, 1) (0 = no density threshold), got " + format_double(h.density_fraction));
  h.reference_density = s.quantity("reference_density", units::density, h.reference_density);
  if (!(h.reference_density >= 0.0))
    s.fail("reference_density", "must be >= 0 (0 = the median SPH density), got " +
                                    with_unit(h.reference_density, units::density));
  h.max_damage = s.number("max_damage", h.max_damage);
  if (!(h.max_damage > 0.0))
    s.fail("max_damage", "must be > 0 (>= 1 = no damage threshold), got " + format_double(h.max_damage));
  h.min_fragment_sph = s.integer("min_fragment_sph", h.min_fragment_sph);
  if (h.min_fragment_sph < 4)
    s.fail("min_fragment_sph", "must be >= 4 (a shape needs four points not in a plane), got " +
                                   std::to_string(h.min_fragment_sph));
  s.reject_unknown_keys();
}

void read_shape(Section& s, Handoff& h) {
  h.alpha_multiple = s.number("alpha_multiple", h.alpha_multiple);
  if (!(h.alpha_multiple > 0.0))
    s.fail("alpha_multiple",
           "must be > 0 (alpha radius in SPH spacings, 1.5-3 usual), got " + format_double(h.alpha_multiple));
  h.shape_out = s.text("out", "");
  if (!h.shape_out.empty() && !ends_with(h.shape_out, ".off") && !ends_with(h.shape_out, ".ply"))
    s.fail("out", "must end in .off or .ply, got \"" + h.shape_out + "\"");
  s.reject_unknown_keys();
}

void read_aggregate(Section& s, Handoff& h) {
  h.aggregate_kind = s.choice("kind", {"hcp", "random", "settled"}, h.aggregate_kind);
  h.n_core = s.optional_integer("n_core");
  h.n_out = s.optional_integer("n_out");
  if (h.n_core && h.n_out) s.fail("n_out", "contradicts handoff.aggregate.n_core: give one of them");
  if (!h.n_core && !h.n_out)
    s.fail("n_out", "is required: the number of particles wanted (or n_core, the number in the core)");
  if (h.n_core && *h.n_core < 1) s.fail("n_core", "must be >= 1, got " + std::to_string(*h.n_core));
  if (h.n_out && *h.n_out < 1) s.fail("n_out", "must be >= 1, got " + std::to_string(*h.n_out));
  forbid_unless(s, "packing_fraction", h.aggregate_kind == "random",
                "handoff.aggregate.kind is not \"random\"");
  h.packing_fraction = s.number("packing_fraction", h.packing_fraction);
  if (!(h.packing_fraction > 0.0 && h.packing_fraction < 0.7))
    s.fail("packing_fraction",
           "must be in (0, 0.7) (equal spheres jam near 0.64), got " + format_double(h.packing_fraction));
  const bool settled = h.aggregate_kind == "settled";
  for (const char* key : {"mu_s", "mu_r", "eps_n", "settle_max_n", "settle_max_steps"})
    forbid_unless(s, key, settled, "handoff.aggregate.kind is not \"settled\"");
  if (settled) {
    h.settle_mu_s = s.number("mu_s", h.settle_mu_s);
    if (!(h.settle_mu_s >= 0.0))
      s.fail("mu_s", "must be >= 0 (static friction of the settling), got " + format_double(h.settle_mu_s));
    h.settle_mu_r = s.number("mu_r", h.settle_mu_r);
    if (!(h.settle_mu_r >= 0.0))
      s.fail("mu_r", "must be >= 0 (rolling friction of the settling), got " + format_double(h.settle_mu_r));
    h.settle_eps_n = s.number("eps_n", h.settle_eps_n);
    if (!(h.settle_eps_n > 0.0 && h.settle_eps_n <= 1.0))
      s.fail("eps_n",
             "must be in (0, 1] (normal restitution of the settling), got " + format_double(h.settle_eps_n));
    h.settle_max_n = s.integer("settle_max_n", h.settle_max_n);
    if (h.settle_max_n < 100) s.fail("settle_max_n", "must be >= 100, got " + std::to_string(h.settle_max_n));
    h.settle_max_steps = s.integer("settle_max_steps", h.settle_max_steps);
    if (h.settle_max_steps < 1)
      s.fail("settle_max_steps", "must be >= 1, got " + std::to_string(h.settle_max_steps));
  }
  h.density_rule = s.choice("density_rule", {"mass_consistent", "grain_density"}, h.density_rule);
  forbid_unless(s, "grain_density", h.density_rule == "grain_density",
                "handoff.aggregate.density_rule is not \"grain_density\"");
  if (h.density_rule == "grain_density") {
    h.grain_density = s.quantity("grain_density", units::density, std::nullopt);
    if (!(h.grain_density > 0.0))
      s.fail("grain_density", "must be > 0, got " + with_unit(h.grain_density, units::density));
  }
  s.reject_unknown_keys();
}

void read_remap(Section& s, Handoff& h) {
  h.interpolation = s.choice("interpolation", {"nearest", "shepard", "linear"}, h.interpolation);
  h.neighbours = s.integer("neighbours", h.neighbours);
  if (h.neighbours < 4) s.fail("neighbours", "must be >= 4, got " + std::to_string(h.neighbours));
  h.kernel_support = s.number("kernel_support", h.kernel_support);
  if (!(h.kernel_support > 0.0))
    s.fail("kernel_support",
           "must be > 0 (smoothing lengths; 2 for Monaghan's h), got " + format_double(h.kernel_support));
  h.spins = s.choice("spins", {"none", "curl"}, h.spins);
  s.reject_unknown_keys();
}

}  // namespace

void read_handoff(Section& s, Handoff& h) {
  h.input = s.text("input", std::nullopt);
  if (h.input.empty()) s.fail("input", "must name the SPH file");
  h.format = s.choice("format", {"auto", "miluphcuda", "swift", "gadget", "text"}, h.format);
  const std::int64_t seed = s.integer("seed", 1);
  if (seed < 0) s.fail("seed", "must be >= 0, got " + std::to_string(seed));
  h.seed = static_cast<std::uint64_t>(seed);
  h.plot_dir = s.text("plot_dir", "");  // `gravel handoff --plot DIR` overrides it
  Section u = s.sub("units");
  h.length_unit = positive(u, "length", units::length, 1.0);
  h.mass_unit = positive(u, "mass", units::mass, 1.0);
  h.time_unit = positive(u, "time", units::time, 1.0);
  u.reject_unknown_keys();
  Section c = s.sub("columns");
  if (c.present()) {
    if (h.format != "text" && h.format != "auto")
      s.fail("columns", "is given but handoff.format = \"" + h.format + "\" (columns are for text tables)");
    read_columns(c, h);
  }
  Section split = s.sub("split");
  read_split(split, h);
  Section shape = s.sub("shape");
  read_shape(shape, h);
  Section aggregate = s.sub("aggregate");
  if (!aggregate.present())
    aggregate.fail("n_out", "is required: add a [handoff.aggregate] section with n_out (or n_core)");
  read_aggregate(aggregate, h);
  Section remap = s.sub("remap");
  read_remap(remap, h);
  Section spray = s.sub("spray");
  h.spray_density = spray.optional_quantity("density", units::density);
  if (h.spray_density && !(*h.spray_density > 0.0))
    spray.fail("density", "must be > 0 (or absent: each material's density), got " +
                              with_unit(*h.spray_density, units::density));
  h.spray_thin = spray.choice("thin", {"auto", "always", "never"}, h.spray_thin);
  spray.reject_unknown_keys();
}

}  // namespace gravel::config

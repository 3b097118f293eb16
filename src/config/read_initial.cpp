#include "readers.hpp"

#include <algorithm>
#include <cmath>
#include <string_view>
#include <vector>

#include "gravel/core/strings.hpp"

namespace gravel::config {
namespace {

std::int64_t particle_count(Section& s) {
  const std::int64_t n = s.integer("n", std::nullopt);
  if (n < 1) s.fail("n", "must be >= 1, got " + std::to_string(n));
  return n;
}

double positive(Section& s, std::string_view key, units::Dimension d, std::optional<double> fallback = {}) {
  const double v = s.quantity(key, d, fallback);
  if (!(v > 0.0)) s.fail(key, "must be > 0, got " + with_unit(v, d));
  return v;
}

struct KindKeys {
  const char* kind;
  std::vector<std::string_view> keys;
};

// The keys of each kind, so that a key of another kind is refused naming that kind (scale_radius with
// kind = "uniform_sphere" is a mix-up, not a typo). Keep in step with the readers below.
const std::vector<KindKeys>& kind_keys() {
  static const std::vector<KindKeys> table = {
      {"uniform_sphere", {"n", "total_mass", "radius", "particle_radius", "spin_period"}},
      {"plummer", {"n", "total_mass", "scale_radius", "particle_radius", "cutoff"}},
      {"kepler",
       {"primary_mass", "secondary_mass", "semi_major_axis", "eccentricity", "start", "particle_radius"}},
      {"sphere_cloud", {"n", "radius", "density", "packing_fraction", "velocity_dispersion", "spin_period"}},
      {"snapshot", {"file"}},
      {"ss", {"file"}},
      {"handoff", {}},
  };
  return table;
}

void reject_keys_of_other_kinds(const Section& s, const std::string& kind) {
  const auto belongs = [](const KindKeys& k, std::string_view key) {
    return std::find(k.keys.begin(), k.keys.end(), key) != k.keys.end();
  };
  const auto& table = kind_keys();
  const auto own =
      std::find_if(table.begin(), table.end(), [&](const KindKeys& k) { return k.kind == kind; });
  for (const auto& other : table) {
    for (std::string_view key : other.keys) {
      if (belongs(*own, key) || !s.has(key)) continue;
      std::vector<std::string> owners;
      for (const auto& k : table)
        if (belongs(k, key)) owners.push_back(std::string("\"") + k.kind + "\"");
      s.fail(key, "belongs to initial.kind = " + join(owners, " or ") + ", not to kind = \"" + kind + "\"");
    }
  }
}

}  // namespace

void read_initial(Section& s, Initial& initial) {
  std::vector<std::string> kinds;
  for (const auto& k : kind_keys()) kinds.emplace_back(k.kind);
  if (!s.present())
    s.fail("kind", "is required: add an [initial] section with kind = one of \"" + join(kinds, "\", \"") +
                       "\" to say where the particles come from");
  const std::string kind = s.choice("kind", kinds, std::nullopt);
  reject_keys_of_other_kinds(s, kind);

  if (kind == "uniform_sphere") {
    UniformSphere p;
    p.n = particle_count(s);
    p.total_mass = positive(s, "total_mass", units::mass);
    p.radius = positive(s, "radius", units::length);
    // Default: the particles fill 1 % of the sphere's volume (a small softening for a cold collapse).
    const double filling = std::cbrt(0.01 / static_cast<double>(p.n));
    p.particle_radius = positive(s, "particle_radius", units::length, p.radius * filling);
    p.spin_period = s.optional_quantity("spin_period", units::time);
    if (p.spin_period && !(*p.spin_period > 0.0))
      s.fail("spin_period", "must be > 0, got " + with_unit(*p.spin_period, units::time));
    initial = p;
  } else if (kind == "plummer") {
    Plummer p;
    p.n = particle_count(s);
    p.total_mass = positive(s, "total_mass", units::mass);
    p.scale_radius = positive(s, "scale_radius", units::length);
    p.particle_radius = positive(s, "particle_radius", units::length, 1e-3 * p.scale_radius);
    p.cutoff = s.number("cutoff", 10.0);
    if (!(p.cutoff > 1.0)) s.fail("cutoff", "must be > 1 (scale radii), got " + format_double(p.cutoff));
    initial = p;
  } else if (kind == "kepler") {
    Kepler p;
    p.primary_mass = positive(s, "primary_mass", units::mass);
    p.secondary_mass = positive(s, "secondary_mass", units::mass);
    p.semi_major_axis = positive(s, "semi_major_axis", units::length);
    p.eccentricity = s.number("eccentricity", 0.0);
    if (!(p.eccentricity >= 0.0 && p.eccentricity < 1.0))
      s.fail("eccentricity", "must be in [0, 1) for a bound orbit, got " + format_double(p.eccentricity));
    p.start_at_apocentre = s.choice("start", {"pericentre", "apocentre"}, "pericentre") == "apocentre";
    p.particle_radius = s.quantity("particle_radius", units::length, 0.0);
    if (p.particle_radius < 0.0)
      s.fail("particle_radius",
             "must be >= 0 (0: point masses), got " + with_unit(p.particle_radius, units::length));
    const double pericentre = p.semi_major_axis * (1.0 - p.eccentricity);
    if (2.0 * p.particle_radius >= pericentre)
      s.fail("particle_radius", "makes the two bodies touch at pericentre (2 R >= a (1 - e))");
    initial = p;
  } else if (kind == "sphere_cloud") {
    SphereCloud p;
    p.n = particle_count(s);
    p.radius = positive(s, "radius", units::length);
    p.density = positive(s, "density", units::density);
    p.packing_fraction = s.number("packing_fraction", 0.2);
    if (!(p.packing_fraction > 0.0 && p.packing_fraction <= 0.6))
      s.fail("packing_fraction", "must be in (0, 0.6] (a random packing jams near 0.64), got " +
                                     format_double(p.packing_fraction));
    p.velocity_dispersion = s.quantity("velocity_dispersion", units::speed, 0.0);
    if (!(p.velocity_dispersion >= 0.0))
      s.fail("velocity_dispersion", "must be >= 0, got " + with_unit(p.velocity_dispersion, units::speed));
    p.spin_period = s.optional_quantity("spin_period", units::time);
    if (p.spin_period && !(*p.spin_period > 0.0))
      s.fail("spin_period", "must be > 0, got " + with_unit(*p.spin_period, units::time));
    initial = p;
  } else if (kind == "snapshot") {
    initial = SnapshotFile{s.text("file", std::nullopt)};
  } else if (kind == "handoff") {
    initial = FromHandoff{};  // load.cpp checks that [handoff] is there
  } else {
    initial = SsFile{s.text("file", std::nullopt)};
  }
}

}  // namespace gravel::config

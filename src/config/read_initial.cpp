#include <cmath>
#include <numbers>
#include <string_view>
#include <vector>

#include "gravel/core/strings.hpp"
#include "readers.hpp"

namespace gravel::config {
namespace {

/// The table of an initial.kind (keys::initial_kinds is in the order of the kind's options).
const Table& kind_table(std::string_view kind) {
  const std::vector<std::string> kinds = options_of(keys::initial["kind"]);
  for (std::size_t k = 0; k < kinds.size(); ++k)
    if (kinds[k] == kind) return keys::initial_kinds[k];
  throw std::logic_error("config: initial.kind \"" + std::string(kind) + "\" has no table");
}

// A key of another kind is refused naming that kind (scale_radius with kind = "uniform_sphere" is a
// mix-up, not a typo).
void reject_keys_of_other_kinds(const Section& s, const std::string& kind) {
  const std::vector<std::string> kinds = options_of(keys::initial["kind"]);
  const Table& own = kind_table(kind);
  for (const Table& other : keys::initial_kinds) {
    for (const KeySpec& key : other.keys) {
      if (own.find(key.name) || !s.has(key.name)) continue;
      std::vector<std::string> owners;
      for (std::size_t k = 0; k < kinds.size(); ++k)
        if (keys::initial_kinds[k].find(key.name)) owners.push_back("\"" + kinds[k] + "\"");
      s.fail(key.name,
             "belongs to initial.kind = " + join(owners, " or ") + ", not to kind = \"" + kind + "\"");
    }
  }
}

void read(Section& s, UniformSphere& p) {
  constexpr const Table& K = keys::uniform_sphere;
  p.n = s.integer(K["n"]);
  p.total_mass = s.quantity(K["total_mass"]);
  p.radius = s.quantity(K["radius"]);
  // Derived: the particles fill 1 % of the sphere's volume (a small softening for a cold collapse).
  const double filling = std::cbrt(0.01 / static_cast<double>(p.n));
  p.particle_radius = s.quantity(K["particle_radius"], p.radius * filling);
  p.spin_period = s.optional_quantity(K["spin_period"]);
}

void read(Section& s, Plummer& p) {
  constexpr const Table& K = keys::plummer;
  p.n = s.integer(K["n"]);
  p.total_mass = s.quantity(K["total_mass"]);
  p.scale_radius = s.quantity(K["scale_radius"]);
  p.particle_radius = s.quantity(K["particle_radius"], 1e-3 * p.scale_radius);
  p.cutoff = s.number(K["cutoff"]);
}

void read(Section& s, Kepler& p) {
  constexpr const Table& K = keys::kepler;
  p.primary_mass = s.quantity(K["primary_mass"]);
  p.secondary_mass = s.quantity(K["secondary_mass"]);
  p.semi_major_axis = s.quantity(K["semi_major_axis"]);
  p.eccentricity = s.number(K["eccentricity"]);
  p.start_at_apocentre = s.choice(K["start"]) == "apocentre";
  p.particle_radius = s.quantity(K["particle_radius"]);
  const double pericentre = p.semi_major_axis * (1.0 - p.eccentricity);
  if (2.0 * p.particle_radius >= pericentre)
    s.fail("particle_radius", "makes the two bodies touch at pericentre (2 R >= a (1 - e))");
}

void read(Section& s, SphereCloud& p) {
  constexpr const Table& K = keys::sphere_cloud;
  p.n = s.integer(K["n"]);
  p.radius = s.quantity(K["radius"]);
  p.density = s.quantity(K["density"]);
  p.packing_fraction = s.number(K["packing_fraction"]);
  p.velocity_dispersion = s.quantity(K["velocity_dispersion"]);
  p.spin_period = s.optional_quantity(K["spin_period"]);
}

// The keys of a body by its kind: rubble piles are generated, files read.
void read(Section& s, ImpactBody& b) {
  constexpr const Table& K = keys::impact_target;  // the same keys as keys::impact_impactor
  if (!s.present())
    s.fail("kind", "is required: initial.kind = \"impact\" needs an [" + s.path() +
                       "] table with kind = \"hcp\", \"random\", \"settled\", \"snapshot\" or \"ss\"");
  const std::string kind = s.choice(K["kind"]);
  const bool pile = kind == "hcp" || kind == "random" || kind == "settled";
  for (const char* key : {"n", "radius", "bulk_density", "spin_period", "spin_axis"})
    forbid_unless(s, key, pile, "a " + kind + " body is read from its file (rubble piles only)");
  forbid_unless(s, "file", !pile, "a rubble pile is generated (file is for snapshot and ss bodies)");
  forbid_unless(s, "packing_fraction", kind == "random", "only a random packing has a packing_fraction");
  if (!pile) {
    b.kind = kind == "snapshot" ? ImpactBody::Kind::snapshot : ImpactBody::Kind::ss;
    b.file = s.text(K["file"]);
    return;
  }
  b.kind = kind == "hcp"      ? ImpactBody::Kind::hcp
           : kind == "random" ? ImpactBody::Kind::random
                              : ImpactBody::Kind::settled;
  b.n = s.integer(K["n"]);
  b.radius = s.quantity(K["radius"]);
  b.bulk_density = s.quantity(K["bulk_density"]);
  if (kind == "random") b.packing_fraction = s.number(K["packing_fraction"]);
  b.spin_period = s.optional_quantity(K["spin_period"]);
  const auto axis = s.vector3(K["spin_axis"]);
  const double norm = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
  if (!(norm > 0.0) || !std::isfinite(norm)) s.fail("spin_axis", "must be a non-zero direction");
  for (int k = 0; k < 3; ++k) b.spin_axis[k] = axis[k] / norm;
}

void read(Section& s, Impact& p) {
  constexpr const Table& K = keys::impact;
  p.speed = s.quantity(K["speed"]);
  const auto angle = s.optional_number(K["angle"]);
  const auto b = s.optional_number(K["impact_parameter"]);
  if (angle && b) s.fail("impact_parameter", "contradicts initial.angle: give one of them, not both");
  if (!angle && !b)
    s.fail("angle", "is required (or initial.impact_parameter): the impact angle at first contact");
  p.angle = angle ? *angle * std::numbers::pi / 180.0 : std::asin(*b);
  p.separation = s.number(K["separation"]);
  p.target_frame = s.choice(K["frame"]) == "target";
  Section target = s.sub(keys::impact_target);
  read(target, p.target);
  target.reject_unknown_keys();
  Section impactor = s.sub(keys::impact_impactor);
  read(impactor, p.impactor);
  impactor.reject_unknown_keys();
}

template <class Kind>
Kind read_kind(Section& s) {
  Kind kind;
  read(s, kind);
  return kind;
}

}  // namespace

void read_initial(Section& s, Initial& initial) {
  constexpr const KeySpec& kind_key = keys::initial["kind"];
  if (!s.present())
    s.fail("kind", "is required: add an [initial] section with kind = one of \"" +
                       join(options_of(kind_key), "\", \"") + "\" to say where the particles come from");
  const std::string kind = s.choice(kind_key);
  reject_keys_of_other_kinds(s, kind);

  if (kind == "uniform_sphere") {
    initial = read_kind<UniformSphere>(s);
  } else if (kind == "plummer") {
    initial = read_kind<Plummer>(s);
  } else if (kind == "kepler") {
    initial = read_kind<Kepler>(s);
  } else if (kind == "sphere_cloud") {
    initial = read_kind<SphereCloud>(s);
  } else if (kind == "snapshot") {
    initial = SnapshotFile{s.text(keys::snapshot["file"])};
  } else if (kind == "handoff") {
    initial = FromHandoff{};  // load.cpp checks that [handoff] is there
  } else if (kind == "impact") {
    initial = read_kind<Impact>(s);
  } else {
    initial = SsFile{s.text(keys::ss["file"])};
  }
}

}  // namespace gravel::config

#include <cmath>

#include "gravel/core/strings.hpp"
#include "readers.hpp"

namespace gravel::config {
namespace {

double fraction(Section& s, std::string_view key, double fallback, double lo, double hi, const char* what) {
  const double v = s.number(key, fallback);
  if (!(v >= lo && v <= hi))
    s.fail(key, std::string("must be in [") + format_double(lo) + ", " + format_double(hi) + "] (" + what +
                    "), got " + format_double(v));
  return v;
}

void read_walls(Section& s, Ssdem& c) {
  for (Section& w : s.table_array("walls")) {
    Wall wall;
    const auto point = w.vector3("point", units::length, std::array<double, 3>{0, 0, 0});
    const auto normal = w.vector3("normal", units::dimensionless, std::nullopt);
    const double size = std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    if (!(size > 0.0)) w.fail("normal", "must not be the zero vector");
    for (int k = 0; k < 3; ++k) wall.point[k] = point[k], wall.normal[k] = normal[k] / size;
    w.reject_unknown_keys();
    c.walls.push_back(wall);
  }
  for (Section& f : s.table_array("fixed")) {
    FixedSphere sphere;
    const auto x = f.vector3("position", units::length, std::nullopt);
    for (int k = 0; k < 3; ++k) sphere.position[k] = x[k];
    sphere.radius = f.quantity("radius", units::length, std::nullopt);
    if (!(sphere.radius > 0.0)) f.fail("radius", "must be > 0");
    f.reject_unknown_keys();
    c.fixed.push_back(sphere);
  }
}

}  // namespace

void read_contacts(Section& s, const Run& run, Contacts& contacts) {
  const std::string model = s.choice("model", {"none", "ssdem"}, "none");
  Section ssdem = s.sub("ssdem");
  if (model == "none") {
    if (ssdem.present()) s.fail("ssdem", "is given but contacts.model = \"none\" (set model = \"ssdem\")");
    if (run.dt_auto)
      s.fail("model",
             "= \"none\" cannot choose run.dt = \"auto\" (the step is chosen from the contact duration); "
             "give run.dt a time");
    contacts = ContactsNone{};
    return;
  }
  Ssdem c;
  c.k_n = ssdem.optional_quantity("k_n", units::stiffness);
  c.max_overlap = fraction(ssdem, "max_overlap", 0.01, 1e-6, 0.5, "of the smallest radius");
  c.max_speed = ssdem.optional_quantity("max_speed", units::speed);
  if (c.k_n && !(*c.k_n > 0.0)) ssdem.fail("k_n", "must be > 0");
  if (c.k_n && c.max_speed)
    ssdem.fail("max_speed", "contradicts contacts.ssdem.k_n: give k_n, or max_overlap and max_speed");
  if (!c.k_n && !c.max_speed)
    ssdem.fail(
        "k_n",
        "is required (a stiffness, e.g. \"1e5 N/m\"), or give max_speed (and max_overlap) to derive it");
  if (c.max_speed && !(*c.max_speed > 0.0)) ssdem.fail("max_speed", "must be > 0");
  c.k_t = ssdem.optional_quantity("k_t", units::stiffness);
  if (c.k_t && !(*c.k_t >= 0.0)) ssdem.fail("k_t", "must be >= 0");
  c.eps_n = fraction(ssdem, "eps_n", 0.5, 1e-6, 1.0, "normal restitution");
  c.eps_t = fraction(ssdem, "eps_t", 1.0, 1e-6, 1.0, "tangential restitution of the dashpot");
  c.mu_s = fraction(ssdem, "mu_s", 0.0, 0.0, 10.0, "static friction");
  c.mu_r = fraction(ssdem, "mu_r", 0.0, 0.0, 10.0, "rolling friction");
  c.mu_t = fraction(ssdem, "mu_t", 0.0, 0.0, 10.0, "twisting friction");
  c.beta = fraction(ssdem, "beta", 0.5, 1e-3, 1.0, "shape parameter");
  c.cohesion = ssdem.quantity("cohesion", units::pressure, 0.0);
  if (c.cohesion < 0.0) ssdem.fail("cohesion", "must be >= 0");
  c.cundall_strack = ssdem.choice("slip", {"pkdgrav", "cundall_strack"}, "pkdgrav") == "cundall_strack";
  c.steps_per_contact = ssdem.number("steps_per_contact", 30.0);
  if (!(c.steps_per_contact >= 5.0))
    ssdem.fail("steps_per_contact", "must be >= 5 (pkdgrav: 10-20 minimum, ~50 preferred), got " +
                                        format_double(c.steps_per_contact));
  c.skin = fraction(ssdem, "skin", 0.1, 1e-3, 10.0, "Verlet-list margin in smallest radii");
  read_walls(ssdem, c);
  ssdem.reject_unknown_keys();
  contacts = c;
}

}  // namespace gravel::config

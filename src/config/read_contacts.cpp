#include <cmath>

#include "readers.hpp"

namespace gravel::config {
namespace {

constexpr const Table& K = keys::ssdem;

void read_walls(Section& s, Ssdem& c) {
  for (Section& w : s.table_array(keys::walls)) {
    Wall wall;
    const auto point = w.vector3(keys::walls["point"]);
    const auto normal = w.vector3(keys::walls["normal"]);
    const double size = std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    if (!(size > 0.0)) w.fail("normal", "must not be the zero vector");
    for (int k = 0; k < 3; ++k) wall.point[k] = point[k], wall.normal[k] = normal[k] / size;
    w.reject_unknown_keys();
    c.walls.push_back(wall);
  }
  for (Section& f : s.table_array(keys::fixed)) {
    FixedSphere sphere;
    const auto x = f.vector3(keys::fixed["position"]);
    for (int k = 0; k < 3; ++k) sphere.position[k] = x[k];
    sphere.radius = f.quantity(keys::fixed["radius"]);
    f.reject_unknown_keys();
    c.fixed.push_back(sphere);
  }
}

}  // namespace

void read_contacts(Section& s, const Run& run, Contacts& contacts) {
  const std::string model = s.choice(keys::contacts["model"]);
  Section ssdem = s.sub(keys::ssdem);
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
  c.k_n = ssdem.optional_quantity(K["k_n"]);
  c.max_overlap = ssdem.number(K["max_overlap"]);
  c.max_speed = ssdem.optional_quantity(K["max_speed"]);
  if (c.k_n && c.max_speed)
    ssdem.fail("max_speed", "contradicts contacts.ssdem.k_n: give k_n, or max_overlap and max_speed");
  if (!c.k_n && !c.max_speed)
    ssdem.fail(
        "k_n",
        "is required (a stiffness, e.g. \"1e5 N/m\"), or give max_speed (and max_overlap) to derive it");
  c.k_t = ssdem.optional_quantity(K["k_t"]);  // absent: derived by contact::spring_scales
  c.eps_n = ssdem.number(K["eps_n"]);
  c.eps_t = ssdem.number(K["eps_t"]);
  c.mu_s = ssdem.number(K["mu_s"]);
  c.mu_r = ssdem.number(K["mu_r"]);
  c.mu_t = ssdem.number(K["mu_t"]);
  c.beta = ssdem.number(K["beta"]);
  c.cohesion = ssdem.quantity(K["cohesion"]);
  c.cundall_strack = ssdem.choice(K["slip"]) == "cundall_strack";
  c.steps_per_contact = ssdem.number(K["steps_per_contact"]);
  c.skin = ssdem.number(K["skin"]);
  read_walls(ssdem, c);
  ssdem.reject_unknown_keys();
  contacts = c;
}

}  // namespace gravel::config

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

HardSphere read_hard_sphere(Section& h) {
  constexpr const Table& H = keys::hard_sphere;
  HardSphere c;
  const std::string outcomes = h.choice(H["outcomes"]);
  c.merge = outcomes != "bounce";
  c.bounce = outcomes != "merge";
  c.merge_limit = h.number(H["merge_limit"]);
  c.eps_n = h.number(H["eps_n"]);
  c.eps_t = h.number(H["eps_t"]);
  c.elastic_below = h.number(H["elastic_below"]);
  c.spin_check = h.boolean(H["spin_check"]);
  c.merge_density = h.optional_quantity(H["merge_density"]);
  c.max_bounces_per_step = h.integer(H["max_bounces_per_step"]);
  const std::string overlap = h.choice(H["overlap"]);
  c.overlap = overlap == "merge"        ? HardSphere::Overlap::merge
              : overlap == "push_apart" ? HardSphere::Overlap::push_apart
                                        : HardSphere::Overlap::error;
  h.reject_unknown_keys();
  return c;
}

}  // namespace

void read_contacts(Section& s, const Run& run, Contacts& contacts) {
  const std::string model = s.choice(keys::contacts["model"]);
  Section ssdem = s.sub(keys::ssdem);
  Section hard = s.sub(keys::hard_sphere);
  if (model != "ssdem" && ssdem.present())
    s.fail("ssdem", "is given but contacts.model = \"" + model + "\" (set model = \"ssdem\")");
  if (model != "hard_sphere" && hard.present())
    s.fail("hard_sphere", "is given but contacts.model = \"" + model + "\" (set model = \"hard_sphere\")");
  if (model != "ssdem" && run.dt_auto)
    s.fail("model", "= \"" + model +
                        "\" cannot choose run.dt = \"auto\" (the step is chosen from the SSDEM contact "
                        "duration); give run.dt a time");
  if (model == "none") {
    contacts = ContactsNone{};
    return;
  }
  if (model == "hard_sphere") {
    contacts = read_hard_sphere(hard);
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

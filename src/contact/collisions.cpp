// contact: the collision models a config can ask for, and the one without collisions.
#include "gravel/contact/collisions.hpp"

#include <variant>

#include "gravel/contact/hard_sphere.hpp"
#include "gravel/contact/ssdem.hpp"
#include "gravel/core/strings.hpp"

namespace gravel::contact {

void NoCollisions::set_forces(particles::ParticleSet& p, double, const parallel::Communicator&) {
  for (auto& a : p.acceleration) a.setZero();
  if (p.has(particles::Field::spin_rate))
    for (auto& w : p.spin_rate) w.setZero();
}

std::unique_ptr<Collisions> make_collisions(const config::Config& config, const particles::ParticleSet& p,
                                            const parallel::Communicator& comm) {
  if (const auto* h = std::get_if<config::HardSphere>(&config.contacts))
    return std::make_unique<HardSphere>(*h, config::gravitational_constant(config), comm);
  const auto* c = std::get_if<config::Ssdem>(&config.contacts);
  if (c == nullptr) return std::make_unique<NoCollisions>();
  auto ssdem = std::make_unique<Ssdem>(*c, spring_scales(*c, p, comm));
  ssdem->set_reproducible(config.domain.reproducible);
  return ssdem;
}

std::string describe(const config::HardSphere& h) {
  std::string out = "collisions: hard spheres, found within each drift; ";
  if (h.merge && h.bounce) {
    out += "merge at <= " +
           (h.merge_limit >= 0 ? format_double(h.merge_limit) + " x the escape speed"
                               : format_double(-h.merge_limit) + " m/s") +
           (h.spin_check ? " unless spinning beyond breakup" : "") + ", else bounce";
  } else {
    out += h.merge ? "every collision merges" : "every collision bounces";
  }
  if (h.bounce) {
    out += " (eps_n = " + format_double(h.eps_n) + ", eps_t = " + format_double(h.eps_t);
    if (h.elastic_below > 0.0 && h.eps_n < 1.0)
      out += "; eps_n = 1 below " + format_double(h.elastic_below) + " x the escape speed";
    out += ")";
  }
  if (h.merge)
    out += h.merge_density ? "; merged bodies of " + format_double(*h.merge_density) + " kg/m^3"
                           : "; merged bodies keep the volume";
  using Overlap = config::HardSphere::Overlap;
  out += h.overlap == Overlap::merge        ? "; spheres overlapping at a step's start merge"
         : h.overlap == Overlap::push_apart ? "; spheres overlapping at a step's start are pushed apart"
                                            : "";
  return out;
}

std::string describe(const config::Contacts& contacts) {
  if (const auto* h = std::get_if<config::HardSphere>(&contacts)) return describe(*h);
  const auto* s = std::get_if<config::Ssdem>(&contacts);
  if (s == nullptr) return "collisions: none (the particles pass through each other)";
  std::string law =
      "contacts: SSDEM soft spheres (Hooke spring + dashpot, eps_n = " + format_double(s->eps_n);
  if (s->mu_s > 0)
    law += std::string("; tangential spring, mu_s = ") + format_double(s->mu_s) + ", slip rule " +
           (s->cundall_strack ? "Cundall-Strack" : "pkdgrav");
  if (s->mu_r > 0) law += "; rolling mu_r = " + format_double(s->mu_r);
  if (s->mu_t > 0 && s->mu_s > 0) law += "; twisting mu_t = " + format_double(s->mu_t);
  if (s->mu_r > 0 || s->mu_t > 0 || s->cohesion > 0) law += ", beta = " + format_double(s->beta);
  if (s->cohesion > 0) law += "; cohesion " + format_double(s->cohesion) + " Pa";
  law += ")";
  if (!s->walls.empty() || !s->fixed.empty())
    law += ", " + std::to_string(s->walls.size()) + " wall(s), " + std::to_string(s->fixed.size()) +
           " fixed sphere(s)";
  return law;
}

std::vector<particles::Field> fields_of(const config::Contacts& contacts) {
  if (std::holds_alternative<config::Ssdem>(contacts))
    return {particles::Field::spin, particles::Field::spin_rate};
  if (std::holds_alternative<config::HardSphere>(contacts)) return {particles::Field::spin};
  return {};
}

}  // namespace gravel::contact

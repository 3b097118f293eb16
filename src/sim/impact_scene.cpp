#include "gravel/sim/impact_scene.hpp"

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "gravel/analysis/aggregates.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/core/units.hpp"
#include "gravel/handoff/settle.hpp"
#include "gravel/ic/centre_of_mass.hpp"
#include "gravel/ic/hcp.hpp"
#include "gravel/ic/impact_orbit.hpp"
#include "gravel/ic/range.hpp"
#include "gravel/ic/sphere_cloud.hpp"
#include "gravel/io/snapshot.hpp"
#include "gravel/io/ss.hpp"
#include "gravel/parallel/communicator.hpp"

namespace gravel::sim {
namespace {

using Body = config::ImpactBody;

constexpr double kTouchingGap = 0.1;  // gravel analyse's default: spheres this close (x the smaller radius)
constexpr double kHcpPacking = std::numbers::pi / (3.0 * std::numbers::sqrt2);

// HCP spheres whose centre is inside the ball, sized so that about n fall inside: the sphere radius is
// corrected by the carved count up to four times (the lattice's shells make the count jump), keeping the
// closest carve.
particles::ParticleSet hcp_pile(const Body& b) {
  ic::HcpLattice lattice;
  lattice.radius = b.radius * std::cbrt(kHcpPacking / static_cast<double>(b.n));
  lattice.density = 1.0;
  particles::ParticleSet best;
  const auto miss = [&](const particles::ParticleSet& p) {
    return std::abs(static_cast<double>(p.size()) - static_cast<double>(b.n));
  };
  for (int k = 0; k < 5; ++k) {
    particles::ParticleSet p = ic::hcp_ball(lattice, b.radius, ic::Containment::centre);
    if (p.empty()) break;
    lattice.radius *= std::cbrt(static_cast<double>(p.size()) / static_cast<double>(b.n));
    if (best.empty() || miss(p) < miss(best)) best = std::move(p);
    if (miss(best) == 0.0) break;
  }
  return best;
}

particles::ParticleSet random_pile(const Body& b, std::uint64_t seed) {
  config::SphereCloud cloud;
  cloud.n = b.n;
  cloud.radius = b.radius * std::cbrt(b.packing_fraction / static_cast<double>(b.n));
  cloud.density = 1.0;
  cloud.packing_fraction = b.packing_fraction;
  return ic::sphere_cloud(cloud, seed, ic::whole(static_cast<std::uint64_t>(b.n)));
}

// The settled ball (radius-1 spheres), scaled so that its outermost sphere reaches the body's radius.
particles::ParticleSet settled_pile(const Body& b, std::uint64_t seed) {
  handoff::SettleParams params;
  params.n = b.n;
  particles::ParticleSet p = handoff::settle_ball(params, seed).particles;
  double extent = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) extent = std::max(extent, p.position[k].norm() + p.radius[k]);
  const double scale = b.radius / extent;
  for (std::size_t k = 0; k < p.size(); ++k) {
    p.position[k] *= scale;
    p.radius[k] *= scale;
  }
  return p;
}

particles::ParticleSet read_body(const Body& b) {
  const parallel::Communicator self(MPI_COMM_SELF);
  particles::ParticleSet p = b.kind == Body::Kind::snapshot ? io::read_snapshot(b.file, self).particles
                                                            : io::read_ss(b.file, self).particles;
  if (p.empty()) throw IoError(b.file + " holds no particles, so it cannot be a body of the impact.");
  return p;
}

bool is_pile(const Body& b) {
  return b.kind != Body::Kind::snapshot && b.kind != Body::Kind::ss;
}

// A body about its centre of mass, at rest there (rubble piles) or with its own motion about it (files).
particles::ParticleSet make_body(const Body& b, std::uint64_t seed, const char* which) {
  particles::ParticleSet p;
  switch (b.kind) {
    case Body::Kind::hcp:
      p = hcp_pile(b);
      break;
    case Body::Kind::random:
      p = random_pile(b, seed);
      break;
    case Body::Kind::settled:
      if (b.n < 100)  // the settling run needs a pile: its surface skin alone is ~3 radii deep
        throw ConfigError(std::string("initial.") + which + ".n = " + std::to_string(b.n) +
                          " is too few spheres to settle; a settled pile needs at least 100 (or use hcp).");
      p = settled_pile(b, seed);
      break;
    case Body::Kind::snapshot:
    case Body::Kind::ss:
      p = read_body(b);
      break;
  }
  if (p.empty())
    throw ConfigError(std::string("initial.") + which + ".n = " + std::to_string(b.n) +
                      " carves no sphere of the lattice; give more spheres.");
  if (is_pile(b)) {
    const double mass = b.bulk_density * 4.0 / 3.0 * std::numbers::pi * std::pow(b.radius, 3);
    for (double& m : p.mass) m = mass / static_cast<double>(p.size());
    for (Vec3& v : p.velocity) v.setZero();
  }
  ic::MassMoments moments;
  moments.add(p);
  ic::shift(p, moments.centre_of_mass(), moments.centre_of_mass_velocity());
  return p;
}

// The rigid rotation a pile turns with (none for files: their particles keep their own motion).
Vec3 spin_of(const Body& b) {
  if (!is_pile(b) || !b.spin_period) return Vec3::Zero();
  return 2.0 * std::numbers::pi / *b.spin_period * Vec3(b.spin_axis[0], b.spin_axis[1], b.spin_axis[2]);
}

// A pile turned by the aim's orientation, then spun rigidly about its centre of mass.
void orient_and_spin(particles::ParticleSet& p, const Body& b, const Mat3& turn) {
  if (!is_pile(b)) return;
  for (Vec3& x : p.position) x = turn * x;
  const Vec3 spin = spin_of(b);
  if (spin == Vec3::Zero()) return;
  p.require(particles::Field::spin);
  for (std::size_t k = 0; k < p.size(); ++k) {
    p.velocity[k] = spin.cross(p.position[k]);
    p.spin[k] = spin;
  }
}

double total_mass(const particles::ParticleSet& p) {
  double m = 0.0;
  for (const double x : p.mass) m += x;
  return m;
}

// The spheres the aim takes for a body, about the whole body's centre of mass: a rubble pile whole; of a
// file, its largest aggregate of touching spheres if that holds half its mass or more. A handoff output
// carries spray and fragments far out (on the miluphcuda end state, a bounding ball 10^7 m across): the
// impact is on the body, and a lone spray sphere there would make the first touch jump about with every aim.
struct AimedBody {
  std::vector<Vec3> positions;
  std::vector<double> radii;
  double bounding_radius = 0.0;
  AimedBody(const particles::ParticleSet& p, const Body& b) {
    std::vector<std::size_t> rows(p.size());
    for (std::size_t k = 0; k < rows.size(); ++k) rows[k] = k;
    if (!is_pile(b)) {  // a loose cloud has no body: then all of it
      const analysis::Aggregate largest = analysis::find_aggregates(p, kTouchingGap).front();
      if (2.0 * largest.mass >= total_mass(p)) rows = largest.members;
    }
    for (const std::size_t k : rows) {
      positions.push_back(p.position[k]);
      radii.push_back(p.radius[k]);
      bounding_radius = std::max(bounding_radius, p.position[k].norm() + p.radius[k]);
    }
  }
};

}  // namespace

ImpactScene build_impact_scene(const config::Impact& impact, double G, std::uint64_t seed) {
  particles::ParticleSet target = make_body(impact.target, seed, "target");
  particles::ParticleSet impactor = make_body(impact.impactor, seed + 1, "impactor");
  const double m_t = total_mass(target), m_i = total_mass(impactor), m = m_t + m_i;
  const AimedBody aimed_t(target, impact.target), aimed_i(impactor, impact.impactor);
  const ic::RigidBody rigid_t{aimed_t.positions,       aimed_t.radii,         spin_of(impact.target), m_t,
                              aimed_t.bounding_radius, is_pile(impact.target)};
  const ic::RigidBody rigid_i{aimed_i.positions,       aimed_i.radii,           spin_of(impact.impactor), m_i,
                              aimed_i.bounding_radius, is_pile(impact.impactor)};
  const ic::ImpactStart start =
      ic::aim_impact(rigid_t, rigid_i, {impact.speed, impact.angle, impact.separation, G});
  orient_and_spin(target, impact.target, start.target_turn);
  orient_and_spin(impactor, impact.impactor, start.impactor_turn);

  // Barycentric: the centre of mass at rest at the origin; target frame: the target at rest there.
  const double share_t = impact.target_frame ? 0.0 : m_i / m;
  const double share_i = impact.target_frame ? 1.0 : m_t / m;
  ic::shift(target, share_t * start.position, share_t * start.velocity);
  ic::shift(impactor, -share_i * start.position, -share_i * start.velocity);

  ImpactScene scene;
  particles::ParticleSet& p = scene.particles;
  if (target.has(particles::Field::spin) || impactor.has(particles::Field::spin)) {
    target.require(particles::Field::spin);
    impactor.require(particles::Field::spin);
    p.require(particles::Field::spin);
  }
  target.require(particles::Field::color);
  impactor.require(particles::Field::color);
  p.require(particles::Field::color);
  p.reserve(target.size() + impactor.size());
  for (std::size_t k = 0; k < target.size(); ++k) {
    target.color[k] = 0;
    p.append(target, k);
  }
  for (std::size_t k = 0; k < impactor.size(); ++k) {
    impactor.color[k] = 1;
    p.append(impactor, k);
  }
  for (std::size_t k = 0; k < p.size(); ++k) {
    p.id[k] = k;
    p.acceleration[k].setZero();
  }

  const double mu = m_t * m_i / m;
  const double q_r = 0.5 * mu * impact.speed * impact.speed / m;
  const double v_esc = std::sqrt(2.0 * G * m / (rigid_t.bounding_radius + rigid_i.bounding_radius));
  const double degrees = impact.angle * 180.0 / std::numbers::pi;
  scene.summary = "impact: target " + std::to_string(target.size()) + " spheres (" + format_sig(m_t) +
                  " kg, radius " + format_sig(rigid_t.bounding_radius) + " m), impactor " +
                  std::to_string(impactor.size()) + " spheres (" + format_sig(m_i) + " kg, radius " +
                  format_sig(rigid_i.bounding_radius) + " m); first contact at " +
                  format_sig(start.contact_speed) + " m/s (" + format_sig(start.contact_speed / v_esc) +
                  " v_esc), " + format_sig(start.contact_angle * 180.0 / std::numbers::pi) + " degrees, " +
                  units::format_time(start.time_to_contact) + " after the start; Q_R " + format_sig(q_r) +
                  " J/kg";
  scene.json =
      "{\"target_mass_kg\": " + format_double(m_t) + ", \"impactor_mass_kg\": " + format_double(m_i) +
      ", \"target_radius_m\": " + format_double(rigid_t.bounding_radius) +
      ", \"impactor_radius_m\": " + format_double(rigid_i.bounding_radius) +
      ", \"target_spheres\": " + std::to_string(target.size()) +
      ", \"impactor_spheres\": " + std::to_string(impactor.size()) +
      ", \"speed_m_s\": " + format_double(impact.speed) + ", \"angle_deg\": " + format_double(degrees) +
      ", \"impact_parameter\": " + format_double(std::sin(impact.angle)) +
      ", \"reduced_mass_kg\": " + format_double(mu) + ", \"specific_energy_J_kg\": " + format_double(q_r) +
      ", \"mutual_escape_speed_m_s\": " + format_double(v_esc) +
      ", \"start_distance_m\": " + format_double(start.position.norm()) +
      ", \"time_to_contact_s\": " + format_double(start.time_to_contact) +
      ", \"contact_distance_m\": " + format_double(start.contact_distance) + ", \"frame\": \"" +
      (impact.target_frame ? "target" : "barycentric") + "\"}\n";
  return scene;
}

}  // namespace gravel::sim

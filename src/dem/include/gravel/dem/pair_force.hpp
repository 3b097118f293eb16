// dem: the force and torques of one contact (PHYSICS.md §2.1-2.6) — a pure function of the geometry, the
// (predicted) surface velocities and spins, and the contact's history, which it updates. The inner loop of
// SSDEM: header-only, templated on the slots so each law compiles to straight-line code (with_slots).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "gravel/core/vec3.hpp"
#include "gravel/dem/law.hpp"

namespace gravel::dem {

/// What a contact remembers between steps (pkdgrav's DEM_ELEMENT). All zero: a new contact.
struct History {
  Vec3 shear = Vec3::Zero();       // tangential spring S [m]
  Vec3 normal_old = Vec3::Zero();  // normal of the last step (zero: none yet)
  Vec3 roll = Vec3::Zero();        // rolling spring theta_r [rad]
  double twist = 0.0;              // twisting angle theta_t [rad]
  double energy = 0.0;             // held by the tangential, rolling and twisting springs after the last
                                   // step [J]: lost when the contact ends (its friction limits vanish)
  std::uint32_t age = 0;           // steps in contact
};

/// Geometry of a contact, from i towards its partner j (another sphere, a fixed sphere or a wall).
struct Geometry {
  Vec3 n;                  // unit normal from i towards j
  double overlap;          // R_i + R_j - d (> 0: touching)
  double lever_i;          // l_i: distance from i's centre to the contact point
  double lever_j;          // l_j (0 for a wall: it cannot turn)
  double reduced_radius;   // R* = R_i R_j / (R_i + R_j); R_i for a wall
  double roll_correction;  // (l_j - l_i) / (2 l_i l_j); 1 / (2 l_i) for a wall
};

/// Motion at the contact: velocities of both surfaces at the contact point (predicted), predicted spins,
/// and the half-step spins that drove the last drift (for transporting the springs).
struct Motion {
  Vec3 relative_velocity;         // u = (v_j - l_j w_j x n) - (v_i + l_i w_i x n)
  Vec3 spin_i, spin_j;            // predicted
  Vec3 half_spin_i, half_spin_j;  // omega_{n+1/2}
  double reduced_mass;            // m_i m_j / (m_i + m_j); m_i for an immovable partner
};

/// Force on i (j receives the opposite) and the torques on i and j; and, for the energy budget, the energy
/// the contact dissipated this step and the energy its springs hold afterwards.
///
/// Dissipated: the work of the dashpots (c u^2 dt) while a slot sticks; while it slips, the work of the
/// force it applies (F.u dt, with the predicted motion) plus what its spring lost (1/2 k (s_old^2 -
/// s_new^2): the reset or rescaled spring). The springs' own work is not counted, so an elastic contact
/// dissipates exactly nothing: estimating it as F.u dt from the end-of-step force disagrees with the exact
/// change of the stored energy by O(dt) and books per cent of the energy as lost at 30 steps per contact.
struct Response {
  Vec3 force = Vec3::Zero();
  Vec3 torque_i = Vec3::Zero();
  Vec3 torque_j = Vec3::Zero();
  double dissipated = 0.0;  // J, this step (0 at dt = 0)
  double stored = 0.0;      // J
};

/// Rotates v about the unit axis k by the angle with this cosine and sine (Rodrigues).
[[nodiscard]] inline Vec3 rotate(const Vec3& v, const Vec3& k, double c, double s) {
  return c * v + s * k.cross(v) + (1.0 - c) * k.dot(v) * k;
}

/// Carries a spring vector along with the contact plane (§2.3 steps 1-2): the spin of the pair about the
/// mean normal over the step, then the rotation of the old normal onto the new one.
[[nodiscard]] inline Vec3 transport(const Vec3& spring, const Vec3& n_old, const Vec3& n, const Vec3& w_i,
                                    const Vec3& w_j, double dt) {
  if (n_old.squaredNorm() == 0.0) return spring;
  Vec3 s = spring;
  const Vec3 mean = (n_old + n);
  const double mean_norm = mean.norm();
  if (mean_norm > 0.0) {
    const Vec3 m = mean / mean_norm;
    const double angle = 0.5 * dt * (w_i + w_j).dot(m);
    s = rotate(s, m, std::cos(angle), std::sin(angle));
  }
  const Vec3 k = n_old.cross(n);
  const double sin_angle = k.norm();
  if (sin_angle > 0.0) s = rotate(s, k / sin_angle, n.dot(n_old), sin_angle);
  return s;
}

/// Calls f(tangential, rolling, twisting, cohesion) with std::true_type or std::false_type for each slot
/// of the law that is on or off: one dispatch, after which contact_response<...> compiles each law to
/// straight-line code.
template <class F>
void with_slots(const Law& law, F&& f) {
  const auto last = [&](auto t, auto r, auto q) {
    if (law.cohesion)
      f(t, r, q, std::true_type{});
    else
      f(t, r, q, std::false_type{});
  };
  const auto twisting = [&](auto t, auto r) {
    if (law.twisting)
      last(t, r, std::true_type{});
    else
      last(t, r, std::false_type{});
  };
  const auto rolling = [&](auto t) {
    if (law.rolling)
      twisting(t, std::true_type{});
    else
      twisting(t, std::false_type{});
  };
  if (law.tangential)
    rolling(std::true_type{});
  else
    rolling(std::false_type{});
}

/// One step of one contact: updates `h` and returns the force on i and both torques. Call only while the
/// spheres touch (g.overlap > 0); a contact that ended must have its history reset by the caller. The
/// template arguments say which slots of `law` are on (with_slots: as its flags say).
template <bool Tangential, bool Rolling, bool Twisting, bool Cohesion>
[[nodiscard]] inline Response contact_response(const Law& law, const Geometry& g, const Motion& m, History& h,
                                               double dt) {
  Response r;
  const Vec3& n = g.n;
  const Vec3& u = m.relative_velocity;
  const double un = u.dot(n);
  const Vec3 ut = u - un * n;
  const double sqrt_mu = std::sqrt(m.reduced_mass);

  // Normal: spring plus (unclipped) dashpot.
  Vec3 f_n = (-law.k_n * g.overlap) * n + (law.normal_damping * sqrt_mu * un) * n;
  const double f_n_size = f_n.norm();  // the friction limits use |F_N|, before cohesion (as pkdgrav)
  if constexpr (Cohesion) {
    const double side = 2.0 * law.beta_c * g.reduced_radius;
    f_n += (law.cohesion_c * side * side) * n;  // attractive: towards j
  }
  r.force = f_n;
  double dissipated = law.normal_damping * sqrt_mu * un * un * dt;
  double stored = 0.5 * law.k_n * g.overlap * g.overlap;  // normal spring and cohesion: elastic
  if constexpr (Cohesion) {
    const double side = 2.0 * law.beta_c * g.reduced_radius;
    stored -= law.cohesion_c * side * side * g.overlap;  // a constant attraction: potential -F_c x
  }

  double held = 0.0;  // by the springs that have a friction limit

  // Tangential: the spring is transported with the contact, then stretched by the tangential motion.
  if constexpr (Tangential) {
    Vec3 s = transport(h.shear, h.normal_old, n, m.half_spin_i, m.half_spin_j, dt) + dt * ut;
    const double c_t = law.tangential_damping * sqrt_mu;
    Vec3 f_t = law.k_t * s + c_t * ut;
    const double limit = law.mu_s * f_n_size;
    const double size = f_t.norm();
    const double old_size2 = h.shear.squaredNorm();  // the transport rotates: |s| is kept
    if (size > limit) {
      if (law.cundall_strack) {
        // Rescale the spring so the spring force sits at the limit, along the trial force.
        f_t = size > 0.0 ? Vec3(f_t * (limit / size)) : Vec3::Zero();
        s = law.k_t > 0.0 ? Vec3((f_t - c_t * ut) / law.k_t) : Vec3::Zero();
      } else {
        // pkdgrav: the spring lets go; only the dashpot remains, capped at the limit.
        s = Vec3::Zero();
        const double ut_size = ut.norm();
        f_t = ut_size > 0.0 ? Vec3(std::min(limit, c_t * ut_size) / ut_size * ut) : Vec3::Zero();
      }
      dissipated += f_t.dot(u) * dt + 0.5 * law.k_t * (old_size2 - s.squaredNorm());
    } else {
      dissipated += c_t * ut.squaredNorm() * dt;
    }
    h.shear = s;
    held += 0.5 * law.k_t * s.squaredNorm();
    r.force += f_t;
    // Torques of the tangential force about each centre: f_t at l_i n on i; -f_t at -l_j n on j (§2.5).
    const Vec3 n_cross_f = n.cross(f_t);
    r.torque_i += g.lever_i * n_cross_f;
    r.torque_j += g.lever_j * n_cross_f;
  }

  // Rolling and twisting: spring-dashpot-sliders on the relative spin (predicted spins).
  const Vec3 w_rel = m.spin_j - m.spin_i;
  const double twist_rate = w_rel.dot(n);
  if constexpr (Rolling) {
    const double br = law.beta_r * g.reduced_radius;
    const double k_r = rolling_scaled(law.k_n, br);
    const double c_r = rolling_scaled(law.normal_damping * sqrt_mu, br);
    const Vec3 w_roll = w_rel - twist_rate * n + g.roll_correction * n.cross(u);
    Vec3 theta = transport(h.roll, h.normal_old, n, m.half_spin_i, m.half_spin_j, dt) + dt * w_roll;
    Vec3 torque = k_r * theta;
    const double limit = law.mu_r * br * f_n_size;  // mu_r beta R* |F_N|
    const double size = torque.norm();
    const double old_size2 = h.roll.squaredNorm();
    if (size > limit) {
      torque = size > 0.0 ? Vec3(torque * (limit / size)) : Vec3::Zero();
      theta -= dt * w_roll;  // slipping: no damping, and the spring does not stretch further
      dissipated += torque.dot(w_rel) * dt + 0.5 * k_r * (old_size2 - theta.squaredNorm());
    } else {
      torque += c_r * w_roll;
      dissipated += c_r * w_roll.dot(w_rel) * dt;
    }
    h.roll = theta;
    held += 0.5 * k_r * theta.squaredNorm();
    r.torque_i += torque;
    r.torque_j -= torque;
  }
  if constexpr (Twisting) {
    const double bt = law.beta_t * g.reduced_radius;
    double k_t = 0.0, c_t = 0.0, mu_s = 0.0;
    if constexpr (Tangential) {
      k_t = law.k_t, c_t = law.tangential_damping * sqrt_mu, mu_s = law.mu_s;
    }
    const double k_q = twisting_scaled(k_t, bt);
    const double c_q = twisting_scaled(c_t, bt);
    const double theta_old = h.twist;
    double theta = theta_old + dt * twist_rate;
    double torque = k_q * theta;
    const double limit = law.mu_t * mu_s * bt * f_n_size;  // mu_t mu_s beta R* |F_N|
    if (std::abs(torque) > limit) {
      torque = std::copysign(limit, theta);
      theta -= dt * twist_rate;
      dissipated += torque * twist_rate * dt + 0.5 * k_q * (theta_old * theta_old - theta * theta);
    } else {
      torque += c_q * twist_rate;
      dissipated += c_q * twist_rate * twist_rate * dt;
    }
    h.twist = theta;
    held += 0.5 * k_q * theta * theta;
    r.torque_i += torque * n;
    r.torque_j -= torque * n;
  }
  // (The force acts on i at the contact point and its opposite on j, so it does work -F.u on the pair;
  // the torques +M on i and -M on j do -M.w_rel.)
  r.dissipated = dt > 0.0 ? dissipated : 0.0;
  r.stored = stored + held;
  h.normal_old = n;
  h.energy = held;
  ++h.age;
  return r;
}

}  // namespace gravel::dem

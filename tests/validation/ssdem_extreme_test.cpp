// Stiff and extreme SSDEM scenes (PHYSICS.md §2.7 guard rails, §2.8 timestep):
//  * a pile with k_n 10^4 times the one that §2.8 derives for its speeds, stepped with the automatic step
//    (contact duration / steps_per_contact): the energy ledger (kinetic + spin + gravity + springs +
//    dissipated) must not rise;
//  * small spheres resting on a sphere 100 times their radius (mass ratio 10^6), itself on a wall: each small
//    one's overlap settles to the static m g cos(theta) / k_n, the big one's to (M + sum m) g / k_n;
//  * one sphere fired at 1 km/s into a dense cluster at rest: with the step of the cluster's own speeds the
//    run stops with a PhysicsError naming the projectile and the sphere in its path; with k_n and the step
//    derived from 1 km/s it is caught. Never a silent pass-through, which is checked independently of the
//    code: the closest approach of every pair along the straight lines of every drift;
//  * the energy ledger itself: an elastic, frictionless collision must book no dissipation.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "gravel/core/error.hpp"
#include "gravel/ic/dense_cluster.hpp"
#include "ssdem_scene.hpp"

using namespace gravel;
using namespace gravel::validation;

namespace {

constexpr double kDensity = 2000.0;  // kg/m^3

double sphere_mass(double radius) {
  return kDensity * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
}

/// PHYSICS.md §2.8, kinetic regime: the spring that takes the kinetic energy of `speed` at an overlap of
/// `max_overlap` of the radius.
double kinetic_stiffness(double mass, double radius, double speed, double max_overlap = 0.01) {
  const double x = max_overlap * radius;
  return mass * (speed / x) * (speed / x);
}

class WallClock {
 public:
  [[nodiscard]] double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

/// Kinetic (translation and spin, I = 2/5 m R^2), uniform-field potential and spring energy, computed here
/// from the particles (the springs' share from the contact pass, which alone knows the histories).
double mechanical_energy(const Scene& s) {
  const Vec3 g = s.forces->uniform_gravity();
  double e = s.stats().stored;
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    const double m = s.p.mass[i], R = s.p.radius[i];
    e += 0.5 * m * s.p.velocity[i].squaredNorm() + 0.2 * m * R * R * s.p.spin[i].squaredNorm();
    e -= m * g.dot(s.p.position[i]);
  }
  return e;
}

/// E + dissipated after every step: what the contacts and gravity must conserve.
class EnergyLedger {
 public:
  explicit EnergyLedger(const Scene& s)
      : initial_(mechanical_energy(s)), lowest_(initial_), lowest_mechanical_(initial_) {}
  void after_step(const Scene& s) {
    dissipated_ += s.stats().dissipated;
    const double mechanical = mechanical_energy(s);
    // Without the dissipated share: contacts only take energy, so it may only rise by the leapfrog's
    // oscillation within a contact (~(pi / steps_per_contact)^2 / 4 of the contact's energy, PHYSICS.md
    // §9.1).
    created_ = std::max(created_, mechanical - lowest_mechanical_);
    lowest_mechanical_ = std::min(lowest_mechanical_, mechanical);
    const double e = mechanical + dissipated_;
    finite_ = finite_ && std::isfinite(e);
    max_rise_ = std::max(max_rise_, e - lowest_);  // above the lowest value reached before: energy created
    lowest_ = std::min(lowest_, e);
    max_change_ = std::max(max_change_, std::abs(e - initial_));
    last_ = e;
  }
  [[nodiscard]] double last() const { return last_; }
  /// The largest rise of the mechanical energy alone above its lowest value before.
  [[nodiscard]] double created() const { return created_; }
  [[nodiscard]] double initial() const { return initial_; }
  [[nodiscard]] double max_rise() const { return max_rise_; }
  [[nodiscard]] double max_change() const { return max_change_; }
  [[nodiscard]] double dissipated() const { return dissipated_; }
  [[nodiscard]] bool finite() const { return finite_; }

 private:
  double initial_, lowest_, lowest_mechanical_;
  double created_ = 0.0;
  double dissipated_ = 0.0, max_rise_ = 0.0, max_change_ = 0.0, last_ = 0.0;
  bool finite_ = true;
};

double kinetic_energy(const particles::ParticleSet& p) {
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) e += 0.5 * p.mass[i] * p.velocity[i].squaredNorm();
  return e;
}

/// Small scenes run on one OpenMP thread: a step's parallel regions cost more than the work of a few hundred
/// bodies, and far more on a shared machine (the pair pass gives the same bits for any thread count).
class OneThread {
 public:
  OneThread() : threads_(omp_get_max_threads()) { omp_set_num_threads(1); }
  ~OneThread() { omp_set_num_threads(threads_); }
  OneThread(const OneThread&) = delete;
  OneThread& operator=(const OneThread&) = delete;

 private:
  int threads_;
};

bool all_finite(const particles::ParticleSet& p) {
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.position[i].allFinite() || !p.velocity[i].allFinite() || !p.spin[i].allFinite()) return false;
  return true;
}

/// Positions by id (the contact pass reorders the particles into tree order at every rebuild).
std::vector<Vec3> positions_by_id(const particles::ParticleSet& p) {
  std::vector<Vec3> x(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) x[p.id[i]] = p.position[i];
  return x;
}

/// The closest approach of any two spheres during one drift (straight lines from `before` to `after`, as
/// the drift moves them), as a fraction of R_a + R_b. Below 1/2 a pair went half through each other.
struct Approach {
  double ratio = INFINITY;
  std::size_t a = 0, b = 0;
};
Approach closest_approach(const std::vector<Vec3>& before, const std::vector<Vec3>& after,
                          const std::vector<double>& radius) {
  const std::size_t n = before.size();
  std::vector<double> moved(n);
  for (std::size_t i = 0; i < n; ++i) moved[i] = (after[i] - before[i]).norm();
  Approach worst;
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = a + 1; b < n; ++b) {
      // Cheap first: on the way the pair was at least |r_end| - moved_a - moved_b apart.
      const Vec3 r1 = after[a] - after[b];
      const double sum = radius[a] + radius[b];
      const double reach = std::min(worst.ratio, 2.0) * sum + moved[a] + moved[b];
      if (r1.squaredNorm() >= reach * reach) continue;
      const Vec3 r0 = before[a] - before[b], d = r1 - r0;
      const double dd = d.squaredNorm();
      const double s = dd > 0.0 ? std::clamp(-r0.dot(d) / dd, 0.0, 1.0) : 0.0;
      const double ratio = (r0 + s * d).norm() / sum;
      if (ratio < worst.ratio) worst = {ratio, a, b};
    }
  }
  return worst;
}

}  // namespace

// ---- a. ten thousand times stiffer ------------------------------------------------------------------------

namespace {

/// Walls: the floor z = 0 and four side walls at x, y = +-half_width.
std::vector<config::Wall> box(double half_width) {
  std::vector<config::Wall> walls = {floor_wall()};
  for (int axis = 0; axis < 2; ++axis)
    for (const double side : {-1.0, 1.0}) {
      config::Wall w;
      w.point[axis] = side * half_width;
      w.normal[0] = w.normal[1] = w.normal[2] = 0.0;
      w.normal[axis] = -side;
      walls.push_back(w);
    }
  return walls;
}

/// The largest overlap of two spheres or of a sphere and a wall of box(half_width), relative to the
/// distance from the centre to the other centre or to the wall's plane.
double largest_relative_overlap(const particles::ParticleSet& p, double half_width) {
  double worst = 0.0;
  for (std::size_t a = 0; a < p.size(); ++a) {
    const Vec3& x = p.position[a];
    const double R = p.radius[a];
    for (const double d :
         {x.z(), half_width - x.x(), half_width + x.x(), half_width - x.y(), half_width + x.y()})
      worst = std::max(worst, (R - d) / d);
    for (std::size_t b = a + 1; b < p.size(); ++b) {
      const double d = (p.position[b] - x).norm();
      worst = std::max(worst, (R + p.radius[b] - d) / d);
    }
  }
  return worst;
}

}  // namespace

TEST(SsdemExtreme, PileTenThousandTimesStifferConservesEnergyWithTheAutomaticStep) {
  OneThread one_thread;
  WallClock wall;
  const double R = 0.05, m = sphere_mass(R), v_typical = 0.5;  // m, kg, m/s
  config::Ssdem c;
  c.k_n = kinetic_stiffness(m, R, v_typical);  // the k_n of PHYSICS.md §2.8 for these speeds
  c.eps_n = 0.5;
  c.eps_t = 0.5;
  c.mu_s = 0.6;
  c.mu_r = 0.1;
  c.mu_t = 0.1;

  // 1. The pile, made with that k_n: a jammed ball of spheres cut from a random close packing, slumped
  // under gravity into a box just wide enough for it.
  ic::DenseCluster dc;
  dc.n = 300;
  dc.cell = 300;
  dc.radius = R;
  dc.density = kDensity;
  dc.packing_fraction = 0.64;  // more than the protocol reaches: it stops jammed, at ~0.637
  dc.max_speed = 0.0;
  particles::ParticleSet p = ic::dense_cluster(dc, /*seed=*/7, ic::whole(static_cast<std::uint64_t>(dc.n)));
  double bottom = INFINITY, reach = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    bottom = std::min(bottom, p.position[i].z() - R);
    reach = std::max({reach, std::abs(p.position[i].x()) + R, std::abs(p.position[i].y()) + R});
  }
  for (auto& x : p.position) x.z() -= bottom;  // the lowest sphere touches the floor
  contact::Ssdem::require_fields(p);
  double half_width = reach + 0.01 * R;
  c.walls = box(half_width);
  {
    Scene settle(c, std::move(p));
    while (settle.t < 0.4) settle.step();
    p = std::move(settle.p);
  }
  // Its overlaps would hold 1e4 times the energy with the stiff spring: stretch the pile and the box until
  // no two spheres (nor a sphere and a wall) overlap, and fire it at the floor.
  const double stretch = 1.0 + 1.001 * largest_relative_overlap(p, half_width);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.position[i] *= stretch;
    p.velocity[i] = Vec3(0, 0, -v_typical);
    p.spin[i].setZero();
  }
  half_width *= stretch;
  c.walls = box(half_width);

  // 2. The same pile with k_n 1e4 times stiffer, on the automatic step.
  c.k_n = 1e4 * *c.k_n;
  Scene s(c, std::move(p));
  EXPECT_DOUBLE_EQ(s.dt, s.scales.max_dt);
  EnergyLedger ledger(s);
  const double kinetic0 = kinetic_energy(s.p);
  const double t_end = 1000.0 * s.scales.duration;  // 10 contact durations of the spring of the speeds
  double largest_overlap = 0.0;
  std::int64_t steps = 0;
  std::uint64_t most_contacts = 0;
  while (s.t < t_end) {
    s.step();
    ++steps;
    s.contacts->check_guards(steps, s.t);
    ledger.after_step(s);
    largest_overlap = std::max(largest_overlap, s.stats().overlap.value);
    most_contacts = std::max(most_contacts, s.stats().touching);
  }
  const double total = ledger.initial(), kinetic = kinetic_energy(s.p);
  std::printf(
      "stiff pile: %zu spheres, stretched by %.2e, k_n = %.3g N/m (1e4 x %.3g), dt = %.3g s (%.0f steps per "
      "contact), %lld steps, up to %llu contacts; E0 = %.6g J (kinetic %.4g J, at the end %.2e J), "
      "dissipated %.4g J; largest rise of E + dissipated %.2e E0 (%.2e of the initial kinetic energy), at "
      "the "
      "end %+.2e E0; largest rise of E alone %.2e of the initial kinetic energy; largest overlap %.3g R; "
      "%.1f s\n",
      s.p.size(), stretch - 1.0, *c.k_n, *c.k_n / 1e4, s.dt, s.scales.duration / s.dt,
      static_cast<long long>(steps), static_cast<unsigned long long>(most_contacts), total, kinetic0, kinetic,
      ledger.dissipated(), ledger.max_rise() / total, ledger.max_rise() / kinetic0,
      (ledger.last() - total) / total, ledger.created() / kinetic0, largest_overlap, wall.seconds());
  EXPECT_TRUE(ledger.finite());
  EXPECT_TRUE(all_finite(s.p));
  EXPECT_GT(most_contacts, s.p.size() / 2);        // a pile in contact, not a gas of binary collisions
  EXPECT_GT(ledger.dissipated(), 0.5 * kinetic0);  // the contacts took the impact
  EXPECT_LT(ledger.max_rise(), 1e-3 * total);
  EXPECT_LT(ledger.created(), 1e-2 * kinetic0);
  EXPECT_LT(largest_overlap, 0.01);  // 1e4 times stiffer than the 1 % spring
}

// ---- b. 100:1 radius ratio --------------------------------------------------------------------------------

TEST(SsdemExtreme, SmallSpheresRestOnAHundredTimesLargerOneAtTheStaticOverlaps) {
  OneThread one_thread;
  WallClock wall;
  const double R = 1.0, r = 0.01, M = sphere_mass(R), m = sphere_mass(r);
  config::Ssdem c;
  c.k_n = M * kG / (0.01 * R);  // the big sphere sinks 1 % of its radius into the floor; a small one 1e-6 r
  c.eps_n = 0.5;
  c.eps_t = 0.5;
  c.mu_s = 0.5;
  c.mu_r = 0.3;  // holds a small sphere on a slope up to tan(theta) = mu_r beta = 0.15
  c.beta = 0.5;
  c.walls = {floor_wall()};
  const double k_n = *c.k_n;
  // The big sphere at its own static overlap; seven small ones, the same density, dropped onto its top from
  // 0.2 r (one at the pole, six on a ring at theta = 0.04, 4 r apart: they touch only the big one).
  constexpr int n_small = 7;
  particles::ParticleSet p;
  p.resize(1 + n_small);
  contact::Ssdem::require_fields(p);
  const Vec3 big(0, 0, R - M * kG / k_n);
  p.id[0] = 0, p.mass[0] = M, p.radius[0] = R, p.position[0] = big;
  for (int k = 0; k < n_small; ++k) {
    const double theta = k == 0 ? 0.0 : 0.04, phi = 2.0 * std::numbers::pi * (k - 1) / 6.0 + 0.1;
    const Vec3 n(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
    p.id[1 + k] = 1 + k, p.mass[1 + k] = m, p.radius[1 + k] = r;
    p.position[1 + k] = big + (R + r) * n + Vec3(0, 0, 0.2 * r);
  }
  Scene s(c, std::move(p));
  EnergyLedger ledger(s);
  const double released = n_small * m * kG * 0.2 * r;  // by the drops, before the contacts dissipate it
  const int n_steps =
      static_cast<int>(4000.0 * s.scales.duration / s.dt);  // 4000 small-pair contact durations
  for (int step = 1; step <= n_steps; ++step) {
    s.step();
    s.contacts->check_guards(step, s.t);
    ledger.after_step(s);
  }
  ASSERT_TRUE(all_finite(s.p));
  std::size_t b = 0;
  while (s.p.id[b] != 0) ++b;
  const Vec3 centre = s.p.position[b];
  const double big_expected = (M + n_small * m) * kG / k_n;
  const double big_overlap = R - centre.z();
  double worst_small = 0.0, fastest = 0.0, worst_theta = 0.0;
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    if (i == b) continue;
    const Vec3 d = s.p.position[i] - centre;
    const double overlap = R + r - d.norm(), cos_theta = d.z() / d.norm();
    const double expected = m * kG * cos_theta / k_n;  // force balance along the normal
    worst_small = std::max(worst_small, std::abs(overlap / expected - 1.0));
    fastest = std::max(fastest, s.p.velocity[i].norm());
    worst_theta = std::max(worst_theta, std::acos(std::min(1.0, cos_theta)));
    EXPECT_NEAR(overlap, expected, 0.01 * expected) << "small sphere " << s.p.id[i];
  }
  std::printf(
      "100:1 radii (mass ratio %.0e): k_n = %.4g N/m, dt = %.3g s, %d steps (%.0f small-pair contact "
      "durations, %.3g s); small overlaps within %.2e of m g cos(theta) / k_n = %.4e m (%.2e r), largest "
      "theta %.4f, fastest small sphere %.2e m/s; big overlap %.6e m vs (M + 7m) g / k_n = %.6e m "
      "(%+.2e); E + dissipated: largest rise %.2e of the drops' %.3e J (largest change %.2e, at the end "
      "%+.2e), %.2e of E0 = %.4g J; E alone: largest rise %.2e of the drops' energy; %.1f s\n",
      M / m, k_n, s.dt, n_steps, n_steps * s.dt / s.scales.duration, s.t, worst_small, m * kG / k_n,
      m * kG / k_n / r, worst_theta, fastest, big_overlap, big_expected, big_overlap / big_expected - 1.0,
      ledger.max_rise() / released, released, ledger.max_change() / released,
      (ledger.last() - ledger.initial()) / released, ledger.max_rise() / ledger.initial(), ledger.initial(),
      ledger.created() / released, wall.seconds());
  EXPECT_TRUE(ledger.finite());
  EXPECT_NEAR(big_overlap, big_expected, 0.01 * big_expected);
  EXPECT_LT(fastest, 1e-3 * std::sqrt(2.0 * kG * 0.2 * r));  // at rest: the impact speed is gone
  EXPECT_LT(worst_theta, 0.05);                              // none rolled off
  EXPECT_EQ(s.stats().touching, 1u + n_small);  // the big one on the floor, each small one on the big one
  EXPECT_LT(ledger.max_rise(), 1e-3 * ledger.initial());
  EXPECT_LT(ledger.created(), 1e-2 * released);  // no energy from the contacts: only the leapfrog's ripple
}

// ---- c. a projectile at 1 km/s ----------------------------------------------------------------------------

namespace {

constexpr double kProjectileSpeed = 1000.0;  // m/s

/// A dense cluster of equal spheres at rest, none touching, and one more (the last id) 3 R outside it,
/// fired at 1 km/s along -x at a point 0.3 R off its centre.
particles::ParticleSet cluster_and_projectile(double R, double& cluster_radius) {
  ic::DenseCluster dc;
  dc.n = 200;
  dc.cell = 200;
  dc.radius = R;
  dc.density = kDensity;
  dc.packing_fraction = 0.62;
  dc.max_speed = 0.0;
  particles::ParticleSet p = ic::dense_cluster(dc, /*seed=*/11, ic::whole(static_cast<std::uint64_t>(dc.n)));
  contact::Ssdem::require_fields(p);
  cluster_radius = 0.0;
  for (const auto& x : p.position) cluster_radius = std::max(cluster_radius, x.norm() + R);
  const std::size_t n = p.size();
  p.resize(n + 1);
  p.id[n] = n;
  p.mass[n] = sphere_mass(R);
  p.radius[n] = R;
  p.position[n] = Vec3(cluster_radius + 3.0 * R, 0.3 * R, 0.0);
  p.velocity[n] = Vec3(-kProjectileSpeed, 0, 0);
  return p;
}

config::Ssdem projectile_law(double max_speed, double steps_per_contact) {
  config::Ssdem c;
  c.steps_per_contact = steps_per_contact;
  c.max_speed = max_speed;  // k_n = m (max_speed / (0.01 R))^2
  c.eps_n = 0.5;
  c.mu_s = 0.5;
  return c;
}

struct Shot {
  std::optional<std::string> stopped;  // the PhysicsError's message
  std::int64_t steps = 0;
  Approach closest;  // over every drift
  Vec3 projectile_velocity = Vec3::Zero();
  double momentum_error = 0.0;   // |sum m v - p0| / p0
  double largest_rise = 0.0;     // of E + dissipated, / E0
  double final_change = 0.0;     // of E + dissipated, / E0
  double created = 0.0;          // the largest rise of E alone, / E0
  double largest_overlap = 0.0;  // the contact pass's, / smaller radius
  double dt = 0.0;
  double seconds = 0.0;
};

Shot fire(double max_speed, double run_time_factor, double steps_per_contact = 30.0) {
  OneThread one_thread;
  WallClock wall;
  const double R = 0.05;
  double cluster_radius = 0.0;
  particles::ParticleSet p = cluster_and_projectile(R, cluster_radius);
  const std::size_t n = p.size();
  const std::uint64_t projectile = n - 1;
  std::vector<double> radius(n, R);
  Scene s(projectile_law(max_speed, steps_per_contact), std::move(p), Vec3::Zero());
  EnergyLedger ledger(s);
  const Vec3 momentum0 = sphere_mass(R) * Vec3(-kProjectileSpeed, 0, 0);
  Shot shot;
  shot.dt = s.dt;
  // run_time_factor 1: long enough to cross the whole cluster at the initial speed.
  const double t_end = run_time_factor * (2.0 * cluster_radius + 3.0 * R) / kProjectileSpeed;
  std::vector<Vec3> before = positions_by_id(s.p);
  try {
    while (s.t < t_end) {
      s.step();
      ++shot.steps;
      const std::vector<Vec3> after = positions_by_id(s.p);
      const Approach a = closest_approach(before, after, radius);
      if (a.ratio < shot.closest.ratio) shot.closest = a;
      before = after;
      ledger.after_step(s);
      shot.largest_overlap = std::max(shot.largest_overlap, s.stats().overlap.value);
      s.contacts->check_guards(shot.steps, s.t);  // as Simulation::step
    }
  } catch (const PhysicsError& e) {
    shot.stopped = e.what();
  }
  Vec3 momentum = Vec3::Zero();
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    momentum += s.p.mass[i] * s.p.velocity[i];
    if (s.p.id[i] == projectile) shot.projectile_velocity = s.p.velocity[i];
  }
  shot.momentum_error = (momentum - momentum0).norm() / momentum0.norm();
  shot.largest_rise = ledger.max_rise() / ledger.initial();
  shot.final_change = (ledger.last() - ledger.initial()) / ledger.initial();
  shot.created = ledger.created() / ledger.initial();
  shot.seconds = wall.seconds();
  return shot;
}

}  // namespace

TEST(SsdemExtreme, ProjectileAtOneKilometrePerSecondStopsTheRunWithTheStepOfTheClusterSpeeds) {
  // k_n and dt from the cluster's own speeds (1 m/s): the projectile moves 0.7 R per step, more than the
  // quarter of R_a + R_b that the guard allows — the run must stop before the first contact, naming the pair.
  const Shot shot = fire(/*max_speed=*/1.0, /*run_time_factor=*/1.0);
  std::printf(
      "1 km/s into a cluster, dt from 1 m/s (%.3g s, the projectile moves %.2f R per step): %s after %lld "
      "steps; closest approach of any pair %.4f (R_a + R_b); %.1f s\n",
      shot.dt, kProjectileSpeed * shot.dt / 0.05, shot.stopped ? "stopped" : "NOT stopped",
      static_cast<long long>(shot.steps), shot.closest.ratio, shot.seconds);
  ASSERT_TRUE(shot.stopped) << "a step of " << kProjectileSpeed * shot.dt / 0.05
                            << " R per step at 1 km/s went through without the guard";
  std::printf("  message: %s\n", shot.stopped->c_str());
  EXPECT_GT(shot.closest.ratio, 0.5) << "a pair passed through before the guard: ids " << shot.closest.a
                                     << ", " << shot.closest.b;
  const std::regex pair_pattern("particle ([0-9]+) and particle ([0-9]+) approach each other");
  std::smatch match;
  ASSERT_TRUE(std::regex_search(*shot.stopped, match, pair_pattern)) << *shot.stopped;
  const std::uint64_t a = std::stoull(match[1]), b = std::stoull(match[2]);
  const std::uint64_t projectile = 200;
  double cluster_radius = 0.0;
  const particles::ParticleSet initial = cluster_and_projectile(0.05, cluster_radius);
  ASSERT_EQ(initial.size(), projectile + 1);
  ASSERT_TRUE(a == projectile || b == projectile) << "the projectile (id " << projectile << ") is not named";
  // The other one is in its path: its centre within R_a + R_b of the projectile's line of flight.
  const std::uint64_t target = a == projectile ? b : a;
  ASSERT_LT(target, projectile);
  const Vec3 offset = initial.position[target] - initial.position[projectile];
  EXPECT_LT(std::hypot(offset.y(), offset.z()), 2.0 * 0.05) << "particle " << target << " is not in the way";
  EXPECT_LT(offset.x(), 0.0);
}

TEST(SsdemExtreme, ProjectileAtOneKilometrePerSecondIsCaughtWithTheStepOfItsOwnSpeed) {
  // k_n and dt from 1 km/s: every pair, the projectile's first included, keeps its overlap near 1 % R.
  const Shot shot = fire(/*max_speed=*/kProjectileSpeed, /*run_time_factor=*/1.0);
  std::printf(
      "1 km/s into a cluster, dt from 1 km/s (%.3g s): %s after %lld steps; closest approach of any pair "
      "%.4f (R_a + R_b), largest overlap %.4f R; projectile velocity (%.1f, %.1f, %.1f) m/s; momentum error "
      "%.1e; largest rise of E + dissipated %.2e E0; %.1f s\n",
      shot.dt, shot.stopped ? "stopped" : "ran through", static_cast<long long>(shot.steps),
      shot.closest.ratio, shot.largest_overlap, shot.projectile_velocity.x(), shot.projectile_velocity.y(),
      shot.projectile_velocity.z(), shot.momentum_error, shot.largest_rise, shot.seconds);
  std::printf("  E + dissipated at the end %+.2e E0; E alone: largest rise %.2e E0\n", shot.final_change,
              shot.created);
  EXPECT_FALSE(shot.stopped) << *shot.stopped;
  EXPECT_GT(shot.closest.ratio, 0.5) << "ids " << shot.closest.a << ", " << shot.closest.b;
  EXPECT_LT(shot.largest_overlap, 0.05);
  // Caught: it gave most of its momentum to the cluster (it did not fly on through it).
  EXPECT_GT(shot.projectile_velocity.x(), -0.5 * kProjectileSpeed);
  EXPECT_LT(shot.momentum_error, 1e-9);
  // E alone never rises beyond the leapfrog's ripple in a contact, (pi / 30)^2 / 4 = 2.7e-3 of its energy.
  EXPECT_LT(shot.created, 1e-2);
  // The ledger: the dashpots' and the sliding friction's work is summed over the steps with the predicted
  // velocities, while the kicks change the kinetic energy with the mean of the half-step velocities; the
  // difference is first order in dt (it comes from the jumps of the force where contacts begin and end).
  // The projectile spends nearly all of E0 in dozens of strongly damped, sliding contacts, so E +
  // dissipated drifts by a few per cent at 30 steps per contact. Being a discretisation error, it must
  // shrink when the steps per contact double (measured: 1.6x at the end, 2.0x for the largest rise).
  EXPECT_LT(shot.largest_rise, 3e-2);
  EXPECT_LT(std::abs(shot.final_change), 3e-2);
  const Shot finer = fire(kProjectileSpeed, 1.0, 60.0);
  std::printf(
      "  at 60 steps per contact: E + dissipated at the end %+.2e E0, largest rise %.2e E0 (%.1f and %.1f "
      "times smaller)\n",
      finer.final_change, finer.largest_rise, shot.final_change / finer.final_change,
      shot.largest_rise / finer.largest_rise);
  EXPECT_FALSE(finer.stopped);
  EXPECT_GT(std::abs(shot.final_change / finer.final_change), 1.4);
  EXPECT_GT(shot.largest_rise / finer.largest_rise, 1.6);
}

// ---- the energy ledger itself -----------------------------------------------------------------------------

TEST(SsdemExtreme, ElasticCollisionAtTenThousandTimesTheStiffnessDissipatesNothing) {
  // Two equal spheres head on at 1 m/s each, eps_n = 1 and no friction: nothing in the law can dissipate, so
  // the contacts must report zero dissipation at every step, while the energy E = kinetic + spring of KDK
  // leapfrog on the linear spring stays within (omega dt)^2 / 4 of E0 (the modified energy of the harmonic
  // oscillator; omega dt = pi / steps_per_contact).
  OneThread one_thread;
  const double R = 0.05, m = sphere_mass(R), v = 1.0;
  particles::ParticleSet p;
  p.resize(2);
  contact::Ssdem::require_fields(p);
  p.id = {0, 1};
  p.mass = {m, m};
  p.radius = {R, R};
  p.position = {Vec3(0, 0, 0), Vec3(2 * R + 1e-3 * R, 1e-3 * R, 0)};
  p.velocity = {Vec3(v, 0, 0), Vec3(-v, 0, 0)};
  config::Ssdem c;
  c.k_n = 1e4 * kinetic_stiffness(m, R, v);
  c.eps_n = 1.0;
  Scene s(c, std::move(p), Vec3::Zero());
  EnergyLedger ledger(s);
  const double e0 = ledger.initial(), ripple = std::pow(std::numbers::pi / c.steps_per_contact, 2) / 4.0;
  double largest_dissipated = 0.0, largest_change = 0.0;
  std::int64_t in_contact = 0;
  for (int step = 0; step < 4.0 * c.steps_per_contact; ++step) {
    s.step();
    ledger.after_step(s);
    in_contact += s.stats().touching > 0;
    largest_dissipated = std::max(largest_dissipated, std::abs(ledger.dissipated()));
    largest_change = std::max(largest_change, std::abs(mechanical_energy(s) - e0));
  }
  std::printf(
      "elastic collision, k_n = %.3g N/m, %lld steps in contact: largest |dissipated| %.3e E0 (at the end "
      "%+.3e E0), largest |E - E0| %.3e E0 ((pi / %.0f)^2 / 4 = %.3e), largest rise of E + dissipated %.3e "
      "E0\n",
      *c.k_n, static_cast<long long>(in_contact), largest_dissipated / e0, ledger.dissipated() / e0,
      largest_change / e0, c.steps_per_contact, ripple, ledger.max_rise() / e0);
  EXPECT_GT(in_contact, 20);
  EXPECT_LT(largest_change, 1.2 * ripple * e0);
  EXPECT_LT(largest_dissipated, 1e-9 * e0) << "the ledger books dissipation without a dissipative force";
  EXPECT_LT(ledger.max_rise(), 1.2 * ripple * e0);
}

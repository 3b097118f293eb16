// Stiff and extreme SSDEM scenes (PHYSICS.md §2.7 guard rails, §2.8 timestep):
//  * a pile with k_n 10^4 times the one that §2.8 derives for its speeds, stepped with the automatic step
//    (contact duration / steps_per_contact): the energy ledger (kinetic + spin + gravity + springs +
//    dissipated) must not rise;
//  * small spheres resting on a sphere 100 times their radius (mass ratio 10^6), itself on a wall: each small
//    one's overlap settles to the static m g cos(theta) / k_n, the big one's to (M + sum m) g / k_n;
//  * one sphere fired at 1 km/s into a dense cluster at rest: with the step of the cluster's own speeds the
//    run stops with a PhysicsError naming the projectile and the sphere in its path; with k_n and the step
//    derived from 1 km/s it is caught. Never a silent pass-through, which is checked independently of the
//    code: the closest approach of every pair along the straight lines of every drift.
#include <gtest/gtest.h>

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

double sphere_mass(double radius) { return kDensity * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius; }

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
  explicit EnergyLedger(const Scene& s) : initial_(mechanical_energy(s)), lowest_(initial_) {}
  void after_step(const Scene& s) {
    dissipated_ += s.stats().dissipated;
    const double e = mechanical_energy(s) + dissipated_;
    finite_ = finite_ && std::isfinite(e);
    max_rise_ = std::max(max_rise_, e - lowest_);  // above the lowest value reached before: energy created
    lowest_ = std::min(lowest_, e);
    max_change_ = std::max(max_change_, std::abs(e - initial_));
  }
  [[nodiscard]] double initial() const { return initial_; }
  [[nodiscard]] double max_rise() const { return max_rise_; }
  [[nodiscard]] double max_change() const { return max_change_; }
  [[nodiscard]] double dissipated() const { return dissipated_; }
  [[nodiscard]] bool finite() const { return finite_; }

 private:
  double initial_, lowest_;
  double dissipated_ = 0.0, max_rise_ = 0.0, max_change_ = 0.0;
  bool finite_ = true;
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
  Approach worst;
  const std::size_t n = before.size();
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = a + 1; b < n; ++b) {
      const Vec3 r0 = before[a] - before[b], d = (after[a] - after[b]) - r0;
      const double dd = d.squaredNorm();
      const double s = dd > 0.0 ? std::clamp(-r0.dot(d) / dd, 0.0, 1.0) : 0.0;
      const double ratio = (r0 + s * d).norm() / (radius[a] + radius[b]);
      if (ratio < worst.ratio) worst = {ratio, a, b};
    }
  }
  return worst;
}

}  // namespace

// ---- a. ten thousand times stiffer ------------------------------------------------------------------------

TEST(SsdemExtreme, PileTenThousandTimesStifferConservesEnergyWithTheAutomaticStep) {
  WallClock wall;
  const double R = 0.05, m = sphere_mass(R), v_typical = 0.5;  // m, kg, m/s
  ic::DenseCluster dc;
  dc.n = 300;
  dc.cell = 300;
  dc.radius = R;
  dc.density = kDensity;
  dc.packing_fraction = 0.62;  // all but jammed: nearly every sphere touches its neighbours
  dc.max_speed = v_typical;
  particles::ParticleSet p = ic::dense_cluster(dc, /*seed=*/7, ic::whole(static_cast<std::uint64_t>(dc.n)));
  double bottom = INFINITY, reach = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    bottom = std::min(bottom, p.position[i].z() - R);
    reach = std::max({reach, std::abs(p.position[i].x()) + R, std::abs(p.position[i].y()) + R});
  }
  for (auto& x : p.position) x.z() -= bottom;  // the lowest sphere touches the floor
  contact::Ssdem::require_fields(p);

  config::Ssdem c;
  c.k_n = 1e4 * kinetic_stiffness(m, R, v_typical);
  c.eps_n = 0.5;
  c.eps_t = 0.5;
  c.mu_s = 0.6;
  c.mu_r = 0.1;
  c.mu_t = 0.1;
  // A box: the floor z = 0 and four side walls just clear of the cluster.
  c.walls = {floor_wall()};
  for (int axis = 0; axis < 2; ++axis)
    for (const double side : {-1.0, 1.0}) {
      config::Wall w;
      w.point[axis] = side * (reach + 0.1 * R);
      w.normal[0] = w.normal[1] = w.normal[2] = 0.0;
      w.normal[axis] = -side;
      c.walls.push_back(w);
    }
  Scene s(c, std::move(p));
  EXPECT_DOUBLE_EQ(s.dt, s.timing.max_dt);
  EnergyLedger ledger(s);
  double kinetic0 = 0.0;
  for (std::size_t i = 0; i < s.p.size(); ++i) kinetic0 += 0.5 * s.p.mass[i] * s.p.velocity[i].squaredNorm();
  const double t_end = 10.0 * s.timing.duration * 100.0;  // 10 contact durations of the k_n of the speeds
  double largest_overlap = 0.0;
  std::int64_t steps = 0;
  std::uint64_t most_contacts = 0;
  while (s.t < t_end) {
    s.step();
    ++steps;
    s.forces->contacts()->check_guards(steps, s.t);
    ledger.after_step(s);
    largest_overlap = std::max(largest_overlap, s.stats().overlap.value);
    most_contacts = std::max(most_contacts, s.stats().touching);
  }
  const double total = ledger.initial();
  std::printf("stiff pile: %zu spheres, k_n = %.3g N/m (1e4 x %.3g), dt = %.3g s (%.0f steps per contact), %lld steps, "
              "up to %llu contacts; E0 = %.6g J (kinetic %.4g J), dissipated %.4g J; largest rise of E + dissipated "
              "%.3e of E0 (%.3e of the initial kinetic energy), largest change %.3e of E0; largest overlap %.3g R; "
              "%.1f s\n", s.p.size(), *c.k_n, *c.k_n / 1e4, s.dt, s.timing.duration / s.dt, static_cast<long long>(steps),
              static_cast<unsigned long long>(most_contacts), total, kinetic0, ledger.dissipated(),
              ledger.max_rise() / total, ledger.max_rise() / kinetic0, ledger.max_change() / total, largest_overlap,
              wall.seconds());
  EXPECT_TRUE(ledger.finite());
  EXPECT_TRUE(all_finite(s.p));
  EXPECT_GT(most_contacts, s.p.size());  // a pile in contact, not a gas
  EXPECT_GT(ledger.dissipated(), 0.1 * kinetic0);  // the contacts did work
  EXPECT_LT(ledger.max_rise(), 1e-3 * total);
  EXPECT_LT(largest_overlap, 0.01);  // 1e4 times stiffer than the 1 % spring
}

// ---- b. 100:1 radius ratio --------------------------------------------------------------------------------

TEST(SsdemExtreme, SmallSpheresRestOnAHundredTimesLargerOneAtTheStaticOverlaps) {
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
  const int n_steps = static_cast<int>(4000.0 * s.timing.duration / s.dt);  // 4000 small-pair contact durations
  for (int step = 1; step <= n_steps; ++step) {
    s.step();
    s.forces->contacts()->check_guards(step, s.t);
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
  std::printf("100:1 radii (mass ratio %.0e): k_n = %.4g N/m, dt = %.3g s, %d steps (%.0f small-pair contact "
              "durations, %.3g s); small overlaps within %.2e of m g cos(theta) / k_n = %.4e m (%.2e r), largest "
              "theta %.4f, fastest small sphere %.2e m/s; big overlap %.6e m vs (M + 7m) g / k_n = %.6e m "
              "(%+.2e); E + dissipated: largest rise %.2e of the drops' %.3e J (largest change %.2e); %.1f s\n",
              M / m, k_n, s.dt, n_steps, n_steps * s.dt / s.timing.duration, s.t, worst_small, m * kG / k_n,
              m * kG / k_n / r, worst_theta, fastest, big_overlap, big_expected, big_overlap / big_expected - 1.0,
              ledger.max_rise() / released, released, ledger.max_change() / released, wall.seconds());
  EXPECT_TRUE(ledger.finite());
  EXPECT_NEAR(big_overlap, big_expected, 0.01 * big_expected);
  EXPECT_LT(fastest, 1e-3 * std::sqrt(2.0 * kG * 0.2 * r));  // at rest: the impact speed is gone
  EXPECT_LT(worst_theta, 0.05);  // none rolled off
  EXPECT_EQ(s.stats().touching, 1u + n_small);  // the big one on the floor, each small one on the big one
  EXPECT_LT(ledger.max_rise(), 1e-3 * released);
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

config::Ssdem projectile_law(double max_speed) {
  config::Ssdem c;
  c.max_speed = max_speed;  // k_n = m (max_speed / (0.01 R))^2
  c.eps_n = 0.5;
  c.mu_s = 0.5;
  return c;
}

struct Shot {
  std::optional<std::string> stopped;  // the PhysicsError's message
  std::int64_t steps = 0;
  Approach closest;                    // over every drift
  Vec3 projectile_velocity = Vec3::Zero();
  double momentum_error = 0.0;         // |sum m v - p0| / p0
  double largest_rise = 0.0;           // of E + dissipated, / E0
  double largest_overlap = 0.0;        // the contact pass's, / smaller radius
  double dt = 0.0;
  double seconds = 0.0;
};

Shot fire(double max_speed, double run_time_factor) {
  WallClock wall;
  const double R = 0.05;
  double cluster_radius = 0.0;
  particles::ParticleSet p = cluster_and_projectile(R, cluster_radius);
  const std::size_t n = p.size();
  const std::uint64_t projectile = n - 1;
  std::vector<double> radius(n, R);
  Scene s(projectile_law(max_speed), std::move(p), Vec3::Zero());
  EnergyLedger ledger(s);
  const Vec3 momentum0 = sphere_mass(R) * Vec3(-kProjectileSpeed, 0, 0);
  Shot shot;
  shot.dt = s.dt;
  // Long enough to cross the cluster twice at the initial speed.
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
      s.forces->contacts()->check_guards(shot.steps, s.t);  // as Simulation::step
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
  shot.seconds = wall.seconds();
  return shot;
}

}  // namespace

TEST(SsdemExtreme, ProjectileAtOneKilometrePerSecondStopsTheRunWithTheStepOfTheClusterSpeeds) {
  // k_n and dt from the cluster's own speeds (1 m/s): the projectile moves 0.7 R per step, more than the
  // quarter of R_a + R_b that the guard allows — the run must stop before the first contact, naming the pair.
  const Shot shot = fire(/*max_speed=*/1.0, /*run_time_factor=*/1.0);
  std::printf("1 km/s into a cluster, dt from 1 m/s (%.3g s, the projectile moves %.2f R per step): %s after %lld "
              "steps; closest approach of any pair %.4f (R_a + R_b); %.1f s\n",
              shot.dt, kProjectileSpeed * shot.dt / 0.05, shot.stopped ? "stopped" : "NOT stopped",
              static_cast<long long>(shot.steps), shot.closest.ratio, shot.seconds);
  ASSERT_TRUE(shot.stopped) << "a step of " << kProjectileSpeed * shot.dt / 0.05
                            << " R per step at 1 km/s went through without the guard";
  std::printf("  message: %s\n", shot.stopped->c_str());
  EXPECT_GT(shot.closest.ratio, 0.5) << "a pair passed through before the guard: ids " << shot.closest.a << ", "
                                     << shot.closest.b;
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
  std::printf("1 km/s into a cluster, dt from 1 km/s (%.3g s): %s after %lld steps; closest approach of any pair "
              "%.4f (R_a + R_b), largest overlap %.4f R; projectile velocity (%.1f, %.1f, %.1f) m/s; momentum error "
              "%.1e; largest rise of E + dissipated %.2e E0; %.1f s\n",
              shot.dt, shot.stopped ? "stopped" : "ran through", static_cast<long long>(shot.steps),
              shot.closest.ratio, shot.largest_overlap, shot.projectile_velocity.x(), shot.projectile_velocity.y(),
              shot.projectile_velocity.z(), shot.momentum_error, shot.largest_rise, shot.seconds);
  EXPECT_FALSE(shot.stopped) << *shot.stopped;
  EXPECT_GT(shot.closest.ratio, 0.5) << "ids " << shot.closest.a << ", " << shot.closest.b;
  EXPECT_LT(shot.largest_overlap, 0.05);
  // Caught: it gave most of its momentum to the cluster (it did not fly on through it).
  EXPECT_GT(shot.projectile_velocity.x(), -0.5 * kProjectileSpeed);
  EXPECT_LT(shot.momentum_error, 1e-9);
  EXPECT_LT(shot.largest_rise, 1e-3);
}

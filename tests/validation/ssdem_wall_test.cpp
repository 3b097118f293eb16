// PHYSICS.md §9.2-9.3: one sphere on a plane wall under uniform gravity — sliding turning into rolling
// (final speed 5/7 v0 for any friction law; for the Cundall-Strack slip rule also the time to rolling
// t* = 2 v0 / (7 mu_s g)), rolling resistance (deceleration 5/7 mu_r beta g) and twisting resistance
// (spin deceleration mu_t mu_s beta R m g / I). The sphere starts at rest on the wall at the static
// overlap m g / k_n, so the normal force is m g from the first step.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "ssdem_scene.hpp"

using namespace gravel;
using namespace gravel::validation;

namespace {

constexpr double kMass = 1.0;       // kg
constexpr double kRadius = 0.1;     // m
constexpr double kStiffness = 1e6;  // N/m: static overlap m g / k_n = 1e-4 R

config::Ssdem wall_law() {
  config::Ssdem c;
  c.k_n = kStiffness;
  c.walls = {floor_wall()};
  return c;
}

/// The sphere resting on the floor z = 0 (centre at R - m g / k_n), moving along +x and spinning.
particles::ParticleSet resting_sphere(Vec3 velocity, Vec3 spin) {
  particles::ParticleSet p =
      one_sphere(kMass, kRadius, Vec3(0, 0, kRadius - kMass * kG / kStiffness), velocity);
  p.spin[0] = spin;
  return p;
}

struct Sliding {
  double final_speed;  // mean speed over the last third of the run [m/s]
  double
      time_to_roll;  // t*: the slip speed's linear fit over its fall from 0.9 v0 to 0.1 v0, extrapolated to 0
  double residual_slip;  // largest |slip| / v0 over the last third of the run
};

/// Slip speed of the contact point: v_x - omega_y l, l = distance from the centre to the wall.
double slip(const particles::ParticleSet& p) {
  return p.velocity[0].x() - p.spin[0].y() * p.position[0].z();
}

Sliding slide(config::Ssdem c, double v0, double duration) {
  Scene s(c, resting_sphere(Vec3(v0, 0, 0), Vec3::Zero()));
  std::vector<double> t_fit, slip_fit, times, speeds, slips;
  bool rolled = false;  // the slip speed fell below 0.1 v0 once
  while (s.t < duration) {
    s.step();
    const double u = slip(s.p);
    times.push_back(s.t);
    speeds.push_back(s.p.velocity[0].norm());
    slips.push_back(u);
    rolled = rolled || u <= 0.1 * v0;
    if (u < 0.9 * v0 && !rolled) t_fit.push_back(s.t), slip_fit.push_back(u);
  }
  EXPECT_GT(t_fit.size(), 10u) << "the sphere never went from sliding to rolling";
  Sliding out{};
  if (t_fit.size() < 2) return out;
  const double rate = slope(t_fit, slip_fit);
  double mean_t = 0, mean_u = 0;
  for (std::size_t i = 0; i < t_fit.size(); ++i) mean_t += t_fit[i], mean_u += slip_fit[i];
  mean_t /= static_cast<double>(t_fit.size()), mean_u /= static_cast<double>(t_fit.size());
  out.time_to_roll = mean_t - mean_u / rate;
  double sum = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (times[i] < 2.0 / 3.0 * duration) continue;
    sum += speeds[i], ++count;
    out.residual_slip = std::max(out.residual_slip, std::abs(slips[i]) / v0);
  }
  out.final_speed = sum / count;
  return out;
}

}  // namespace

TEST(SsdemWall, SlidingSphereRollsAtFiveSeventhsWithCundallStrackAfterTheCoulombTime) {
  config::Ssdem c = wall_law();
  c.mu_s = 0.3;
  c.cundall_strack = true;
  const double v0 = 1.0;
  const double t_star = 2.0 * v0 / (7.0 * c.mu_s * kG);
  const Sliding r = slide(c, v0, 3.0 * t_star);
  std::printf(
      "Cundall-Strack, eps_t 1: final speed / v0 = %.5f (5/7 = %.5f, %+.3f %%), t* = %.5f s (Coulomb %.5f s, "
      "%+.2f %%), slip at the end < %.1e v0\n",
      r.final_speed / v0, 5.0 / 7.0, 100 * (r.final_speed / (5.0 / 7.0 * v0) - 1), r.time_to_roll, t_star,
      100 * (r.time_to_roll / t_star - 1), r.residual_slip);
  EXPECT_NEAR(r.final_speed, 5.0 / 7.0 * v0, 0.01 * 5.0 / 7.0 * v0);
  EXPECT_NEAR(r.time_to_roll, t_star, 0.05 * t_star);
  EXPECT_LT(r.residual_slip, 0.01);
}

TEST(SsdemWall, SlidingSphereRollsAtFiveSeventhsWithThePkdgravSlipRule) {
  // pkdgrav's rule keeps only the dashpot in slip (capped at mu_s |F_N|), so friction while sliding is at
  // most Coulomb's and sliding lasts at least t*; the final speed is still 5/7 v0 (angular momentum about
  // the contact point). Two regimes: a tangential dashpot (eps_t < 1) strong enough to reach the cap, and
  // no dashpot (eps_t = 1), slow enough that the spring re-grows below the cap within a step
  // (k_t v0 dt < mu_s m g), giving the sawtooth friction of PHYSICS.md §2.3. Without a dashpot the
  // stick-slip rocking after the sliding only dies out through the spring resets: a longer run.
  struct Case {
    double eps_t, v0, run;  // run: in units of t*
  };
  for (const Case k : {Case{0.5, 1.0, 5.0}, Case{1.0, 0.1, 30.0}}) {
    config::Ssdem c = wall_law();
    c.mu_s = 0.3;
    c.eps_t = k.eps_t;
    const double t_star = 2.0 * k.v0 / (7.0 * c.mu_s * kG);
    const Sliding r = slide(c, k.v0, k.run * t_star);
    std::printf(
        "pkdgrav, eps_t %.1f, v0 %.1f m/s: final speed / v0 = %.5f (5/7 = %.5f, %+.3f %%), t* = %.5f s "
        "(Coulomb %.5f s, %+.1f %%), slip at the end < %.1e v0\n",
        k.eps_t, k.v0, r.final_speed / k.v0, 5.0 / 7.0, 100 * (r.final_speed / (5.0 / 7.0 * k.v0) - 1),
        r.time_to_roll, t_star, 100 * (r.time_to_roll / t_star - 1), r.residual_slip);
    EXPECT_NEAR(r.final_speed, 5.0 / 7.0 * k.v0, 0.01 * 5.0 / 7.0 * k.v0) << "eps_t " << k.eps_t;
    EXPECT_GE(r.time_to_roll, 0.99 * t_star) << "friction above Coulomb's, eps_t " << k.eps_t;
    EXPECT_LT(r.residual_slip, 0.01) << "eps_t " << k.eps_t;
  }
}

TEST(SsdemWall, RollingResistanceDeceleratesAtFiveSeventhsMuRBetaG) {
  for (const bool cundall_strack : {false, true}) {
    config::Ssdem c = wall_law();
    c.mu_s = 0.5;
    c.mu_r = 0.1;
    c.beta = 0.5;
    c.cundall_strack = cundall_strack;
    const double v0 = 0.5, expected = 5.0 / 7.0 * c.mu_r * c.beta * kG;
    const double lever = kRadius - kMass * kG / kStiffness;
    Scene s(c, resting_sphere(Vec3(v0, 0, 0), Vec3(0, v0 / lever, 0)));
    std::vector<double> t, v;
    double largest_slip = 0.0;
    while (s.p.velocity[0].x() > 0.1 * v0 && s.t < 2.0 * v0 / expected) {
      s.step();
      const double speed = s.p.velocity[0].x();
      if (speed > 0.9 * v0) continue;
      t.push_back(s.t), v.push_back(speed);
      largest_slip = std::max(largest_slip, std::abs(slip(s.p)) / v0);
    }
    ASSERT_GT(t.size(), 100u);
    const double deceleration = -slope(t, v);
    std::printf(
        "rolling resistance (%s): deceleration %.5f m/s^2, 5/7 mu_r beta g = %.5f (%+.3f %%), slip < %.1e "
        "v0\n",
        cundall_strack ? "Cundall-Strack" : "pkdgrav", deceleration, expected,
        100 * (deceleration / expected - 1), largest_slip);
    EXPECT_NEAR(deceleration, expected, 0.03 * expected);
    EXPECT_LT(largest_slip, 1e-3);  // it rolls: no sliding on the way
  }
}

TEST(SsdemWall, TwistingResistanceDeceleratesTheSpinAboutTheNormal) {
  config::Ssdem c = wall_law();
  c.mu_s = 0.5;
  c.mu_t = 0.5;
  c.beta = 0.5;
  const double w0 = 10.0;  // rad/s about +z, the wall's normal
  const double inertia = 0.4 * kMass * kRadius * kRadius;
  const double expected = c.mu_t * c.mu_s * c.beta * kRadius * kMass * kG / inertia;
  Scene s(c, resting_sphere(Vec3::Zero(), Vec3(0, 0, w0)));
  std::vector<double> t, w;
  double drift = 0.0;
  while (s.p.spin[0].z() > 0.1 * w0 && s.t < 2.0 * w0 / expected) {
    s.step();
    if (s.p.spin[0].z() < 0.9 * w0) t.push_back(s.t), w.push_back(s.p.spin[0].z());
    drift = std::max({drift, s.p.velocity[0].head<2>().norm(), s.p.spin[0].head<2>().norm() * kRadius});
  }
  ASSERT_GT(t.size(), 100u);
  const double deceleration = -slope(t, w);
  std::printf(
      "twisting: spin deceleration %.4f rad/s^2, mu_t mu_s beta R m g / I = %.4f (%+.3f %%); "
      "sideways motion < %.1e m/s\n",
      deceleration, expected, 100 * (deceleration / expected - 1), drift);
  EXPECT_NEAR(deceleration, expected, 0.03 * expected);
  EXPECT_LT(drift, 1e-9);  // a spin about the normal moves nothing sideways
}

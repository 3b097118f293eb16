// The contact law against the analytic linear spring-dashpot (PHYSICS.md §9.1) and against symmetry.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "gravel/dem/pair_force.hpp"

using namespace gravel;
using namespace gravel::dem;

namespace {

/// Analytic head-on collision of a linear spring-dashpot: restitution, duration, largest overlap.
struct Analytic {
  double eps, duration, max_overlap;
};
Analytic analytic(double k, double c, double mu, double v0) {
  const double w0 = std::sqrt(k / mu), alpha = c / (2 * mu), w1 = std::sqrt(w0 * w0 - alpha * alpha);
  return {std::exp(-alpha * std::numbers::pi / w1), std::numbers::pi / w1,
          v0 / w0 * std::exp(-(alpha / w1) * std::atan(w1 / alpha))};
}

struct Measured {
  double eps, duration, max_overlap, momentum_drift;
};

/// Two spheres (masses 2 and 3 kg) head on with approach speed v0, integrated with KDK and predicted
/// velocities (PHYSICS.md §1), the kernel as the force. They touch at t = phase * dt: phase 0 is the set-up
/// of §9.1's table (contact begins exactly at a step), phase 1/2 the middle of a step — the centre of the
/// phases at which contacts begin in a real run. The contact's end is interpolated between two steps.
Measured simulate(double eps, int steps_per_contact, double phase) {
  const double m1 = 2.0, m2 = 3.0, R = 0.5, k = 1e4, v0 = 0.1;
  const double mu = m1 * m2 / (m1 + m2);
  Law law;
  law.k_n = k, law.normal_damping = dashpot_factor(k, eps);
  const Analytic a = analytic(k, law.normal_damping * std::sqrt(mu), mu, v0);
  const double dt = a.duration / steps_per_contact;
  const double gap = phase * dt * v0;
  double x1 = -R - gap / 2, x2 = R + gap / 2, v1 = 0.07, v2 = v1 - v0, a1 = 0, a2 = 0;
  const double p0 = m1 * v1 + m2 * v2;
  double t = 0, t_end = -1, max_overlap = 0, previous = 0;
  History h;
  for (int step = 0; step < 10 * steps_per_contact && t_end < 0; ++step) {
    v1 += 0.5 * dt * a1, v2 += 0.5 * dt * a2;
    x1 += dt * v1, x2 += dt * v2;
    const double vp1 = v1 + 0.5 * dt * a1, vp2 = v2 + 0.5 * dt * a2;
    t += dt;
    const double overlap = 2 * R - (x2 - x1);
    a1 = a2 = 0;
    if (overlap > 0) {
      max_overlap = std::max(max_overlap, overlap);
      const double lever = R - overlap / 2;
      Geometry g{Vec3::UnitX(), overlap, lever, lever, R / 2, 0.0};
      Motion mo{Vec3(vp2 - vp1, 0, 0), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), mu};
      const Response r = contact_response<false, false, false, false>(law, g, mo, h, dt);
      a1 = r.force.x() / m1, a2 = -r.force.x() / m2;
    } else {
      t_end = t - dt + dt * previous / (previous - overlap);
    }
    previous = overlap;
    v1 += 0.5 * dt * a1, v2 += 0.5 * dt * a2;
  }
  return {(v2 - v1) / v0, t_end - phase * dt, max_overlap,
          std::abs(m1 * v1 + m2 * v2 - p0) / (m1 * std::abs(v1) + m2 * std::abs(v2))};
}

}  // namespace

TEST(PairForce, HeadOnRestitutionMatchesTheLinearSpringDashpot) {
  for (double eps : {0.2, 0.5, 0.8, 0.95}) {
    const double k = 1e4, mu = 2.0 * 3.0 / 5.0;
    const Analytic a = analytic(k, dashpot_factor(k, eps) * std::sqrt(mu), mu, 0.1);
    EXPECT_NEAR(a.eps, eps, 1e-12);  // the Cleary relation inverts the analytic restitution
    for (int steps : {30, 50}) {
      for (double phase : {0.5, 0.0}) {
        const Measured s = simulate(eps, steps, phase);
        const double tol = steps == 30 ? 0.02 : 0.01;
        std::printf(
            "eps_n %.2f, %d steps/contact, contact from %.1f dt: eps %.4f (%+.2f %%), duration %+.2f %%, "
            "max overlap %+.2f %%\n",
            eps, steps, phase, s.eps, 100 * (s.eps / eps - 1), 100 * (s.duration / a.duration - 1),
            100 * (s.max_overlap / a.max_overlap - 1));
        EXPECT_NEAR(s.eps, eps, tol * eps);
        EXPECT_NEAR(s.duration, a.duration, 0.02 * a.duration);
        // A contact that begins exactly at a step misses half a step of dashpot impulse: its largest
        // overlap is too deep by up to 4.9 % (eps 0.2, 30 steps); from mid-step it is within 0.5 %.
        if (phase > 0) {
          EXPECT_NEAR(s.max_overlap, a.max_overlap, 0.02 * a.max_overlap);
        }
        EXPECT_LT(s.momentum_drift, 1e-15);  // equal and opposite forces: momentum to round-off
      }
    }
  }
}

TEST(PairForce, TransportKeepsTheSpringInTheContactPlane) {
  const Vec3 n_old = Vec3(1, 0, 0), n = Vec3(1, 0.1, 0).normalized();
  const Vec3 s = Vec3(0, 0.3, 0.2);  // in the old plane
  const Vec3 t = transport(s, n_old, n, Vec3::Zero(), Vec3::Zero(), 0.1);
  EXPECT_NEAR(t.dot(n), 0.0, 1e-15);
  EXPECT_NEAR(t.norm(), s.norm(), 1e-15);
}

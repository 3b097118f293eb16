// PHYSICS.md §9.1 through the whole contact module (pair list, law, sums, integrator): two spheres head
// on. Restitution, contact duration and largest overlap against the analytic linear spring-dashpot,
// written out here independently of bench::head_on_analytic.
#include "gravel/bench/head_on.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

using namespace gravel;

namespace {

struct Analytic {
  double duration, x_max;
};

/// m = 2 and 3 kg (mu = 1.2 kg), k = 1e4 N/m, v0 = 0.1 m/s: x'' + 2 alpha x' + w0^2 x = 0 with the damping
/// alpha that gives eps = exp(-alpha pi / w1).
Analytic analytic(double eps) {
  const double mu = 1.2, k = 1e4, v0 = 0.1;
  const double w0 = std::sqrt(k / mu);
  const double l = std::log(eps);
  const double alpha = -l * w0 / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
  const double w1 = std::sqrt(w0 * w0 - alpha * alpha);
  return {std::numbers::pi / w1, v0 / w0 * std::exp(-(alpha / w1) * std::atan(w1 / alpha))};
}

}  // namespace

TEST(SsdemHeadOn, RestitutionDurationAndOverlapMatchTheAnalyticSpringDashpot) {
  for (double eps : {0.2, 0.5, 0.8, 0.95}) {
    const Analytic a = analytic(eps);
    for (double steps : {30.0, 50.0}) {
      const bench::HeadOnResult o = bench::head_on_collision({eps, steps, 0.5});
      std::printf(
          "eps_n %.2f, %2.0f steps/contact: eps %+.2f %%, duration %+.2f %%, max overlap %+.2f %%, momentum "
          "%.1e\n",
          eps, steps, 100 * (o.eps_n / eps - 1), 100 * (o.duration / a.duration - 1),
          100 * (o.max_overlap / a.x_max - 1), o.momentum_error);
      EXPECT_NEAR(o.eps_n, eps, (steps == 30 ? 0.02 : 0.01) * eps);
      EXPECT_NEAR(o.duration, a.duration, 0.02 * a.duration);
      EXPECT_NEAR(o.max_overlap, a.x_max, 0.02 * a.x_max);
      EXPECT_LT(o.momentum_error, 1e-14);
    }
  }
}

// Where in a step the contact begins changes the discrete answer. The restitution and the duration stay
// within the tolerances above from any phase; the largest overlap, sampled only at steps, can be missed or
// overshot by a few per cent at strong damping when the contact begins exactly on a step (phase 0: the
// first step sees no force at all), so it gets 6 % there.
TEST(SsdemHeadOn, AnyPhaseOfTheContactStartWithinAStep) {
  for (double eps : {0.2, 0.5, 0.8, 0.95}) {
    const Analytic a = analytic(eps);
    for (double phase : {0.0, 0.25, 0.75}) {
      const bench::HeadOnResult o = bench::head_on_collision({eps, 30.0, phase});
      std::printf(
          "eps_n %.2f, 30 steps/contact, phase %.2f: eps %+.2f %%, duration %+.2f %%, max overlap %+.2f %%\n",
          eps, phase, 100 * (o.eps_n / eps - 1), 100 * (o.duration / a.duration - 1),
          100 * (o.max_overlap / a.x_max - 1));
      EXPECT_NEAR(o.eps_n, eps, 0.02 * eps);
      EXPECT_NEAR(o.duration, a.duration, 0.02 * a.duration);
      EXPECT_NEAR(o.max_overlap, a.x_max, 0.06 * a.x_max);
    }
  }
}

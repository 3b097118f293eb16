// handoff: measurements of settle_ball by ball size (not run by default: the cases are DISABLED_). One JSON
// line per ball on stdout: the settling run's report, the interior packing fraction and phi in shells of
// two radii, all from the returned ball (sphere volumes inside balls, exact). Run:
//
//   build/tests/handoff_unit --gtest_also_run_disabled_tests --gtest_filter='SettleMeasure.*'
//
// Environment (all optional): GRAVEL_SETTLE_N (comma list, default 4000,9000,18000,40000), and overrides of
// SettleParams: GRAVEL_SETTLE_DAMPING_TIME, GRAVEL_SETTLE_MAX_OVERLAP, GRAVEL_SETTLE_STEPS_PER_CONTACT,
// GRAVEL_SETTLE_CLOUD (cloud_packing_fraction), GRAVEL_SETTLE_MU_S, GRAVEL_SETTLE_MU_R,
// GRAVEL_SETTLE_KINETIC_FRACTION, GRAVEL_SETTLE_MAX_STEPS, GRAVEL_SETTLE_SEED.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "gravel/handoff/aggregate.hpp"
#include "gravel/handoff/settle.hpp"
#include "aggregate_checks.hpp"

namespace gravel::handoff {
namespace {

using test::ball_volume;
using test::sphere_in_ball;

double env_number(const char* name, double fallback) {
  const char* s = std::getenv(name);
  return s && *s ? std::strtod(s, nullptr) : fallback;
}

std::vector<std::int64_t> env_sizes() {
  const char* s = std::getenv("GRAVEL_SETTLE_N");
  std::string text = s && *s ? s : "4000,9000,18000,40000";
  std::vector<std::int64_t> sizes;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) sizes.push_back(std::stoll(item));
  return sizes;
}

/// Sphere volume inside the ball of radius R about the origin.
double volume_inside(const particles::ParticleSet& s, double R) {
  double v = 0.0;
  for (std::size_t k = 0; k < s.size(); ++k) v += sphere_in_ball(s.radius[k], R, s.position[k].norm());
  return v;
}

TEST(SettleMeasure, DISABLED_BallsBySize) {
  for (const std::int64_t n : env_sizes()) {
    SettleParams p;
    p.n = n;
    p.damping_time = env_number("GRAVEL_SETTLE_DAMPING_TIME", p.damping_time);
    p.max_overlap = env_number("GRAVEL_SETTLE_MAX_OVERLAP", p.max_overlap);
    p.steps_per_contact = env_number("GRAVEL_SETTLE_STEPS_PER_CONTACT", p.steps_per_contact);
    p.cloud_packing_fraction = env_number("GRAVEL_SETTLE_CLOUD", p.cloud_packing_fraction);
    p.mu_s = env_number("GRAVEL_SETTLE_MU_S", p.mu_s);
    p.mu_r = env_number("GRAVEL_SETTLE_MU_R", p.mu_r);
    p.kinetic_fraction = env_number("GRAVEL_SETTLE_KINETIC_FRACTION", p.kinetic_fraction);
    p.max_steps = static_cast<std::int64_t>(env_number("GRAVEL_SETTLE_MAX_STEPS", static_cast<double>(p.max_steps)));
    const auto seed = static_cast<std::uint64_t>(env_number("GRAVEL_SETTLE_SEED", 7));
    const SettledBall ball = settle_ball(p, seed);
    const SettleReport& r = ball.report;
    const particles::ParticleSet& s = ball.particles;
    // phi in shells 2 radii thick, out to the outer radius.
    std::string shells;
    for (double lo = 0.0; lo + 2.0 <= r.outer_radius + 1e-9; lo += 2.0) {
      const double hi = lo + 2.0;
      const double phi = (volume_inside(s, hi) - volume_inside(s, lo)) / (ball_volume(hi) - ball_volume(lo));
      char item[32];
      std::snprintf(item, sizeof item, "%s%.4f", shells.empty() ? "" : ",", phi);
      shells += item;
    }
    const double gap = min_gap(s.position, s.radius);
    std::printf("{\"n\":%lld,\"settled\":%s,\"steps\":%lld,\"seconds\":%.2f,\"contact_seconds\":%.2f,"
                "\"gravity_seconds\":%.2f,\"k_n\":%.6g,\"dt\":%.6g,\"damping_time\":%.6g,\"kinetic_ratio\":%.3e,"
                "\"largest_overlap\":%.5f,\"rest_overlap\":%.5f,\"push_sweeps\":%d,\"push_lists\":%d,\"expansion\":%.6f,"
                "\"outer_radius\":%.3f,\"interior_radius\":%.3f,\"rest_phi\":%.4f,\"interior_phi\":%.4f,\"min_gap\":%.3e,"
                "\"shells_2r\":[%s]}\n",
                static_cast<long long>(n), r.settled ? "true" : "false", static_cast<long long>(r.steps), r.seconds,
                r.contact_seconds, r.gravity_seconds, r.k_n, r.dt, r.damping_time, r.final_kinetic / r.peak_kinetic,
                r.largest_overlap, r.rest_overlap, r.push_sweeps, r.push_lists, r.expansion, r.outer_radius,
                r.interior_radius, r.rest_packing_fraction, r.interior_packing_fraction, gap, shells.c_str());
    std::fflush(stdout);
    EXPECT_GE(gap, 0.0);
  }
}

}  // namespace
}  // namespace gravel::handoff

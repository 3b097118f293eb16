// handoff: measurements of the settled ball and aggregate by size (not run by default: the cases are
// DISABLED_). One JSON line per ball or aggregate on stdout. Run:
//
//   cd build && OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 ./tests/handoff_unit
//       --gtest_also_run_disabled_tests --gtest_filter='SettleMeasure.*Balls*'      (one line)
//
// or --gtest_filter='SettleMeasure.*Carved*' (the DISABLED_ prefix is part of the names: '*Balls*').
//
// BallsBySize: settle_ball alone, its report, and phi in shells of two radii from the returned ball (sphere
// volumes inside balls, exact). CarvedBySize: build_aggregate of a shape of jittered lattice points (a ball,
// or an ellipsoid of axes 1 : 0.8 : 0.6) at each n_core, its report and an independent overlap sweep.
// Environment (all optional): GRAVEL_SETTLE_N (comma list; balls: 4000,9000,18000,40000; carved: n_core,
// 5000,20000,50000), GRAVEL_SETTLE_SHAPE (ball | ellipsoid, carved only), and overrides of SettleParams:
// GRAVEL_SETTLE_DAMPING_TIME, GRAVEL_SETTLE_MAX_OVERLAP, GRAVEL_SETTLE_STEPS_PER_CONTACT,
// GRAVEL_SETTLE_CLOUD (cloud_packing_fraction), GRAVEL_SETTLE_MU_S, GRAVEL_SETTLE_MU_R,
// GRAVEL_SETTLE_KINETIC_FRACTION, GRAVEL_SETTLE_MAX_STEPS, GRAVEL_SETTLE_SEED.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <sstream>
#include <string>
#include <vector>

#include "aggregate_checks.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/handoff/aggregate.hpp"
#include "gravel/handoff/settle.hpp"

namespace gravel::handoff {
namespace {

using test::ball_volume;
using test::sphere_in_ball;

double env_number(const char* name, double fallback) {
  const char* s = std::getenv(name);
  return s && *s ? std::strtod(s, nullptr) : fallback;
}

std::vector<std::int64_t> env_sizes(const char* fallback) {
  const char* s = std::getenv("GRAVEL_SETTLE_N");
  std::string text = s && *s ? s : fallback;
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

/// The defaults with the overrides from the environment.
SettleParams env_settle_params() {
  SettleParams p;
  p.damping_time = env_number("GRAVEL_SETTLE_DAMPING_TIME", p.damping_time);
  p.max_overlap = env_number("GRAVEL_SETTLE_MAX_OVERLAP", p.max_overlap);
  p.steps_per_contact = env_number("GRAVEL_SETTLE_STEPS_PER_CONTACT", p.steps_per_contact);
  p.cloud_packing_fraction = env_number("GRAVEL_SETTLE_CLOUD", p.cloud_packing_fraction);
  p.mu_s = env_number("GRAVEL_SETTLE_MU_S", p.mu_s);
  p.mu_r = env_number("GRAVEL_SETTLE_MU_R", p.mu_r);
  p.kinetic_fraction = env_number("GRAVEL_SETTLE_KINETIC_FRACTION", p.kinetic_fraction);
  p.max_steps =
      static_cast<std::int64_t>(env_number("GRAVEL_SETTLE_MAX_STEPS", static_cast<double>(p.max_steps)));
  return p;
}

std::uint64_t env_seed() {
  return static_cast<std::uint64_t>(env_number("GRAVEL_SETTLE_SEED", 7));
}

TEST(SettleMeasure, DISABLED_BallsBySize) {
  for (const std::int64_t n : env_sizes("4000,9000,18000,40000")) {
    SettleParams p = env_settle_params();
    p.n = n;
    const std::uint64_t seed = env_seed();
    const std::clock_t cpu = std::clock();
    const SettledBall ball = settle_ball(p, seed);
    const double cpu_seconds = static_cast<double>(std::clock() - cpu) / CLOCKS_PER_SEC;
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
    std::printf(
        "{\"n\":%lld,\"settled\":%s,\"steps\":%lld,\"seconds\":%.2f,\"cpu_seconds\":%.2f,\"contact_seconds\":"
        "%.2f,"
        "\"gravity_seconds\":%.2f,\"cloud_seconds\":%.2f,\"push_seconds\":%.2f,\"k_n\":%.6g,\"dt\":%.6g,"
        "\"damping_time\":%.6g,\"kinetic_ratio\":%.3e,"
        "\"largest_overlap\":%.5f,\"rest_overlap\":%.5f,\"push_sweeps\":%d,\"push_lists\":%d,\"expansion\":%."
        "6f,"
        "\"outer_radius\":%.3f,\"interior_radius\":%.3f,\"rest_phi\":%.4f,\"interior_phi\":%.4f,\"min_gap\":%"
        ".3e,"
        "\"shells_2r\":[%s]}\n",
        static_cast<long long>(n), r.settled ? "true" : "false", static_cast<long long>(r.steps), r.seconds,
        cpu_seconds, r.contact_seconds, r.gravity_seconds, r.cloud_seconds, r.push_seconds, r.k_n, r.dt,
        r.damping_time, r.final_kinetic / r.peak_kinetic, r.largest_overlap, r.rest_overlap, r.push_sweeps,
        r.push_lists, r.expansion, r.outer_radius, r.interior_radius, r.rest_packing_fraction,
        r.interior_packing_fraction, gap, shells.c_str());
    std::fflush(stdout);
    EXPECT_GE(gap, 0.0);
  }
}

/// Jittered cubic-lattice points of spacing d inside the ellipsoid of semi-axes `axes`: an SPH body.
Shape lattice_shape(const Vec3& axes, double d) {
  Rng rng(21);
  std::vector<Vec3> points;
  const Vec3 n = (2.0 * axes / d).array().ceil().matrix();
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i) {
        Vec3 x = -axes + d * Vec3(i + 0.5, j + 0.5, k + 0.5);
        for (int a = 0; a < 3; ++a) x[a] += d * rng.uniform(-0.15, 0.15);
        if (x.cwiseQuotient(axes).squaredNorm() < 1.0) points.push_back(x);
      }
  ShapeParams params;
  params.spacing = d;
  params.volume = static_cast<double>(points.size()) * d * d * d;
  return Shape::build(points, params);
}

TEST(SettleMeasure, DISABLED_CarvedBySize) {
  constexpr double d = 1000.0;  // m
  const char* name = std::getenv("GRAVEL_SETTLE_SHAPE");
  const std::string shape_name = name && *name ? name : "ball";
  const Vec3 axes = shape_name == "ellipsoid" ? Vec3(15 * d, 12 * d, 9 * d) : Vec3::Constant(12 * d);
  const Shape shape = lattice_shape(axes, d);
  for (const std::int64_t n_core : env_sizes("5000,20000,50000")) {
    AggregateParams p;
    p.kind = AggregateKind::settled;
    p.n_core = n_core;
    p.core_mass = 1e16;
    p.settle = env_settle_params();
    p.settle_max_n = std::int64_t{1} << 40;
    Stopwatch clock;
    const std::clock_t cpu = std::clock();
    const Aggregate a = build_aggregate(shape, p, env_seed());
    const double seconds = clock.seconds();
    const double cpu_seconds = static_cast<double>(std::clock() - cpu) / CLOCKS_PER_SEC;
    const AggregateReport& r = a.report;
    const SettleReport& t = r.settle;
    const double sweep_gap = test::sweep_min_gap(a.particles);
    std::printf(
        "{\"shape\":\"%s\",\"n_core\":%lld,\"n_settled\":%lld,\"n_carved\":%lld,\"steps\":%lld,"
        "\"settle_seconds\":%.2f,\"seconds\":%.2f,\"cpu_seconds\":%.2f,\"contact_seconds\":%.2f,"
        "\"gravity_seconds\":%.2f,\"cloud_seconds\":%.2f,\"push_seconds\":%.2f,\"k_n\":%.6g,\"dt\":%.6g,"
        "\"kinetic_ratio\":%.3e,"
        "\"largest_overlap\":%.5f,\"rest_overlap\":%.5f,\"push_sweeps\":%d,\"expansion\":%.6f,"
        "\"rest_phi\":%.4f,\"interior_phi\":%.4f,\"phi_eff\":%.4f,\"min_gap_over_r\":%.3e,"
        "\"sweep_gap_over_r\":%.3e}\n",
        shape_name.c_str(), static_cast<long long>(n_core), static_cast<long long>(r.n_settled),
        static_cast<long long>(r.n_carved), static_cast<long long>(t.steps), t.seconds, seconds, cpu_seconds,
        t.contact_seconds, t.gravity_seconds, t.cloud_seconds, t.push_seconds, t.k_n, t.dt,
        t.final_kinetic / t.peak_kinetic, t.largest_overlap, t.rest_overlap, t.push_sweeps, t.expansion,
        t.rest_packing_fraction, t.interior_packing_fraction, r.effective_packing_fraction,
        r.min_gap / r.radius_max, sweep_gap / r.radius_max);
    std::fflush(stdout);
    EXPECT_GE(sweep_gap, 0.0);
  }
}

}  // namespace
}  // namespace gravel::handoff

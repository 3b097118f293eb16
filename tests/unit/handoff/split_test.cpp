// handoff: the core/ejecta split — friends-of-friends against brute force, the two-body escape rule on a
// hand-built ball at and around the escape speed, detached bound clumps, and the synthetic impact whose core
// the generator knows.
#include "gravel/handoff/split.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <vector>

#include "gravel/core/constants.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/ic/sph_impact.hpp"

namespace gravel::handoff {
namespace {

/// O(N^2) friends-of-friends: union of every pair closer than max(l_i, l_j); label = smallest index.
std::vector<std::uint32_t> brute_force_fof(const std::vector<Vec3>& x, const std::vector<double>& l) {
  const std::size_t n = x.size();
  std::vector<std::uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  const auto find = [&](std::uint32_t i) {
    while (parent[i] != i) i = parent[i];
    return i;
  };
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double li = l.size() == 1 ? l[0] : std::max(l[i], l[j]);
      const Vec3 d = x[i] - x[j];
      if (d.x() * d.x() + d.y() * d.y() + d.z() * d.z() < li * li) {
        const std::uint32_t a = find(static_cast<std::uint32_t>(i)), b = find(static_cast<std::uint32_t>(j));
        parent[std::max(a, b)] = std::min(a, b);
      }
    }
  std::vector<std::uint32_t> label(n);
  for (std::size_t i = 0; i < n; ++i) label[i] = find(static_cast<std::uint32_t>(i));
  return label;
}

std::size_t n_groups(const std::vector<std::uint32_t>& label) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < label.size(); ++i) n += label[i] == i;
  return n;
}

TEST(FriendsOfFriends, MatchesBruteForceWithOneLength) {
  Rng rng(11);
  std::vector<Vec3> x(2000);
  for (auto& p : x) p = Vec3(rng.uniform(), rng.uniform(), rng.uniform());
  // Near the percolation threshold (n l^3 ~ 0.65 for the mean number of friends ~2.7): many groups.
  for (double l : {0.03, 0.06, 0.085}) {
    const std::vector<double> lengths{l};
    const auto expected = brute_force_fof(x, lengths);
    const auto got = friends_of_friends(x, lengths);
    EXPECT_EQ(got, expected) << "l = " << l;
    EXPECT_GT(n_groups(expected), 1u);
    EXPECT_LT(n_groups(expected), x.size());
  }
}

TEST(FriendsOfFriends, MatchesBruteForceWithPerParticleLengths) {
  Rng rng(12);
  std::vector<Vec3> x(1500);
  std::vector<double> l(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = Vec3(rng.uniform(), rng.uniform(), 0.3 * rng.uniform());  // a slab: some anisotropy
    l[i] = rng.uniform(0.01, 0.07);
  }
  const auto expected = brute_force_fof(x, l);
  EXPECT_EQ(friends_of_friends(x, l), expected);
  EXPECT_GT(n_groups(expected), 10u);
}

TEST(FriendsOfFriends, RejectsBadLengths) {
  const std::vector<Vec3> x(3, Vec3::Zero());
  EXPECT_THROW((void)friends_of_friends(x, std::vector<double>{0.0}), std::invalid_argument);
  EXPECT_THROW((void)friends_of_friends(x, std::vector<double>{1.0, 1.0}), std::invalid_argument);
  // Coincident points are friends at any positive length.
  EXPECT_EQ(friends_of_friends(x, std::vector<double>{1e-9}), (std::vector<std::uint32_t>{0, 0, 0}));
}

// ---- a hand-built ball ------------------------------------------------------------------------------------

constexpr double kSpacing = 100.0;  // m
constexpr double kDensity = 2700.0;
constexpr int kBallRadius = 10;  // lattice spacings

void add_particle(particles::SphState& s, const Vec3& x, const Vec3& v) {
  s.position.push_back(x);
  s.velocity.push_back(v);
  s.mass.push_back(kDensity * kSpacing * kSpacing * kSpacing);
  s.density.push_back(kDensity);
  s.smoothing_length.push_back(1.5 * kSpacing);
  s.material.push_back(0);
  s.damage.push_back(0.0);
}

/// A ball of simple-cubic sites at rest, symmetric about the origin (centre of mass 0).
particles::SphState ball() {
  particles::SphState s;
  for (int i = -kBallRadius; i <= kBallRadius; ++i)
    for (int j = -kBallRadius; j <= kBallRadius; ++j)
      for (int k = -kBallRadius; k <= kBallRadius; ++k)
        if (i * i + j * j + k * k <= kBallRadius * kBallRadius)
          add_particle(s, kSpacing * Vec3(i, j, k), Vec3::Zero());
  return s;
}

double total_mass(const particles::SphState& s) {
  return std::accumulate(s.mass.begin(), s.mass.end(), 0.0);
}

/// Two-body escape speed from the ball (plus the particle) at x.
double escape_speed(const particles::SphState& ball_state, const Vec3& x) {
  const double m = kDensity * kSpacing * kSpacing * kSpacing;
  return std::sqrt(2.0 * constants::G * (total_mass(ball_state) + m) / x.norm());
}

TEST(SplitCore, ParticleTouchingTheBallIsCoreJustBelowEscapeAndEjectaJustAbove) {
  const particles::SphState b = ball();
  const std::size_t n_ball = b.size();
  // One lattice spacing above the top site: a friend of the ball, so in the largest group (the seed).
  const Vec3 x(0.0, 0.0, (kBallRadius + 1) * kSpacing);
  const double v_esc = escape_speed(b, x);
  ASSERT_GT(v_esc, 0.5);  // m/s: ~1.2 for this ball
  for (const double f : {1.0 - 1e-6, 1.0 + 1e-6}) {
    particles::SphState s = b;
    add_particle(s, x, Vec3(f * v_esc, 0.0, 0.0));
    const SplitResult r = split_core(s);
    EXPECT_EQ(r.n_largest_group, n_ball + 1) << "the particle touches the ball";
    EXPECT_TRUE(r.converged);
    const bool bound = f < 1.0;
    EXPECT_EQ(r.is_core.back(), bound ? 1 : 0) << "v / v_esc = " << f;
    EXPECT_EQ(r.n_core, n_ball + (bound ? 1 : 0));
    EXPECT_EQ(r.n_ejecta, bound ? 0u : 1u);
    EXPECT_TRUE(std::all_of(r.is_core.begin(), r.is_core.end() - 1, [](std::uint8_t c) { return c == 1; }));
    // The aggregate's centre of mass and velocity are those of its members.
    const double m = s.mass.back();
    const double mass = static_cast<double>(r.n_core) * m;
    EXPECT_NEAR(r.core_mass, mass, 1e-12 * mass);
    const Vec3 expected_x = bound ? Vec3(m * x / mass) : Vec3::Zero();
    const Vec3 expected_v = bound ? Vec3(m * f * v_esc * Vec3::UnitX() / mass) : Vec3::Zero();
    EXPECT_LT((r.core_position - expected_x).norm(), 1e-9 * kSpacing);
    EXPECT_LT((r.core_velocity - expected_v).norm(), 1e-12 * v_esc);

    // add_only keeps every member of the largest group, bound or not.
    SplitParams add_only;
    add_only.rule = BoundnessRule::add_only;
    EXPECT_EQ(split_core(s, add_only).is_core.back(), 1);
  }
}

TEST(SplitCore, DetachedParticleFollowsTheEscapeSpeedOnlyWithoutConnectivity) {
  const particles::SphState b = ball();
  const Vec3 x(3.0 * kBallRadius * kSpacing, 0.0, 0.0);  // far outside the linking length
  const double v_esc = escape_speed(b, x);
  SplitParams any_bound;
  any_bound.connected_only = false;
  for (const double f : {0.999, 1.001}) {
    particles::SphState s = b;
    add_particle(s, x, Vec3(0.0, 0.0, -f * v_esc));
    const bool bound = f < 1.0;
    const SplitResult connected = split_core(s);
    EXPECT_EQ(connected.is_core.back(), 0) << "detached: ejecta even when bound";
    EXPECT_EQ(connected.n_bound, b.size() + (bound ? 1 : 0));
    const SplitResult loose = split_core(s, any_bound);
    EXPECT_EQ(loose.is_core.back(), bound ? 1 : 0) << "v / v_esc = " << f;
  }
}

TEST(SplitCore, DetachedBoundClumpStaysEjecta) {
  particles::SphState s = ball();
  const std::size_t n_ball = s.size();
  // A 7-particle clump (a site and its 6 lattice neighbours) at 3 ball radii, moving at 0.3 v_esc.
  const Vec3 centre(0.0, 3.0 * kBallRadius * kSpacing, 0.0);
  const Vec3 v = 0.3 * escape_speed(s, centre) * Vec3(1.0, 0.0, 0.0);
  add_particle(s, centre, v);
  for (int axis = 0; axis < 3; ++axis)
    for (const double sign : {-1.0, 1.0}) add_particle(s, centre + sign * kSpacing * Vec3::Unit(axis), v);
  const SplitResult r = split_core(s);
  EXPECT_EQ(r.n_core, n_ball);
  EXPECT_EQ(r.n_ejecta, 7u);
  EXPECT_EQ(r.n_groups, 2u);
  EXPECT_EQ(r.n_bound, n_ball + 7) << "the clump is bound, but not connected";
  SplitParams any_bound;
  any_bound.connected_only = false;
  EXPECT_EQ(split_core(s, any_bound).n_core, n_ball + 7);
}

TEST(SplitCore, ThresholdsExcludeParticles) {
  particles::SphState s = ball();
  const std::size_t n_ball = s.size();
  const Vec3 x(0.0, 0.0, (kBallRadius + 1) * kSpacing);
  add_particle(s, x, Vec3::Zero());  // touching and at rest: core without thresholds
  s.damage.back() = 0.9;
  add_particle(s, -x, Vec3::Zero());
  s.density.back() = 0.4 * kDensity;
  EXPECT_EQ(split_core(s).n_core, n_ball + 2);
  SplitParams damage;
  damage.max_damage = 0.5;
  const SplitResult rd = split_core(s, damage);
  EXPECT_EQ(rd.n_core, n_ball + 1);
  EXPECT_EQ(rd.is_core[n_ball], 0);
  EXPECT_EQ(rd.n_candidates, n_ball + 1);
  SplitParams dense;
  dense.density_fraction = 0.5;  // rho_0 = the median density = kDensity
  const SplitResult rr = split_core(s, dense);
  EXPECT_EQ(rr.n_core, n_ball + 1);
  EXPECT_EQ(rr.is_core[n_ball + 1], 0);
}

TEST(SplitCore, RejectsInvalidParameters) {
  const particles::SphState s = ball();
  SplitParams p;
  p.linking_factor = 0.0;
  EXPECT_THROW((void)split_core(s, p), ConfigError);
  p = {};
  p.max_iterations = 0;
  EXPECT_THROW((void)split_core(s, p), ConfigError);
  p = {};
  p.density_fraction = 10.0;  // nobody is ten times denser than the median
  EXPECT_THROW((void)split_core(s, p), PhysicsError);
}

// ---- the synthetic impact
// -----------------------------------------------------------------------------------

const ic::SphImpactState& impact() {
  static const ic::SphImpactState state = [] {
    ic::SphImpact p;
    p.n = 60000;
    return ic::sph_impact(p, 3);
  }();
  return state;
}

/// Bound to the aggregate `core` by the rule split_core uses: members against the aggregate without
/// themselves. Sums in long double, independently of the code under test.
std::vector<std::uint8_t> bound_to(const particles::SphState& s, const std::vector<std::uint8_t>& core) {
  long double m = 0, mx[3] = {0, 0, 0}, mv[3] = {0, 0, 0};
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!core[i]) continue;
    m += s.mass[i];
    for (int d = 0; d < 3; ++d) {
      mx[d] += static_cast<long double>(s.mass[i]) * s.position[i][d];
      mv[d] += static_cast<long double>(s.mass[i]) * s.velocity[i][d];
    }
  }
  std::vector<std::uint8_t> bound(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const long double rest = core[i] ? m - s.mass[i] : m;
    long double r2 = 0, u2 = 0;
    for (int d = 0; d < 3; ++d) {
      const long double own = core[i] ? static_cast<long double>(s.mass[i]) : 0.0L;
      const long double x = (mx[d] - own * s.position[i][d]) / rest;
      const long double v = (mv[d] - own * s.velocity[i][d]) / rest;
      r2 += (s.position[i][d] - x) * (s.position[i][d] - x);
      u2 += (s.velocity[i][d] - v) * (s.velocity[i][d] - v);
    }
    bound[i] = u2 < 2.0L * constants::G * (rest + s.mass[i]) / std::sqrt(r2);
  }
  return bound;
}

TEST(SplitCore, RecoversTheGeneratorsCore) {
  const auto& g = impact();
  const std::size_t n = g.state.size();
  // The generator keeps every ejecta particle >= ~2.5 d from the core surface and jitters the core lattice
  // by <= 0.12 d per axis (neighbours <= 1.29 d apart), so any linking length in (1.29 d, ~2.4 d) separates
  // them. Slow ejecta that are bound are nevertheless detached, so the connectivity rule leaves them out.
  struct Case {
    LinkingScale scale;
    double b;
  };
  for (const Case c : {Case{LinkingScale::spacing, 1.5}, Case{LinkingScale::spacing, 2.0},
                       Case{LinkingScale::smoothing_length, 1.0}}) {
    SplitParams p;
    p.scale = c.scale;
    p.linking_factor = c.b;
    const SplitResult r = split_core(g.state, p);
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < n; ++i) wrong += r.is_core[i] != (i < g.n_core ? 1 : 0);
    EXPECT_EQ(wrong, 0u) << "b = " << c.b;
    EXPECT_EQ(r.n_core, g.n_core);
    EXPECT_EQ(r.n_largest_group, g.n_core) << "the generator's core is one FoF group, the largest";
    EXPECT_TRUE(r.converged);
    EXPECT_NEAR(r.spacing, g.spacing, 0.03 * g.spacing);
    std::printf(
        "[ split ] n = %zu, b = %.1f: core %zu, bound %zu, groups %zu, %d iterations, fof %.3f s, "
        "boundness %.3f s, total %.3f s\n",
        n, c.b, r.n_core, r.n_bound, r.n_groups, r.iterations, r.fof_seconds, r.boundness_seconds, r.seconds);
  }
}

TEST(SplitCore, WithoutConnectivityTheBoundSlowEjectaJoinAtAFixedPoint) {
  const auto& g = impact();
  const std::size_t n = g.state.size();
  SplitParams p;
  p.connected_only = false;
  const SplitResult r = split_core(g.state, p);
  ASSERT_TRUE(r.converged);
  // The whole generator core is bound (rotation ~0.25 v_esc at the surface, expansion 1 m/s).
  for (std::size_t i = 0; i < g.n_core; ++i) ASSERT_EQ(r.is_core[i], 1) << i;
  // The extra members are slow ejecta only: launched at 0.3-1.2 v_esc a few spacings above the surface,
  // the slower ones are bound by the two-body rule; the fast ejecta leave at >= 1.5 v_esc.
  std::size_t n_slow_bound = 0;
  for (std::size_t i = g.n_core; i < n; ++i) {
    if (!r.is_core[i]) continue;
    EXPECT_GE(i, n - g.n_slow) << "fast ejecta particle " << i << " counted as core";
    ++n_slow_bound;
  }
  EXPECT_GT(n_slow_bound, 0u);
  EXPECT_LT(n_slow_bound, g.n_slow);
  // A fixed point: membership is exactly the two-body rule against the aggregate itself.
  const auto bound = bound_to(g.state, r.is_core);
  std::size_t mismatch = 0;
  for (std::size_t i = 0; i < n; ++i) mismatch += bound[i] != r.is_core[i];
  EXPECT_EQ(mismatch, 0u);
  std::printf("[ split ] without connectivity: %zu of %llu slow ejecta bound, %d iterations\n", n_slow_bound,
              static_cast<unsigned long long>(g.n_slow), r.iterations);
}

TEST(SplitCore, DeterministicAndIndependentOfOrder) {
  const auto& g = impact();
  const SplitResult a = split_core(g.state);
  const SplitResult b = split_core(g.state);
  EXPECT_EQ(a.is_core, b.is_core);
  EXPECT_EQ(a.core_position, b.core_position);  // bit for bit
  EXPECT_EQ(a.core_velocity, b.core_velocity);
  EXPECT_EQ(a.iterations, b.iterations);

  // The same particles in reverse order: the same partition; mass and centre of mass to round-off
  // (compensated sums).
  particles::SphState reversed = g.state;
  std::reverse(reversed.position.begin(), reversed.position.end());
  std::reverse(reversed.velocity.begin(), reversed.velocity.end());
  std::reverse(reversed.mass.begin(), reversed.mass.end());
  std::reverse(reversed.density.begin(), reversed.density.end());
  std::reverse(reversed.smoothing_length.begin(), reversed.smoothing_length.end());
  std::reverse(reversed.material.begin(), reversed.material.end());
  std::reverse(reversed.damage.begin(), reversed.damage.end());
  const SplitResult c = split_core(reversed);
  std::vector<std::uint8_t> back(c.is_core.rbegin(), c.is_core.rend());
  EXPECT_EQ(back, a.is_core);
  EXPECT_NEAR(c.core_mass, a.core_mass, 1e-14 * a.core_mass);
  EXPECT_LT((c.core_position - a.core_position).norm(), 1e-12 * g.shape.radius);
}

}  // namespace
}  // namespace gravel::handoff

// merge: hard-sphere collisions against answers worked out by hand (PHYSICS.md §3): the restitution of a
// bounce, the conservation of a merge, the two thresholds of merge-or-bounce, and a drift that finds every
// collision of a chain and of simultaneous impacts, in time order.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "gravel/core/error.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/merge/collide.hpp"
#include "gravel/merge/hard_sphere.hpp"
#include "sphere_bodies.hpp"

using namespace gravel;
using merge::Body;
using testing_support::set_of;
using testing_support::sphere;

namespace {

constexpr double kG = 6.674e-11;

struct Totals {
  double mass = 0.0;
  Vec3 momentum = Vec3::Zero(), angular = Vec3::Zero();  // angular: about the origin, orbit + spin
};

Totals totals(const particles::ParticleSet& p) {
  Totals t;
  for (std::size_t i = 0; i < p.size(); ++i) {
    t.mass += p.mass[i];
    t.momentum += p.mass[i] * p.velocity[i];
    t.angular += p.mass[i] * p.position[i].cross(p.velocity[i]) +
                 0.4 * p.mass[i] * p.radius[i] * p.radius[i] * p.spin[i];
  }
  return t;
}

void expect_conserved(const Totals& before, const Totals& after, double tol) {
  EXPECT_EQ(after.mass, before.mass);
  EXPECT_LE((after.momentum - before.momentum).norm(), tol * before.momentum.norm());
  EXPECT_LE((after.angular - before.angular).norm(), tol * before.angular.norm());
}

merge::CollideParams merge_only() {
  merge::CollideParams c;
  c.outcomes.merge = true, c.outcomes.bounce = false;
  c.G = kG;
  return c;
}

merge::CollideParams bounce_only(double eps_n, double eps_t) {
  merge::CollideParams c;
  c.outcomes.merge = false, c.outcomes.bounce = true;
  c.restitution = {eps_n, eps_t};
  c.G = kG;
  return c;
}

}  // namespace

TEST(TimeOfImpact, HeadOnObliqueAndMisses) {
  // 10 m apart, 3 m of reach, closing at 2 m/s: touch after 3.5 s.
  EXPECT_DOUBLE_EQ(merge::time_of_impact(Vec3(10, 0, 0), Vec3(-2, 0, 0), 3.0), 3.5);
  // Offset by 1.8 across the line: |r + v t| = 3 when (10 - 2t)^2 + 1.8^2 = 9, t = (10 - 2.4) / 2.
  EXPECT_NEAR(merge::time_of_impact(Vec3(10, 1.8, 0), Vec3(-2, 0, 0), 3.0), 3.8, 1e-14);
  const double never = std::numeric_limits<double>::infinity();
  EXPECT_EQ(merge::time_of_impact(Vec3(10, 3.5, 0), Vec3(-2, 0, 0), 3.0), never);  // passes by
  EXPECT_EQ(merge::time_of_impact(Vec3(10, 0, 0), Vec3(2, 0, 0), 3.0), never);     // receding
  EXPECT_EQ(merge::time_of_impact(Vec3(10, 0, 0), Vec3(0, 0, 0), 3.0), never);     // at rest
  EXPECT_EQ(merge::time_of_impact(Vec3(2, 0, 0), Vec3(-1, 0, 0), 3.0), 0.0);       // overlapping
}

// The contact points' relative velocity u goes to -eps_n u_n + eps_t u_t; momentum and angular momentum
// are kept, for unequal, spinning spheres meeting obliquely.
TEST(Bounce, GivesTheRestitutionsAndKeepsTheMomenta) {
  for (const auto& [eps_n, eps_t] :
       {std::pair{0.5, 0.8}, std::pair{1.0, 1.0}, std::pair{0.2, -0.6}, std::pair{0.0, -1.0}}) {
    const Vec3 n = Vec3(1, 2, -0.5).normalized();
    Body a = sphere(3.0, 1.0, Vec3(0.1, 0.2, 0.3), Vec3(0.4, 0.3, -0.1), Vec3(0.2, -0.5, 0.1));
    Body b = sphere(1.5, 0.7, a.position + 1.7 * n, Vec3(-0.3, 0.2, 0.4), Vec3(-0.1, 0.3, 0.6));
    const auto contact_u = [&](const Body& x, const Body& y) -> Vec3 {
      return (y.velocity - y.radius * y.spin.cross(n)) - (x.velocity + x.radius * x.spin.cross(n));
    };
    const Vec3 u = contact_u(a, b);
    ASSERT_LT(u.dot(n), 0.0);
    const particles::ParticleSet before = set_of({a, b});
    merge::bounce(a, b, {eps_n, eps_t});
    const Vec3 u2 = contact_u(a, b);
    const Vec3 un = u.dot(n) * n, ut = u - un;
    EXPECT_LE((u2.dot(n) * n + eps_n * un).norm(), 1e-12 * u.norm()) << eps_n << " " << eps_t;
    EXPECT_LE(((u2 - u2.dot(n) * n) - eps_t * ut).norm(), 1e-12 * u.norm()) << eps_n << " " << eps_t;
    expect_conserved(totals(before), totals(set_of({a, b})), 1e-14);
  }
}

// Head-on and oblique, with spins: one body of the summed mass, momentum and angular momentum (orbit +
// spin, about the origin, far from the bodies) kept to 1e-14, through a whole drift.
TEST(Merge, KeepsMassMomentumAndAngularMomentum) {
  for (const double offset : {0.0, 0.9}) {
    const std::vector<Body> bodies = {
        sphere(2.0e12, 50.0, Vec3(1e4, 2e3, -3e3), Vec3(0.5, 0, 0), Vec3(1e-4, 0, 2e-5)),
        sphere(0.7e12, 30.0, Vec3(1e4 + 300.0, 2e3 + offset * 80.0, -3e3), Vec3(-0.2, 0.01, 0),
               Vec3(0, -3e-5, 1e-4))};
    particles::ParticleSet p = set_of(bodies);
    const Totals before = totals(p);
    const merge::CollideReport r = merge::drift_and_collide(p, 1000.0, merge_only());
    ASSERT_EQ(p.size(), 1u) << "offset " << offset;
    ASSERT_EQ(r.merges, 1u);
    EXPECT_EQ(p.id[0], 10u);  // the lower id survives
    expect_conserved(before, totals(p), 1e-14);
    EXPECT_GT(r.dissipated, 0.0);
  }
}

// Merge at a relative speed of merge_limit v_esc, bounce above; a negative limit is an absolute speed.
TEST(Decide, MergeBelowTheSpeedLimitBounceAbove) {
  merge::OutcomeRule rule;
  rule.merge = rule.bounce = true;
  rule.spin_check = false;
  const double m = 1e12, R = 40.0;
  const double v_esc = std::sqrt(2.0 * kG * (2 * m) / (2 * R));
  for (const double limit : {1.0, 2.5, -0.3}) {
    rule.merge_limit = limit;
    const double v_limit = limit >= 0 ? limit * v_esc : -limit;
    for (const double f : {1.0 - 1e-12, 1.0 + 1e-12}) {
      const Body a = sphere(m, R, Vec3::Zero(), Vec3::Zero());
      const Body b = sphere(m, R, Vec3(2 * R, 0, 0), Vec3(-f * v_limit, 0, 0));
      const merge::Decision d = merge::decide(a, b, rule, kG);
      EXPECT_EQ(d.outcome, f < 1.0 ? merge::Outcome::merge : merge::Outcome::bounce)
          << "limit " << limit << ", speed " << f << " of the limit";
      EXPECT_NEAR(d.escape_speed, v_esc, 1e-15 * v_esc);
    }
  }
  rule.bounce = false;  // merge only: whatever the speed
  EXPECT_EQ(merge::decide(sphere(m, R, Vec3::Zero(), Vec3::Zero()),
                          sphere(m, R, Vec3(2 * R, 0, 0), Vec3(-1e3 * v_esc, 0, 0)), rule, kG)
                .outcome,
            merge::Outcome::merge);
}

// Two equal spheres touching with a tangential relative speed u: the product (volume kept, R' = 2^(1/3) R)
// spins at w = mu 2R u / (2/5 2m R'^2); it breaks up when w^2 > G 2m / R'^3, so at
// u_c = sqrt(G 2m / R'^3) (2/5 2m R'^2) / (mu 2R). The spin check turns the merge into a bounce there.
TEST(Decide, SpinCheckTurnsAMergeIntoABounceAtBreakup) {
  merge::OutcomeRule rule;
  rule.merge = rule.bounce = true;
  rule.merge_limit = 1e6;  // the speed test passes
  const double m = 1e12, R = 40.0, mu = 0.5 * m, R2 = std::cbrt(2.0) * R;
  const double u_c = std::sqrt(kG * 2 * m / (R2 * R2 * R2)) * (0.4 * 2 * m * R2 * R2) / (mu * 2 * R);
  for (const double f : {1.0 - 1e-9, 1.0 + 1e-9}) {
    const Body a = sphere(m, R, Vec3::Zero(), Vec3::Zero());
    const Body b = sphere(m, R, Vec3(2 * R, 0, 0), Vec3(-1e-6, f * u_c, 0));
    const merge::Decision d = merge::decide(a, b, rule, kG);
    EXPECT_EQ(d.outcome, f < 1.0 ? merge::Outcome::merge : merge::Outcome::bounce) << f;
    EXPECT_EQ(d.spins_too_fast, f > 1.0);
  }
}

// Newton's cradle with gaps: the first of 10 equal spheres runs into the other nine; elastic and smooth,
// each collision hands the whole velocity on. Nine collisions, one after the other within a single drift.
TEST(DriftAndCollide, ChainOfTenClosingInOneStep) {
  std::vector<Body> bodies;
  const double R = 1.0, gap = 0.1, v = 1.0;
  for (int k = 0; k < 10; ++k)
    bodies.push_back(sphere(1.0, R, Vec3(k * (2 * R + gap), 0, 0), Vec3(k == 0 ? v : 0.0, 0, 0)));
  particles::ParticleSet p = set_of(bodies);
  const double dt = 9 * gap / v + 0.5;  // the last collision at 0.9 s
  const merge::CollideReport r = merge::drift_and_collide(p, dt, bounce_only(1.0, 1.0));
  ASSERT_EQ(r.events.size(), 9u);
  for (std::size_t k = 0; k < r.events.size(); ++k) {
    EXPECT_NEAR(r.events[k].time, (k + 1) * gap / v, 1e-12) << "collision " << k;
    EXPECT_EQ(r.events[k].id_a, 10 + k);
    EXPECT_EQ(r.events[k].id_b, 11 + k);
  }
  for (std::size_t k = 0; k < 9; ++k) EXPECT_LE(p.velocity[k].norm(), 1e-12) << "sphere " << k;
  EXPECT_NEAR(p.velocity[9].x(), v, 1e-12);
  // The last sphere left at 0.9 s from x = 9 (2R + gap) and moved on for the rest of the step.
  EXPECT_NEAR(p.position[9].x(), 9 * (2 * R + gap) + v * (dt - 0.9), 1e-12);
  EXPECT_NEAR(r.dissipated, 0.0, 1e-12);
}

// Two spheres hit a third from opposite sides at the same instant. Bouncing (elastic, equal masses) gives
// the symmetric answer, -v, 0, +v, with all three collisions at that instant (the middle sphere is hit,
// hits back, and is hit again); merging gives one body.
TEST(DriftAndCollide, ThreeSpheresAtTheSameInstant) {
  const double R = 1.0, v = 2.0;
  const std::vector<Body> bodies = {sphere(1.0, R, Vec3(-3.0, 0, 0), Vec3(v, 0, 0)),
                                    sphere(1.0, R, Vec3(0, 0, 0), Vec3::Zero()),
                                    sphere(1.0, R, Vec3(3.0, 0, 0), Vec3(-v, 0, 0))};
  particles::ParticleSet bounced = set_of(bodies);
  const merge::CollideReport r = merge::drift_and_collide(bounced, 1.0, bounce_only(1.0, 1.0));
  ASSERT_EQ(r.events.size(), 3u);
  for (const auto& e : r.events) EXPECT_NEAR(e.time, 0.5, 1e-15);
  EXPECT_NEAR(bounced.velocity[0].x(), -v, 1e-12);
  EXPECT_NEAR(bounced.velocity[1].norm(), 0.0, 1e-12);
  EXPECT_NEAR(bounced.velocity[2].x(), v, 1e-12);

  // Merging: the pair with the lower ids first, at 0.5 s; their product (at x = -1, R' = 2^(1/3) R,
  // moving at v/2) meets the third sphere (at x = 2, moving at -v) later, closing at 3 v/2.
  particles::ParticleSet merged = set_of(bodies);
  const Totals before = totals(merged);
  const merge::CollideReport m = merge::drift_and_collide(merged, 1.0, merge_only());
  ASSERT_EQ(merged.size(), 1u);
  ASSERT_EQ(m.merges, 2u);
  EXPECT_NEAR(m.events[0].time, 0.5, 1e-15);
  EXPECT_EQ(m.events[0].id_b, 11u);
  EXPECT_NEAR(m.events[1].time, 0.5 + (3.0 - (1.0 + std::cbrt(2.0)) * R) / (1.5 * v), 1e-14);
  expect_conserved(before, totals(merged), 1e-14);
  EXPECT_NEAR(merged.radius[0], std::cbrt(3.0) * R, 1e-14);
}

TEST(DriftAndCollide, OverlapAtTheStartIsAnErrorOrAMerge) {
  const std::vector<Body> bodies = {sphere(1.0, 1.0, Vec3::Zero(), Vec3::Zero()),
                                    sphere(1.0, 1.0, Vec3(1.5, 0, 0), Vec3(0.1, 0, 0))};  // receding
  particles::ParticleSet p = set_of(bodies);
  try {
    (void)merge::drift_and_collide(p, 1.0, bounce_only(0.5, 1.0));
    ADD_FAILURE() << "no error for overlapping spheres";
  } catch (const PhysicsError& e) {
    EXPECT_NE(std::string(e.what()).find("particles 10 and 11 overlap"), std::string::npos) << e.what();
  }
  merge::CollideParams params = bounce_only(0.5, 1.0);
  params.overlap = merge::OverlapPolicy::merge;
  particles::ParticleSet q = set_of(bodies);
  const merge::CollideReport r = merge::drift_and_collide(q, 1.0, params);
  EXPECT_EQ(q.size(), 1u);
  EXPECT_EQ(r.merges, 1u);
}

// push_apart (pkdgrav's "adjust position"): an overlapping pair moves apart along its line of centres to
// touching, each sphere in inverse proportion to its mass, before the drift; a cluster of overlapping
// spheres ends with no pair closer than contact by more than round-off (1e-10, the drift's own test) and
// its centre of mass where it was; spheres piled on one point
// cannot be parted within the passes allowed, which is an error naming a pair.
TEST(DriftAndCollide, OverlapPushedApartKeepsTheCentreOfMass) {
  merge::CollideParams params = bounce_only(0.5, 1.0);
  params.overlap = merge::OverlapPolicy::push_apart;
  {
    particles::ParticleSet p = set_of({sphere(1.0, 1.0, Vec3::Zero(), Vec3(-0.1, 0, 0)),
                                       sphere(3.0, 1.0, Vec3(1.5, 0, 0), Vec3(0.1, 0, 0))});
    const merge::CollideReport r = merge::drift_and_collide(p, 2.0, params);
    EXPECT_EQ(r.pushed_apart, 1u);
    EXPECT_EQ(r.bounces, 0u);
    const double shift = 2.0 * (1.0 + 1e-9) - 1.5;  // to contact, with the pass's margin
    EXPECT_NEAR(p.position[0].x(), -0.75 * shift - 0.2, 1e-12);
    EXPECT_NEAR(p.position[1].x(), 1.5 + 0.25 * shift + 0.2, 1e-12);
  }
  std::vector<Body> bodies;
  Rng rng(7);
  for (int k = 0; k < 200; ++k) {
    const Vec3 x(rng.uniform(-4.0, 4.0), rng.uniform(-4.0, 4.0), rng.uniform(-4.0, 4.0));
    bodies.push_back(sphere(rng.uniform(0.5, 2.0), rng.uniform(0.4, 0.8), x, Vec3::Zero()));
  }
  particles::ParticleSet p = set_of(bodies);
  const Totals before = totals(p);
  Vec3 com_before = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) com_before += p.mass[i] * p.position[i];
  const merge::CollideReport r = merge::drift_and_collide(p, 1.0, params);
  int overlaps = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      overlaps += (p.position[i] - p.position[j]).norm() < (p.radius[i] + p.radius[j]) * (1.0 - 1e-10);
  Vec3 com_after = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) com_after += p.mass[i] * p.position[i];
  std::printf("%zu pushes for 200 spheres in a cube of 8 radii\n", r.pushed_apart);
  EXPECT_GT(r.pushed_apart, 50u);
  EXPECT_EQ(overlaps, 0);
  EXPECT_LE((com_after - com_before).norm(), 1e-12 * before.mass * 4.0);
  EXPECT_EQ(p.size(), bodies.size());

  particles::ParticleSet piled = set_of(std::vector<Body>(64, sphere(1.0, 1.0, Vec3::Zero(), Vec3::Zero())));
  try {
    (void)merge::drift_and_collide(piled, 1.0, params);
    ADD_FAILURE() << "64 spheres on one point were parted";
  } catch (const PhysicsError& e) {
    EXPECT_NE(std::string(e.what()).find("still overlap after 100 passes"), std::string::npos) << e.what();
  }
}

// A gas of 2000 unequal spheres, elastic and smooth, over a drift with hundreds of collisions: no pair
// overlaps at the end (checked over all pairs), and momentum and kinetic energy are what they were.
TEST(DriftAndCollide, GasOfSpheresEndsWithoutOverlaps) {
  std::vector<Body> bodies;
  Rng rng(12345);
  const auto uniform = [&] { return rng.uniform(); };
  while (bodies.size() < 2000) {
    const double R = 0.5 + uniform();
    const Vec3 x(60 * uniform(), 60 * uniform(), 60 * uniform());
    bool apart = true;
    for (const Body& b : bodies) apart = apart && (b.position - x).norm() > b.radius + R;
    if (apart)
      bodies.push_back(sphere(R * R * R, R, x, Vec3(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5)));
  }
  particles::ParticleSet p = set_of(bodies);
  const Totals before = totals(p);
  double energy_before = 0.0;
  for (const Body& b : bodies) energy_before += merge::kinetic_energy(b);
  const merge::CollideReport r = merge::drift_and_collide(p, 8.0, bounce_only(1.0, 1.0));
  std::printf("%zu collisions in one drift\n", r.events.size());
  EXPECT_GT(r.events.size(), 100u);
  int overlaps = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      overlaps += (p.position[i] - p.position[j]).norm() < (p.radius[i] + p.radius[j]) * (1.0 - 1e-12);
  EXPECT_EQ(overlaps, 0);
  double energy_after = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) energy_after += merge::kinetic_energy(merge::body_of(p, i));
  EXPECT_NEAR(energy_after, energy_before, 1e-12 * energy_before);
  EXPECT_LE((totals(p).momentum - before.momentum).norm(), 1e-12 * before.mass);
}

// Resting contact: a bounce slower along the line of centres than elastic_below is elastic in the normal
// direction, one faster takes eps_n; the switch is at that speed, the tangential rule unchanged.
TEST(Bounce, ElasticBelowTheMinimumNormalSpeed) {
  const double limit = 0.25;
  for (const double speed : {0.1, 0.2499, 0.2501, 0.4}) {
    Body a = sphere(2.0, 1.0, Vec3::Zero(), Vec3(speed, 0.05, 0));
    Body b = sphere(1.0, 0.5, Vec3(1.5, 0, 0), Vec3::Zero());
    merge::bounce(a, b, {0.5, 0.8, limit});
    const double eps_n = (b.velocity.x() - a.velocity.x()) / speed;  // normal: -(u'.n) / (u.n)
    EXPECT_NEAR(eps_n, speed < limit ? 1.0 : 0.5, 1e-12) << speed;
  }
}

// The energy a collision takes is counted at the leapfrog's velocity for its time t within the drift,
// v(t) = v + a (t - dt/2), not at the drift's mid-step velocity: a perfect merge at t takes
// mu |u(t)|^2 / 2 of kinetic energy (u the relative velocity, mu the reduced mass; head-on, so that the
// merged body does not spin).
TEST(DriftAndCollide, MergeEnergyAtTheVelocitiesOfItsTime) {
  const double m = 3e9, R = 5.0, dt = 200.0;  // they touch at t = 50 s, a quarter of the step
  std::vector<Body> bodies = {sphere(m, R, Vec3(-6, 0, 0), Vec3(0.03, 0, 0)),
                              sphere(2 * m, R, Vec3(6, 0, 0), Vec3(-0.01, 0, 0))};
  bodies[0].acceleration = Vec3(2e-5, 0, 0);  // the step's accelerations (the opening kick's)
  bodies[1].acceleration = Vec3(-1e-5, 0, 0);
  particles::ParticleSet p = set_of(bodies);
  const merge::CollideReport r = merge::drift_and_collide(p, dt, merge_only());
  ASSERT_EQ(r.merges, 1u);
  const double t = r.events[0].time;
  const double mu = m * 2 * m / (3 * m);
  const Vec3 u = (bodies[1].velocity - bodies[0].velocity) +
                 (t - 0.5 * dt) * (bodies[1].acceleration - bodies[0].acceleration);
  EXPECT_NEAR(r.events[0].dissipated, 0.5 * mu * u.squaredNorm(), 1e-12 * 0.5 * mu * u.squaredNorm());
}

// merge: the energy ledger of merges inside a leapfrog step (merge_ledger.hpp). Small self-gravitating
// scenes integrated kick-drift-kick with direct summation, the drift being drift_and_collide: the particles'
// kinetic plus potential energy, plus what the steps' merges report they took, must stay what it was at the
// start, to the leapfrog's own order (h^2, here far below a merge's error counted at its instant).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "gravel/merge/collide.hpp"
#include "gravel/merge/merge.hpp"
#include "sphere_bodies.hpp"

using namespace gravel;
using merge::Body;
using testing_support::set_of;
using testing_support::sphere;

namespace {

constexpr double kG = 6.674e-11;

/// Newtonian accelerations by direct summation (hard spheres never overlap at the end of a step).
void set_accelerations(particles::ParticleSet& p) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.acceleration[i].setZero();
    for (std::size_t j = 0; j < p.size(); ++j) {
      if (j == i) continue;
      const Vec3 r = p.position[j] - p.position[i];
      p.acceleration[i] += kG * p.mass[j] / (r.squaredNorm() * r.norm()) * r;
    }
  }
}

/// Kinetic (translation and spin) plus potential energy.
double energy(const particles::ParticleSet& p) {
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    e += merge::kinetic_energy(merge::body_of(p, i));
    for (std::size_t j = i + 1; j < p.size(); ++j)
      e -= kG * p.mass[i] * p.mass[j] / (p.position[j] - p.position[i]).norm();
  }
  return e;
}

/// The energy the leapfrog conserves (kick-drift-kick, step h, at the end of a step): E plus
/// h^2 [v.U''.v / 12 - sum m |a|^2 / 24] (Hairer, Lubich & Wanner, IX.3), a pair's term of v.U''.v being
/// -G m_i m_j (3 (u.r)^2 / r^2 - u^2) / r^3. Without it the ledger of spheres that start or end close is
/// off by the leapfrog's own ~(h/T)^2 before any merge.
double modified_energy(const particles::ParticleSet& p, double h) {
  double hessian = 0.0, force = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    force += p.mass[i] * p.acceleration[i].squaredNorm();
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const Vec3 r = p.position[j] - p.position[i], u = p.velocity[j] - p.velocity[i];
      const double d = r.norm(), ur = u.dot(r) / d;
      hessian -= kG * p.mass[i] * p.mass[j] * (3.0 * ur * ur - u.squaredNorm()) / (d * d * d);
    }
  }
  return energy(p) + h * h * (hessian / 12.0 - force / 24.0);
}

struct Ledger {
  double error = 0.0;           // |E + taken - E0| / |E0| at the end
  double modified_error = 0.0;  // the same for the modified energy
  std::size_t merges = 0, bounces = 0, left = 0;
};

merge::CollideParams merge_only() {
  merge::CollideParams params;
  params.outcomes.merge = true, params.outcomes.bounce = false;
  params.G = kG;
  return params;
}

/// Integrates `bodies` for `steps` steps of h (perfect merging unless told).
Ledger integrate(const std::vector<Body>& bodies, double h, int steps,
                 const merge::CollideParams& params = merge_only()) {
  particles::ParticleSet p = set_of(bodies);
  set_accelerations(p);
  const double e0 = energy(p), modified0 = modified_energy(p, h);
  double taken = 0.0;
  Ledger out;
  for (int s = 0; s < steps; ++s) {
    for (std::size_t i = 0; i < p.size(); ++i) p.velocity[i] += 0.5 * h * p.acceleration[i];
    const merge::CollideReport r = merge::drift_and_collide(p, h, params);
    taken += r.energy_taken;
    out.merges += r.merges;
    out.bounces += r.bounces;
    set_accelerations(p);
    for (std::size_t i = 0; i < p.size(); ++i) p.velocity[i] += 0.5 * h * p.acceleration[i];
  }
  out.error = std::abs(energy(p) + taken - e0) / std::abs(e0);
  out.modified_error = std::abs(modified_energy(p, h) + taken - modified0) / std::abs(e0);
  out.left = p.size();
  return out;
}

// A T of a pair at contact: sqrt(r^3 / (G M)) = 87 s for these spheres (1e9 kg, 5 m).
constexpr double kMass = 1e9, kRadius = 5.0;

// Two spheres falling together from rest, off-centre (the merged body spins), then others in turn, among
// bystanders near enough to pull on them and be pulled. The modified energy plus what the merges took is
// kept to the leapfrog's own order, not the first: the error falls more than 6x when h halves (h^2 terms
// left would give 4x, a first-order one 2x). Counted at each merge's instant instead (the kinetic loss at
// the leapfrog's velocity for that time, the potential change at the positions of that time), the ledger
// was off by 1.5e-3 at h = 2 s and 5.1e-4 at h = 1 s.
TEST(MergeLedger, ClosesThroughMergesToTheLeapfrogsOrder) {
  const double R = kRadius, m = kMass;
  const std::vector<Body> bodies = {sphere(m, R, Vec3(-3 * R, 0, 0), Vec3::Zero()),
                                    sphere(m, R, Vec3(3 * R, 0.7 * R, 0), Vec3::Zero()),
                                    sphere(0.5 * m, 0.8 * R, Vec3(0.5 * R, 5 * R, 1 * R), Vec3::Zero()),
                                    sphere(2 * m, 1.26 * R, Vec3(-2 * R, -6 * R, 3 * R), Vec3::Zero()),
                                    sphere(m, R, Vec3(10 * R, 2 * R, -4 * R), Vec3::Zero())};
  double errors[2];
  for (const int k : {0, 1}) {
    const double h = k == 0 ? 2.0 : 1.0;  // T/43 and T/87
    const Ledger l = integrate(bodies, h, static_cast<int>(600.0 / h));
    std::printf("h = %.0f s: %zu merges, %zu bodies left; ledger closed to %.2e (modified energy %.2e)\n", h,
                l.merges, l.left, l.error, l.modified_error);
    EXPECT_EQ(l.merges, 3u);
    EXPECT_LE(l.modified_error, 1e-6);
    errors[k] = l.modified_error;
  }
  EXPECT_GE(errors[0] / errors[1], 6.0);
}

// A cascade: the product of a merge has grown into a third sphere, which it takes in at the same instant.
// The spheres start close, where the leapfrog's energy and its modified energy differ by 2e-5 of the
// total; after the merges one body is left and the two agree, so only the modified energy closes.
TEST(MergeLedger, ClosesThroughACascade) {
  const double R = kRadius, m = kMass;
  const std::vector<Body> bodies = {sphere(m, R, Vec3(-1.02 * R, 0, 0), Vec3(0.01, 0, 0)),
                                    sphere(m, R, Vec3(1.02 * R, 0, 0), Vec3(-0.01, 0, 0)),
                                    sphere(m, R, Vec3(0.1 * R, 2.2 * R, 0), Vec3::Zero())};
  const Ledger l = integrate(bodies, 2.0, 20);
  std::printf("%zu merges, %zu body left; ledger closed to %.2e (modified energy %.2e)\n", l.merges, l.left,
              l.error, l.modified_error);
  EXPECT_EQ(l.left, 1u);
  EXPECT_LE(l.modified_error, 1e-8);
}

// A bounce, then a merge of one of its bodies, in one step (merge or bounce by speed): A hits B at 3 m/s
// and bounces (slowed to 0.75 m/s), then C catches A at 1.4 m/s and they merge. Counted at the step's start,
// the bounce must move A's start to the one of its new path, or A's kinetic energy would be counted twice
// (once lost in the bounce, once in the merge from its old velocity): 4.9e-2 of the total here, against
// 8e-8 (h = T/22; the bounce moves the start of A by 3.7 m, and the kick terms are to h^2 only).
TEST(MergeLedger, ClosesThroughABounceThenAMergeInOneStep) {
  const double R = kRadius, m = kMass;
  const std::vector<Body> bodies = {sphere(m, R, Vec3(-15, 0, 0), Vec3(3, 0, 0)),
                                    sphere(m, R, Vec3::Zero(), Vec3::Zero()),
                                    sphere(m, R, Vec3(-25.5, 0.5, 0), Vec3(2.17, 0, 0))};
  merge::CollideParams params;
  params.outcomes.merge = true, params.outcomes.bounce = true;
  params.outcomes.merge_limit = 12.0;  // x v_esc = 0.16 m/s: merge below 2 m/s, bounce above
  params.restitution = {0.5, 1.0};
  params.G = kG;
  const Ledger l = integrate(bodies, 4.0, 5, params);
  std::printf("%zu bounce, %zu merge, %zu bodies left; modified energy closed to %.2e\n", l.bounces, l.merges,
              l.left, l.modified_error);
  EXPECT_EQ(l.bounces, 1u);
  EXPECT_EQ(l.merges, 1u);
  EXPECT_LE(l.modified_error, 1e-6);
}

}  // namespace

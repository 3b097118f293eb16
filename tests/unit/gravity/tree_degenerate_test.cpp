// gravity: the tree solver on finite spheres (spline softening, PHYSICS.md §2.10) and on degenerate inputs
// (issue 3 acceptance: all particles at one point, coincident pairs, a line, a 1e12 mass ratio, a far
// outlier, massless particles, N = 0, 1, 2): finite forces, no NaN, and direct summation's answer to
// within the tree error wherever direct summation has one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "gravel/core/rng.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/gravity/direct_sum.hpp"
#include "gravel/gravity/softening.hpp"
#include "gravel/gravity/tree_gravity.hpp"
#include "test_scenes.hpp"

using namespace gravel;

namespace {

config::GravityTree tree_params(double theta = 0.7, int order = 4) {
  config::GravityTree t;
  t.G = 1.0;
  t.theta = theta;
  t.order = order;
  return t;
}

struct Forces {
  std::vector<Vec3> acceleration;
  std::vector<double> potential;
  double seconds = 0.0;
  int depth = 0;
};

/// Tree forces on a copy of p, in p's row order (matched by id).
Forces tree_forces(const particles::ParticleSet& p, const config::GravityTree& prm = tree_params()) {
  particles::ParticleSet q = p;
  q.require(particles::Field::potential);
  for (auto& a : q.acceleration) a.setZero();
  gravity::TreeGravity solver(prm);
  Stopwatch clock;
  solver.add_accelerations(q, parallel::Communicator(MPI_COMM_SELF), true);
  Forces out;
  out.seconds = clock.seconds();
  out.depth = solver.stats().depth;
  std::map<std::uint64_t, std::size_t> row;
  for (std::size_t i = 0; i < p.size(); ++i) row[p.id[i]] = i;
  out.acceleration.resize(p.size());
  out.potential.resize(p.size());
  for (std::size_t i = 0; i < q.size(); ++i) {
    out.acceleration[row.at(q.id[i])] = q.acceleration[i];
    out.potential[row.at(q.id[i])] = q.potential[i];
  }
  return out;
}

/// Exact forces with the same spline (DirectSum, G = 1).
Forces direct_forces(const particles::ParticleSet& p) {
  particles::ParticleSet q = p;
  q.require(particles::Field::potential);
  for (auto& a : q.acceleration) a.setZero();
  config::GravityDirect d;
  d.G = 1.0;
  gravity::DirectSum(d).add_accelerations(q, parallel::Communicator(MPI_COMM_SELF), true);
  return {q.acceleration, q.potential};
}

bool all_finite(const Forces& f) {
  for (const auto& a : f.acceleration)
    if (!a.allFinite()) return false;
  for (double phi : f.potential)
    if (!std::isfinite(phi)) return false;
  return true;
}

/// rms of |a_tree - a_exact| / |a_exact| over the particles with a nonzero exact force.
double rms_error(const Forces& tree, const Forces& exact, const std::vector<bool>* skip = nullptr) {
  double sum2 = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < exact.acceleration.size(); ++i) {
    if ((skip && (*skip)[i]) || exact.acceleration[i].norm() == 0.0) continue;
    sum2 +=
        (tree.acceleration[i] - exact.acceleration[i]).squaredNorm() / exact.acceleration[i].squaredNorm();
    ++n;
  }
  return n ? std::sqrt(sum2 / static_cast<double>(n)) : 0.0;
}

double rms_potential_error(const Forces& tree, const Forces& exact) {
  double sum2 = 0.0;
  for (std::size_t i = 0; i < exact.potential.size(); ++i)
    sum2 += std::pow((tree.potential[i] - exact.potential[i]) / exact.potential[i], 2);
  return std::sqrt(sum2 / static_cast<double>(exact.potential.size()));
}

/// The common assertions: finite, and direct summation's forces to the tree error.
void expect_like_direct(const particles::ParticleSet& p, const std::string& what, double tolerance = 1e-3) {
  const Forces tree = tree_forces(p);
  const Forces exact = direct_forces(p);
  ASSERT_TRUE(all_finite(tree)) << what;
  const double err = rms_error(tree, exact), perr = rms_potential_error(tree, exact);
  std::printf("%s: N = %zu, depth %d, %.3f s; rms relative force error %.3e, potential %.3e\n", what.c_str(),
              p.size(), tree.depth, tree.seconds, err, perr);
  EXPECT_LE(err, tolerance) << what;
  EXPECT_LE(perr, tolerance) << what;
}

particles::ParticleSet from_positions(const std::vector<Vec3>& x, double mass, double radius) {
  particles::ParticleSet p;
  p.resize(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    p.id[i] = i;
    p.mass[i] = mass;
    p.radius[i] = radius;
    p.position[i] = x[i];
  }
  return p;
}

}  // namespace

// ---- finite spheres ---------------------------------------------------------------------------------------

// Spheres about as large as their spacing overlap their neighbours: the softened pairs must come out as
// direct summation's spline (cells are only used once no sphere of theirs can touch the group's).
TEST(TreeSoftening, OverlappingSpheresMatchDirectSpline) {
  const std::size_t n = 4000;
  auto p = testing_support::random_ball(n, 1.0, 1.0 / n, 0.08);  // spacing ~0.1, 2R = 0.16
  const Forces exact = direct_forces(p);
  auto points = p;
  for (auto& r : points.radius) r = 0.0;
  const Forces newtonian = direct_forces(points);
  const double softening_effect = rms_error(newtonian, exact);
  for (double theta : {0.7, 0.4}) {
    const Forces tree = tree_forces(p, tree_params(theta));
    ASSERT_TRUE(all_finite(tree));
    const double err = rms_error(tree, exact);
    std::printf(
        "theta %.1f: rms relative error vs direct spline %.3e (the softening itself changes the forces "
        "by %.3e rms)\n",
        theta, err, softening_effect);
    EXPECT_LE(err, theta > 0.5 ? 1e-3 : 1e-4);
    EXPECT_LT(err, softening_effect / 20) << "the test would not see a missing softening";
    EXPECT_LE(rms_potential_error(tree, exact), theta > 0.5 ? 1e-4 : 1e-5);
  }
}

// Spheres so large that every cell's softening reach covers every group: nothing may be accepted, and
// the tree is direct summation in float.
TEST(TreeSoftening, HugeSpheresMakeTheTreeDirect) {
  const std::size_t n = 1500;
  auto p = testing_support::random_ball(n, 1.0, 1.0 / n, 1.0);
  const Forces exact = direct_forces(p);
  const Forces tree = tree_forces(p);
  const double err = rms_error(tree, exact);
  std::printf("radius = ball radius: rms relative error %.3e\n", err);
  EXPECT_LE(err, 1e-5);
  EXPECT_LE(rms_potential_error(tree, exact), 1e-5);
}

// ---- degenerate inputs
// --------------------------------------------------------------------------------------

TEST(TreeDegenerate, ZeroOneAndTwoParticles) {
  {
    particles::ParticleSet p;
    const Forces f = tree_forces(p);
    EXPECT_TRUE(f.acceleration.empty());
  }
  {
    auto p = from_positions({Vec3(1, 2, 3)}, 5.0, 0.1);
    const Forces f = tree_forces(p);
    EXPECT_EQ(f.acceleration[0], Vec3::Zero());
    EXPECT_EQ(f.potential[0], 0.0);
  }
  {
    auto p = from_positions({Vec3(0, 0, 0), Vec3(0, 0, 2)}, 1.0, 0.0);
    p.mass[1] = 3.0;
    const Forces f = tree_forces(p);
    EXPECT_NEAR(f.acceleration[0].z(), 3.0 / 4.0, 1e-6);
    EXPECT_NEAR(f.acceleration[1].z(), -1.0 / 4.0, 1e-6);
    EXPECT_NEAR(f.acceleration[0].head<2>().norm(), 0.0, 1e-12);
    EXPECT_NEAR(f.potential[0], -1.5, 1e-6);
    EXPECT_NEAR(f.potential[1], -0.5, 1e-6);
  }
}

TEST(TreeDegenerate, TwoCoincidentParticles) {
  for (double radius : {0.0, 0.5}) {
    auto p = from_positions({Vec3(1, 1, 1), Vec3(1, 1, 1)}, 1.0, radius);
    const Forces f = tree_forces(p);
    ASSERT_TRUE(all_finite(f)) << "radius " << radius;
    EXPECT_EQ(f.acceleration[0], Vec3::Zero());
    EXPECT_EQ(f.acceleration[1], Vec3::Zero());
  }
}

TEST(TreeDegenerate, AllParticlesAtOnePointPointMasses) {
  auto p = from_positions(std::vector<Vec3>(2000, Vec3(0.5, 0.25, -3.0)), 1.0, 0.0);
  const Forces f = tree_forces(p);
  ASSERT_TRUE(all_finite(f));
  std::printf("2000 point masses at one point: depth %d, %.3f s\n", f.depth, f.seconds);
  for (const auto& a : f.acceleration) EXPECT_EQ(a, Vec3::Zero());
}

// Spheres at one point: no force (r = 0); the potential of each pair is the spline's -1.4 G m / h at
// u = 0 (h = (R_i + R_j) / 2), as direct summation gives.
TEST(TreeDegenerate, AllParticlesAtOnePointSpheres) {
  auto p = from_positions(std::vector<Vec3>(500, Vec3(0.5, 0.25, -3.0)), 1.0, 0.1);
  const Forces f = tree_forces(p);
  ASSERT_TRUE(all_finite(f));
  for (const auto& a : f.acceleration) EXPECT_EQ(a, Vec3::Zero());
  const Forces exact = direct_forces(p);
  const double expected = -499 * 1.4 / 0.1;
  EXPECT_NEAR(exact.potential[0], expected, 1e-9 * std::abs(expected));  // the reference itself
  std::printf("500 spheres at one point: tree potential %.6g, direct %.6g\n", f.potential[0],
              exact.potential[0]);
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_NEAR(f.potential[i], expected, 1e-5 * std::abs(expected));
}

TEST(TreeDegenerate, CoincidentPairs) {
  auto base = testing_support::random_ball(2000, 1.0, 1.0 / 4000, 0.0, 3);
  std::vector<Vec3> x;
  for (const auto& v : base.position) x.insert(x.end(), {v, v});
  expect_like_direct(from_positions(x, 1.0 / 4000, 0.0), "coincident point-mass pairs");
  // With radii the pair's own potential is the (dropped) r = 0 spline term: compare forces only.
  auto spheres = from_positions(x, 1.0 / 4000, 0.01);
  const Forces tree = tree_forces(spheres), exact = direct_forces(spheres);
  ASSERT_TRUE(all_finite(tree));
  const double err = rms_error(tree, exact);
  std::printf("coincident sphere pairs: rms relative force error %.3e\n", err);
  EXPECT_LE(err, 1e-3);
}

/// |a_tree - a_exact| relative to the rms force of the set: on a line, forces nearly cancel in places
/// (|a| down to 1e-3 of its rms), where a per-particle relative error says nothing about the tree.
double global_error(const Forces& tree, const Forces& exact) {
  double e2 = 0.0, a2 = 0.0;
  for (std::size_t i = 0; i < exact.acceleration.size(); ++i) {
    e2 += (tree.acceleration[i] - exact.acceleration[i]).squaredNorm();
    a2 += exact.acceleration[i].squaredNorm();
  }
  return std::sqrt(e2 / a2);
}

TEST(TreeDegenerate, AllOnALine) {
  Rng rng(4);
  const std::size_t n = 5000;
  std::vector<Vec3> random(n), jittered(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double s = rng.uniform(-1.0, 1.0);
    random[k] = Vec3(0.3 + s, 2.0 * s, -0.5 * s);  // a tilted line: no axis is special
    const double g = -1.0 + 2.0 * (k + 0.5 + 0.3 * rng.uniform(-1, 1)) / n;
    jittered[k] = Vec3(0.3 + g, 2.0 * g, -0.5 * g);
  }
  for (double radius : {0.0, 2e-4}) {
    for (const auto* x : {&random, &jittered}) {
      const auto p = from_positions(*x, 1.0 / n, radius);
      const Forces tree = tree_forces(p), exact = direct_forces(p);
      ASSERT_TRUE(all_finite(tree));
      const double err = global_error(tree, exact);
      std::printf(
          "a line (%s, radius %.0e): depth %d; rms |da| / rms |a| = %.3e, rms relative error %.3e, "
          "potential %.3e\n",
          x == &random ? "random" : "jittered grid", radius, tree.depth, err, rms_error(tree, exact),
          rms_potential_error(tree, exact));
      // Random points on a line come as close as ~L/N^2 = 2e-7: float coordinates in a leaf (ulp ~1e-9)
      // put a floor of ~5e-4 under the error of such pairs, whatever theta. The jittered grid has no close
      // pairs and shows the tree's own error (1e-4 at theta 0.7).
      EXPECT_LE(err, x == &random ? 2e-3 : 5e-4);
      EXPECT_LE(rms_potential_error(tree, exact), 1e-3);
    }
  }
}

TEST(TreeDegenerate, HugeMassRatio) {
  auto p = testing_support::random_ball(5000, 1.0, 1.0, 0.001, 5);
  p.mass[123] = 1.0e12;
  expect_like_direct(p, "mass ratio 1e12");
  // A heavy particle among light ones, off centre: the light ones' pull on it is still resolved.
  const Forces tree = tree_forces(p), exact = direct_forces(p);
  const double rel =
      (tree.acceleration[123] - exact.acceleration[123]).norm() / exact.acceleration[123].norm();
  std::printf("the heavy particle's own acceleration: relative error %.3e\n", rel);
  EXPECT_LE(rel, 1e-3);
}

TEST(TreeDegenerate, OneParticleFarOut) {
  auto p = testing_support::random_ball(5000, 1.0, 1.0, 0.001, 6);
  p.position[0] = Vec3(1.0e6, 0.0, 0.0);
  expect_like_direct(p, "one particle 1e6 times further out");
  const Forces tree = tree_forces(p);
  // The outlier feels the whole ball as a point mass of 4999 at ~1e6.
  EXPECT_NEAR(tree.acceleration[0].x(), -4999.0 / 1e12, 1e-5 * 4999.0 / 1e12);
}

TEST(TreeDegenerate, MasslessParticles) {
  auto p = testing_support::random_ball(6000, 1.0, 1.0 / 3000, 0.001, 7);
  for (std::size_t i = 0; i < p.size(); i += 2) p.mass[i] = 0.0;  // tracers: feel gravity, exert none
  expect_like_direct(p, "half the particles massless");
  for (std::size_t i = 0; i < p.size(); ++i) p.mass[i] = 0.0;
  const Forces none = tree_forces(p);
  ASSERT_TRUE(all_finite(none));
  for (const auto& a : none.acceleration) EXPECT_EQ(a, Vec3::Zero());
}

// Point masses closer than a float can resolve in their leaf's coordinates (1e-9 of the ball): the tree
// cannot give direct summation's (huge) pair force, but it must stay finite.
TEST(TreeDegenerate, NearlyCoincidentPointMassesStayFinite) {
  auto p = testing_support::random_ball(2000, 1.0, 1.0 / 2000, 0.0, 8);
  for (std::size_t i = 0; i + 1 < p.size(); i += 2) p.position[i + 1] = p.position[i] + Vec3(1e-9, 0, 0);
  const Forces f = tree_forces(p);
  EXPECT_TRUE(all_finite(f));
}

// A cluster smaller than a float's ulp at its position (1e-3 across, 1e6 from the origin: ulp 0.06): the
// partition sees one point and splits by count, the kernels work relative to each leaf and group.
TEST(TreeDegenerate, ClusterSmallerThanAFloatUlp) {
  auto p = testing_support::random_ball(3000, 1.0e-3, 1.0 / 3000, 0.0, 9);
  for (auto& x : p.position) x += Vec3(1.0e6, -1.0e6, 1.0e6);
  expect_like_direct(p, "cluster below float resolution");
}

// ---- cost ------------------------------------------------------------------------------------------------

namespace {

struct Work {
  double p2p_per_particle, m2p_per_particle, seconds;
};
Work work_of(const particles::ParticleSet& p) {
  particles::ParticleSet q = p;
  gravity::TreeGravity solver(tree_params());
  Stopwatch clock;
  solver.add_accelerations(q, parallel::Communicator(MPI_COMM_SELF), false);
  const double n = static_cast<double>(p.size());
  return {double(solver.stats().particle_interactions) / n, double(solver.stats().cell_interactions) / n,
          clock.seconds()};
}

}  // namespace

// A rubble pile of 1 km at 1 AU from the origin (heliocentric coordinates) must cost what it costs at the
// origin: the tree's work depends on the particles' relative positions only.
TEST(TreeCost, ClusterFarFromTheOriginCostsTheSame) {
  auto p = testing_support::random_ball(20000, 1.0e3, 1.0e12, 1.0, 10);
  const Work here = work_of(p);
  for (auto& x : p.position) x += Vec3(1.5e11, 4.5e10, 0.0);
  const Work there = work_of(p);
  std::printf(
      "1 km cluster, N = 20000: at the origin %.0f P2P + %.0f M2P per particle (%.3f s); at 1 AU %.0f P2P "
      "+ %.0f M2P (%.3f s)\n",
      here.p2p_per_particle, here.m2p_per_particle, here.seconds, there.p2p_per_particle,
      there.m2p_per_particle, there.seconds);
  EXPECT_LE(there.p2p_per_particle + there.m2p_per_particle,
            1.5 * (here.p2p_per_particle + here.m2p_per_particle));
}

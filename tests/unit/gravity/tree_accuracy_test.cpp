// gravity: tree accelerations and potentials against exact direct summation (issue 3 acceptance):
// uniform sphere N = 1e5, rms relative force error <= 1e-3 at theta 0.7 and <= 2e-4 at theta 0.5 (order 4);
// the error falls monotonically with theta and with the order; potentials; Newton's third law.
#include <gtest/gtest.h>

#include <omp.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <vector>

#include "gravel/core/rng.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/gravity/direct_sum.hpp"
#include "gravel/gravity/tree_gravity.hpp"
#include "gravel/ic/clumpy.hpp"
#include "gravel/ic/plummer.hpp"
#include "gravel/ic/uniform_sphere.hpp"

using namespace gravel;

namespace {

constexpr double kG = 6.674e-11;

config::GravityTree tree_params(double theta, int order) {
  config::GravityTree t;
  t.G = kG;
  t.theta = theta;
  t.order = order;
  return t;
}

config::GravityDirect direct_params() {
  config::GravityDirect d;
  d.G = kG;
  return d;
}

/// Tree accelerations (and potentials) of a copy of `p`, returned in the row order of `p` (the solver
/// reorders its particles into tree order; rows are matched by id).
struct TreeResult {
  std::vector<Vec3> acceleration;
  std::vector<double> potential;
  gravity::TreeStats stats;
  double seconds = 0.0;
};
TreeResult tree_forces(const particles::ParticleSet& p, const config::GravityTree& prm,
                       bool with_potential = false) {
  particles::ParticleSet q = p;
  if (with_potential) q.require(particles::Field::potential);
  for (auto& a : q.acceleration) a.setZero();
  gravity::TreeGravity solver(prm);
  Stopwatch clock;
  solver.add_accelerations(q, parallel::Communicator(MPI_COMM_SELF), with_potential);
  TreeResult out;
  out.seconds = clock.seconds();
  out.stats = solver.stats();
  std::map<std::uint64_t, std::size_t> row;
  for (std::size_t i = 0; i < p.size(); ++i) row[p.id[i]] = i;
  out.acceleration.resize(p.size());
  out.potential.resize(p.size());
  for (std::size_t i = 0; i < q.size(); ++i) {
    const std::size_t k = row.at(q.id[i]);
    out.acceleration[k] = q.acceleration[i];
    if (with_potential) out.potential[k] = q.potential[i];
  }
  return out;
}

/// Exact accelerations on a random sample of rows.
struct Sample {
  std::vector<std::size_t> rows;
  std::vector<Vec3> exact;
};
Sample exact_sample(const particles::ParticleSet& p, std::size_t k, std::uint64_t seed) {
  Sample s;
  Rng rng(seed);
  std::vector<std::size_t> all(p.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  for (std::size_t i = 0; i < std::min(k, all.size()); ++i)
    std::swap(all[i], all[i + rng.next() % (all.size() - i)]);
  s.rows.assign(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(std::min(k, all.size())));
  s.exact = gravity::direct_accelerations(p, s.rows, direct_params());
  return s;
}

struct Errors {
  double rms = 0.0, p99 = 0.0, max = 0.0;
};
Errors relative_errors(const Sample& s, const std::vector<Vec3>& a) {
  std::vector<double> rel;
  double sum2 = 0.0;
  for (std::size_t i = 0; i < s.rows.size(); ++i) {
    rel.push_back((a[s.rows[i]] - s.exact[i]).norm() / s.exact[i].norm());
    sum2 += rel.back() * rel.back();
  }
  std::sort(rel.begin(), rel.end());
  return {std::sqrt(sum2 / rel.size()), rel[static_cast<std::size_t>(0.99 * (rel.size() - 1))], rel.back()};
}

particles::ParticleSet uniform_sphere(std::int64_t n, std::uint64_t seed) {
  config::UniformSphere s;
  s.n = n;
  s.total_mass = 1.0e18;
  s.radius = 1.0e4;
  s.particle_radius = 1.0;  // spheres far smaller than the spacing (~200 m): Newtonian but for rare overlaps
  return ic::uniform_sphere(s, seed, ic::whole(static_cast<std::uint64_t>(n)));
}

/// The N = 1e5 uniform sphere and its exact sample, shared by the tests that sweep theta and the order.
class UniformSphere1e5 : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    particles_ = std::make_unique<particles::ParticleSet>(uniform_sphere(100000, 1));
    Stopwatch clock;
    sample_ = std::make_unique<Sample>(exact_sample(*particles_, 1000, 2));
    std::printf("exact sample of %zu targets in %.2f s\n", sample_->rows.size(), clock.seconds());
  }
  static void TearDownTestSuite() {
    particles_.reset();
    sample_.reset();
  }
  static Errors run(double theta, int order) {
    const TreeResult r = tree_forces(*particles_, tree_params(theta, order));
    const Errors e = relative_errors(*sample_, r.acceleration);
    std::printf(
        "uniform N = 1e5, theta %.1f, order %d: rms %.3e, p99 %.3e, max %.3e; %.0f P2P + %.0f M2P per "
        "particle; %.3f s (%s)\n",
        theta, order, e.rms, e.p99, e.max, double(r.stats.particle_interactions) / 1e5,
        double(r.stats.cell_interactions) / 1e5, r.seconds, r.stats.isa);
    return e;
  }
  static std::unique_ptr<particles::ParticleSet> particles_;
  static std::unique_ptr<Sample> sample_;
};
std::unique_ptr<particles::ParticleSet> UniformSphere1e5::particles_;
std::unique_ptr<Sample> UniformSphere1e5::sample_;

}  // namespace

// Issue 3 acceptance: rms <= 1e-3 at theta 0.7 and <= 2e-4 at theta 0.5, order 4; and monotonic in theta.
TEST_F(UniformSphere1e5, ErrorTargetsAndMonotonicInTheta) {
  std::vector<double> rms;
  for (double theta : {0.9, 0.7, 0.5, 0.3}) {
    const Errors e = run(theta, 4);
    if (theta == 0.7) {
      EXPECT_LE(e.rms, 1e-3);
    }
    if (theta == 0.5) {
      EXPECT_LE(e.rms, 2e-4);
    }
    if (!rms.empty()) {
      EXPECT_LT(e.rms, rms.back()) << "theta " << theta;
    }
    rms.push_back(e.rms);
  }
}

TEST_F(UniformSphere1e5, ErrorFallsWithOrder) {
  double previous = 1.0;
  for (int order = 1; order <= 4; ++order) {
    const Errors e = run(0.7, order);
    EXPECT_LT(e.rms, previous) << "order " << order;
    EXPECT_LT(e.p99, 5 * e.rms + 1e-6) << "a long tail of bad forces, order " << order;
    previous = e.rms;
  }
}

// The other distributions of `gravel bench gravity`: centrally concentrated and clumpy (the hard case).
TEST(TreeAccuracy, PlummerAndClumpyAtTheta07) {
  config::Plummer pl;
  pl.n = 30000;
  pl.total_mass = 1.0e18;
  pl.scale_radius = 1.0e3;
  pl.particle_radius = 0.1;
  ic::ClumpyCloud cl;
  cl.n = 30000;
  cl.total_mass = 1.0e18;
  cl.radius = 1.0e4;
  cl.particle_radius = 0.1;
  const std::pair<const char*, particles::ParticleSet> sets[] = {
      {"Plummer", ic::plummer(pl, kG, 3, ic::whole(30000))},
      {"clumpy", ic::clumpy_cloud(cl, 4, ic::whole(30000))},
  };
  for (const auto& [name, p] : sets) {
    const Sample s = exact_sample(p, 1000, 5);
    const Errors e = relative_errors(s, tree_forces(p, tree_params(0.7, 4)).acceleration);
    const Errors e5 = relative_errors(s, tree_forces(p, tree_params(0.5, 4)).acceleration);
    std::printf("%s N = 30000, order 4: theta 0.7 rms %.3e (p99 %.3e, max %.3e); theta 0.5 rms %.3e\n", name,
                e.rms, e.p99, e.max, e5.rms);
    EXPECT_LE(e.rms, 1e-3) << name;
    EXPECT_LE(e5.rms, 2e-4) << name;
    EXPECT_LT(e5.rms, e.rms) << name;
  }
}

// Potentials against direct summation's (with_potential = true).
TEST(TreeAccuracy, PotentialsMatchDirectSummation) {
  auto p = uniform_sphere(10000, 6);
  for (std::size_t i = 0; i < p.size(); ++i) p.mass[i] *= 1.0 + (i % 3);  // unequal masses
  particles::ParticleSet exact = p;
  exact.require(particles::Field::potential);
  gravity::DirectSum(direct_params()).add_accelerations(exact, parallel::Communicator(MPI_COMM_SELF), true);
  for (double theta : {0.7, 0.4}) {
    const TreeResult r = tree_forces(p, tree_params(theta, 4), true);
    double sum2 = 0.0, worst = 0.0, energy = 0.0, exact_energy = 0.0, force2 = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double rel = std::abs(r.potential[i] - exact.potential[i]) / std::abs(exact.potential[i]);
      sum2 += rel * rel;
      worst = std::max(worst, rel);
      energy += 0.5 * p.mass[i] * r.potential[i];
      exact_energy += 0.5 * p.mass[i] * exact.potential[i];
      force2 +=
          (r.acceleration[i] - exact.acceleration[i]).squaredNorm() / exact.acceleration[i].squaredNorm();
      ASSERT_LT(r.potential[i], 0.0);
    }
    const double rms = std::sqrt(sum2 / p.size());
    const double force_rms = std::sqrt(force2 / p.size());
    std::printf(
        "theta %.1f: potential rms relative error %.3e (max %.3e), potential energy %.3e relative; "
        "force rms %.3e\n",
        theta, rms, worst, std::abs(energy / exact_energy - 1), force_rms);
    EXPECT_LE(rms, theta > 0.5 ? 1e-4 : 2e-5);
    EXPECT_LE(worst, 10 * rms + 1e-6);
    EXPECT_LE(std::abs(energy / exact_energy - 1), 1e-4);
    EXPECT_LE(force_rms, theta > 0.5 ? 1e-3 : 1e-4);
  }
}

// Newton's third law, approximately: the tree's forces are not pairwise symmetric, but the total force is
// small against the sum of the magnitudes (direct summation: ~1e-13).
TEST(TreeAccuracy, TotalForceNearlyVanishes) {
  auto p = uniform_sphere(30000, 8);
  for (std::size_t i = 0; i < p.size(); ++i) p.mass[i] *= 1.0 + (i % 7);
  for (double theta : {0.7, 0.5}) {
    const TreeResult r = tree_forces(p, tree_params(theta, 4));
    Vec3 total = Vec3::Zero();
    double scale = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      total += p.mass[i] * r.acceleration[i];
      scale += p.mass[i] * r.acceleration[i].norm();
    }
    std::printf("theta %.1f: |sum m a| / sum |m a| = %.3e\n", theta, total.norm() / scale);
    EXPECT_LT(total.norm(), 1e-4 * scale) << "theta " << theta;
  }
}

// The tree is built in relative float coordinates: moving the whole set far from the origin (where a
// float's ulp is 1/100 of the spacing) must not spoil the forces.
TEST(TreeAccuracy, TranslationFarFromTheOrigin) {
  auto p = uniform_sphere(20000, 9);
  const Sample s = exact_sample(p, 500, 10);
  const Errors here = relative_errors(s, tree_forces(p, tree_params(0.7, 4)).acceleration);
  for (auto& x : p.position) x += Vec3(3.0e7, -2.0e7, 1.0e7);  // float ulp at 3e7: 2 m, spacing ~300 m
  const Errors there = relative_errors(s, tree_forces(p, tree_params(0.7, 4)).acceleration);
  std::printf("rms relative error at the origin %.3e, 3e7 m away %.3e\n", here.rms, there.rms);
  EXPECT_LE(there.rms, 1e-3);
  EXPECT_LE(there.rms, 1.5 * here.rms);
}

// Bucket and group sizes change the work and, through the size of the box the criterion is tested
// against, the error: a group of one particle accepts cells out to rho = b/r = sqrt(3) theta / 2 = 0.61
// at theta 0.7, where a group box of 32 particles keeps most cells much farther. Every combination stays
// accurate (no breakdown); the acceptance target (1e-3) holds from groups of 32 (the default) up.
TEST(TreeAccuracy, BucketAndGroupSizes) {
  auto p = uniform_sphere(20000, 11);
  const Sample s = exact_sample(p, 500, 12);
  for (int bucket : {1, 4, 16, 64}) {
    for (int group : {1, 8, 32, 128}) {
      particles::ParticleSet q = p;
      auto prm = tree_params(0.7, 4);
      prm.bucket_size = bucket;
      gravity::TreeGravity solver(prm);
      solver.set_group_size(group);
      solver.add_accelerations(q, parallel::Communicator(MPI_COMM_SELF), false);
      std::vector<Vec3> a(p.size());
      for (std::size_t i = 0; i < q.size(); ++i) a[q.id[i]] = q.acceleration[i];  // ids are 0..n-1
      const Errors e = relative_errors(s, a);
      std::printf("bucket %2d, group %3d: rms %.3e, max %.3e, %.0f P2P + %.0f M2P per particle\n", bucket,
                  group, e.rms, e.max, double(solver.stats().particle_interactions) / p.size(),
                  double(solver.stats().cell_interactions) / p.size());
      EXPECT_LE(e.rms, group >= 32 || bucket >= 16 ? 1e-3 : 4e-3)
          << "bucket " << bucket << ", group " << group;
      EXPECT_LE(e.max, 3e-2) << "bucket " << bucket << ", group " << group;
    }
  }
}

// One solver object used for sets of different sizes (particles merged or added between steps).
TEST(TreeAccuracy, SolverReusedForDifferentSets) {
  gravity::TreeGravity solver(tree_params(0.7, 4));
  for (std::int64_t n : {20000, 3000, 0, 1, 12000}) {
    auto p = uniform_sphere(std::max<std::int64_t>(n, 1), 20 + n);
    if (n == 0) p.clear();
    const auto fresh = tree_forces(p, tree_params(0.7, 4));
    particles::ParticleSet q = p;
    solver.add_accelerations(q, parallel::Communicator(MPI_COMM_SELF), false);
    for (std::size_t i = 0; i < q.size(); ++i) {
      const Vec3& ref = fresh.acceleration[q.id[i]];
      ASSERT_LE((q.acceleration[i] - ref).norm(), 1e-12 * ref.norm() + 1e-300)
          << "n = " << n << ", row " << i;
    }
  }
}

// The result does not depend on the number of OpenMP threads (the tree and every group's sums are the
// same): runs are reproducible on any thread count.
TEST(TreeAccuracy, IndependentOfThreadCount) {
  auto p = uniform_sphere(60000, 13);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto one = tree_forces(p, tree_params(0.7, 4), true);
  omp_set_num_threads(std::max(2, threads));
  const auto many = tree_forces(p, tree_params(0.7, 4), true);
  omp_set_num_threads(threads);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    differ += one.acceleration[i] != many.acceleration[i] || one.potential[i] != many.potential[i];
  std::printf("1 vs %d threads: %zu of %zu particles differ\n", std::max(2, threads), differ, p.size());
  EXPECT_EQ(differ, 0u);
}

// The solver adds to the accelerations already there (other force modules run first) and sets potentials.
TEST(TreeAccuracy, AddsToExistingAccelerations) {
  auto p = uniform_sphere(5000, 14);
  const auto alone = tree_forces(p, tree_params(0.7, 4), true);
  particles::ParticleSet q = p;
  q.require(particles::Field::potential);
  for (std::size_t i = 0; i < q.size(); ++i) {
    q.acceleration[i] = Vec3(1.0, -2.0, 0.5) * static_cast<double>(q.id[i]);
    q.potential[i] = 12345.0;
  }
  gravity::TreeGravity(tree_params(0.7, 4)).add_accelerations(q, parallel::Communicator(MPI_COMM_SELF), true);
  for (std::size_t i = 0; i < q.size(); ++i) {
    const Vec3 expected = Vec3(1.0, -2.0, 0.5) * static_cast<double>(q.id[i]) + alone.acceleration[q.id[i]];
    ASSERT_LE((q.acceleration[i] - expected).norm(), 1e-12 * expected.norm()) << i;
    ASSERT_EQ(q.potential[i], alone.potential[q.id[i]]) << i;
  }
}

// Memory (issue 3: <= 200 bytes per particle for particles + tree at order 4): the particle columns of a
// gravity run take 104 bytes (id, mass, radius, position, velocity, acceleration, potential), so the tree
// and the kernels' copies may take at most 96.
TEST(TreeAccuracy, TreeMemoryPerParticle) {
  auto p = uniform_sphere(100000, 15);
  gravity::TreeGravity solver(tree_params(0.7, 4));
  solver.add_accelerations(p, parallel::Communicator(MPI_COMM_SELF), false);
  const double per_particle = static_cast<double>(solver.stats().tree_bytes) / static_cast<double>(p.size());
  std::printf("tree + kernel data: %.1f bytes per particle (bucket %d, order 4)\n", per_particle,
              solver.params().bucket_size);
  EXPECT_LE(per_particle, 96.0);
}

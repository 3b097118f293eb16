// Tree gravity on several ranks (each rank its own tree, the others' locally essential trees): as accurate
// as a single tree against direct summation, and different from it by about the tree's own error, whether
// the ranks hold interleaved blocks or ORB domains (issue 4 acceptance).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>

#include "gravel/domain/decomposition.hpp"
#include "gravel/gravity/direct_sum.hpp"
#include "gravel/gravity/tree_gravity.hpp"
#include "gravel/ic/clumpy.hpp"
#include "test_scenes.hpp"

using namespace gravel;

namespace {

config::GravityTree tree_params() {
  config::GravityTree t;
  t.theta = 0.7;
  t.order = 4;
  return t;
}

/// `all` split over the ranks — in uneven blocks of ids (every domain spans the whole set), or by ORB
/// domains — against the serial tree and direct summation (every 8th particle).
void check_split(const particles::ParticleSet& all, const char* scene, bool orb) {
  parallel::Communicator world;
  const std::size_t n = all.size();

  // Reference: the whole set on this process alone (reordered into tree order: match rows by id).
  auto serial = all;
  serial.require(particles::Field::potential);
  gravity::TreeGravity(tree_params()).add_accelerations(serial, parallel::Communicator(MPI_COMM_SELF), true);
  std::map<std::uint64_t, std::size_t> serial_row;
  for (std::size_t i = 0; i < n; ++i) serial_row[serial.id[i]] = i;

  const std::size_t first = n * world.rank() / world.size();
  const std::size_t last = n * (world.rank() + 1) / world.size();
  auto local = testing_support::slice(all, first, last - first);
  if (orb) domain::migrate(local, domain::Decomposition::balance(local, {}, world), world);
  local.require(particles::Field::potential);
  gravity::TreeGravity solver(tree_params());
  solver.add_accelerations(local, world, true);
  const std::uint64_t total = world.sum<std::uint64_t>(local.size());

  // Every 8th particle by id: exact, serial tree and multi-rank tree.
  std::map<std::uint64_t, std::size_t> all_row;
  for (std::size_t i = 0; i < n; ++i) all_row[all.id[i]] = i;
  std::vector<std::size_t> targets, rows;
  for (std::size_t i = 0; i < local.size(); ++i)
    if (local.id[i] % 8 == 0) targets.push_back(all_row.at(local.id[i])), rows.push_back(i);
  // Exact accelerations and potentials (the scale against which the potentials' differences are judged)
  // at the sample only: an eighth of the N^2 pairs.
  const auto exact_field = gravity::direct_field(all, targets, config::GravityDirect{}, true);
  const auto& exact = exact_field.acceleration;
  double tree_vs_direct = 0.0, serial_vs_direct = 0.0, ranks_vs_serial = 0.0, phi_vs_serial = 0.0,
         phi_serial_vs_direct = 0.0, phi_ranks_vs_direct = 0.0;
  bool finite = true;
  for (std::size_t k = 0; k < targets.size(); ++k) {
    const Vec3& a = local.acceleration[rows[k]];
    const std::size_t s = serial_row.at(local.id[rows[k]]);
    finite = finite && a.allFinite();
    tree_vs_direct += (a - exact[k]).squaredNorm() / exact[k].squaredNorm();
    serial_vs_direct += (serial.acceleration[s] - exact[k]).squaredNorm() / exact[k].squaredNorm();
    ranks_vs_serial += (a - serial.acceleration[s]).squaredNorm() / serial.acceleration[s].squaredNorm();
    phi_vs_serial += std::pow((local.potential[rows[k]] - serial.potential[s]) / serial.potential[s], 2);
    const double phi_exact = exact_field.potential[k];
    phi_serial_vs_direct += std::pow((serial.potential[s] - phi_exact) / phi_exact, 2);
    phi_ranks_vs_direct += std::pow((local.potential[rows[k]] - phi_exact) / phi_exact, 2);
  }
  const double count = world.sum(static_cast<double>(targets.size()));
  const auto rms = [&](double x) { return std::sqrt(world.sum(x) / count); };
  const double err_ranks = rms(tree_vs_direct), err_serial = rms(serial_vs_direct),
               diff = rms(ranks_vs_serial), diff_phi = rms(phi_vs_serial),
               err_phi = rms(phi_serial_vs_direct), err_phi_ranks = rms(phi_ranks_vs_direct);
  const bool all_finite = world.min(finite ? 1 : 0) == 1;
  const double let_bytes =
      world.sum(double(solver.stats().bytes_sent)) / world.size();  // collective: not in the if
  if (world.is_root())
    std::printf(
        "%s (%s), N = %zu, ranks %d: rms error vs direct %.3e (one rank: %.3e); rms difference from one "
        "rank %.3e (potential %.3e; potential error %.3e, one rank's %.3e); LET %.3g bytes/rank\n",
        scene, orb ? "ORB domains" : "interleaved blocks", n, world.size(), err_ranks, err_serial, diff,
        diff_phi, err_phi_ranks, err_phi, let_bytes);
  EXPECT_EQ(total, n);
  EXPECT_TRUE(all_finite);
  // As accurate as one tree: the multi-rank error against direct summation is the single tree's, and the two
  // differ by about that error. (Two estimates with independent errors of rms e differ by sqrt(2) e: a
  // difference <= e itself only holds where the errors are correlated, as with ORB domains at 2 ranks.)
  EXPECT_LE(err_ranks, 1.25 * err_serial);
  EXPECT_LE(diff, 1.5 * err_serial);
  EXPECT_LE(err_ranks, 1e-3);
  // Potentials (diagnostics only) within twice the single tree's potential error (seen: up to 1.7x with ORB
  // domains cutting through clumps at 3 ranks).
  EXPECT_LE(err_phi_ranks, 2.0 * err_phi + 1e-6);
}

}  // namespace

TEST(TreeGravityRanks, UniformBallAsGoodAsOneRank) {
  const auto all = testing_support::random_ball(20001, 1.0e4, 1.0e12, 5.0, 3);
  check_split(all, "uniform ball", true);
  check_split(all, "uniform ball", false);
}

TEST(TreeGravityRanks, ClumpyCloudAsGoodAsOneRank) {
  ic::ClumpyCloud c;
  c.n = 15001;
  c.total_mass = 1.0e16;
  c.radius = 1.0e4;
  c.particle_radius = 0.5;
  const auto all = ic::clumpy_cloud(c, 4, ic::whole(15001));
  check_split(all, "clumpy cloud", true);
  check_split(all, "clumpy cloud", false);
}

// A rank with no particles at all still takes part (the gather and the sum are collective).
TEST(TreeGravityRanks, RankWithoutParticles) {
  parallel::Communicator world;
  const auto all = testing_support::random_ball(3000, 1.0, 1.0, 0.0, 9);
  auto serial = all;
  gravity::TreeGravity(tree_params()).add_accelerations(serial, parallel::Communicator(MPI_COMM_SELF), false);
  std::map<std::uint64_t, std::size_t> row;
  for (std::size_t i = 0; i < serial.size(); ++i) row[serial.id[i]] = i;
  // Everything on the last rank.
  auto local = world.rank() == world.size() - 1 ? all : testing_support::slice(all, 0, 0);
  gravity::TreeGravity(tree_params()).add_accelerations(local, world, false);
  double worst = 0.0;
  for (std::size_t i = 0; i < local.size(); ++i) {
    const Vec3& ref = serial.acceleration[row.at(local.id[i])];
    worst = std::max(worst, (local.acceleration[i] - ref).norm() / ref.norm());
  }
  worst = world.max(worst);
  EXPECT_LE(worst, 1e-5);
}

// Replicated (domain.reproducible): the same bits for every particle whatever the rank count, the split
// and the order the particles come in, the local rows left in their order, and the accuracy of one tree.
TEST(TreeGravityRanks, ReplicatedHasTheSameBitsOnAnyRankCount) {
  parallel::Communicator world;
  const auto all = testing_support::random_ball(5001, 1.0e4, 1.0e12, 5.0, 17);
  // Reference: one process, the particles in reverse order.
  particles::ParticleSet reversed;
  reversed.require(particles::Field::potential);
  reversed.resize(all.size());
  for (std::size_t i = 0; i < all.size(); ++i) {
    const std::size_t j = all.size() - 1 - i;
    reversed.id[i] = all.id[j], reversed.position[i] = all.position[j];
    reversed.mass[i] = all.mass[j], reversed.radius[i] = all.radius[j];
    reversed.acceleration[i].setZero();
  }
  gravity::TreeGravity one(tree_params());
  one.set_replicated(true);
  one.add_accelerations(reversed, parallel::Communicator(MPI_COMM_SELF), true);
  std::map<std::uint64_t, std::size_t> row;
  for (std::size_t i = 0; i < reversed.size(); ++i) row[reversed.id[i]] = i;
  EXPECT_EQ(reversed.id.front(), all.id.back()) << "replicated gravity reordered the particles";
  // The usual tree of the same particles: different leaves' orders, agreement to its round-off.
  auto serial = all;
  gravity::TreeGravity(tree_params()).add_accelerations(serial, parallel::Communicator(MPI_COMM_SELF), false);
  double vs_tree = 0.0;
  for (std::size_t i = 0; i < serial.size(); ++i) {
    const Vec3& r = reversed.acceleration[row.at(serial.id[i])];
    vs_tree = std::max(vs_tree, (r - serial.acceleration[i]).norm() / serial.acceleration[i].norm());
  }
  EXPECT_LE(vs_tree, 1e-5);

  // On the world: uneven blocks, then ORB domains.
  const std::size_t n = all.size();
  auto local =
      testing_support::slice(all, n * world.rank() / world.size(),
                             n * (world.rank() + 1) / world.size() - n * world.rank() / world.size());
  domain::migrate(local, domain::Decomposition::balance(local, {}, world), world);
  local.require(particles::Field::potential);
  const std::vector<std::uint64_t> ids_before = local.id;
  gravity::TreeGravity solver(tree_params());
  solver.set_replicated(true);
  solver.add_accelerations(local, world, true);
  EXPECT_EQ(local.id, ids_before) << "replicated gravity reordered the local particles";
  std::size_t differ = 0;
  for (std::size_t i = 0; i < local.size(); ++i) {
    const std::size_t r = row.at(local.id[i]);
    differ +=
        std::memcmp(local.acceleration[i].data(), reversed.acceleration[r].data(), 3 * sizeof(double)) != 0;
    differ += std::memcmp(&local.potential[i], &reversed.potential[r], sizeof(double)) != 0;
  }
  const std::uint64_t total_differ = world.sum<std::uint64_t>(differ);
  EXPECT_EQ(total_differ, 0u) << "on " << world.size() << " ranks";
  EXPECT_EQ(world.sum<std::uint64_t>(local.size()), n);
  if (world.is_root())
    std::printf(
        "  replicated on %d rank(s): %llu of %zu particles bit-identical to one process; one process "
        "against the usual tree %.2e\n",
        world.size(), static_cast<unsigned long long>(n - total_differ), n, vs_tree);
}

// No particles on any rank: nothing to do, no crash, no hang.
TEST(TreeGravityRanks, NoParticlesAnywhere) {
  parallel::Communicator world;
  particles::ParticleSet none;
  none.require(particles::Field::potential);
  gravity::TreeGravity solver(tree_params());
  solver.add_accelerations(none, world, true);
  EXPECT_TRUE(none.empty());
}

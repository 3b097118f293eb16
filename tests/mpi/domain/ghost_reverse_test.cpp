// Ghost layer, reverse and refresh steps: every owner receives exactly the contributions of the ranks that
// imported it (each once, computed independently from the gathered positions and all ranks' boxes); pair
// forces computed once per pair under the "lower id owns the pair" rule sum to zero over all ranks and
// equal the brute-force forces per particle; refresh brings the owners' current values to the ghosts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "ghost_test_support.hpp"

using namespace gravel;
using namespace gravel::ghost_testing;

namespace {

/// Which ranks import the gathered particle k, from the definition (not from the layer): the other ranks
/// with particles whose box (of centres, or of spheres) lies within the threshold of x_k.
std::vector<int> importers(const Gathered& all, std::size_t k, double margin, domain::Reach reach) {
  std::vector<int> out;
  for (std::size_t r = 0; r + 1 < all.first.size(); ++r) {
    if (int(r) == all.rank_of(k) || all.first[r] == all.first[r + 1]) continue;
    Box box;
    for (std::size_t q = all.first[r]; q < all.first[r + 1]; ++q) {
      const double grow = reach == domain::Reach::spheres ? all.radius[q] : 0.0;
      box.lo = box.lo.cwiseMin(all.position[q] - Vec3::Constant(grow));
      box.hi = box.hi.cwiseMax(all.position[q] + Vec3::Constant(grow));
    }
    const double threshold = margin + (reach == domain::Reach::spheres ? all.radius[k] : 0.0);
    if (box_distance(all.position[k], box.lo, box.hi) <= threshold) out.push_back(int(r));
  }
  return out;
}

particles::ParticleSet scene() {
  return random_spheres(8000, 5, 74.0);
}

double max_radius(const particles::ParticleSet& local, const parallel::Communicator& comm) {
  double r_max = 0.0;
  for (double r : local.radius) r_max = std::max(r_max, r);
  return comm.max(r_max);
}

/// Contact "forces" for the Newton test: a spring along the line of centres within the reach, and the
/// torques of a tangential drag (both spheres turn the same way, by their own radii).
struct PairForce {
  Vec3 force_on_i, torque_on_i, torque_on_j;
};
PairForce pair_force(const Vec3& xi, const Vec3& vi, double ri, const Vec3& xj, const Vec3& vj, double rj,
                     double skin) {
  const Vec3 d = xi - xj;
  const double distance = d.norm();
  const Vec3 n = d / distance;
  const Vec3 dv = vj - vi;
  const Vec3 tangential = dv - dv.dot(n) * n;
  return {1e3 * (ri + rj + skin - distance) * n, ri * (-n).cross(tangential), rj * (-n).cross(tangential)};
}

}  // namespace

TEST(GhostReverse, EachOwnerReceivesTheSumOverItsImporters) {
  parallel::Communicator comm;
  const auto local = distribute(scene(), comm);
  const double skin = 0.5, r_max = max_radius(local, comm);
  for (const auto reach : {domain::Reach::centres, domain::Reach::spheres}) {
    const double margin = reach == domain::Reach::centres ? 2.0 * r_max + skin : skin;
    const auto ghosts = domain::import_ghosts(local, margin, comm, reach);
    const double me = comm.rank();
    std::vector<Vec3> to_send(ghosts.size());
    std::vector<double> to_send_double(ghosts.size());
    std::vector<std::int32_t> ones(ghosts.size(), 1);
    for (std::size_t k = 0; k < ghosts.size(); ++k) {
      const double id = double(ghosts.particles().id[k]);
      to_send[k] = Vec3(id, me + 1.0, 1.0);
      to_send_double[k] = id + 1e6 * (me + 1.0);
    }
    std::vector<Vec3> received(local.size(), Vec3(0.25, 0.0, 0.0));  // add_back adds to what is there
    std::vector<double> received_double(local.size(), 0.0);
    std::vector<std::int32_t> count(local.size(), 0);
    ghosts.add_back(to_send, received, comm);
    ghosts.add_back(to_send_double, received_double, comm);
    ghosts.add_back(ones, count, comm);
    const auto all = gather(local, comm);
    const auto first = all.first[comm.rank()];

    std::size_t wrong = 0, imported = 0;
    std::string example;
    for (std::size_t i = 0; i < local.size(); ++i) {
      const auto by = importers(all, first + i, margin, reach);
      const double id = double(local.id[i]), c = double(by.size());
      double ranks = 0.0;
      for (int r : by) ranks += r + 1.0;
      const Vec3 expected(0.25 + c * id, ranks, c);
      const double expected_double = c * id + 1e6 * ranks;
      imported += by.size();
      if (received[i] != expected || received_double[i] != expected_double || count[i] != int(by.size())) {
        if (wrong++ == 0)
          example = "particle " + std::to_string(local.id[i]) + " imported by " + std::to_string(by.size()) +
                    " ranks, received count " + std::to_string(count[i]);
      }
    }
    const auto total_imported = comm.sum<std::uint64_t>(imported);
    const auto total_ghosts = comm.sum<std::uint64_t>(ghosts.size());
    EXPECT_EQ(wrong, 0u) << example;
    EXPECT_EQ(total_imported, total_ghosts);
    if (comm.size() > 1) {
      EXPECT_GT(total_ghosts, 0u);
    }
  }
}

// Every contact pair computed once, on the rank of its lower id; the reaction on a ghost travels back with
// add_back. The forces then cancel over all ranks, and each particle's total equals brute force.
TEST(GhostReverse, PairForcesComputedOnceObeyNewtonsThirdLaw) {
  parallel::Communicator comm;
  const auto local = distribute(scene(), comm);
  const double skin = 0.5, r_max = max_radius(local, comm);
  const auto ghosts = domain::import_ghosts(local, skin, comm, domain::Reach::spheres);
  (void)r_max;
  const auto& g = ghosts.particles();
  std::vector<Vec3> force(local.size(), Vec3::Zero()), torque(local.size(), Vec3::Zero());
  std::vector<Vec3> ghost_force(g.size(), Vec3::Zero()), ghost_torque(g.size(), Vec3::Zero());
  const std::size_t n = local.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n + g.size(); ++j) {
      const bool is_ghost = j >= n;
      const std::size_t k = j - n;
      const auto& other = is_ghost ? g : local;
      const std::size_t q = is_ghost ? k : j;
      if (!(local.id[i] < other.id[q])) continue;
      const double reach = local.radius[i] + other.radius[q] + skin;
      if ((local.position[i] - other.position[q]).squaredNorm() > reach * reach) continue;
      const auto f = pair_force(local.position[i], local.velocity[i], local.radius[i], other.position[q],
                                other.velocity[q], other.radius[q], skin);
      force[i] += f.force_on_i;
      torque[i] += f.torque_on_i;
      (is_ghost ? ghost_force[k] : force[q]) -= f.force_on_i;
      (is_ghost ? ghost_torque[k] : torque[q]) += f.torque_on_j;
    }
  ghosts.add_back(ghost_force, force, comm);
  ghosts.add_back(ghost_torque, torque, comm);

  // Totals over all ranks, and the brute-force forces over all particles (gathered with their velocities).
  Vec3 sum = Vec3::Zero();
  double magnitude = 0.0;
  for (const auto& f : force) sum += f, magnitude += f.norm();
  comm.sum_in_place<Vec3>(std::span<Vec3>(&sum, 1));
  magnitude = comm.sum(magnitude);
  const auto all = gather(local, comm);
  const auto velocity = comm.all_gather_v<Vec3>(local.velocity);
  std::size_t wrong = 0;
  double worst = 0.0;
  const std::size_t first = all.first[comm.rank()];
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 f_expected = Vec3::Zero(), t_expected = Vec3::Zero();
    double scale = 0.0;
    for (std::size_t j = 0; j < all.size(); ++j) {
      if (j == first + i) continue;
      const double reach = local.radius[i] + all.radius[j] + skin;
      if ((local.position[i] - all.position[j]).squaredNorm() > reach * reach) continue;
      const bool lower = local.id[i] < all.id[j];  // evaluate each pair in its owner's orientation
      const auto f = lower ? pair_force(local.position[i], local.velocity[i], local.radius[i],
                                        all.position[j], velocity[j], all.radius[j], skin)
                           : pair_force(all.position[j], velocity[j], all.radius[j], local.position[i],
                                        local.velocity[i], local.radius[i], skin);
      f_expected += lower ? f.force_on_i : Vec3(-f.force_on_i);
      t_expected += lower ? f.torque_on_i : f.torque_on_j;
      scale += f.force_on_i.norm() + f.torque_on_i.norm() + f.torque_on_j.norm();
    }
    const double error = (force[i] - f_expected).norm() + (torque[i] - t_expected).norm();
    worst = std::max(worst, error / std::max(scale, 1e-300));
    if (error > 1e-13 * scale) ++wrong;
  }
  const auto n_contacts = comm.sum<std::uint64_t>([&] {
    std::uint64_t c = 0;
    for (const auto& f : force) c += f != Vec3::Zero();
    return c;
  }());
  if (comm.is_root())
    std::printf("ghost pair forces, ranks %d: |sum F| / sum |F| = %.2e over %llu particles in contact\n",
                comm.size(), sum.norm() / magnitude, (unsigned long long)n_contacts);
  EXPECT_EQ(wrong, 0u) << "largest relative difference from brute force " << worst;
  EXPECT_LE(sum.norm(), 1e-13 * magnitude);
  EXPECT_GT(n_contacts, all.size() / 2);
}

TEST(GhostReverse, RefreshBringsTheOwnersCurrentValues) {
  parallel::Communicator comm;
  auto local = distribute(scene(), comm);
  const double skin = 0.5, r_max = max_radius(local, comm);
  auto ghosts = domain::import_ghosts(local, 2.0 * r_max + skin, comm);
  for (std::size_t i = 0; i < local.size(); ++i) {
    local.velocity[i] = Vec3(double(local.id[i]), double(comm.rank()), 7.0);
    local.mass[i] = 3.0 * double(local.id[i]);
  }
  ghosts.particles().velocity = ghosts.refresh(local.velocity, comm);
  const auto mass = ghosts.refresh(local.mass, comm);
  std::size_t wrong = 0;
  const auto& g = ghosts.particles();
  for (std::size_t k = 0; k < g.size(); ++k)
    if (g.velocity[k] != Vec3(double(g.id[k]), double(ghosts.origin_rank()[k]), 7.0) ||
        mass[k] != 3.0 * double(g.id[k]))
      ++wrong;
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(g.velocity.size(), ghosts.size());
  EXPECT_EQ(ghosts.bytes_refresh<Vec3>(), ghosts.exported_rows().size() * 24);
}

// A layer cut to some of its ghosts (those of ids divisible by 3, or none) moves only those: refresh
// brings each kept ghost its owner's value, add_back gives each owner one value from every rank that kept
// it, and the owners' routes shrink to match (bytes_refresh).
TEST(GhostReverse, RetainedGhostsAloneAreRefreshedAndAddedBack) {
  parallel::Communicator comm;
  auto local = distribute(scene(), comm);
  for (std::size_t i = 0; i < local.size(); ++i) local.velocity[i] = Vec3(double(local.id[i]), 0.5, -2.0);
  for (const bool keep_none : {false, true}) {
    auto ghosts = domain::import_ghosts(local, 3.0, comm, domain::Reach::spheres);
    const std::vector<std::uint64_t> imported = ghosts.particles().id;
    std::vector<std::uint8_t> kept(imported.size());
    for (std::size_t k = 0; k < kept.size(); ++k) kept[k] = !keep_none && imported[k] % 3 == 0;
    ghosts.retain(kept, comm);

    std::vector<std::uint64_t> expected_ids;
    for (std::size_t k = 0; k < kept.size(); ++k)
      if (kept[k]) expected_ids.push_back(imported[k]);
    EXPECT_EQ(ghosts.particles().id, expected_ids);
    ASSERT_EQ(ghosts.origin_rank().size(), expected_ids.size());
    const std::vector<Vec3> v = ghosts.refresh(local.velocity, comm);
    std::size_t wrong = 0;
    for (std::size_t k = 0; k < v.size(); ++k) wrong += v[k] != Vec3(double(expected_ids[k]), 0.5, -2.0);
    EXPECT_EQ(wrong, 0u);

    // Each owner row: one count from every rank that kept it (and imported it before the cut).
    std::vector<std::int32_t> ones(ghosts.size(), 1), count(local.size(), 0);
    ghosts.add_back(ones, count, comm);
    std::vector<std::uint64_t> kept_anywhere = comm.all_gather_v<std::uint64_t>(expected_ids);
    std::sort(kept_anywhere.begin(), kept_anywhere.end());
    for (std::size_t i = 0; i < local.size(); ++i) {
      const auto range = std::equal_range(kept_anywhere.begin(), kept_anywhere.end(), local.id[i]);
      wrong += count[i] != range.second - range.first;
    }
    EXPECT_EQ(wrong, 0u);
    EXPECT_EQ(comm.sum<std::uint64_t>(ghosts.bytes_refresh<Vec3>()),
              comm.sum<std::uint64_t>(expected_ids.size() * sizeof(Vec3)));
    if (comm.size() > 1 && !keep_none) {
      EXPECT_GT(comm.sum<std::uint64_t>(expected_ids.size()), 0u);
      EXPECT_LT(comm.sum<std::uint64_t>(expected_ids.size()), comm.sum<std::uint64_t>(imported.size()));
    }
  }
}

TEST(GhostReverse, ImportIsDeterministic) {
  parallel::Communicator comm;
  const auto local = distribute(scene(), comm);
  const auto a = domain::import_ghosts(local, 5.0, comm, domain::Reach::spheres);
  const auto b = domain::import_ghosts(local, 5.0, comm, domain::Reach::spheres);
  EXPECT_EQ(a.particles().id, b.particles().id);
  EXPECT_EQ(a.particles().position, b.particles().position);
  EXPECT_TRUE(
      std::equal(a.origin_row().begin(), a.origin_row().end(), b.origin_row().begin(), b.origin_row().end()));
  EXPECT_TRUE(std::equal(a.exported_rows().begin(), a.exported_rows().end(), b.exported_rows().begin(),
                         b.exported_rows().end()));
}

// Wrong sizes are caught before any message is sent (on every rank alike here), and a layer that was never
// imported has no routes.
TEST(GhostReverse, RejectsArraysOfTheWrongSize) {
  parallel::Communicator comm;
  const auto local = distribute(scene(), comm);
  const auto ghosts = domain::import_ghosts(local, 3.0, comm);
  std::vector<double> too_many(ghosts.size() + 1), owners(local.size());
  EXPECT_THROW(ghosts.add_back(too_many, owners, comm), Error);
  std::vector<double> just_right(ghosts.size()), too_few_owners(local.size() + 2);
  EXPECT_THROW(ghosts.add_back(just_right, too_few_owners, comm), Error);
  domain::Ghosts copy = ghosts;
  const std::vector<std::uint8_t> one_too_many(ghosts.size() + 1, 1);
  EXPECT_THROW(copy.retain(one_too_many, comm), Error);
  const domain::Ghosts never_imported;
  std::vector<double> none;
  EXPECT_THROW(never_imported.add_back(none, none, comm), Error);
  EXPECT_THROW((void)never_imported.refresh(none, comm), Error);
  EXPECT_THROW((void)domain::import_ghosts(local, -1.0, comm), Error);
  EXPECT_THROW((void)domain::import_ghosts(local, std::nan(""), comm), Error);
  // One rank alone with a bad margin: every rank throws.
  EXPECT_THROW((void)domain::import_ghosts(local, comm.rank() == comm.size() - 1 ? -2.0 : 3.0, comm), Error);
  // Ranks whose rows would not match: every rank throws, none waits.
  auto odd = local;
  if (comm.rank() == 0) odd.require(particles::Field::potential);
  if (comm.size() > 1) {
    EXPECT_THROW((void)domain::import_ghosts(odd, 3.0, comm), Error);
  } else {
    EXPECT_NO_THROW((void)domain::import_ghosts(odd, 3.0, comm));
  }
}

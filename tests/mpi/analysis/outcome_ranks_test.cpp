// analysis: analyse_outcome over ranks equals the serial outcome of all particles (to the rounding of the
// moments' partial sums, which the rank count groups) — a pile with a satellite, a colliding clump and
// escaping singles, dealt out to the ranks in a scrambled order.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis_piles.hpp"
#include "gravel/analysis/outcome.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/parallel/communicator.hpp"

using namespace gravel;

namespace {

particles::ParticleSet scene() {
  particles::ParticleSet p = test::hcp_ellipsoid(1.0, 1.0, 7.0, 7.0, 7.0);
  particles::ParticleSet moon = test::hcp_ellipsoid(1.0, 1.0, 3.0, 3.0, 3.0);
  particles::ParticleSet clump = test::hcp_ellipsoid(1.0, 1.0, 2.5, 2.5, 2.5);
  const double M = test::place(p, Vec3::Zero(), Vec3::Zero());
  const Vec3 w(0.0, 0.02, 0.05);  // turning slowly, so that its spin period is not rounding's
  for (std::size_t i = 0; i < p.size(); ++i) p.velocity[i] = w.cross(p.position[i]), p.spin[i] = w;
  test::place(moon, Vec3(60.0, 0.0, 0.0), Vec3(0.0, 0.9 * std::sqrt(M / 60.0), 0.0));  // G = 1: bound
  test::place(clump, Vec3(0.0, 14.0, 0.0), Vec3(0.0, -0.5, 0.0));                      // falling in: joined
  test::append(p, moon);
  test::append(p, clump);
  Rng rng(5);
  const std::size_t n = p.size();
  p.resize(n + 30);
  for (std::size_t i = n; i < n + 30; ++i) {  // singles far out, fast
    p.id[i] = i;
    p.position[i] =
        Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)) * 300.0 + Vec3(0, 0, 400);
    p.velocity[i] = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(2, 3));
    p.mass[i] = 1.0, p.radius[i] = rng.uniform(0.5, 1.0);
  }
  return p;
}

}  // namespace

TEST(OutcomeRanks, SameOnEveryRankCountAsSerial) {
  const parallel::Communicator comm;
  const particles::ParticleSet all = scene();
  particles::ParticleSet local;
  local.require(particles::Field::spin);
  for (std::size_t k = 0; k < all.size(); ++k) {
    const std::size_t i = (k * 7919) % all.size();  // 7919 is prime: a permutation of the rows
    if (static_cast<int>(k % static_cast<std::size_t>(comm.size())) != comm.rank()) continue;
    const std::size_t j = local.size();
    local.resize(j + 1);
    local.id[j] = all.id[i], local.mass[j] = all.mass[i], local.radius[j] = all.radius[i];
    local.position[j] = all.position[i], local.velocity[j] = all.velocity[i], local.spin[j] = all.spin[i];
  }
  const analysis::OutcomeOptions options{.gap = 0.1, .join_bound = true, .G = 1.0};
  const analysis::Outcome o = analysis::analyse_outcome(local, comm, options);
  const analysis::Outcome serial = analysis::analyse_outcome(all, options);
  ASSERT_EQ(o.aggregates.size(), serial.aggregates.size());
  EXPECT_EQ(o.n_particles, all.size());
  EXPECT_EQ(o.n_joined, 1u);
  EXPECT_EQ(o.satellites.size(), 1u);
  EXPECT_EQ(o.escapers.size(), 30u);
  const auto near = [](double a, double b) {
    return std::abs(a - b) <= 1e-12 * std::max(std::abs(a), std::abs(b));
  };
  EXPECT_EQ(o.largest.n_members, serial.largest.n_members);
  EXPECT_EQ(o.largest.body_members, serial.largest.body_members);
  EXPECT_TRUE(near(o.largest.mass_fraction, serial.largest.mass_fraction));
  EXPECT_TRUE(near(o.largest.spin_period, serial.largest.spin_period));
  EXPECT_TRUE(near(o.largest.porosity, serial.largest.porosity));
  EXPECT_TRUE(near(o.largest.hull_volume, serial.largest.hull_volume));
  for (int a = 0; a < 3; ++a) EXPECT_TRUE(near(o.largest.semi_axes[a], serial.largest.semi_axes[a]));
  EXPECT_TRUE(near(o.escaping_fraction, serial.escaping_fraction));
  ASSERT_EQ(o.satellites.size(), serial.satellites.size());
  for (std::size_t k = 0; k < o.satellites.size(); ++k)
    EXPECT_TRUE(near(o.satellites[k].semi_major_axis, serial.satellites[k].semi_major_axis));
  ASSERT_EQ(o.escapers.size(), serial.escapers.size());
  for (std::size_t k = 0; k < o.escapers.size(); ++k) {
    EXPECT_EQ(o.aggregates[o.escapers[k].aggregate].label,
              serial.aggregates[serial.escapers[k].aggregate].label);
    EXPECT_TRUE(near(o.escapers[k].speed_at_infinity, serial.escapers[k].speed_at_infinity));
  }
  EXPECT_EQ(o.binaries.size(), serial.binaries.size());
}

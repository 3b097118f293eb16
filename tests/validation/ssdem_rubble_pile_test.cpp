// A self-gravitating rubble pile settles from a loose cloud (issue 5 acceptance): a cold cloud of equal
// spheres at packing fraction 0.5 collapses under tree gravity onto SSDEM contacts. Asserted against
// answers the code does not produce: the kinetic energy falls below 1e-6 of its peak (the pile comes to
// rest), the largest overlap stays below 1 % of a radius (k_n from the rule of PHYSICS.md §2.8 with the
// cloud's escape speed), and the energy budget closes: kinetic (with spins) + gravitational potential +
// contact springs + dissipated stays at its initial value to 1e-3 of |E_0|.
//
// The 1000-sphere pile runs by default; the 5000-sphere one is DISABLED_ here and run by the ctest entry
// validation_ssdem_rubble_pile_5000 (label "long": `ctest -L long`).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "gravel/analysis/energy_budget.hpp"
#include "gravel/core/constants.hpp"
#include "gravel/gravity/gravity.hpp"
#include "gravel/ic/sphere_cloud.hpp"
#include "ssdem_scene.hpp"

using namespace gravel;
using namespace gravel::validation;

namespace {

constexpr double kRadius = 50.0;        // m, of each sphere
constexpr double kDensity = 2500.0;     // kg/m^3
constexpr double kCloudPacking = 0.5;   // a dense-ish cloud: a short collapse
constexpr double kNewtonG = 6.674e-11;  // m^3 kg^-1 s^-2, the gravity module's default
constexpr int kSampleEvery = 50;        // steps between energy measurements (they need potentials)

struct Settled {
  double peak_kinetic = 0.0;   // J
  double final_kinetic = 0.0;  // J
  std::int64_t peak_step = 0;
  std::int64_t steps = 0;
  double largest_overlap = 0.0;    // / radius, over every step
  double budget_drift = 0.0;       // max |E - E_0| / |E_0| over the samples
  double budget_drift_peak = 0.0;  // the same in units of the peak kinetic energy
  double initial_energy = 0.0;     // J
  double dissipated = 0.0;         // J
  std::uint64_t contacts = 0;
  double wall_seconds = 0.0;
  double dt = 0.0;
  double k_n = 0.0;
  std::uint64_t rebuilds = 0;             // of the pair list
  std::uint64_t most_reorders = 0;        // of the particles in one step (one per tree build)
  std::uint64_t reorders_at_rebuild = 0;  // the same, in the steps with a rebuild
};

double kinetic_energy(const particles::ParticleSet& p) {
  double k = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    k += 0.5 * p.mass[i] *
         (p.velocity[i].squaredNorm() + 0.4 * p.radius[i] * p.radius[i] * p.spin[i].squaredNorm());
  return k;
}

/// Steps the cloud of n spheres until its kinetic energy is below `fraction` of its peak (checked every
/// kSampleEvery steps) or max_steps have been taken.
Settled settle(std::int64_t n, std::int64_t max_steps, double fraction) {
  config::SphereCloud cloud;
  cloud.n = n;
  cloud.radius = kRadius;
  cloud.density = kDensity;
  cloud.packing_fraction = kCloudPacking;
  particles::ParticleSet p = ic::sphere_cloud(cloud, /*seed=*/1, ic::whole(static_cast<std::uint64_t>(n)));

  // The speed for the k_n rule (PHYSICS.md §2.8, as in its worked example): the escape speed from the
  // cloud's surface, R_0 = r (n / phi_0)^(1/3) (ic/sphere_cloud). No sphere moves that fast, but when the
  // collapse stops, the mass still falling squeezes the spheres below it harder than one binary impact at
  // the free-fall speed would, the more so the larger the pile: with 1.5 times the free fall speed to a
  // random close packing as max_speed, the largest overlap was measured at 0.72 % of a radius for 1000
  // spheres and 1.59 % for 5000.
  const double m = 4.0 / 3.0 * std::numbers::pi * std::pow(kRadius, 3) * kDensity;
  const double total_mass = m * static_cast<double>(n);
  const double r0 = kRadius * std::cbrt(static_cast<double>(n) / kCloudPacking);
  const double v_escape = std::sqrt(2.0 * kNewtonG * total_mass / r0);

  config::Ssdem c;
  c.max_overlap = 0.01;
  c.max_speed = v_escape;
  // Strong damping and strong friction. With "gravel"-like friction (mu_s 0.6, mu_r 1.05, mu_t 1.3, beta 0.5,
  // PHYSICS.md §2.9) spheres keep rolling and spinning on the surface in the pile's weak gravity, and the
  // kinetic energy stalls near 1e-3 of its peak for 10^4 steps; high rolling and twisting resistance (as for
  // angular grains) freezes the surface within a few thousand steps of the collapse.
  c.eps_n = 0.2;
  c.eps_t = 0.2;
  c.mu_s = 1.0;
  c.mu_r = 3.0;
  c.mu_t = 3.0;
  c.beta = 1.0;
  config::GravityTree tree;
  tree.G = kNewtonG;
  Scene s(c, std::move(p), Vec3::Zero(), gravity::make_solver(config::Gravity{tree}));

  const auto start = std::chrono::steady_clock::now();
  s.forces->compute(s.p, s.self, true, 0.0);  // the potentials of step 0 (dt = 0: the springs stay put)
  const auto energy = [&](double dissipated) {
    analysis::EnergyBudget b = analysis::measure(s.p, s.self);
    b.contact = s.stats().stored;
    return b.total() + dissipated;
  };
  Settled out;
  out.dt = s.dt;
  out.k_n = s.scales.k_n;
  out.initial_energy = energy(0.0);
  double dissipated = 0.0;
  for (std::int64_t step = 1; step <= max_steps; ++step) {
    const bool sample = step % kSampleEvery == 0;
    const std::uint64_t rows_before = s.p.rows_version(), rebuilds_before = s.stats().rebuilds;
    sim::kdk_step(s.p, *s.forces, s.self, s.dt, sample);
    s.t += s.dt;
    const std::uint64_t reorders = s.p.rows_version() - rows_before;
    out.most_reorders = std::max(out.most_reorders, reorders);
    if (s.stats().rebuilds > rebuilds_before)
      out.reorders_at_rebuild = std::max(out.reorders_at_rebuild, reorders);
    s.contacts->check_guards(step, s.t);  // as the Simulation does: throws on a runaway overlap
    dissipated += s.stats().dissipated;
    out.largest_overlap = std::max(out.largest_overlap, s.stats().overlap.value);
    const double k = kinetic_energy(s.p);
    if (k > out.peak_kinetic) out.peak_kinetic = k, out.peak_step = step;
    out.final_kinetic = k;
    out.steps = step;
    if (!sample) continue;
    const double drift = std::abs(energy(dissipated) - out.initial_energy);
    out.budget_drift = std::max(out.budget_drift, drift / std::abs(out.initial_energy));
    out.budget_drift_peak = std::max(out.budget_drift_peak, drift / out.peak_kinetic);
    if (k < fraction * out.peak_kinetic) break;
  }
  out.dissipated = dissipated;
  out.contacts = s.stats().touching;
  out.rebuilds = s.stats().rebuilds;
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "rubble pile of %lld spheres: k_n = %.4g N/m, dt = %.4g s; peak kinetic energy %.4e J at step %lld "
      "(%.4g %% of |E_0| = %.4e J); after %lld steps kinetic/peak = %.3e; largest overlap %.4f %% of a "
      "radius; energy budget drift %.3e of |E_0| (%.3e of the peak kinetic energy); dissipated %.4e J; "
      "%llu contacts at the end (%.2f per sphere); wall time %.1f s (%.2f ms/step)\n",
      static_cast<long long>(n), out.k_n, out.dt, out.peak_kinetic, static_cast<long long>(out.peak_step),
      100 * out.peak_kinetic / std::abs(out.initial_energy), out.initial_energy,
      static_cast<long long>(out.steps), out.final_kinetic / out.peak_kinetic, 100 * out.largest_overlap,
      out.budget_drift, out.budget_drift_peak, out.dissipated, static_cast<unsigned long long>(out.contacts),
      2.0 * static_cast<double>(out.contacts) / static_cast<double>(n), out.wall_seconds,
      1e3 * out.wall_seconds / static_cast<double>(out.steps));
  return out;
}

void expect_settled(const Settled& r, std::int64_t max_steps) {
  EXPECT_GT(r.peak_step, 0);
  EXPECT_LT(r.steps, max_steps) << "did not settle within the step budget";
  EXPECT_LT(r.final_kinetic, 1e-6 * r.peak_kinetic);
  EXPECT_LT(r.largest_overlap, 0.01);
  EXPECT_LT(r.budget_drift, 1e-3);
  // The collapse really happened: at rest, all the kinetic energy the fall gained has been dissipated.
  EXPECT_GT(r.dissipated, 0.9 * r.peak_kinetic);
  // One tree build per step, the pair list's rebuilds included: the contacts search tree gravity's tree.
  EXPECT_GT(r.rebuilds, 10u);
  EXPECT_EQ(r.most_reorders, 1u);
  EXPECT_EQ(r.reorders_at_rebuild, 1u);
}

}  // namespace

TEST(SsdemRubblePile, ThousandSpheresSettleFromALooseCloud) {
  const std::int64_t max_steps = 100000;
  expect_settled(settle(1000, max_steps, 1e-6), max_steps);
}

// 5000 spheres: minutes. Run by `ctest -L long` (validation_ssdem_rubble_pile_5000).
TEST(SsdemRubblePile, DISABLED_FiveThousandSpheresSettleFromALooseCloud) {
  const std::int64_t max_steps = 150000;
  expect_settled(settle(5000, max_steps, 1e-6), max_steps);
}

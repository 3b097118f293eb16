// PHYSICS.md §9.5: fixed-step KDK leapfrog on a Kepler orbit. Energy error is second order in dt (halving
// dt divides it by 4 for e = 0.5) and the angular momentum is conserved to round-off.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "gravel/analysis/energy_budget.hpp"
#include "gravel/ic/kepler.hpp"
#include "gravel/sim/forces.hpp"

using namespace gravel;

namespace {

struct OrbitErrors {
  double max_energy_error = 0.0;            // max |E - E0| / |E0| over the run
  double max_energy_error_first = 0.0;      // over the first half
  double max_energy_error_second = 0.0;     // over the second half
  double max_angular_momentum_error = 0.0;  // max |L - L0| / |L0|
};

OrbitErrors integrate_orbits(double eccentricity, int steps_per_orbit, int orbits) {
  config::Kepler k;
  k.primary_mass = 2.0e20;
  k.secondary_mass = 5.0e19;
  k.semi_major_axis = 3.0e5;
  k.eccentricity = eccentricity;
  config::GravityDirect g;  // SI G, point masses: pure Newtonian
  const double M = k.primary_mass + k.secondary_mass;
  const double period = 2 * std::numbers::pi * std::sqrt(std::pow(k.semi_major_axis, 3) / (g.G * M));
  const double dt = period / steps_per_orbit;

  parallel::Communicator self(MPI_COMM_SELF);
  auto p = ic::kepler(k, g.G, ic::whole(2));
  sim::Forces forces{gravity::DirectSum(g)};
  forces.require_fields(p);
  forces.compute(p, self, true, 0.0);
  const auto start = analysis::measure(p, self);
  const double E0 = start.total();
  const Vec3 L0 = analysis::angular_momentum_about_com(start);

  OrbitErrors e;
  const int steps = steps_per_orbit * orbits;
  for (int s = 1; s <= steps; ++s) {
    sim::kdk_step(p, forces, self, dt, true);
    const auto b = analysis::measure(p, self);
    const double dE = std::abs((b.total() - E0) / E0);
    e.max_energy_error = std::max(e.max_energy_error, dE);
    (s <= steps / 2 ? e.max_energy_error_first : e.max_energy_error_second) =
        std::max(s <= steps / 2 ? e.max_energy_error_first : e.max_energy_error_second, dE);
    e.max_angular_momentum_error = std::max(
        e.max_angular_momentum_error, (analysis::angular_momentum_about_com(b) - L0).norm() / L0.norm());
  }
  return e;
}

}  // namespace

TEST(Kepler, EnergyErrorIsSecondOrderInTheStep) {
  const auto coarse = integrate_orbits(0.5, 200, 20);
  const auto fine = integrate_orbits(0.5, 400, 20);
  const double ratio = coarse.max_energy_error / fine.max_energy_error;
  std::printf("e = 0.5: max |dE/E| %.3e (200 steps/orbit), %.3e (400 steps/orbit), ratio %.3f\n",
              coarse.max_energy_error, fine.max_energy_error, ratio);
  EXPECT_NEAR(ratio, 4.0, 0.4);
  // Same order of magnitude as an independent integration (PHYSICS.md §9.5: 2.7e-3 at 200 steps/orbit).
  EXPECT_GT(coarse.max_energy_error, 1.3e-3);
  EXPECT_LT(coarse.max_energy_error, 5.4e-3);
}

TEST(Kepler, NoSecularEnergyDrift) {
  const auto e = integrate_orbits(0.5, 200, 20);
  EXPECT_NEAR(e.max_energy_error_second / e.max_energy_error_first, 1.0, 0.05);
}

TEST(Kepler, AngularMomentumConservedToRoundOff) {
  const auto e = integrate_orbits(0.5, 400, 20);
  std::printf("e = 0.5: max |dL|/L over 20 orbits: %.3e\n", e.max_angular_momentum_error);
  EXPECT_LT(e.max_angular_momentum_error, 1e-12);
}

TEST(Kepler, CircularOrbitErrorIsFourthOrder) {
  // For e = 0 the leapfrog energy error falls as dt^4 (PHYSICS.md §9.5: 3.9e-6, 2.4e-7 at 100, 200 steps).
  const auto coarse = integrate_orbits(0.0, 100, 5);
  const auto fine = integrate_orbits(0.0, 200, 5);
  EXPECT_NEAR(coarse.max_energy_error / fine.max_energy_error, 16.0, 2.0);
}

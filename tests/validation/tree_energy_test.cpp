// Issue 3 acceptance: runs with the tree conserve energy as well as with direct summation, to within the
// tree's force error: |dE/E| of the tree run <= 2 |dE/E| of the direct run + 1e-4, for a cold collapse
// (uniform sphere, to 1 t_ff) and a Plummer sphere (one crossing time), both N = 5000, KDK leapfrog,
// checked at five times along each run (at t_ff itself the bounce's time-step error dominates both runs).
// The energies of both runs are measured with exact (direct-summation) potentials, so dE is the error of
// the trajectory against the true Hamiltonian, not the tree's potential error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "gravel/analysis/energy_budget.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/ic/plummer.hpp"
#include "gravel/ic/uniform_sphere.hpp"
#include "gravel/sim/forces.hpp"

using namespace gravel;

namespace {

constexpr double kG = 6.674e-11;

/// Total energy with exact potentials (direct summation on a copy).
double exact_energy(const particles::ParticleSet& p, const parallel::Communicator& comm) {
  particles::ParticleSet q = p;
  q.require(particles::Field::potential);
  config::GravityDirect d;
  d.G = kG;
  sim::Forces exact{gravity::DirectSum(d)};
  exact.compute(q, comm, true, 0.0);
  return analysis::measure(q, comm).total();
}

constexpr int kCheckpoints = 5;

struct Run {
  std::vector<double> relative_energy_error;  // |E / E(0) - 1| at each checkpoint
  double seconds = 0.0;
};

/// Integrates a copy of `initial` with `solver` for `steps` KDK steps of dt, measuring the energy at
/// kCheckpoints evenly spaced steps (the last one at the end).
Run integrate(const particles::ParticleSet& initial, gravity::Solver solver, int steps, double dt) {
  parallel::Communicator self(MPI_COMM_SELF);
  particles::ParticleSet p = initial;
  sim::Forces forces{std::move(solver)};
  forces.require_fields(p);
  Stopwatch clock;
  forces.compute(p, self, false, 0.0);
  const double e0 = exact_energy(p, self);
  Run run;
  for (int step = 1; step <= steps; ++step) {
    sim::kdk_step(p, forces, self, dt, false);
    if (step % (steps / kCheckpoints) == 0)
      run.relative_energy_error.push_back(std::abs(exact_energy(p, self) / e0 - 1));
  }
  run.seconds = clock.seconds();
  return run;
}

config::GravityTree tree_solver() {
  config::GravityTree t;
  t.G = kG;
  t.theta = 0.7;
  t.order = 4;
  return t;
}

config::GravityDirect direct_solver() {
  config::GravityDirect d;
  d.G = kG;
  return d;
}

/// At every checkpoint: |dE/E|_tree <= 2 |dE/E|_direct + 1e-4.
void compare(const particles::ParticleSet& p, int steps, double dt, double duration, const char* unit,
             const char* scene) {
  const Run direct = integrate(p, gravity::DirectSum(direct_solver()), steps, dt);
  const Run tree = integrate(p, gravity::TreeGravity(tree_solver()), steps, dt);
  std::printf("%s, N = %zu, %d steps (direct %.1f s, tree %.1f s):\n", scene, p.size(), steps, direct.seconds,
              tree.seconds);
  ASSERT_EQ(direct.relative_energy_error.size(), tree.relative_energy_error.size());
  for (std::size_t k = 0; k < tree.relative_energy_error.size(); ++k) {
    const double t = duration * static_cast<double>(k + 1) / kCheckpoints;
    const double d = direct.relative_energy_error[k], e = tree.relative_energy_error[k];
    std::printf("  t = %.2f %s: |dE/E| direct %.3e, tree %.3e (bound %.3e)\n", t, unit, d, e, 2 * d + 1e-4);
    EXPECT_LE(e, 2 * d + 1e-4) << scene << " at t = " << t << " " << unit;
  }
}

}  // namespace

TEST(TreeEnergy, ColdCollapseToOneFreeFallTime) {
  config::UniformSphere s;
  s.n = 5000;
  s.total_mass = 1.0e18;
  s.radius = 1.0e4;
  s.particle_radius = 0.01 * s.radius;  // small softening: 2h = 0.02 R against a spacing of ~0.1 R
  const double rho = s.total_mass / (4.0 / 3.0 * std::numbers::pi * std::pow(s.radius, 3));
  const double t_ff = std::sqrt(3 * std::numbers::pi / (32 * kG * rho));
  const int steps = 300;
  compare(ic::uniform_sphere(s, 11, ic::whole(s.n)), steps, t_ff / steps, 1.0, "t_ff", "cold collapse");
}

TEST(TreeEnergy, PlummerSphereForOneCrossingTime) {
  config::Plummer s;
  s.n = 5000;
  s.total_mass = 1.0e18;
  s.scale_radius = 1.0e3;
  // 2h = 0.1 a: with smaller softening, close encounters give both runs a time-step error of ~5e-4 at
  // 250 steps, which would hide the tree's share.
  s.particle_radius = 0.05 * s.scale_radius;
  // Crossing time 2 sqrt(2) sqrt(R_v^3 / (G M)) with the virial radius R_v = 16 a / (3 pi).
  const double r_v = 16.0 * s.scale_radius / (3.0 * std::numbers::pi);
  const double t_cross = 2.0 * std::sqrt(2.0) * std::sqrt(r_v * r_v * r_v / (kG * s.total_mass));
  const int steps = 250;
  compare(ic::plummer(s, kG, 12, ic::whole(s.n)), steps, t_cross / steps, 1.0, "t_cross", "Plummer sphere");
}

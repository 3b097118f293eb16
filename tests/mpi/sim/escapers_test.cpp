// Escapers retired (run.escape_radius): a particle leaves the run only when it is beyond the radius,
// moving outward, unbound and touching nothing; the ledger carries its mass, momentum, angular momentum
// and energy, so the whole system's totals after retirement (the others' potentials computed afresh,
// without it) equal those before to rounding; and in a run, the last snapshot and escapers.h5 together
// hold every particle exactly once.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include "gravel/analysis/energy_budget.hpp"
#include "gravel/config/load.hpp"
#include "gravel/core/log.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/gravity/direct_sum.hpp"
#include "gravel/io/escapers.hpp"
#include "gravel/io/snapshot.hpp"
#include "gravel/sim/escapers.hpp"
#include "gravel/sim/simulation.hpp"

using namespace gravel;

namespace {

constexpr double kG = 6.674e-11;

std::string scratch(const parallel::Communicator& comm, const std::string& name) {
  std::string dir = comm.is_root() ? (std::filesystem::temp_directory_path() /
                                      ("gravel_escapers_" + name + "_" + std::to_string(::getpid())))
                                         .string()
                                   : "";
  comm.broadcast(dir);
  if (comm.is_root()) std::filesystem::create_directories(dir);
  comm.barrier();
  return dir;
}

/// Particle `id` on the rank that holds it (round robin).
void add(particles::ParticleSet& p, const parallel::Communicator& comm, std::uint64_t id, double m, double r,
         const Vec3& x, const Vec3& v) {
  if (static_cast<int>(id % static_cast<std::uint64_t>(comm.size())) != comm.rank()) return;
  p.resize(p.size() + 1);
  const std::size_t i = p.size() - 1;
  p.id[i] = id, p.mass[i] = m, p.radius[i] = r, p.position[i] = x, p.velocity[i] = v;
}

/// A cluster of 200 spheres (10 km, 8.4e15 kg, escape speed ~10 m/s at its surface).
particles::ParticleSet cluster(const parallel::Communicator& comm) {
  particles::ParticleSet p;
  p.require(particles::Field::potential);
  Rng rng(7);
  for (std::uint64_t id = 0; id < 200; ++id) {
    Vec3 x;
    do x = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    while (x.norm() > 1.0);
    const Vec3 v(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    add(p, comm, id, 4.2e13, 100.0, 1e4 * x, 0.5 * v);
  }
  return p;
}

/// The cluster at rest, and particle 500 leaving its edge at 5x the escape speed, as a snapshot.
void write_fast_particle_scene(const std::string& path, const parallel::Communicator& comm) {
  particles::ParticleSet p = cluster(comm);
  for (auto& v : p.velocity) v = Vec3::Zero();
  add(p, comm, 500, 4.2e13, 100.0, {1.05e4, 0, 0}, {50, 0, 0});
  io::write_snapshot(path, p, {}, comm);
}

void direct_forces(particles::ParticleSet& p, const parallel::Communicator& comm) {
  std::fill(p.acceleration.begin(), p.acceleration.end(), Vec3::Zero());
  gravity::DirectSum({kG, {}}).add_accelerations(p, comm, true);
}

double relative(const Vec3& a, const Vec3& b, double scale) {
  return (a - b).norm() / scale;
}

}  // namespace

TEST(Escapers, OnlyTheUnboundOutgoingLoneOnesLeaveAndTheLedgerCloses) {
  const parallel::Communicator comm;
  const std::string dir = scratch(comm, "ledger");
  const config::Config c = config::parse(
      "[run]\nn_steps = 1\ndt = 1\nescape_radius = 2\n[initial]\nkind = \"uniform_sphere\"\nn = 1\n"
      "total_mass = 1\nradius = 1\n[gravity]\nsolver = \"direct\"\n",
      "test.toml");
  particles::ParticleSet p = cluster(comm);
  sim::Escapers escapers(c, dir + "/escapers.h5");
  escapers.measure_initial_radius(p, comm);
  const double R = escapers.radius();
  ASSERT_GT(R, 1.9e4);
  ASSERT_LT(R, 2.1e4);
  // Beyond R: two that leave (fast, outward, apart), one falling in, one too slow, a touching pair.
  const double m = 4.2e13;
  add(p, comm, 1000, m, 100.0, {1.3 * R, 0, 0}, {60, 5, 0});
  add(p, comm, 1001, 2 * m, 150.0, {0, -1.2 * R, 0.1 * R}, {3, -40, 1});
  add(p, comm, 1002, m, 100.0, {0, 0, 1.4 * R}, {0, 0, -60});
  add(p, comm, 1003, m, 100.0, {-1.1 * R, 0, 0}, {-1, 0, 0});
  add(p, comm, 1004, m, 100.0, {0, 1.5 * R, 0}, {0, 60, 0});
  add(p, comm, 1005, m, 100.0, {0, 1.5 * R + 199.0, 0}, {0, 61, 0});
  direct_forces(p, comm);
  const analysis::EnergyBudget before = analysis::measure(p, comm);

  const sim::Clock clock{40, 123.0, 1.0};
  const sim::Escapers::Retired r = escapers.retire(p, p.acceleration, before, c.gravity, clock, comm);
  EXPECT_EQ(r.count, 2u);
  EXPECT_DOUBLE_EQ(r.mass, 3 * m);
  std::set<std::uint64_t> stayed;
  for (const std::uint64_t id : comm.all_gather_v<std::uint64_t>(p.id)) stayed.insert(id);
  EXPECT_EQ(stayed.size(), 204u);
  EXPECT_FALSE(stayed.count(1000) || stayed.count(1001));

  // What the solver left, less the escapers' pull, against a fresh evaluation without them.
  const std::vector<Vec3> corrected = p.acceleration;
  const std::vector<double> corrected_phi = p.potential;
  direct_forces(p, comm);
  double worst_a = 0.0, worst_phi = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    worst_a = std::max(worst_a, (corrected[i] - p.acceleration[i]).norm() / p.acceleration[i].norm());
    worst_phi = std::max(worst_phi, std::abs(corrected_phi[i] - p.potential[i]) / std::abs(p.potential[i]));
  }
  worst_a = comm.max(worst_a), worst_phi = comm.max(worst_phi);

  const analysis::EnergyBudget after = escapers.whole(analysis::measure(p, comm), clock.time);
  const double dE = std::abs(after.total() - before.total()) / std::abs(before.total());
  const double dM = std::abs(after.mass - before.mass) / before.mass;
  const double dP = relative(after.momentum, before.momentum, before.mass * 60.0);
  const double dL = relative(analysis::angular_momentum_about_com(after),
                             analysis::angular_momentum_about_com(before), before.angular_momentum_scale);
  const double dX = relative(after.centre_of_mass, before.centre_of_mass, R);
  if (comm.is_root())
    std::printf(
        "2 of 6 beyond %.0f m retired (%.3g J carried): energy %.1e, mass %.1e, momentum %.1e, "
        "L %.1e, COM %.1e; the others' gravity without them %.1e (a), %.1e (phi)\n",
        R, escapers.ledger().energy, dE, dM, dP, dL, dX, worst_a, worst_phi);
  EXPECT_LE(dE, 1e-12);
  EXPECT_LE(dM, 1e-15);
  EXPECT_LE(dP, 1e-14);
  EXPECT_LE(dL, 1e-13);
  EXPECT_LE(dX, 1e-14);
  EXPECT_LE(worst_a, 1e-12);
  EXPECT_LE(worst_phi, 1e-12);
  // The ledger is not empty bookkeeping: the retired energy is what the particles left carried.
  EXPECT_GT(std::abs(escapers.ledger().energy), 1e-3 * std::abs(before.total()));

  const io::Escapers file = io::read_escapers(dir + "/escapers.h5", comm);
  std::set<std::uint64_t> in_file;
  for (const std::uint64_t id : comm.all_gather_v<std::uint64_t>(file.particles.id)) in_file.insert(id);
  EXPECT_EQ(in_file, (std::set<std::uint64_t>{1000, 1001}));
  for (std::size_t i = 0; i < file.particles.size(); ++i) {
    EXPECT_EQ(file.step[i], 40);
    EXPECT_EQ(file.time[i], 123.0);
  }
  if (comm.is_root()) std::filesystem::remove_all(dir);
}

TEST(Escapers, AFastParticleLeavesAtTheRadiusAndEveryParticleIsKeptOnce) {
  const parallel::Communicator comm;
  const std::string dir = scratch(comm, "run");
  write_fast_particle_scene(dir + "/start.h5", comm);
  const auto config = [&](const std::string& escape, const std::string& out) {
    return "[run]\nt_end = \"300 s\"\ndt = \"2 s\"\n" + escape + "[initial]\nkind = \"snapshot\"\nfile = \"" +
           dir + "/start.h5\"\n[gravity]\nsolver = \"direct\"\n[output]\ndir = \"" + dir + "/" + out +
           "\"\ninitial_snapshot = false\n[checkpoint]\nwall_interval = 0\n[diagnostics]\nevery = 10\n"
           "progress = \"off\"\n";
  };
  Log quiet(false, LogLevel::quiet);
  sim::Simulation kept(config::parse(config("", "kept"), "test.toml"), comm, quiet);
  kept.start({});
  kept.run();
  sim::Simulation s(config::parse(config("escape_radius = 2\n", "out"), "test.toml"), comm, quiet);
  s.start({});
  s.run();
  const double worst = s.conservation().worst_energy_error, end = s.conservation().energy_error;
  const double worst_kept = kept.conservation().worst_energy_error,
               end_kept = kept.conservation().energy_error;

  const io::Escapers gone = io::read_escapers(dir + "/out/escapers.h5", comm);
  const io::Snapshot last = io::read_snapshot(s.output().snapshot_path(s.clock().step), comm);
  std::vector<std::uint64_t> ids = comm.all_gather_v<std::uint64_t>(last.particles.id);
  const std::vector<std::uint64_t> gone_ids = comm.all_gather_v<std::uint64_t>(gone.particles.id);
  ids.insert(ids.end(), gone_ids.begin(), gone_ids.end());
  const std::set<std::uint64_t> unique(ids.begin(), ids.end());
  EXPECT_EQ(ids.size(), 201u);
  EXPECT_EQ(unique.size(), 201u);
  ASSERT_EQ(gone_ids, std::vector<std::uint64_t>{500});

  // Retired at the first diagnostics step beyond the radius: at most one interval's travel (20 s) past it.
  const double radius = 2.0 * (1.05e4 + 100.0);
  double distance = 0.0, time = 0.0;
  for (std::size_t i = 0; i < gone.particles.size(); ++i)
    distance = gone.particles.position[i].norm(), time = gone.time[i];
  distance = comm.max(distance), time = comm.max(time);
  if (comm.is_root())
    std::printf(
        "retired at t = %.0f s, %.0f m out (radius %.0f m); every particle once (%zu); worst energy "
        "error %.2e, at the end %.2e (with the particle kept in the run: %.2e, %.2e)\n",
        time, distance, radius, unique.size(), worst, end, worst_kept, end_kept);
  // (Measured from the origin, the centre of mass within a few hundred metres of it.)
  EXPECT_GT(distance, radius - 600.0);
  EXPECT_LT(distance, radius + 20.0 * 55.0 + 600.0);
  // The integrator's own error, no more: without the ledger, the departed kinetic energy is ~10 % of |E|.
  EXPECT_LE(worst, 1.1 * worst_kept + 1e-12);
  EXPECT_LE(std::abs(end - end_kept), 0.1 * std::abs(end_kept) + 1e-9);
  if (comm.is_root()) std::filesystem::remove_all(dir);
}

namespace {

/// The end of a run of the fast-particle scene: its energy and positions' fingerprint, and who escaped.
struct End {
  double energy = 0.0, inertia = 0.0;
  std::vector<std::uint64_t> escaped;
  std::vector<double> escaped_x;
};

End run_scene(const std::string& dir, const std::string& out, const std::string& run_keys,
              std::optional<std::string> restart, const parallel::Communicator& comm) {
  const std::string text =
      "[run]\n" + run_keys +
      "dt = \"2 s\"\nescape_radius = 2\n[initial]\nkind = " + "\"snapshot\"\nfile = \"" + dir +
      "/start.h5\"\n[gravity]\nsolver = \"direct\"\n" + "[output]\ndir = \"" + dir + "/" + out +
      "\"\ninitial_snapshot = false\n" + "[checkpoint]\nat_end = true\nwall_interval = 0\n" +
      (restart ? "" : "every = 105\n") + "[diagnostics]\nevery = 10\nprogress = \"off\"\n";
  Log quiet(false, LogLevel::quiet);
  sim::Simulation s(config::parse(text, "test.toml"), comm, quiet);
  s.start({.restart = restart});
  s.run();
  End e;
  e.energy = s.conservation().energy_error;
  for (std::size_t i = 0; i < s.particles().size(); ++i)
    e.inertia += s.particles().mass[i] * s.particles().position[i].squaredNorm();
  e.inertia = comm.sum(e.inertia);
  const io::Escapers gone = io::read_escapers(dir + "/" + out + "/escapers.h5", comm);
  e.escaped = comm.all_gather_v<std::uint64_t>(gone.particles.id);
  std::vector<double> x;
  for (const Vec3& p : gone.particles.position) x.push_back(p.x());
  e.escaped_x = comm.all_gather_v<double>(x);
  return e;
}

}  // namespace

TEST(Escapers, ARestartContinuesTheLedgerAndTheFileWithTheSameBits) {
  const parallel::Communicator comm;
  const std::string dir = scratch(comm, "restart");
  write_fast_particle_scene(dir + "/start.h5", comm);
  const End whole = run_scene(dir, "whole", "t_end = \"300 s\"\n", {}, comm);
  ASSERT_EQ(whole.escaped, std::vector<std::uint64_t>{500});  // at step 110
  // From a checkpoint after the retirement (step 130): the ledger goes on.
  run_scene(dir, "after", "t_end = \"260 s\"\n", {}, comm);
  const End after = run_scene(dir, "after", "t_end = \"300 s\"\n", "latest", comm);
  // From one before it (step 105) of a run that went past it: escapers.h5 is cut back, and it leaves again.
  run_scene(dir, "before", "t_end = \"260 s\"\n", {}, comm);
  const End before = run_scene(dir, "before", "t_end = \"300 s\"\n",
                               dir + "/before/checkpoints/checkpoint_000000105.h5", comm);
  for (const End* e : {&after, &before}) {
    EXPECT_EQ(e->energy, whole.energy);
    EXPECT_EQ(e->inertia, whole.inertia);
    EXPECT_EQ(e->escaped, whole.escaped);
    EXPECT_EQ(e->escaped_x, whole.escaped_x);
  }
  if (comm.is_root()) std::filesystem::remove_all(dir);
}

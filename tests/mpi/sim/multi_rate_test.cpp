// Multi-rate stepping (gravity.max_substeps): without contacts the inner steps only drift, so k inner
// steps of dt between gravity's kicks of k dt / 2 are the leapfrog of step k dt — a direct-summation cold
// collapse ends with the energy and positions of the single-rate run at 10x the step, to rounding; and a
// multi-rate run continued from its checkpoint ends with the same bits as the uninterrupted one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "gravel/analysis/energy_budget.hpp"
#include "gravel/config/load.hpp"
#include "gravel/core/log.hpp"
#include "gravel/sim/simulation.hpp"

using namespace gravel;

namespace {

std::string scene(const std::string& run, const std::string& gravity, const std::string& dir) {
  return "[run]\n" + run +
         "[initial]\nkind = \"uniform_sphere\"\nn = 800\ntotal_mass = \"8.4e15 kg\"\nradius = \"10 km\"\n"
         "particle_radius = \"60 m\"\n"
         "[gravity]\nsolver = \"direct\"\n" +
         gravity + "[output]\ndir = \"" + dir +
         "\"\ninitial_snapshot = false\nfinal_snapshot = false\n"
         "[checkpoint]\nat_end = true\nwall_interval = 0\n[diagnostics]\nevery = 100\nprogress = \"off\"\n";
}

std::string scratch(const parallel::Communicator& comm, const std::string& name) {
  std::string dir = comm.is_root() ? (std::filesystem::temp_directory_path() /
                                      ("gravel_multi_rate_" + name + "_" + std::to_string(::getpid())))
                                         .string()
                                   : "";
  comm.broadcast(dir);
  return dir;
}

struct End {
  double energy = 0.0;
  double inertia = 0.0;  // sum of m |x|^2 over all particles: a fingerprint of the positions
};

End run(const std::string& text, const parallel::Communicator& comm,
        std::optional<std::string> restart = {}) {
  Log quiet(false, LogLevel::quiet);
  sim::Simulation s(config::parse(text, "test.toml"), comm, quiet);
  s.start({.restart = restart});
  s.run();
  End e;
  e.energy = analysis::measure(s.particles(), comm).total();
  for (std::size_t i = 0; i < s.particles().size(); ++i)
    e.inertia += s.particles().mass[i] * s.particles().position[i].squaredNorm();
  e.inertia = comm.sum(e.inertia);
  return e;
}

}  // namespace

TEST(MultiRate, WithoutContactsItIsTheLeapfrogOfTheOuterStep) {
  const parallel::Communicator comm;
  const std::string dir = scratch(comm, "outer");
  const End single = run(scene("n_steps = 100\ndt = \"4 s\"\n", "", dir + "/single"), comm);
  const End multi =
      run(scene("n_steps = 1000\ndt = \"0.4 s\"\n", "max_substeps = 10\nsubstep_eta = 1\n", dir + "/multi"),
          comm);
  const double de = std::abs(multi.energy - single.energy) / std::abs(single.energy);
  const double dx = std::abs(multi.inertia - single.inertia) / single.inertia;
  if (comm.is_root())
    std::printf("100 steps of 4 s against 100 x 10 of 0.4 s: energy %.2e, sum m x^2 %.2e apart\n", de, dx);
  EXPECT_LE(de, 1e-10);
  EXPECT_LE(dx, 1e-10);
  if (comm.is_root()) std::filesystem::remove_all(dir);
}

TEST(MultiRate, ContinuedFromItsCheckpointWithTheSameBits) {
  const parallel::Communicator comm;
  const std::string dir = scratch(comm, "restart");
  const std::string gravity = "max_substeps = 10\nsubstep_eta = 1\n";
  const End whole = run(scene("n_steps = 400\ndt = \"0.4 s\"\n", gravity, dir + "/whole"), comm);
  const std::string text = scene("n_steps = 200\ndt = \"0.4 s\"\n", gravity, dir + "/parts");
  run(text, comm);
  const End continued =
      run(scene("n_steps = 400\ndt = \"0.4 s\"\n", gravity, dir + "/parts"), comm, "latest");
  EXPECT_EQ(continued.energy, whole.energy);
  EXPECT_EQ(continued.inertia, whole.inertia);
  if (comm.is_root()) std::filesystem::remove_all(dir);
}

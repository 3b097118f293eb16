// The same physics on 1 rank or many (issue 4 acceptance): a direct-summation cold collapse reaches the
// same energy after 100 steps on every rank count to 1e-10 relative; tree gravity, decomposed over the
// ranks by ORB, stays within its own error of the single-rank run. Each rank count runs on a
// sub-communicator of this mpirun job (1, 2, ..., all its ranks), so one job compares them all.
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

std::string config_text(const std::string& solver, const std::string& dir) {
  return "[run]\nn_steps = 100\ndt = \"4 s\"\n"
         "[initial]\nkind = \"uniform_sphere\"\nn = 3000\ntotal_mass = \"8.4e15 kg\"\nradius = \"10 km\"\n"
         "particle_radius = \"60 m\"\n"
         "[gravity]\nsolver = \"" +
         solver +
         "\"\n"
         "[output]\ndir = \"" +
         dir +
         "\"\ninitial_snapshot = false\nfinal_snapshot = false\n"
         "[checkpoint]\nat_end = false\nwall_interval = 0\n[diagnostics]\nevery = 50\nprogress = \"off\"\n";
}

/// Runs the scene on each communicator size 1..world and returns the final total energies (on every rank).
std::vector<double> energies(const std::string& solver) {
  parallel::Communicator world;
  std::string base = world.is_root() ? std::filesystem::temp_directory_path() /
                                           ("gravel_ranks_" + std::to_string(::getpid()))
                                     : "";
  world.broadcast(base);
  std::vector<double> out;
  for (int size = 1; size <= world.size(); ++size) {
    const parallel::Communicator group = world.split(world.rank() < size ? 0 : -1, world.rank());
    double energy = 0.0;
    if (group.valid()) {
      const std::string dir = base + "/" + solver + "_" + std::to_string(size);
      Log quiet(false, LogLevel::quiet);
      sim::Simulation s(config::parse(config_text(solver, dir), "test.toml"), group, quiet);
      s.start({});
      s.run();
      energy = analysis::measure(s.particles(), group).total();
    }
    energy = world.max(group.valid() && group.is_root() ? energy : -INFINITY);
    out.push_back(energy);
    world.barrier();
  }
  if (world.is_root()) std::filesystem::remove_all(base);
  return out;
}

}  // namespace

TEST(RankCount, DirectSummationEnergyIdenticalOnEveryRankCount) {
  const auto e = energies("direct");
  for (std::size_t k = 0; k < e.size(); ++k) {
    const double rel = std::abs(e[k] - e[0]) / std::abs(e[0]);
    if (parallel::Communicator().is_root())
      std::printf("direct, %zu rank(s): E = %.17g, relative to 1 rank %.3e\n", k + 1, e[k], rel);
    EXPECT_LE(rel, 1e-10) << k + 1 << " ranks";
  }
}

TEST(RankCount, TreeEnergyWithinTheTreeErrorOnEveryRankCount) {
  const auto e = energies("tree");
  for (std::size_t k = 0; k < e.size(); ++k) {
    const double rel = std::abs(e[k] - e[0]) / std::abs(e[0]);
    if (parallel::Communicator().is_root())
      std::printf("tree, %zu rank(s): E = %.17g, relative to 1 rank %.3e\n", k + 1, e[k], rel);
    EXPECT_LE(rel, 1e-4) << k + 1 << " ranks";  // the tree's force error is ~5e-4; energies agree far better
  }
}

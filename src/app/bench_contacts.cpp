// gravel bench contacts: steps of an SSDEM scene, timed by phase (broad phase, pair loop, exchange).
#include <omp.h>

#include <cmath>
#include <cstdio>

#include "bench.hpp"
#include "commands.hpp"
#include "gravel/contact/ssdem.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/domain/balancer.hpp"
#include "gravel/ic/dense_cluster.hpp"
#include "gravel/integrate/leapfrog.hpp"
#include "gravel/sim/forces.hpp"

namespace gravel::app {
namespace {

constexpr const char* kHelp = R"(usage: gravel bench contacts [--scene dense-cluster] [--n N] [--steps S] [--warmup W]
                            [--threads K] [--gravity] [--json]

Steps an SSDEM scene with every contact slot on (Hooke + dashpot eps_n 0.5, tangential spring mu_s 0.5,
rolling mu_r 0.1, twisting mu_t 0.1, beta 0.5, cohesion) and dt = contact duration / 30:
  dense-cluster: N equal spheres (R = 1 m, 2000 kg/m^3) of a random close packing (jammed, phi ~0.637) filling a
  ball, speeds uniform in [0, 0.1 m/s]; k_n from max_overlap = 1 % and max_speed = 0.14 m/s (so that the
  fastest head-on pair overlaps about 1 % of a radius); no gravity unless --gravity (tree, theta 0.7, order 4).
Defaults: N = 100000, S = 500 measured steps after W = 50, all threads. Under mpirun, R ranks share the
scene (ORB domains, ghosts). With --json, prints one JSON object:
  n, ranks, threads, steps, dt_s, k_n, s_per_step, particle_steps_per_s, contacts_per_particle (mean
  touching pairs per particle over the measured steps), candidates_per_particle, ns_per_contact_step (the
  pair loop's core-seconds per contact per step, all ranks), broad_phase_fraction, pair_loop_fraction,
  exchange_fraction (of the step's wall time), rebuilds, max_overlap (largest overlap / radius seen),
  peak_rss_bytes.
)";

}  // namespace

int bench_contacts(Arguments& args, const parallel::Communicator& comm) {
  if (args.wants_help()) {
    if (comm.is_root()) std::fputs(kHelp, stdout);
    return 0;
  }
  BenchOptions o(args);
  const std::string scene = args.option("--scene").value_or("dense-cluster");
  ic::DenseCluster cluster;
  cluster.n = o.integer("--n", 100000);
  const std::int64_t steps = o.integer("--steps", 500);
  const std::int64_t warmup = o.integer("--warmup", 50);
  const int threads = static_cast<int>(o.integer("--threads", omp_get_max_threads()));
  const bool with_gravity = args.flag("--gravity");
  const bool json = args.flag("--json");
  o.finish();
  if (scene != "dense-cluster")
    throw UsageError("gravel bench contacts: --scene must be dense-cluster, got \"" + scene + "\".");
  if (cluster.n < 10 || steps < 1 || warmup < 0 || threads < 1)
    throw UsageError("gravel bench contacts: need n >= 10, steps >= 1, warmup >= 0, threads >= 1.");
  omp_set_num_threads(threads);

  particles::ParticleSet p =
      ic::dense_cluster(cluster, 2024, ic::block_range(static_cast<std::uint64_t>(cluster.n), comm.rank(), comm.size()));
  const std::uint64_t n = comm.sum<std::uint64_t>(p.size());
  config::Ssdem c;
  c.max_overlap = 0.01;
  c.max_speed = std::sqrt(2.0) * cluster.max_speed;
  c.eps_n = 0.5, c.eps_t = 0.5, c.mu_s = 0.5, c.mu_r = 0.1, c.mu_t = 0.1, c.beta = 0.5;
  const contact::ContactTiming timing = contact::contact_timing(c, p, comm);
  // Cohesion at a few per cent of the normal force at 1 % overlap: present, not dominant.
  c.cohesion = 0.02 * timing.k_n * 0.01 * cluster.radius / std::pow(2.0 * c.beta * 0.5 * cluster.radius, 2);
  const double dt = timing.max_dt;

  config::GravityTree tree;
  tree.theta = 0.7, tree.order = 4;
  sim::Forces forces(with_gravity ? gravity::Solver(gravity::TreeGravity(tree)) : gravity::Solver(gravity::NoGravity{}));
  forces.enable_contacts(contact::Ssdem(c, timing));
  forces.require_fields(p);
  if (comm.size() > 1) p.require(particles::Field::work);
  domain::Balancer balancer(config::Domain{}, comm.size());
  std::int64_t step = 0;
  auto sync = [&] { balancer.sync(p, comm, step); };
  forces.prepare(p, comm, dt, sync);
  forces.compute(p, comm, false, 0.0);

  const contact::Ssdem& contacts = *forces.contacts();
  double touching = 0.0, max_overlap = 0.0;
  contact::ContactStats start;
  Stopwatch clock;
  for (std::int64_t s = 0; s < warmup + steps; ++s) {
    if (s == warmup) {
      comm.barrier();
      start = contacts.stats();
      clock.reset();
    }
    ++step;
    integrate::kick(p, 0.5 * dt);
    integrate::drift(p, dt);
    forces.prepare(p, comm, dt, sync);
    forces.compute(p, comm, false, dt);
    integrate::kick(p, 0.5 * dt);
    contacts.check_guards(step, static_cast<double>(step) * dt);
    if (s >= warmup) {
      touching += static_cast<double>(contacts.stats().touching);
      max_overlap = std::max(max_overlap, contacts.stats().overlap.value);
    }
  }
  comm.barrier();
  const double wall = clock.seconds();
  const contact::ContactStats& end = contacts.stats();
  const double pair_core_seconds = comm.sum((end.pair_seconds - start.pair_seconds) * threads);
  auto fraction = [&](double mine) { return comm.max(mine) / wall; };

  BenchReport report;
  report.add("scene", scene).add("n", n).add("ranks", comm.size()).add("threads", threads).add("steps", steps);
  report.add("gravity", with_gravity ? std::string("tree") : std::string("none"));
  report.add("dt_s", dt).add("k_n", timing.k_n).add("s_per_step", wall / double(steps));
  report.add("particle_steps_per_s", double(n) * double(steps) / wall);
  report.add("contacts_per_particle", touching / double(steps) / double(n));
  report.add("candidates_per_particle", double(end.candidates) / double(n));
  report.add("ns_per_contact_step", 1e9 * pair_core_seconds / touching);
  report.add("broad_phase_fraction", fraction(end.broad_seconds - start.broad_seconds));
  report.add("pair_loop_fraction", fraction(end.pair_seconds - start.pair_seconds));
  report.add("exchange_fraction", fraction(end.exchange_seconds - start.exchange_seconds));
  report.add("rebuilds", end.rebuilds - start.rebuilds).add("max_overlap", max_overlap);
  report.add("peak_rss_bytes", comm.max(peak_rss_bytes()));
  if (comm.is_root()) report.print(json);
  return 0;
}

}  // namespace gravel::app

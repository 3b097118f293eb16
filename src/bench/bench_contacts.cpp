// gravel bench contacts: steps of an SSDEM scene, timed by phase (broad phase, pair loop, exchange).
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench.hpp"
#include "gravel/contact/ssdem.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/domain/balancer.hpp"
#include "gravel/ic/dense_cluster.hpp"
#include "gravel/integrate/leapfrog.hpp"
#include "gravel/sim/forces.hpp"

namespace gravel::bench {
namespace {

constexpr const char* kHelp =
    R"(usage: gravel bench contacts [--scene dense-cluster] [--n N] [--steps S] [--warmup W]
                            [--threads K] [--ranks R] [--gravity] [--json]

Steps an SSDEM scene with every contact slot on (Hooke + dashpot eps_n 0.5, tangential spring mu_s 0.5,
rolling mu_r 0.1, twisting mu_t 0.1, beta 0.5, cohesion) and dt = contact duration / {steps_per_contact}
(contacts.ssdem.steps_per_contact's default):
  dense-cluster: N equal spheres (R = 1 m, 2000 kg/m^3) of a random close packing (jammed, phi ~0.637) filling a
  ball, speeds uniform in [0, 0.1 m/s]; k_n from max_overlap = 1 % and max_speed = 0.14 m/s (so that the
  fastest head-on pair overlaps about 1 % of a radius); no gravity unless --gravity (tree gravity with the
  [gravity] defaults: theta {theta}, order {order}).
Defaults: N = 100000, S = 500 measured steps after W = 50, K = the cores / R. Under mpirun, the ranks share the
scene (ORB domains, ghosts); --ranks R started on one rank runs itself under mpirun -np R. With --json, prints one JSON object:
  n, ranks, threads, steps, dt_s, k_n, s_per_step, particle_steps_per_s, contacts_per_particle (mean
  touching pairs per particle over the measured steps), candidates_per_particle, tested_per_particle
  (candidates tested per step; the others slept, farther apart than the bodies had travelled),
  ns_per_contact_step (the pair loop's core-seconds per contact per step, all ranks), broad_phase_fraction,
  pair_loop_fraction, exchange_fraction (of the step's wall time), rebuilds, max_overlap (largest overlap /
  radius seen), peak_rss_bytes.
)";

}  // namespace

DenseClusterResult run_dense_cluster(const DenseClusterRun& run, const parallel::Communicator& comm) {
  ic::DenseCluster cluster;
  cluster.n = run.n;
  omp_set_num_threads(run.threads);
  particles::ParticleSet p = ic::dense_cluster(
      cluster, 2024, ic::block_range(static_cast<std::uint64_t>(cluster.n), comm.rank(), comm.size()));
  const std::uint64_t n = comm.sum<std::uint64_t>(p.size());
  config::Ssdem c;
  c.max_overlap = 0.01;
  c.max_speed = std::sqrt(2.0) * cluster.max_speed;
  c.eps_n = 0.5, c.eps_t = 0.5, c.mu_s = 0.5, c.mu_r = 0.1, c.mu_t = 0.1, c.beta = 0.5;
  c.steps_per_contact = run.steps_per_contact;
  const contact::SpringScales scales = contact::spring_scales(c, p, comm);
  // Cohesion at a few per cent of the normal force at 1 % overlap: present, not dominant.
  c.cohesion = 0.02 * scales.k_n * 0.01 * cluster.radius / std::pow(2.0 * c.beta * 0.5 * cluster.radius, 2);
  const double dt = scales.max_dt;

  const config::GravityTree tree;  // the [gravity] defaults
  sim::Forces forces(run.gravity ? gravity::Solver(gravity::TreeGravity(tree))
                                 : gravity::Solver(gravity::NoGravity{}));
  const contact::Ssdem& contacts = forces.set_collisions(std::make_unique<contact::Ssdem>(c, scales));
  forces.require_fields(p);
  if (comm.size() > 1) p.require(particles::Field::work);
  domain::Balancer balancer(config::Domain{}, comm.size());
  contact::Collisions& collisions = forces.collisions();
  std::int64_t step = 0;
  // As Simulation::sync_domain and Simulation::step.
  auto sync_domain = [&] {
    if (!collisions.sync_due(p, dt, comm)) return;
    collisions.before_sync();
    balancer.sync(p, comm, step);
    collisions.after_sync(p, dt, comm, [&] { return forces.sort_particles(p); });
  };
  sync_domain();
  forces.compute(p, comm, false, 0.0);

  double touching = 0.0, max_overlap = 0.0;
  contact::ContactStats start;
  Stopwatch clock;
  for (std::int64_t s = 0; s < run.warmup + run.steps; ++s) {
    if (s == run.warmup) {
      comm.barrier();
      start = contacts.stats();
      clock.reset();
    }
    ++step;
    collisions.kick_drift(p, dt, comm);
    sync_domain();
    forces.compute(p, comm, false, dt);
    integrate::kick(p, 0.5 * dt);
    collisions.check(step, static_cast<double>(step) * dt);
    if (s >= run.warmup) {
      touching += static_cast<double>(contacts.stats().touching);
      max_overlap = std::max(max_overlap, contacts.stats().overlap.value);
    }
  }
  comm.barrier();
  const double wall = clock.seconds();
  const contact::ContactStats& end = contacts.stats();
  const double steps = static_cast<double>(run.steps);
  auto fraction = [&](double mine) { return comm.max(mine) / wall; };

  DenseClusterResult r;
  r.n = n;
  r.dt = dt;
  r.k_n = scales.k_n;
  r.s_per_step = wall / steps;
  r.particle_steps_per_s = double(n) * steps / wall;
  r.contacts_per_particle = touching / steps / double(n);
  r.candidates_per_particle = double(end.candidates) / double(n);
  r.tested_per_particle = double(comm.sum<std::uint64_t>(end.tested - start.tested)) / steps / double(n);
  r.ns_per_contact_step = 1e9 * comm.sum((end.pair_seconds - start.pair_seconds) * run.threads) / touching;
  r.broad_phase_fraction = fraction(end.broad_seconds - start.broad_seconds);
  r.pair_loop_fraction = fraction(end.pair_seconds - start.pair_seconds);
  r.exchange_fraction = fraction(end.exchange_seconds - start.exchange_seconds);
  r.rebuilds = end.rebuilds - start.rebuilds;
  r.max_overlap = max_overlap;
  return r;
}

int bench_contacts(Arguments& args, const parallel::Communicator& comm) {
  if (args.wants_help()) {
    const config::GravityTree tree;
    const std::string help =
        fill_in(kHelp, {{"steps_per_contact", format_double(DenseClusterRun{}.steps_per_contact)},
                        {"theta", format_double(tree.theta)},
                        {"order", std::to_string(tree.order)}});
    if (comm.is_root()) std::fputs(help.c_str(), stdout);
    return 0;
  }
  BenchOptions o(args);
  const std::string scene = args.option("--scene").value_or("dense-cluster");
  DenseClusterRun run;
  run.n = o.integer("--n", 100000);
  run.steps = o.integer("--steps", 500);
  run.warmup = o.integer("--warmup", 50);
  const std::int64_t ranks = o.integer("--ranks", comm.size());
  // The ranks share this machine's cores: by default each takes its share (R ranks of all threads each
  // would oversubscribe the cores R times over).
  const std::int64_t share =
      std::max<std::int64_t>(1, omp_get_max_threads() / std::max<std::int64_t>(1, ranks));
  run.threads = static_cast<int>(o.integer("--threads", share));
  run.gravity = args.flag("--gravity");
  const bool json = args.flag("--json");
  o.finish();
  if (ranks != comm.size()) {
    if (comm.size() != 1 || ranks < 1)
      throw UsageError("gravel bench contacts: --ranks " + std::to_string(ranks) + " under mpirun -np " +
                       std::to_string(comm.size()) + " (give one or the other).");
    // Started on one rank and asked for more: the same benchmark under mpirun.
    const std::string command =
        relaunch_under_mpirun(ranks) + " bench contacts --scene " + scene + " --n " + std::to_string(run.n) +
        " --steps " + std::to_string(run.steps) + " --warmup " + std::to_string(run.warmup) + " --threads " +
        std::to_string(run.threads) + (run.gravity ? " --gravity" : "") + (json ? " --json" : "");
    return std::system(command.c_str()) == 0 ? 0 : 1;
  }
  if (scene != "dense-cluster")
    throw UsageError("gravel bench contacts: --scene must be dense-cluster, got \"" + scene + "\".");
  if (run.n < 10 || run.steps < 1 || run.warmup < 0 || run.threads < 1)
    throw UsageError("gravel bench contacts: need n >= 10, steps >= 1, warmup >= 0, threads >= 1.");
  const DenseClusterResult r = run_dense_cluster(run, comm);

  BenchReport report;
  report.add("scene", scene)
      .add("n", r.n)
      .add("ranks", comm.size())
      .add("threads", run.threads)
      .add("steps", run.steps);
  report.add("gravity", run.gravity ? std::string("tree") : std::string("none"));
  report.add("dt_s", r.dt).add("k_n", r.k_n).add("s_per_step", r.s_per_step);
  report.add("particle_steps_per_s", r.particle_steps_per_s);
  report.add("contacts_per_particle", r.contacts_per_particle);
  report.add("candidates_per_particle", r.candidates_per_particle);
  report.add("tested_per_particle", r.tested_per_particle);
  report.add("ns_per_contact_step", r.ns_per_contact_step);
  report.add("broad_phase_fraction", r.broad_phase_fraction);
  report.add("pair_loop_fraction", r.pair_loop_fraction);
  report.add("exchange_fraction", r.exchange_fraction);
  report.add("rebuilds", r.rebuilds).add("max_overlap", r.max_overlap);
  report.add("peak_rss_bytes", comm.max(peak_rss_bytes()));
  if (comm.is_root()) report.print(json);
  return 0;
}

}  // namespace gravel::bench

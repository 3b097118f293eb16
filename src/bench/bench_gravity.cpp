// gravel bench gravity: one complete tree force evaluation, timed, with its error against direct summation.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "bench.hpp"
#include "gravel/core/constants.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/domain/decomposition.hpp"
#include "gravel/gravity/direct_sum.hpp"
#include "gravel/gravity/tree_gravity.hpp"
#include "gravel/ic/clumpy.hpp"
#include "gravel/ic/plummer.hpp"
#include "gravel/ic/uniform_sphere.hpp"

namespace gravel::bench {

namespace {

constexpr const char* kHelp =
    R"(usage: gravel bench gravity [--n N] [--dist uniform|plummer|clumpy] [--theta T] [--order P]
                           [--bucket B] [--threads K] [--repeat R] [--sample S] [--json]

Times one complete tree-gravity force evaluation (build + moments + walk) on N particles, R times from the
same unsorted initial order (medians reported; after one evaluation not counted, whose allocations a run
pays once), and measures its relative force error against direct summation on S random particles.
Defaults: N = 100000, uniform, theta = {theta}, order {order}, bucket {bucket} (the [gravity] defaults),
all threads, R = 5, S = 2000. With --json, prints one JSON object:
  n, ranks, threads, dist, theta, order, bucket_size, isa, build_s, moments_s, walk_s, decompose_s
  (routing + migration), exchange_s (essential trees), total_s (medians: everything a step of a run does,
  on all ranks), rebalance_s (recomputing the ORB), initial_decompose_s (from blocks of ids),
  total_s_min, total_s_max, pp_per_particle, pc_per_particle, p2p_interactions_per_s_per_core,
  rms_rel_error, p99_rel_error, max_rel_error, peak_rss_bytes, bytes_per_particle (peak RSS / N, which
  includes the MPI runtime and build scratch), particles_and_tree_bytes_per_particle (what stays allocated).
)";

}  // namespace

particles::ParticleSet bench_distribution(const std::string& dist, std::int64_t n, std::uint64_t seed,
                                          ic::Range range) {
  const double mass = 1e18, radius = 1e5;  // a 100-km cloud of 10^18 kg; units do not matter for the error
  if (dist == "uniform") {
    config::UniformSphere s;
    s.n = n, s.total_mass = mass, s.radius = radius, s.particle_radius = 0.0;
    return ic::uniform_sphere(s, seed, range);
  }
  if (dist == "plummer") {
    config::Plummer p;
    p.n = n, p.total_mass = mass, p.scale_radius = radius / 10, p.particle_radius = 0.0;
    return ic::plummer(p, constants::G, seed, range);
  }
  if (dist == "clumpy") {
    ic::ClumpyCloud c;
    c.n = n, c.total_mass = mass, c.radius = radius;
    return ic::clumpy_cloud(c, seed, range);
  }
  throw UsageError("gravel bench gravity: --dist must be uniform, plummer or clumpy, got \"" + dist + "\".");
}

int bench_gravity(Arguments& args, const parallel::Communicator& comm) {
  if (args.wants_help()) {
    const config::GravityTree defaults;
    const std::string help = fill_in(kHelp, {{"theta", format_double(defaults.theta)},
                                             {"order", std::to_string(defaults.order)},
                                             {"bucket", std::to_string(defaults.bucket_size)}});
    if (comm.is_root()) std::fputs(help.c_str(), stdout);
    return 0;
  }
  BenchOptions o(args);
  const std::int64_t n = o.integer("--n", 100000);
  const std::string dist = args.option("--dist").value_or("uniform");
  config::GravityTree params;  // the [gravity] defaults unless the options say otherwise
  params.theta = o.number("--theta", params.theta);
  params.order = static_cast<int>(o.integer("--order", params.order));
  params.bucket_size = static_cast<int>(o.integer("--bucket", params.bucket_size));
  const int threads = static_cast<int>(o.integer("--threads", omp_get_max_threads()));
  const int repeat = static_cast<int>(o.integer("--repeat", 5));
  const std::int64_t sample = o.integer("--sample", 2000);
  const int group = static_cast<int>(o.integer("--group", 64));
  const bool json = args.flag("--json");
  o.finish();
  if (n < 1 || repeat < 1 || threads < 1 || params.order < 1 || params.order > 4 || !(params.theta > 0))
    throw UsageError("gravel bench gravity: need n, repeat, threads >= 1, order in 1..4, theta > 0.");
  omp_set_num_threads(threads);

  const auto range = ic::block_range(static_cast<std::uint64_t>(n), comm.rank(), comm.size());
  gravity::TreeGravity solver(params);
  solver.set_group_size(group);
  std::vector<double> build, moments, walk, total, decompose, exchange, rebalance, initial;
  particles::ParticleSet p;
  // One evaluation first, not counted: the first one pays the allocator's growth (the tree's staged cells,
  // and the moments that later builds borrow as scratch), which a run pays once; the medians are of the
  // steady state a run's steps see.
  for (int r = -1; r < repeat; ++r) {
    const bool counted = r >= 0;
    p = particles::ParticleSet{};  // free the last one first: two at once would inflate the peak RSS
    p = bench_distribution(dist, n, 12345, range);  // the same unsorted start every time (not timed)
    // Under mpirun the particles are generated in blocks of ids, spread over the whole volume. They are
    // first decomposed into ORB domains (as at the start of a run; timed apart as initial_decompose_s).
    // The evaluation then times what every step of a run does: route the particles with the current
    // decomposition and migrate those that left their domain, build, exchange, walk. Recomputing the ORB
    // (when the imbalance exceeds domain.rebalance_threshold) is timed apart as rebalance_s.
    domain::Decomposition decomposition(comm.size());
    if (comm.size() > 1) {
      comm.barrier();
      Stopwatch start;
      decomposition = domain::Decomposition::balance(p, {}, comm);
      domain::migrate(p, decomposition, comm);
      const double initial_s = comm.max(start.seconds());
      if (counted) initial.push_back(initial_s);
      comm.barrier();
      Stopwatch again;
      decomposition = domain::Decomposition::balance(p, {}, comm);
      const double rebalance_s = comm.max(again.seconds());
      if (counted) rebalance.push_back(rebalance_s);
    }
    comm.barrier();
    Stopwatch clock;
    domain::migrate(p, decomposition, comm);
    const double decomposed = clock.seconds();
    solver.add_accelerations(p, comm, false);
    comm.barrier();
    if (!counted) continue;
    total.push_back(comm.max(clock.seconds()));
    decompose.push_back(comm.max(decomposed));
    exchange.push_back(comm.max(solver.stats().exchange_seconds));
    build.push_back(comm.max(solver.stats().build_seconds));
    moments.push_back(comm.max(solver.stats().moments_seconds));
    walk.push_back(comm.max(solver.stats().walk_seconds));
  }
  const long long rss = comm.max(peak_rss_bytes());
  // What the run itself holds per particle: the particle set and the tree with its kernel data.
  std::size_t particle_bytes = 0;
  p.for_each_column([&](const particles::ColumnInfo&, const auto& column) {
    particle_bytes += column.capacity() * sizeof(column[0]);
  });
  const double held = comm.sum<double>(static_cast<double>(particle_bytes + solver.stats().tree_bytes));
  const auto pp = comm.sum<std::uint64_t>(solver.stats().particle_interactions);
  const auto pc = comm.sum<std::uint64_t>(solver.stats().cell_interactions);

  const ForceErrors errors = force_errors(p, params.G, sample, comm);
  const double walk_median = median(walk);
  BenchReport report;
  report.add("n", n).add("ranks", comm.size()).add("threads", threads).add("dist", dist);
  report.add("theta", params.theta).add("order", params.order).add("bucket_size", params.bucket_size);
  report.add("group_size", group);
  report.add("isa", std::string(solver.stats().isa));
  report.add("build_s", median(build)).add("moments_s", median(moments)).add("walk_s", walk_median);
  report.add("decompose_s", median(decompose)).add("exchange_s", median(exchange));
  report.add("rebalance_s", median(rebalance)).add("initial_decompose_s", median(initial));
  report.add("total_s", median(total)).add("total_s_min", *std::min_element(total.begin(), total.end()));
  report.add("total_s_max", *std::max_element(total.begin(), total.end())).add("repeat", repeat);
  report.add("pp_per_particle", double(pp) / double(n)).add("pc_per_particle", double(pc) / double(n));
  // Kernel rates from the time spent in each kernel (summed over threads and ranks): interactions per
  // second per core.
  const auto& st = solver.stats();
  report.add("p2p_interactions_per_s_per_core", double(pp) / comm.sum(st.p2p_thread_seconds));
  report.add("m2p_interactions_per_s_per_core", double(pc) / comm.sum(st.m2p_thread_seconds));
  report.add("walk_fraction",
             comm.sum(st.list_thread_seconds) /
                 comm.sum(st.list_thread_seconds + st.p2p_thread_seconds + st.m2p_thread_seconds));
  report.add("rms_rel_error", errors.rms).add("p99_rel_error", errors.p99).add("max_rel_error", errors.max);
  report.add("error_sample", errors.sample);
  report.add("let_bytes_per_rank", comm.sum(double(st.bytes_sent)) / comm.size());
  report.add("particles_per_rank_max", comm.max<std::uint64_t>(p.size()));
  report.add("peak_rss_bytes", rss).add("bytes_per_particle", double(rss) / double(n) * comm.size());
  report.add("particles_and_tree_bytes_per_particle", held / double(n));
  if (comm.is_root()) report.print(json);
  return 0;
}

ForceErrors force_errors(const particles::ParticleSet& p, double G, std::int64_t sample,
                         const parallel::Communicator& comm) {
  // Everything to rank 0, which measures a random sample against exact direct summation.
  particles::ParticleSet all;
  all.id = comm.all_gather_v<std::uint64_t>(p.id);
  all.mass = comm.all_gather_v<double>(p.mass);
  all.radius = comm.all_gather_v<double>(p.radius);
  all.position = comm.all_gather_v<Vec3>(p.position);
  all.acceleration = comm.all_gather_v<Vec3>(p.acceleration);
  all.velocity.assign(all.id.size(), Vec3::Zero());
  ForceErrors e;
  if (comm.is_root()) e = errors_against(reference_sample(all, G, sample), all);
  comm.broadcast(e.rms);
  comm.broadcast(e.p99);
  comm.broadcast(e.max);
  comm.broadcast(e.sample);
  return e;
}

}  // namespace gravel::bench

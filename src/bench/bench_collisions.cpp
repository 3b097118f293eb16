// gravel bench collisions: the hard-sphere drift (merge::drift_and_collide) on a cloud of moving spheres,
// without gravity: the time to find a step's collisions and to resolve them.
#include <cstdio>
#include <vector>

#include "bench.hpp"
#include "gravel/core/constants.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/ic/range.hpp"
#include "gravel/ic/sphere_cloud.hpp"
#include "gravel/merge/collide.hpp"

namespace gravel::bench {
namespace {

constexpr const char* kHelp = R"(usage: gravel bench collisions [--n N] [--steps S] [--warmup W] [--packing F]
                              [--dt T] [--outcomes merge|bounce|merge_or_bounce] [--json]

Drifts a cloud of N equal spheres (R = 1 m, 2000 kg/m^3, random positions at packing fraction F, random
velocities of 1 m/s per axis) through W + S steps of dt with their hard-sphere collisions (the S after
the W measured: the generator places the spheres apart, and the collision rate takes a few steps to
settle), on one rank and one thread, without gravity (the escape speed uses the physical G:
merge_or_bounce bounces nearly always). Defaults: N = 100000, S = 5, W = 5, F = 0.1, dt = 0.3 s (about
10^4 collisions per step at 10^5), outcomes bounce (eps_n 0.8). With --json, prints one JSON object:
n, steps, warmup, dt_s, outcomes, collisions_per_step, merges_per_step, search_s (the candidate search
and first predictions, median per step), resolve_s (the events, median per step), ledger_s (the merges'
energy ledger, exact and O(N) per merge, median per step), s_per_step (median), peak_rss_bytes.
)";

}  // namespace

int bench_collisions(Arguments& args, const parallel::Communicator& comm) {
  if (args.wants_help()) {
    if (comm.is_root()) std::fputs(kHelp, stdout);
    return 0;
  }
  BenchOptions o(args);
  const std::int64_t n = o.integer("--n", 100000);
  const std::int64_t steps = o.integer("--steps", 5);
  const std::int64_t warmup = o.integer("--warmup", 5);
  const double packing = o.number("--packing", 0.1);
  const double dt = o.number("--dt", 0.3);
  const std::string outcomes = args.option("--outcomes").value_or("bounce");
  const bool json = args.flag("--json");
  o.finish();
  if (n < 2 || steps < 1 || warmup < 0 || !(packing > 0 && packing < 0.5) || !(dt > 0))
    throw UsageError(
        "gravel bench collisions: need n >= 2, steps >= 1, warmup >= 0, packing in (0, 0.5), dt > 0.");
  if (outcomes != "merge" && outcomes != "bounce" && outcomes != "merge_or_bounce")
    throw UsageError("gravel bench collisions: --outcomes must be merge, bounce or merge_or_bounce, got \"" +
                     outcomes + "\".");
  if (comm.size() > 1) throw UsageError("gravel bench collisions runs on one rank.");

  config::SphereCloud cloud;
  cloud.n = n;
  cloud.radius = 1.0;
  cloud.density = 2000.0;
  cloud.packing_fraction = packing;
  cloud.velocity_dispersion = 1.0;
  particles::ParticleSet p = ic::sphere_cloud(cloud, 7, ic::whole(static_cast<std::uint64_t>(n)));
  merge::CollideParams params;
  params.outcomes.merge = outcomes != "bounce";
  params.outcomes.bounce = outcomes != "merge";
  params.restitution = {0.8, 1.0};
  params.G = constants::G;

  for (std::int64_t s = 0; s < warmup; ++s) (void)merge::drift_and_collide(p, dt, params);
  std::vector<double> search, resolve, ledger, total;
  double collisions = 0.0, merges = 0.0;
  for (std::int64_t s = 0; s < steps; ++s) {
    Stopwatch clock;
    const merge::CollideReport r = merge::drift_and_collide(p, dt, params);
    total.push_back(clock.seconds());
    search.push_back(r.search_seconds);
    resolve.push_back(r.resolve_seconds);
    ledger.push_back(r.ledger_seconds);
    collisions += static_cast<double>(r.events.size());
    merges += static_cast<double>(r.merges);
  }
  BenchReport report;
  report.add("n", n).add("steps", steps).add("warmup", warmup).add("dt_s", dt).add("outcomes", outcomes);
  report.add("collisions_per_step", collisions / static_cast<double>(steps));
  report.add("merges_per_step", merges / static_cast<double>(steps));
  report.add("search_s", median(search)).add("resolve_s", median(resolve)).add("ledger_s", median(ledger));
  report.add("s_per_step", median(total));
  report.add("peak_rss_bytes", peak_rss_bytes());
  if (comm.is_root()) report.print(json);
  return 0;
}

}  // namespace gravel::bench

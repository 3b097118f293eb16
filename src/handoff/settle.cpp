// A ball of equal spheres settled under self-gravity with our SSDEM (PHYSICS.md §2, §7.2): the loop is
// sim::kdk_step's, written out here because the handoff sits below sim/ in the module order.
#include "gravel/handoff/settle.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "gravel/contact/ssdem.hpp"
#include "gravel/core/constants.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/gravity/gravity.hpp"
#include "gravel/handoff/aggregate.hpp"
#include "gravel/ic/exact_sum.hpp"
#include "gravel/ic/sphere_cloud.hpp"
#include "gravel/integrate/kick_drift.hpp"
#include "gravel/integrate/leapfrog.hpp"
#include "gravel/parallel/communicator.hpp"

namespace gravel::handoff {
namespace {

constexpr double pi = constants::pi;
constexpr double kG = 1.0;                    // settle units: radius 1, grain density 1, G = 1
constexpr double kSettledPackingGuess = 0.6;  // for the size of the settled ball in the k_n rule
// Self-gravity is refreshed every this many steps and held in between: the field changes on the free-fall
// time, hundreds to thousands of contact steps here, and a tree evaluation costs more than a contact pass.
constexpr std::int64_t kGravityEvery = 10;

/// Tree gravity evaluated every kGravityEvery calls, its accelerations kept by particle id in between (the
/// contacts and the tree both reorder the particles).
class HeldGravity {
 public:
  explicit HeldGravity(std::size_t n) : held_(n, Vec3::Zero()) {
    config::GravityTree params;
    params.G = kG;
    params.order = 2;  // quadrupole: force errors ~1e-3, far below what moves a settling grain
    tree_.emplace(params);
  }
  /// Adds the held (or fresh) gravitational accelerations; a fresh one sorts p into the tree's order.
  void add(particles::ParticleSet& p, const parallel::Communicator& comm) {
    const bool fresh = calls_++ % kGravityEvery == 0;
    if (fresh) {
      scratch_.swap(p.acceleration);  // the contact accelerations, in the current order
      p.acceleration.assign(p.size(), Vec3::Zero());
      tree_->add_accelerations(p, comm, false);
      const auto& original = tree_->tree().original_index();
      for (std::size_t i = 0; i < p.size(); ++i) {
        held_[p.id[i]] = p.acceleration[i];
        p.acceleration[i] += scratch_[original[i]];
      }
      return;
    }
    for (std::size_t i = 0; i < p.size(); ++i) p.acceleration[i] += held_[p.id[i]];
  }

 private:
  std::optional<gravity::TreeGravity> tree_;
  std::vector<Vec3> held_, scratch_;  // held_: by id
  std::int64_t calls_ = 0;
};

void require(bool ok, const char* key, const std::string& what) {
  if (!ok) throw ConfigError(std::string("handoff.aggregate.") + key + ": " + what);
}

void validate(const SettleParams& p) {
  require(p.n >= 100, "settle_n", "a settled ball needs at least 100 spheres, got " + std::to_string(p.n));
  require(p.cloud_packing_fraction > 0.0 && p.cloud_packing_fraction <= 0.6, "settle_cloud_fraction",
          "must be in (0, 0.6], got " + format_double(p.cloud_packing_fraction));
  require(p.mu_s >= 0.0 && std::isfinite(p.mu_s), "mu_s", "must be >= 0, got " + format_double(p.mu_s));
  require(p.mu_r >= 0.0 && std::isfinite(p.mu_r), "mu_r", "must be >= 0, got " + format_double(p.mu_r));
  require(p.mu_t >= 0.0 && std::isfinite(p.mu_t), "mu_t", "must be >= 0, got " + format_double(p.mu_t));
  require(p.beta > 0.0 && p.beta <= 1.0, "beta", "must be in (0, 1], got " + format_double(p.beta));
  require(p.eps_n > 0.0 && p.eps_n <= 1.0, "eps_n", "must be in (0, 1], got " + format_double(p.eps_n));
  require(p.eps_t > 0.0 && p.eps_t <= 1.0, "eps_t", "must be in (0, 1], got " + format_double(p.eps_t));
  require(p.max_overlap > 0.0 && p.max_overlap <= 0.05, "max_overlap",
          "must be in (0, 0.05] (a fraction of a radius), got " + format_double(p.max_overlap));
  require(p.steps_per_contact >= 10.0, "steps_per_contact",
          "must be >= 10 (PHYSICS.md 2.8), got " + format_double(p.steps_per_contact));
  require(p.damping_time > 0.0 && std::isfinite(p.damping_time), "damping_time",
          "must be > 0 (free-fall times), got " + format_double(p.damping_time));
  require(p.kinetic_fraction > 0.0 && p.kinetic_fraction < 1.0, "kinetic_fraction",
          "must be in (0, 1), got " + format_double(p.kinetic_fraction));
  require(p.max_steps >= 1, "settle_max_steps", "must be >= 1, got " + std::to_string(p.max_steps));
}

double kinetic_energy(const particles::ParticleSet& p) {
  double k = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    k += 0.5 * p.mass[i] *
         (p.velocity[i].squaredNorm() + 0.4 * p.radius[i] * p.radius[i] * p.spin[i].squaredNorm());
  return k;
}

/// One kick-drift-kick step (sim::kdk_step with one rank and no domain), then the drag: velocities and
/// spins times `drag` (exp(-dt / damping time)). The contacts follow the tree's reordering by themselves.
template <class Gravity>
void step(particles::ParticleSet& p, contact::Ssdem& contacts, Gravity& gravity,
          const parallel::Communicator& comm, double dt, double drag, double& gravity_seconds) {
  integrate::kick_drift(p, 0.5 * dt, dt, contacts.drift_watch(p));
  if (contacts.sync_due(p, dt, comm)) contacts.rebuild(p, dt, contacts.histories(), comm);
  contacts.set_forces(p, dt, comm);
  const Stopwatch gravity_clock;
  gravity.add(p, comm);
  gravity_seconds += gravity_clock.seconds();
  integrate::kick(p, 0.5 * dt);
  for (auto& v : p.velocity) v *= drag;
  for (auto& w : p.spin) w *= drag;
}

/// Steps until the kinetic energy is below `fraction` of the peak seen so far (after at least one step
/// that raised it), or max_steps. Returns the steps taken; peak, final energy and the largest overlap
/// (/ radius) are written to the outputs.
template <class Gravity>
std::int64_t run(particles::ParticleSet& p, contact::Ssdem& contacts, Gravity& gravity,
                 const parallel::Communicator& comm, double dt, double drag, double fraction,
                 std::int64_t max_steps, double& peak, double& final_kinetic, double& largest_overlap,
                 std::int64_t& step_count, double& gravity_seconds) {
  peak = kinetic_energy(p);
  largest_overlap = 0.0;
  std::int64_t steps = 0;
  while (steps < max_steps) {
    step(p, contacts, gravity, comm, dt, drag, gravity_seconds);
    ++steps;
    contacts.check_guards(step_count + steps, dt * static_cast<double>(step_count + steps));
    largest_overlap = std::max(largest_overlap, contacts.stats().overlap.value);
    final_kinetic = kinetic_energy(p);
    peak = std::max(peak, final_kinetic);
    if (peak > 0.0 && final_kinetic < fraction * peak) break;
  }
  step_count += steps;
  return steps;
}

/// Pairs of unit spheres whose centres are closer than `reach`, each once (i < j), from a cell grid.
std::vector<std::array<std::uint32_t, 2>> close_pairs(const std::vector<Vec3>& x, double reach) {
  Vec3 lo = x[0], hi = x[0];
  for (const Vec3& q : x) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  std::array<std::int64_t, 3> dims{};
  for (int a = 0; a < 3; ++a) dims[a] = static_cast<std::int64_t>((hi[a] - lo[a]) / reach) + 1;
  auto cell_of = [&](const Vec3& q, int a) {
    return std::min(dims[a] - 1, static_cast<std::int64_t>((q[a] - lo[a]) / reach));
  };
  const auto n_cells = static_cast<std::size_t>(dims[0] * dims[1] * dims[2]);
  std::vector<std::uint32_t> start(n_cells + 1, 0), order(x.size());
  std::vector<std::size_t> cell(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    cell[i] = static_cast<std::size_t>((cell_of(x[i], 2) * dims[1] + cell_of(x[i], 1)) * dims[0] +
                                       cell_of(x[i], 0));
    ++start[cell[i] + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) start[c + 1] += start[c];
  std::vector<std::uint32_t> next(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < x.size(); ++i) order[next[cell[i]]++] = static_cast<std::uint32_t>(i);
  std::vector<std::array<std::uint32_t, 2>> pairs;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const std::int64_t cx = cell_of(x[i], 0), cy = cell_of(x[i], 1), cz = cell_of(x[i], 2);
    for (std::int64_t z = std::max<std::int64_t>(cz - 1, 0); z <= std::min(cz + 1, dims[2] - 1); ++z)
      for (std::int64_t y = std::max<std::int64_t>(cy - 1, 0); y <= std::min(cy + 1, dims[1] - 1); ++y)
        for (std::int64_t w = std::max<std::int64_t>(cx - 1, 0); w <= std::min(cx + 1, dims[0] - 1); ++w) {
          const auto c = static_cast<std::size_t>((z * dims[1] + y) * dims[0] + w);
          for (std::uint32_t k = start[c]; k < start[c + 1]; ++k) {
            const std::uint32_t j = order[k];
            if (j > i && (x[j] - x[i]).squaredNorm() < reach * reach)
              pairs.push_back({static_cast<std::uint32_t>(i), j});
          }
        }
  }
  std::sort(pairs.begin(), pairs.end());  // a fixed sweep order
  return pairs;
}

/// Removes the overlaps of unit spheres left at rest by pushing each overlapping pair apart along its line
/// of centres, in Gauss-Seidel sweeps until a sweep finds none. Each sphere of a pair moves by half the
/// overlap (and 1e-9 more), times kOverRelaxation once the largest overlap of the last sweep is below
/// kOverRelaxFrom: the slow part of the push is the dilation of the whole ball (each push squeezes the
/// neighbours, and the excess travels out to the surface), where the overlaps decay by ~1 % per sweep;
/// over-relaxed, the tail takes a fifth of the sweeps (742 at 40,000 spheres) and the interior phi is the
/// same to 1e-4, as the gaps it opens are below 1e-2 of a radius (over-relaxed from the start, it would
/// open gaps of several 1e-3 and lower phi by 0.003).
/// The pairs come from a Verlet list of reach 2 + 2 kPushMargin, rebuilt whenever a sphere has moved
/// kPushMargin from where it was at the last build: a pair not in the list is then still at least 2 apart,
/// so a sweep that finds no overlap in the list leaves none at all. (A sphere near the surface moves by
/// the sum of the strains below it, ~0.01 R_out: a list built once would miss the pairs that close in from
/// beyond its reach, and the fallback would scale the whole ball apart for them, the more the larger the
/// ball; docs/performance.md.) Returns the sweeps, or -1 if an overlap is left after max_sweeps;
/// `rebuilds` counts the lists built.
int push_apart(std::vector<Vec3>& x, int max_sweeps, int& rebuilds) {
  constexpr double kPushMargin = 0.05;
  constexpr double kOverRelaxation = 1.9;
  constexpr double kOverRelaxFrom = 1e-2;
  std::vector<std::array<std::uint32_t, 2>> pairs;
  std::vector<Vec3> reference;
  bool stale = true;
  double last_worst = std::numeric_limits<double>::infinity();
  rebuilds = 0;
  for (int sweep = 0; sweep < max_sweeps; ++sweep) {
    if (stale) {
      pairs = close_pairs(x, 2.0 + 2.0 * kPushMargin);
      reference = x;
      stale = false;
      ++rebuilds;
    }
    const double half = last_worst < kOverRelaxFrom ? 0.5 * kOverRelaxation : 0.5;
    double worst = 0.0;
    for (const auto& [i, j] : pairs) {
      const Vec3 d = x[j] - x[i];
      const double dist = d.norm();
      if (dist >= 2.0) continue;
      worst = std::max(worst, 2.0 - dist);
      const Vec3 push = (half * (2.0 - dist) + 1e-9) / dist * d;
      x[i] -= push;
      x[j] += push;
    }
    last_worst = worst;
    for (std::size_t i = 0; i < x.size() && !stale; ++i)
      stale = (x[i] - reference[i]).squaredNorm() >= kPushMargin * kPushMargin;
    if (worst == 0.0 && !stale) return sweep;
  }
  return -1;
}

/// Volume of the part of a sphere of radius r inside a ball of radius R, centres D apart.
double sphere_in_ball(double r, double R, double D) {
  if (D >= R + r) return 0.0;
  if (D <= R - r) return 4.0 / 3.0 * pi * r * r * r;
  if (D <= r - R) return 4.0 / 3.0 * pi * R * R * R;
  return pi * (R + r - D) * (R + r - D) *
         (D * D + 2 * D * r - 3 * r * r + 2 * D * R + 6 * r * R - 3 * R * R) / (12 * D);
}

}  // namespace

SettledBall settle_ball(const SettleParams& params, std::uint64_t seed) {
  validate(params);
  Stopwatch clock;
  SettledBall out;
  SettleReport& report = out.report;

  config::SphereCloud cloud;
  cloud.n = params.n;
  cloud.radius = 1.0;
  cloud.density = 1.0;
  cloud.packing_fraction = params.cloud_packing_fraction;
  particles::ParticleSet p = ic::sphere_cloud(cloud, seed, ic::whole(static_cast<std::uint64_t>(params.n)));
  report.cloud_seconds = clock.seconds();
  contact::Ssdem::require_fields(p);

  // k_n from the static rule (PHYSICS.md §2.8) for the ball once settled: g = G M / R^2, H = R.
  const double G = kG;
  const double grain_mass = 4.0 / 3.0 * pi;
  const double total_mass = grain_mass * static_cast<double>(params.n);
  const double settled_radius = std::cbrt(static_cast<double>(params.n) / kSettledPackingGuess);
  const double surface_gravity = G * total_mass / (settled_radius * settled_radius);
  config::Ssdem c;
  c.k_n = kSettledPackingGuess * 1.0 * surface_gravity * settled_radius * 1.0 / params.max_overlap;
  c.eps_n = params.eps_n;
  c.eps_t = params.eps_t;
  c.mu_s = params.mu_s;
  c.mu_r = params.mu_r;
  c.mu_t = params.mu_t;
  c.beta = params.beta;
  c.steps_per_contact = params.steps_per_contact;

  const parallel::Communicator self{MPI_COMM_SELF};
  const contact::SpringScales scales = contact::spring_scales(c, p, self);
  const double dt = scales.max_dt;
  report.dt = dt;
  report.k_n = scales.k_n;
  contact::Ssdem contacts(c, scales);
  HeldGravity gravity(p.size());

  // Forces at step 0 (dt = 0: the springs stay put), as the Simulation does before its first step.
  contacts.rebuild(p, dt, {}, self);
  contacts.set_forces(p, 0.0, self);
  gravity.add(p, self);

  std::int64_t step_count = 0;
  // The drag (PHYSICS.md §7.2 settles without one; we add it so that every friction comes to rest in a
  // bounded number of steps): e-folding time damping_time free-fall times of the settled ball.
  const double free_fall = std::sqrt(3.0 * pi / (32.0 * G * kSettledPackingGuess * 1.0));
  report.damping_time = params.damping_time * free_fall;
  const double drag = std::exp(-dt / report.damping_time);
  report.steps = run(p, contacts, gravity, self, dt, drag, params.kinetic_fraction, params.max_steps,
                     report.peak_kinetic, report.final_kinetic, report.largest_overlap, step_count,
                     report.gravity_seconds);
  report.settled = report.final_kinetic < params.kinetic_fraction * report.peak_kinetic;

  report.rebuilds = contacts.stats().rebuilds;
  report.contact_seconds = contacts.stats().broad_seconds + contacts.stats().pair_seconds;

  // Centre of mass at the origin (equal masses: the mean position, exactly summed), at rest.
  std::array<ic::ExactSum, 3> moment;
  for (const Vec3& x : p.position)
    for (int a = 0; a < 3; ++a) moment[a].add(x[a]);
  const Vec3 centre =
      Vec3(moment[0].value(), moment[1].value(), moment[2].value()) / static_cast<double>(p.size());
  for (Vec3& x : p.position) x -= centre;

  // The overlaps left at rest: pushed apart pair by pair; should any be left (they were not), equal spheres
  // of radius 1 overlapping by x are 2 - x apart, and a scaling of 2 / (2 - x) (and a hair more against
  // rounding) separates the worst pair and so every pair.
  report.rest_overlap = std::max(0.0, -min_gap(p.position, p.radius));
  const std::vector<Vec3> at_rest = p.position;
  const Stopwatch push_clock;
  report.push_sweeps = push_apart(p.position, 10000, report.push_lists);
  for (int attempt = 0; attempt < 4; ++attempt) {
    const double gap = min_gap(p.position, p.radius);
    if (gap >= 0.0) break;
    const double factor = 2.0 / (2.0 + gap) * (1.0 + 1e-12);
    for (Vec3& x : p.position) x *= factor;
    report.expansion *= factor;
  }
  report.push_seconds = push_clock.seconds();
  if (!(min_gap(p.position, p.radius) >= 0.0))
    throw PhysicsError("handoff aggregate: the settled ball still overlaps after scaling (internal error)");

  // Ids by distance from the centre (ties by coordinates), velocities and spins dropped.
  const std::size_t n = p.size();
  std::vector<double> distance(n);
  for (std::size_t i = 0; i < n; ++i) distance[i] = p.position[i].norm();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (distance[a] != distance[b]) return distance[a] < distance[b];
    const Vec3 &x = p.position[a], &y = p.position[b];
    return std::lexicographical_compare(x.data(), x.data() + 3, y.data(), y.data() + 3);
  });
  particles::ParticleSet ball;
  ball.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    ball.id[k] = k;
    ball.mass[k] = grain_mass;
    ball.radius[k] = 1.0;
    ball.position[k] = p.position[order[k]];
  }

  report.outer_radius = std::cbrt(2.0) * distance[order[n / 2]];
  report.interior_radius = std::max(0.0, report.outer_radius - kSettleSkin);
  const double interior_volume = 4.0 / 3.0 * pi * std::pow(report.interior_radius, 3);
  auto interior_fraction = [&](const std::vector<Vec3>& x) {
    double inside = 0.0;
    for (const Vec3& q : x) inside += sphere_in_ball(1.0, report.interior_radius, q.norm());
    return report.interior_radius > 0.0 ? inside / interior_volume : 0.0;
  };
  report.interior_packing_fraction = interior_fraction(ball.position);
  report.rest_packing_fraction = interior_fraction(at_rest);
  report.seconds = clock.seconds();
  out.particles = std::move(ball);
  return out;
}

}  // namespace gravel::handoff

// The SSDEM module across ranks: a compressed, stirred dense cluster (thousands of contacts) decomposed by
// ORB over the ranks, driven as sim::Forces and sim::kdk_step drive it (rebuild_due / histories / sync /
// rebuild, predict, reset, evaluate). Checked against answers the decomposed run does not produce:
//   (a) Newton's third law — the total contact force and the total rate of angular momentum vanish to
//       round-off (every pair once, its reaction on the partner, across ranks through the ghosts);
//   (b) the accelerations and spin rates of every particle equal those of the same scene on one rank
//       (each rank also runs the whole scene on MPI_COMM_SELF);
//   (c) after steps with forced rebuilds and a moving decomposition (histories routed between ranks), the
//       contact histories and the touching count equal the one-rank run's: a pair's history does not
//       depend on which rank computes it;
//   (d) with set_reproducible (domain.reproducible) the same run gives every particle the bits of the
//       one-rank run, and the same histories to the bit;
//   (e) pairs apart that sleep (not tested until the bodies could have closed their gaps) wake by the
//       ghosts' travel too: the contacts are those a test of all pairs finds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <tuple>
#include <vector>

#include "contact_scenes.hpp"
#include "gravel/contact/history_routing.hpp"
#include "gravel/contact/ssdem.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/domain/decomposition.hpp"
#include "gravel/ic/dense_cluster.hpp"
#include "gravel/ic/range.hpp"

using namespace gravel;

namespace {

constexpr std::uint64_t kSeed = 31;
constexpr int kSteps = 30;             // one contact duration: contacts begin and end
constexpr double kCompression = 0.99;  // positions scaled by this: neighbours overlap by up to ~2 % of R

/// The scene, identical on every rank: ~3000 unit spheres of a random close packing, pressed together,
/// with speeds up to 1 m/s and spins up to 1 rad/s (from per-id streams).
particles::ParticleSet scene() {
  return test::pressed_cluster(3000, 3000, kSeed, kCompression);
}

config::Ssdem law() {
  return test::all_slots_law();
}

/// A run on one communicator, stepped as sim::kdk_step steps it (the integrator written out here: this
/// suite links the contact module only). At every rebuild the decomposition is recomputed from a work
/// that changes with the rebuild count, so that particles, and with them pairs and their histories,
/// change rank.
class Run {
 public:
  Run(const parallel::Communicator& comm, const particles::ParticleSet& all, bool reproducible = false)
      : comm_(comm) {
    const ic::Range mine = ic::block_range(all.size(), comm.rank(), comm.size());
    for (auto f : all.fields()) p.require(f);
    for (std::uint64_t i = mine.first; i < mine.end(); ++i) p.append(all, i);
    const config::Ssdem c = law();
    const contact::SpringScales scales = contact::spring_scales(c, p, comm);
    dt = scales.max_dt;
    k_n = scales.k_n;
    ssdem = std::make_unique<contact::Ssdem>(c, scales);
    ssdem->set_reproducible(reproducible);
    prepare();
    compute(0.0);  // the force evaluation before the first step
  }

  void step() {
    kick(0.5 * dt);
    for (std::size_t i = 0; i < p.size(); ++i) p.position[i] += dt * p.velocity[i];
    prepare();
    compute(dt);
    kick(0.5 * dt);
  }

  particles::ParticleSet p;
  std::unique_ptr<contact::Ssdem> ssdem;
  double dt = 0.0, k_n = 0.0;
  int rebuilds = 0;
  std::uint64_t moved = 0;  // particles that changed rank at rebuilds after the first

 private:
  void kick(double h) {
    for (std::size_t i = 0; i < p.size(); ++i)
      p.velocity[i] += h * p.acceleration[i], p.spin[i] += h * p.spin_rate[i];
  }
  void prepare() {
    if (!ssdem->rebuild_due(p, dt, comm_)) return;
    std::vector<contact::Entry> histories = ssdem->histories();
    std::vector<double> work(p.size());
    // One side of the cluster four times as costly as the other, the sides swapping at every rebuild.
    for (std::size_t i = 0; i < p.size(); ++i)
      work[i] = (p.position[i].x() > 0.0) == (rebuilds % 2 == 0) ? 4.0 : 1.0;
    const domain::Decomposition d = domain::Decomposition::balance(p, work, comm_);
    const std::uint64_t left = domain::migrate(p, d, comm_);
    if (rebuilds > 0) moved += comm_.sum(left);
    ssdem->rebuild(p, dt, std::move(histories), comm_);
    ++rebuilds;
  }
  void compute(double step_dt) {
    ssdem->predict(p, step_dt);  // from a_n, before it is reset
    for (auto& a : p.acceleration) a.setZero();
    for (auto& w : p.spin_rate) w.setZero();
    ssdem->evaluate(p, step_dt, comm_);
    ssdem->check_guards(0, 0.0);
  }

  const parallel::Communicator& comm_;
};

/// Accelerations and spin rates of all ranks' particles, by id (every rank gets all).
struct ById {
  std::map<std::uint64_t, std::size_t> row;
  std::vector<double> mass, radius;
  std::vector<Vec3> acceleration, spin_rate;
};

ById gather(const particles::ParticleSet& p, const parallel::Communicator& comm) {
  ById g;
  const std::vector<std::uint64_t> id = comm.all_gather_v<std::uint64_t>(p.id);
  g.mass = comm.all_gather_v<double>(p.mass);
  g.radius = comm.all_gather_v<double>(p.radius);
  g.acceleration = comm.all_gather_v<Vec3>(p.acceleration);
  g.spin_rate = comm.all_gather_v<Vec3>(p.spin_rate);
  for (std::size_t k = 0; k < id.size(); ++k) g.row[id[k]] = k;
  return g;
}

/// Every rank's contact histories, sorted by ids.
std::vector<contact::Entry> all_histories(const contact::Ssdem& s, const parallel::Communicator& comm) {
  const std::vector<contact::Entry> mine = s.histories();
  std::vector<contact::Entry> all = comm.all_gather_v<contact::Entry>(mine);
  std::sort(all.begin(), all.end(), [](const contact::Entry& a, const contact::Entry& b) {
    return std::tie(a.id_a, a.id_b) < std::tie(b.id_a, b.id_b);
  });
  return all;
}

/// Net force, net torque about the origin, and the sums of their terms' sizes, over all ranks.
struct Totals {
  Vec3 force = Vec3::Zero(), torque = Vec3::Zero();
  double force_scale = 0.0, torque_scale = 0.0;
};

Totals totals(const particles::ParticleSet& p, const parallel::Communicator& comm) {
  std::vector<double> t(8, 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 f = p.mass[i] * p.acceleration[i];
    const Vec3 orbital = p.position[i].cross(f);
    const Vec3 spin = 0.4 * p.mass[i] * p.radius[i] * p.radius[i] * p.spin_rate[i];
    for (int c = 0; c < 3; ++c) t[c] += f[c], t[3 + c] += orbital[c] + spin[c];
    t[6] += f.norm();
    t[7] += orbital.norm() + spin.norm();
  }
  comm.sum_in_place(std::span<double>(t));
  return {Vec3(t[0], t[1], t[2]), Vec3(t[3], t[4], t[5]), t[6], t[7]};
}

/// Largest differences of the accelerations and spin rates by id, in units of one contact's: the force of
/// a 1 % overlap, k_n 0.01 R, over m (and over m R for the spin rates).
struct Difference {
  double acceleration = 0.0, spin_rate = 0.0;
  std::size_t missing = 0;
};

Difference compare(const ById& many, const ById& one, double k_n) {
  Difference d;
  for (const auto& [id, k] : one.row) {
    const auto it = many.row.find(id);
    if (it == many.row.end()) {
      ++d.missing;
      continue;
    }
    const std::size_t j = it->second;
    const double a_unit = k_n * 0.01 * one.radius[k] / one.mass[k];
    d.acceleration = std::max(d.acceleration, (many.acceleration[j] - one.acceleration[k]).norm() / a_unit);
    d.spin_rate =
        std::max(d.spin_rate, (many.spin_rate[j] - one.spin_rate[k]).norm() / (a_unit / one.radius[k]));
  }
  d.missing += many.row.size() > one.row.size() ? many.row.size() - one.row.size() : 0;
  return d;
}

/// Both runs and what the tests compare, made once (collectively) for all the tests below.
struct Results {
  std::vector<Totals> totals;  // decomposed run: after the first evaluation and after each step
  ById initial_many, initial_one, final_many, final_one;
  std::vector<contact::Entry> histories_many, histories_one;
  std::uint64_t touching_many = 0, touching_one = 0, touching_initial = 0;
  std::vector<std::uint64_t> touching_steps_many, touching_steps_one;
  int rebuilds_many = 0, rebuilds_one = 0;
  std::uint64_t moved = 0;
  double dt_many = 0.0, dt_one = 0.0, k_n = 0.0;
  std::size_t n = 0;
};

const Results& results() {
  static const Results r = [] {
    const parallel::Communicator world;
    const parallel::Communicator self(MPI_COMM_SELF);
    const particles::ParticleSet all = scene();
    Results out;
    out.n = all.size();
    Run many(world, all), one(self, all);
    out.dt_many = many.dt, out.dt_one = one.dt, out.k_n = one.k_n;
    out.totals.push_back(totals(many.p, world));
    out.initial_many = gather(many.p, world);
    out.initial_one = gather(one.p, self);
    out.touching_initial = many.ssdem->stats().touching;
    for (int s = 0; s < kSteps; ++s) {
      if (s == 5 || s == 12 || s == 20) many.ssdem->request_rebuild(), one.ssdem->request_rebuild();
      many.step();
      one.step();
      out.totals.push_back(totals(many.p, world));
      out.touching_steps_many.push_back(many.ssdem->stats().touching);
      out.touching_steps_one.push_back(one.ssdem->stats().touching);
    }
    out.final_many = gather(many.p, world);
    out.final_one = gather(one.p, self);
    out.histories_many = all_histories(*many.ssdem, world);
    out.histories_one = all_histories(*one.ssdem, self);
    out.touching_many = many.ssdem->stats().touching;
    out.touching_one = one.ssdem->stats().touching;
    out.rebuilds_many = world.max(many.rebuilds);
    out.rebuilds_one = one.rebuilds;
    out.moved = many.moved;
    return out;
  }();
  return r;
}

bool root() {
  return parallel::Communicator().is_root();
}

}  // namespace

TEST(SsdemRanks, SceneHasManyContacts) {
  const Results& r = results();
  if (root())
    std::printf(
        "  %zu spheres on %d rank(s), dt %.3e s, k_n %.3e N/m: %llu contacts at the start, %llu after %d "
        "steps; %d rebuilds (decomposed run: %d), %llu particles changed rank at them\n",
        r.n, parallel::Communicator().size(), r.dt_one, r.k_n,
        static_cast<unsigned long long>(r.touching_initial), static_cast<unsigned long long>(r.touching_one),
        kSteps, r.rebuilds_one, r.rebuilds_many, static_cast<unsigned long long>(r.moved));
  EXPECT_EQ(r.dt_many, r.dt_one);
  EXPECT_GT(r.touching_initial, 2 * r.n);  // several contacts per sphere
  EXPECT_GE(r.rebuilds_one, 4);            // the first, and the three forced ones
  // The rebuilds moved particles between ranks, so histories were routed to new owners.
  if (parallel::Communicator().size() > 1) {
    EXPECT_GT(r.moved, r.n / 10);
  }
}

// (a) Every pair once, with its reaction: the total force and the total torque about the origin vanish.
TEST(SsdemRanks, TotalForceAndAngularMomentumRateVanish) {
  const Results& r = results();
  double worst_force = 0.0, worst_torque = 0.0;
  for (const Totals& t : r.totals) {
    worst_force = std::max(worst_force, t.force.norm() / t.force_scale);
    worst_torque = std::max(worst_torque, t.torque.norm() / t.torque_scale);
    EXPECT_GT(t.force_scale, 0.0);
  }
  if (root())
    std::printf(
        "  |sum m a| / sum |m a|: %.2e;  |sum (r x m a + I dw/dt)| / sum of sizes: %.2e (over %zu "
        "evaluations)\n",
        worst_force, worst_torque, r.totals.size());
  EXPECT_LE(worst_force, 1e-14);
  EXPECT_LE(worst_torque, 1e-14);
}

// (b) The decomposed evaluation gives every particle what the one-rank evaluation gives it.
TEST(SsdemRanks, AccelerationsAndSpinRatesEqualOneRank) {
  const Results& r = results();
  const Difference start = compare(r.initial_many, r.initial_one, r.k_n);
  const Difference end = compare(r.final_many, r.final_one, r.k_n);
  if (root())
    std::printf(
        "  vs 1 rank, in units of one contact's (k_n 0.01 R / m): first evaluation |da| %.2e, |dw/dt| "
        "%.2e; after %d steps |da| %.2e, |dw/dt| %.2e\n",
        start.acceleration, start.spin_rate, kSteps, end.acceleration, end.spin_rate);
  EXPECT_EQ(start.missing, 0u);
  EXPECT_EQ(end.missing, 0u);
  // The same pairs with the same inputs, summed per body in another order: round-off only.
  EXPECT_LE(start.acceleration, 1e-13);
  EXPECT_LE(start.spin_rate, 1e-13);
  // After 30 steps of a dense granular flow, that round-off has grown (by ~100).
  EXPECT_LE(end.acceleration, 1e-11);
  EXPECT_LE(end.spin_rate, 1e-11);
}

// (c) After steps, rebuilds and migrations, the histories are those of the one-rank run.
TEST(SsdemRanks, HistoriesEqualOneRankAfterSteps) {
  const Results& r = results();
  EXPECT_EQ(r.touching_many, r.touching_one);
  EXPECT_EQ(r.touching_steps_many, r.touching_steps_one);
  ASSERT_EQ(r.histories_many.size(), r.histories_one.size());
  EXPECT_EQ(r.histories_one.size(), r.touching_one);  // no walls: every contact is a pair
  // Scales: the largest of each field over the scene.
  double shear = 0.0, roll = 0.0, twist = 0.0, energy = 0.0;
  for (const contact::Entry& e : r.histories_one) {
    shear = std::max(shear, e.history.shear.norm());
    roll = std::max(roll, e.history.roll.norm());
    twist = std::max(twist, std::abs(e.history.twist));
    energy = std::max(energy, std::abs(e.history.energy));
  }
  ASSERT_GT(shear, 0.0);
  ASSERT_GT(roll, 0.0);
  ASSERT_GT(twist, 0.0);
  double d_shear = 0.0, d_normal = 0.0, d_roll = 0.0, d_twist = 0.0, d_energy = 0.0;
  std::size_t wrong_keys = 0, wrong_age = 0;
  for (std::size_t k = 0; k < r.histories_one.size(); ++k) {
    const contact::Entry& a = r.histories_many[k];
    const contact::Entry& b = r.histories_one[k];
    if (a.id_a != b.id_a || a.id_b != b.id_b) {
      ++wrong_keys;
      continue;
    }
    wrong_age += a.history.age != b.history.age;
    d_shear = std::max(d_shear, (a.history.shear - b.history.shear).norm() / shear);
    d_normal = std::max(d_normal, (a.history.normal_old - b.history.normal_old).norm());
    d_roll = std::max(d_roll, (a.history.roll - b.history.roll).norm() / roll);
    d_twist = std::max(d_twist, std::abs(a.history.twist - b.history.twist) / twist);
    d_energy = std::max(d_energy, std::abs(a.history.energy - b.history.energy) / energy);
  }
  if (root())
    std::printf(
        "  %zu histories after %d steps vs 1 rank, relative to each field's largest: shear %.2e, normal "
        "%.2e, roll %.2e, twist %.2e, energy %.2e\n",
        r.histories_one.size(), kSteps, d_shear, d_normal, d_roll, d_twist, d_energy);
  EXPECT_EQ(wrong_keys, 0u);
  EXPECT_EQ(wrong_age, 0u);
  EXPECT_LE(d_shear, 1e-12);
  EXPECT_LE(d_normal, 1e-12);
  EXPECT_LE(d_roll, 1e-12);
  EXPECT_LE(d_twist, 1e-12);
  EXPECT_LE(d_energy, 1e-12);
}

/// Whether two histories hold the same bits, field by field (the struct has padding).
bool same_bits(const dem::History& a, const dem::History& b) {
  const auto same = [](const auto& x, const auto& y) { return std::memcmp(&x, &y, sizeof x) == 0; };
  return same(a.shear, b.shear) && same(a.normal_old, b.normal_old) && same(a.roll, b.roll) &&
         same(a.twist, b.twist) && same(a.energy, b.energy) && a.age == b.age;
}

// (d) Reproducible: the bits of one rank, after steps, forced rebuilds and migrations, and the same
// histories; Newton's third law still exact (each rank keeps its own body's share of a mirrored pair).
TEST(SsdemRanks, ReproducibleGivesTheBitsOfOneRank) {
  const parallel::Communicator world;
  const parallel::Communicator self(MPI_COMM_SELF);
  const particles::ParticleSet all = scene();
  ::Run many(world, all, true), one(self, all, true);  // (gtest's Test has a Run too)
  double worst_force = 0.0;
  for (int s = 0; s < kSteps; ++s) {
    if (s == 5 || s == 12 || s == 20) many.ssdem->request_rebuild(), one.ssdem->request_rebuild();
    many.step();
    one.step();
    const Totals t = totals(many.p, world);
    worst_force = std::max(worst_force, t.force.norm() / t.force_scale);
  }
  const ById a = gather(many.p, world), b = gather(one.p, self);
  ASSERT_EQ(a.row.size(), b.row.size());
  std::size_t differ = 0;
  for (const auto& [id, k] : b.row) {
    const std::size_t j = a.row.at(id);
    differ += std::memcmp(a.acceleration[j].data(), b.acceleration[k].data(), 3 * sizeof(double)) != 0;
    differ += std::memcmp(a.spin_rate[j].data(), b.spin_rate[k].data(), 3 * sizeof(double)) != 0;
  }
  const auto ha = all_histories(*many.ssdem, world), hb = all_histories(*one.ssdem, self);
  ASSERT_EQ(ha.size(), hb.size());
  std::size_t differ_histories = 0;
  for (std::size_t k = 0; k < ha.size(); ++k)
    differ_histories +=
        ha[k].id_a != hb[k].id_a || ha[k].id_b != hb[k].id_b || !same_bits(ha[k].history, hb[k].history);
  const int rebuilds = world.max(many.rebuilds);  // collective: not inside the root's printf
  if (root())
    std::printf(
        "  reproducible on %d rank(s), %d steps, %d rebuilds, %llu particles moved: %zu of %zu particles' "
        "accelerations and spin rates and %zu of %zu histories differ from 1 rank; |sum m a| / sum |m a| "
        "%.2e\n",
        world.size(), kSteps, rebuilds, static_cast<unsigned long long>(many.moved), differ, b.row.size(),
        differ_histories, hb.size(), worst_force);
  EXPECT_EQ(many.ssdem->stats().touching, one.ssdem->stats().touching);
  EXPECT_EQ(differ, 0u);
  EXPECT_EQ(differ_histories, 0u);
  EXPECT_LE(worst_force, 1e-14);
}

// (e) Pairs apart sleep until the bodies could have closed their gaps, the ghosts' motion counted: with the
// even ranks' spheres at rest and the odd ranks' moving into them, a rank's own bodies hardly move, and a
// pair with a ghost wakes by the ghost's travel alone. Every step, the contacts are exactly those a test
// of all pairs of the gathered spheres finds.
TEST(SsdemRanks, SleepingPairsWakeByTheGhostsTravelToo) {
  const parallel::Communicator world;
  if (world.size() == 1) GTEST_SKIP() << "needs ranks at rest and ranks moving";
  ::Run run(world, test::pressed_cluster(2000, 2000, kSeed + 7, 1.0));
  if (world.rank() % 2 == 0)
    for (auto& v : run.p.velocity) v.setZero();
  std::uint64_t changed = 0, before = 0;
  for (int step = 0; step < kSteps; ++step) {
    run.step();
    const std::vector<Vec3> x = world.all_gather_v<Vec3>(run.p.position);
    const std::vector<double> r = world.all_gather_v<double>(run.p.radius);
    const std::uint64_t expected = test::touching_by_all_pairs(x, r);
    ASSERT_EQ(run.ssdem->stats().touching, expected) << "step " << step;
    changed += step > 0 && expected != before;
    before = expected;
  }
  EXPECT_GT(changed, kSteps / 2) << "contacts must come and go";
}

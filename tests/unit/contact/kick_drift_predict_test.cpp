// A step with contacts opens with one pass over the particles (integrate::kick_drift watched by the
// contacts): the half kick, the drift, the predicted velocities and the margin test of the pair list. It
// must give the bits of the separate passes it replaces, through rebuilds, step after step. And the
// contacts follow a reordering of the particles by someone else (a tree build) without being told.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>

#include "contact_scenes.hpp"
#include "gravel/contact/ssdem.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/integrate/kick_drift.hpp"

namespace gravel::contact {
namespace {

void half_kick(particles::ParticleSet& p, double h) {
  for (std::size_t i = 0; i < p.size(); ++i)
    p.velocity[i] += h * p.acceleration[i], p.spin[i] += h * p.spin_rate[i];
}

void drift(particles::ParticleSet& p, double dt) {
  for (std::size_t i = 0; i < p.size(); ++i) p.position[i] += dt * p.velocity[i];
}

/// Two copies of one pressed cluster springing apart at up to 1 m/s (contacts end and begin, the list is
/// rebuilt), each with its own contacts: the two runs a test compares.
struct Twins {
  particles::ParticleSet p = test::pressed_cluster(2000, 1000, 11, 0.985);
  particles::ParticleSet q = p;
  parallel::Communicator self{MPI_COMM_SELF};
  config::Ssdem law = test::all_slots_law();
  Ssdem a{law, spring_scales(law, p, self)}, b{law, spring_scales(law, q, self)};
  double dt = a.scales().max_dt, h = 0.5 * dt;
};

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

TEST(KickDriftPredict, GivesTheBitsOfTheSeparatePasses) {
  Twins t;
  auto &p = t.p, &q = t.q;
  Ssdem &separate = t.a, &fused = t.b;
  const parallel::Communicator& self = t.self;
  const double dt = t.dt, h = t.h;
  // The forces before the first step, as a run evaluates them.
  for (auto [s, x] : {std::pair{&separate, &p}, std::pair{&fused, &q}}) {
    s->rebuild(*x, dt, {}, self);
    s->predict(*x, 0.0);
    s->evaluate(*x, 0.0, self);
  }
  // The rest of a step, the same for both: the list rebuilt if due, the contacts, the second half kick.
  const auto finish_step = [&](Ssdem& s, particles::ParticleSet& x) {
    if (s.rebuild_due(x, dt, self)) s.rebuild(x, dt, s.histories(), self);
    s.predict(x, dt);
    s.evaluate(x, dt, self);
    half_kick(x, h);
  };
  int fused_steps = 0;
  const int steps = 120;
  for (int step = 0; step < steps; ++step) {
    half_kick(p, h);
    drift(p, dt);
    finish_step(separate, p);
    if (integrate::DriftWatch* watch = fused.drift_watch(q)) {
      integrate::kick_drift(q, h, dt, watch);
      ++fused_steps;
    } else {
      half_kick(q, h);
      drift(q, dt);
    }
    finish_step(fused, q);

    ASSERT_TRUE(same_bits(p.position, q.position)) << "positions differ at step " << step;
    ASSERT_TRUE(same_bits(p.velocity, q.velocity)) << "velocities differ at step " << step;
    ASSERT_TRUE(same_bits(p.spin, q.spin)) << "spins differ at step " << step;
    ASSERT_EQ(separate.stats().touching, fused.stats().touching) << "step " << step;
    ASSERT_EQ(separate.stats().rebuilds, fused.stats().rebuilds) << "step " << step;
    ASSERT_EQ(separate.stats().dissipated, fused.stats().dissipated) << "step " << step;
  }
  std::printf("%d of %d steps fused, %llu rebuilds, %llu contacts at the end\n", fused_steps, steps,
              static_cast<unsigned long long>(fused.stats().rebuilds),
              static_cast<unsigned long long>(fused.stats().touching));
  EXPECT_EQ(fused_steps, steps) << "the list holds the particles after the first build: every step fuses";
  EXPECT_GE(fused.stats().rebuilds, 3u) << "the margin test must have called for rebuilds, or it is untested";
}

/// Each column of `x` in the order of increasing id.
std::vector<Vec3> by_id(const std::vector<Vec3>& column, const particles::ParticleSet& x) {
  std::vector<Vec3> out(column.size());
  for (std::size_t i = 0; i < x.size(); ++i) out[x.id[i]] = column[i];
  return out;
}

TEST(KickDriftPredict, FollowsAReorderingOfTheParticles) {
  Twins t;
  auto &p = t.p, &q = t.q;
  Ssdem &still = t.a, &shuffled = t.b;
  const parallel::Communicator& self = t.self;
  // Sums by partner id: the forces do not depend on the rows' order, so after a rebuild too the two runs
  // may be compared bit for bit.
  still.set_reproducible(true), shuffled.set_reproducible(true);
  const double dt = t.dt, h = t.h;
  Rng rng(5);
  for (int step = 0; step < 80; ++step) {
    for (auto [s, x] : {std::pair{&still, &p}, std::pair{&shuffled, &q}}) {
      integrate::kick_drift(*x, h, dt, s->drift_watch(*x));
      if (s->sync_due(*x, dt, self)) s->rebuild(*x, dt, s->histories(), self);
      s->set_forces(*x, step == 0 ? 0.0 : dt, self);
      half_kick(*x, h);
    }
    // Someone else (as a tree build would) puts q's particles in another order, and says nothing.
    q.permute(test::shuffled_rows(q.size(), rng));
    ASSERT_TRUE(same_bits(by_id(p.position, p), by_id(q.position, q))) << "positions differ at step " << step;
    ASSERT_TRUE(same_bits(by_id(p.velocity, p), by_id(q.velocity, q)))
        << "velocities differ at step " << step;
    ASSERT_TRUE(same_bits(by_id(p.spin, p), by_id(q.spin, q))) << "spins differ at step " << step;
    ASSERT_EQ(still.stats().touching, shuffled.stats().touching) << "step " << step;
  }
  // Followed, not rebuilt: a lost reordering would show as extra rebuilds.
  EXPECT_EQ(still.stats().rebuilds, shuffled.stats().rebuilds);
  EXPECT_GE(still.stats().rebuilds, 2u);
}

}  // namespace
}  // namespace gravel::contact

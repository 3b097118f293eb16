// A candidate pair apart is not tested again until the bodies could have closed its gap (its wake,
// ContactArrays::wake, against the travel the contact pass adds up). Whatever it skips, the contacts must
// be exactly those a test of all pairs finds, step after step, while contacts end and new ones form.
#include <gtest/gtest.h>

#include <cstdio>

#include "contact_scenes.hpp"
#include "gravel/contact/ssdem.hpp"

namespace gravel::contact {
namespace {

TEST(SleepingPairs, ContactsAreThoseATestOfAllPairsFinds) {
  // A pressed cluster springs apart at up to 1 m/s: contacts end and others begin.
  particles::ParticleSet p = test::pressed_cluster(2000, 1000, 11, 0.985);
  parallel::Communicator self(MPI_COMM_SELF);
  const config::Ssdem law = test::all_slots_law();
  Ssdem ssdem(law, spring_scales(law, p, self));
  const double dt = ssdem.scales().max_dt;
  std::uint64_t candidate_steps = 0, first_touching = 0, ended_or_new = 0, before = 0;
  const int steps = 120;
  for (int step = 0; step < steps; ++step) {
    for (std::size_t i = 0; i < p.size(); ++i) p.position[i] += dt * p.velocity[i];
    if (ssdem.rebuild_due(p, dt, self)) ssdem.rebuild(p, dt, ssdem.histories(), self);
    ssdem.predict(p, dt);
    ssdem.evaluate(p, dt, self);
    for (std::size_t i = 0; i < p.size(); ++i)
      p.velocity[i] += dt * p.acceleration[i], p.spin[i] += dt * p.spin_rate[i];
    const std::uint64_t expected = test::touching_by_all_pairs(p.position, p.radius);
    ASSERT_EQ(ssdem.stats().touching, expected) << "step " << step;
    candidate_steps += ssdem.stats().candidates;
    if (step == 0) first_touching = expected;
    ended_or_new += step > 0 && expected != before;
    before = expected;
  }
  const double tested = static_cast<double>(ssdem.stats().tested) / static_cast<double>(candidate_steps);
  std::printf("%llu contacts at first, %.1f %% of the candidates tested per step, %llu rebuilds\n",
              static_cast<unsigned long long>(first_touching), 100.0 * tested,
              static_cast<unsigned long long>(ssdem.stats().rebuilds));
  EXPECT_GT(first_touching, 2000u) << "the scene must start with many contacts";
  EXPECT_GT(ended_or_new, steps / 2) << "contacts must come and go";
  EXPECT_LT(tested, 0.9) << "pairs apart must sleep, or this test checks nothing";
}

}  // namespace
}  // namespace gravel::contact

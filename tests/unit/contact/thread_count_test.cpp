// The contact pass gives the same bits on any number of threads: one thread sums the forces per body in
// pair order as the sweep goes; several add those of the bodies whose pairs are all their own the same way
// and gather the others' pairs afterwards in the same order (evaluate.cpp).
#include <gtest/gtest.h>
#include <omp.h>
#include <cmath>

#include "contact_scenes.hpp"
#include "gravel/contact/ssdem.hpp"

namespace gravel::contact {
namespace {

struct Outcome {
  std::vector<Vec3> acceleration, spin_rate;
  std::vector<std::uint64_t> id;
  std::uint64_t touching = 0;
  std::size_t candidates = 0;
  double dissipated = 0.0;
};

/// Ten steps of a pressed dense cluster (more candidate pairs than the threaded path's threshold).
Outcome run(int threads) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  particles::ParticleSet p = test::pressed_cluster(12000, 6000, 5);
  parallel::Communicator self(MPI_COMM_SELF);
  const config::Ssdem law = test::all_slots_law();
  Ssdem ssdem(law, spring_scales(law, p, self));
  const double dt = ssdem.scales().max_dt;
  Outcome out;
  for (int step = 0; step < 10; ++step) {
    for (std::size_t i = 0; i < p.size(); ++i) {  // drift with the half-step velocities (kick omitted)
      p.position[i] += dt * p.velocity[i];
    }
    if (ssdem.rebuild_due(p, dt, self)) ssdem.rebuild(p, dt, ssdem.histories(), self);
    ssdem.predict(p, dt);
    // evaluate() overwrites the accelerations and spin rates: what they held (NaN, on more than one
    // thread) must not show in the results.
    const double stale = threads > 1 ? std::nan("") : 0.0;
    for (auto& a : p.acceleration) a.setConstant(stale);
    for (auto& w : p.spin_rate) w.setConstant(stale);
    ssdem.evaluate(p, dt, self);
    out.dissipated += ssdem.stats().dissipated;
    for (std::size_t i = 0; i < p.size(); ++i)
      p.velocity[i] += dt * p.acceleration[i], p.spin[i] += dt * p.spin_rate[i];
  }
  out.acceleration = p.acceleration, out.spin_rate = p.spin_rate, out.id = p.id;
  out.touching = ssdem.stats().touching;
  out.candidates = ssdem.pairs().contacts().size();
  omp_set_num_threads(saved);
  return out;
}

// Two and three threads: each thread's own bodies summed as it sweeps, the bodies on the seams between
// the threads' runs of pairs gathered afterwards (three threads: uneven runs, two seams).
TEST(ThreadCount, OneTwoAndThreeThreadsGiveTheSameBits) {
  const Outcome one = run(1);
  std::printf("%llu touching pairs after 10 steps\n", static_cast<unsigned long long>(one.touching));
  ASSERT_GT(one.candidates, 50000u) << "the scene must exercise the threaded sweep and per-body sums";
  for (const int threads : {2, 3}) {
    const Outcome other = run(threads);
    EXPECT_EQ(one.touching, other.touching) << threads << " threads";
    EXPECT_EQ(one.dissipated, other.dissipated) << threads << " threads";
    ASSERT_EQ(one.id, other.id);
    std::size_t differ = 0;
    for (std::size_t i = 0; i < one.id.size(); ++i)
      differ += one.acceleration[i] != other.acceleration[i] || one.spin_rate[i] != other.spin_rate[i];
    EXPECT_EQ(differ, 0u) << threads << " threads";
  }
}

}  // namespace
}  // namespace gravel::contact

// analysis: the NaN guard — a non-finite value anywhere stops the run naming the lowest such particle id,
// its field and value, the step and the time; finite values, even ones whose sum overflows, pass.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "gravel/analysis/finite_check.hpp"
#include "gravel/core/error.hpp"

using namespace gravel;

namespace {

particles::ParticleSet cloud(std::size_t n) {
  particles::ParticleSet p;
  p.require(particles::Field::spin);
  p.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    p.id[i] = 100 + i;
    p.position[i] = Vec3(1e3 * double(i), -2.0, 3.0);
    p.velocity[i] = Vec3(0.5, 0.0, -0.25 * double(i));
    p.acceleration[i] = Vec3(0.0, 1e-6, 0.0);
    p.spin[i] = Vec3(0.0, 0.0, 1e-4);
  }
  return p;
}

/// The message require_finite stops with, or "" if it passes.
std::string stop_message(const particles::ParticleSet& p) {
  try {
    analysis::require_finite(p, parallel::Communicator(MPI_COMM_SELF), 42, 12.5);
  } catch (const PhysicsError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(FiniteCheck, FiniteValuesPassEvenWhenTheirSumOverflows) {
  particles::ParticleSet p = cloud(37);
  EXPECT_EQ(stop_message(p), "");
  for (std::size_t i = 0; i < p.size(); ++i) p.position[i].x() = 1e308;  // their sum is +inf
  EXPECT_EQ(stop_message(p), "");
}

TEST(FiniteCheck, TheLowestBadIdIsNamedWithItsFieldStepAndTime) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  particles::ParticleSet p = cloud(37);
  p.velocity[30].y() = nan;  // id 130
  p.spin[21].z() = -inf;     // id 121, the lowest bad id
  const std::string message = stop_message(p);
  EXPECT_NE(message.find("step 42, t = 12.5 s: particle 121 has a non-finite spin (0, 0, -inf)"),
            std::string::npos)
      << message;
  p.spin[21].z() = 0.0;
  EXPECT_NE(stop_message(p).find("particle 130 has a non-finite velocity"), std::string::npos);
  p.velocity[30].y() = 0.0;
  p.acceleration[36].x() = inf;  // the last row, past the eight-wide blocks of the sums
  EXPECT_NE(stop_message(p).find("particle 136 has a non-finite acceleration"), std::string::npos);
}

TEST(FiniteCheck, WithoutSpinsTheSpinColumnIsNotRead) {
  particles::ParticleSet p;
  p.resize(3);
  for (std::size_t i = 0; i < p.size(); ++i) p.id[i] = i;
  EXPECT_EQ(stop_message(p), "");
  p.position[2].z() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(stop_message(p).find("particle 2 has a non-finite position"), std::string::npos);
}

// handoff: the weighted two-sample Kolmogorov-Smirnov distance on hand-computed cases, its invariances, and
// a brute-force evaluation of both CDFs at every sample point.
#include "gravel/handoff/ks.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "gravel/core/rng.hpp"

namespace gravel::handoff {
namespace {

using Values = std::vector<double>;

TEST(KsDistance, HandComputedUnweighted) {
  // F_a jumps by 1/3 at 1, 2, 3; F_b by 1 at 2.5: |F_a - F_b| = 1/3, 2/3, 1/3, 0 -> 2/3.
  EXPECT_DOUBLE_EQ(ks_distance(Values{1, 2, 3}, Values{2.5}), 2.0 / 3.0);
  // Interleaved: a = {1, 3}, b = {2, 4}: 1/2 after 1, 0 after 2, 1/2 after 3, 0 after 4.
  EXPECT_DOUBLE_EQ(ks_distance(Values{1, 3}, Values{2, 4}), 0.5);
}

TEST(KsDistance, HandComputedWeighted) {
  // a = {1, 2, 3} with weights {1, 1, 2}: F_a = .25, .5, 1; b = {1.5, 2.5} with {3, 1}: F_b = .75, 1.
  // At 1: .25 - 0; 1.5: .25 - .75; 2: .5 - .75; 2.5: .5 - 1; 3: 1 - 1 -> D = 0.5.
  EXPECT_DOUBLE_EQ(ks_distance(Values{1, 2, 3}, Values{1, 1, 2}, Values{1.5, 2.5}, Values{3, 1}), 0.5);
}

TEST(KsDistance, TiesJumpTogether) {
  // Shared values: at 1, F_a = 1/4 and F_b = 3/4 (0.5); at 2 both are 1. Stepping one sample through a tie
  // before the other would report 3/4.
  EXPECT_DOUBLE_EQ(ks_distance(Values{1, 2}, Values{1, 3}, Values{1, 2}, Values{3, 1}), 0.5);
  // Ties within a sample: a = {1, 1, 2}, b = {1, 2, 2}: 2/3 - 1/3 at 1, 0 at 2.
  EXPECT_DOUBLE_EQ(ks_distance(Values{1, 1, 2}, Values{1, 2, 2}), 1.0 / 3.0);
}

TEST(KsDistance, IdenticalIsZeroAndDisjointIsOne) {
  Rng rng(5);
  Values a(1000), w(1000);
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = rng.uniform(0.0, 10.0), w[i] = rng.uniform(0.1, 3.0);
  EXPECT_EQ(ks_distance(a, w, a, w), 0.0);
  // The same sample in another order.
  Values ra(a.rbegin(), a.rend()), rw(w.rbegin(), w.rend());
  EXPECT_LT(ks_distance(a, w, ra, rw), 1e-15);
  Values b = a;
  for (double& x : b) x += 10.0;  // every b above every a
  EXPECT_EQ(ks_distance(a, w, b, w), 1.0);
  EXPECT_EQ(ks_distance(b, w, a, w), 1.0);
}

TEST(KsDistance, InvariantUnderWeightScalingAndSymmetric) {
  Rng rng(6);
  Values a(300), wa(300), b(500), wb(500);
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = rng.uniform(), wa[i] = rng.uniform(0.5, 2.0);
  for (std::size_t i = 0; i < b.size(); ++i)
    b[i] = rng.uniform() * rng.uniform(0.8, 1.3), wb[i] = rng.uniform();
  const double d = ks_distance(a, wa, b, wb);
  EXPECT_GT(d, 0.01);
  Values wa8 = wa, wb3 = wb;
  for (double& w : wa8) w *= 8.0;  // a power of two: exact
  for (double& w : wb3) w *= 3.7;
  EXPECT_EQ(ks_distance(a, wa8, b, wb), d);
  EXPECT_NEAR(ks_distance(a, wa, b, wb3), d, 1e-15);
  EXPECT_EQ(ks_distance(b, wb, a, wa), d);
  // Equal weights and no weights are the same.
  EXPECT_EQ(ks_distance(a, Values(a.size(), 2.5), b, {}), ks_distance(a, b));
}

TEST(KsDistance, MatchesBruteForceCdfs) {
  Rng rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const std::size_t na = 1 + static_cast<std::size_t>(rng.uniform() * 60);
    const std::size_t nb = 1 + static_cast<std::size_t>(rng.uniform() * 60);
    Values a(na), wa(na), b(nb), wb(nb);
    // Values on a coarse grid, so that ties within and across the samples are common.
    for (std::size_t i = 0; i < na; ++i) a[i] = std::floor(rng.uniform() * 12), wa[i] = rng.uniform();
    for (std::size_t i = 0; i < nb; ++i) b[i] = std::floor(rng.uniform() * 10) + 1, wb[i] = rng.uniform();
    const auto cdf = [](const Values& x, const Values& w, double t) {
      double below = 0.0, total = 0.0;
      for (std::size_t i = 0; i < x.size(); ++i) {
        total += w[i];
        if (x[i] <= t) below += w[i];
      }
      return below / total;
    };
    double expected = 0.0;
    for (const Values* s : {&a, &b})
      for (double t : *s) expected = std::max(expected, std::abs(cdf(a, wa, t) - cdf(b, wb, t)));
    EXPECT_NEAR(ks_distance(a, wa, b, wb), expected, 1e-14) << "trial " << trial;
  }
}

TEST(KsDistance, RejectsBadSamples) {
  EXPECT_THROW((void)ks_distance(Values{}, Values{1.0}), std::invalid_argument);
  EXPECT_THROW((void)ks_distance(Values{1.0, 2.0}, Values{1.0}, Values{1.0}, {}), std::invalid_argument);
  EXPECT_THROW((void)ks_distance(Values{1.0}, Values{-1.0}, Values{1.0}, {}), std::invalid_argument);
  EXPECT_THROW((void)ks_distance(Values{1.0}, Values{0.0}, Values{1.0}, {}), std::invalid_argument);
  EXPECT_THROW((void)ks_distance(Values{std::nan("")}, Values{1.0}), std::invalid_argument);
  // Zero weights are allowed if some weight is positive; infinite values are ordinary extreme values.
  EXPECT_EQ(ks_distance(Values{1.0, 5.0}, Values{1.0, 0.0}, Values{1.0}, {}), 0.0);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ks_distance(Values{-inf}, Values{inf}), 1.0);
}

}  // namespace
}  // namespace gravel::handoff

// handoff: weighted two-sample Kolmogorov-Smirnov distance — sort both samples, walk the merged order.
#include "gravel/handoff/ks.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "gravel/core/compensated_sum.hpp"

namespace gravel::handoff {
namespace {

/// The sample's indices sorted by value, and the total weight; validates the input.
struct Sorted {
  std::vector<std::size_t> order;
  double total = 0.0;
};

Sorted sort_sample(std::span<const double> x, std::span<const double> w, const char* name) {
  const auto fail = [&](const std::string& what) {
    throw std::invalid_argument(std::string("ks_distance: sample ") + name + " " + what);
  };
  if (x.empty()) fail("is empty");
  if (!w.empty() && w.size() != x.size())
    fail("has " + std::to_string(x.size()) + " values but " + std::to_string(w.size()) + " weights");
  Sorted s;
  CompensatedSum total;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (std::isnan(x[i])) fail("has a NaN value at " + std::to_string(i));
    const double wi = w.empty() ? 1.0 : w[i];
    if (!(wi >= 0.0 && std::isfinite(wi)))
      fail("has an invalid weight " + std::to_string(wi) + " at " + std::to_string(i));
    total.add(wi);
  }
  s.total = total.value();
  if (!(s.total > 0.0)) fail("has weights summing to 0");
  s.order.resize(x.size());
  std::iota(s.order.begin(), s.order.end(), std::size_t{0});
  std::stable_sort(s.order.begin(), s.order.end(), [&](std::size_t i, std::size_t j) { return x[i] < x[j]; });
  return s;
}

}  // namespace

double ks_distance(std::span<const double> a, std::span<const double> weight_a, std::span<const double> b,
                   std::span<const double> weight_b) {
  const Sorted sa = sort_sample(a, weight_a, "a");
  const Sorted sb = sort_sample(b, weight_b, "b");
  const auto weight = [](std::span<const double> w, std::size_t i) { return w.empty() ? 1.0 : w[i]; };
  // Cumulative weights as compensated sums, so that F reaches exactly 1 at the end of each sample (up to
  // the final division) and identical samples give exactly 0.
  CompensatedSum ca, cb;
  std::size_t i = 0, j = 0;
  double d = 0.0;
  while (i < sa.order.size() || j < sb.order.size()) {
    // The next distinct value; both CDFs take every point equal to it before they are compared.
    double x;
    if (i == sa.order.size())
      x = b[sb.order[j]];
    else if (j == sb.order.size())
      x = a[sa.order[i]];
    else
      x = std::min(a[sa.order[i]], b[sb.order[j]]);
    for (; i < sa.order.size() && a[sa.order[i]] <= x; ++i) ca.add(weight(weight_a, sa.order[i]));
    for (; j < sb.order.size() && b[sb.order[j]] <= x; ++j) cb.add(weight(weight_b, sb.order[j]));
    d = std::max(d, std::abs(ca.value() / sa.total - cb.value() / sb.total));
  }
  return std::min(d, 1.0);
}

double ks_distance(std::span<const double> a, std::span<const double> b) {
  return ks_distance(a, {}, b, {});
}

}  // namespace gravel::handoff

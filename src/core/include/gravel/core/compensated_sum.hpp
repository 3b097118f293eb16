// core: compensated summation, so reference sums do not depend on the order of their terms.
#pragma once

namespace gravel {

/// Knuth's TwoSum: s + e == a + b exactly, with s = fl(a + b). Branch-free, so loops using it vectorise.
/// Requires strict IEEE arithmetic: never compile callers with -ffast-math (it would fold e to zero).
struct TwoSum {
  double sum;
  double error;
};
[[nodiscard]] constexpr TwoSum two_sum(double a, double b) noexcept {
  const double s = a + b;
  const double b_virtual = s - a;
  const double a_virtual = s - b_virtual;
  return {s, (a - a_virtual) + (b - b_virtual)};
}

/// Sum of doubles carried as value + accumulated rounding error. The result equals the correctly rounded
/// sum unless the error term itself loses more than ~N eps^2 of the sum of |terms|, so the same terms
/// added in any order (on any number of MPI ranks) agree to the last bit or within one ulp.
class CompensatedSum {
 public:
  constexpr void add(double term) noexcept {
    const TwoSum t = two_sum(sum_, term);
    sum_ = t.sum;
    error_ += t.error;
  }
  constexpr void add(const CompensatedSum& other) noexcept {
    add(other.sum_);
    add(other.error_);
  }
  [[nodiscard]] constexpr double value() const noexcept { return sum_ + error_; }
  [[nodiscard]] constexpr double head() const noexcept { return sum_; }
  [[nodiscard]] constexpr double tail() const noexcept { return error_; }

 private:
  double sum_ = 0.0;
  double error_ = 0.0;
};

}  // namespace gravel

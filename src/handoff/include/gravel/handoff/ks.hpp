// handoff: the two-sample Kolmogorov-Smirnov distance between weighted samples, to compare the
// mass-weighted speed distributions before and after the handoff (PHYSICS.md §5.3 step 7). Pure numerics.
#pragma once

#include <span>

namespace gravel::handoff {

/// D = sup_x |F_a(x) - F_b(x)|, F_s(x) = sum_{i: s_i <= x} w_i / sum_i w_i the weighted empirical CDF.
/// Ties (within and across the samples) are handled exactly: both CDFs jump together at a shared value.
/// D is in [0, 1]; 0 for samples with the same values and proportional weights; 1 for samples whose
/// ranges do not overlap; unchanged when either weight vector is multiplied by a positive constant.
/// An empty weight span means equal weights. Throws std::invalid_argument for an empty sample, a
/// weight span of the wrong size, a NaN value, or weights that are negative, non-finite or sum to 0.
[[nodiscard]] double ks_distance(std::span<const double> a, std::span<const double> weight_a,
                                 std::span<const double> b, std::span<const double> weight_b);

/// Unweighted: ks_distance(a, {}, b, {}).
[[nodiscard]] double ks_distance(std::span<const double> a, std::span<const double> b);

}  // namespace gravel::handoff

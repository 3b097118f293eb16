// ic: an exact (error-free) sum of doubles, so sums over particles do not depend on how they are split
// over ranks. Knows nothing of particles or MPI (the limbs are plain integers that callers reduce).
#pragma once

#include <array>
#include <cstdint>
#include <span>

namespace gravel::ic {

/// Sum of doubles held exactly as a fixed-point integer covering every finite double (2^-1074 to
/// 2^1024, plus headroom), so the same terms give the same value() bit for bit in any order and under
/// any grouping; value() is the exact sum correctly rounded to nearest (ties to even). A superaccumulator
/// in the spirit of Kulisch: 68 signed 64-bit limbs of 32 bits each, carries deferred. Non-finite terms
/// are summed separately and returned as they would be by plain addition (inf, -inf or NaN). A zero
/// sum is +0 (also for -0 + -0, where IEEE addition gives -0).
/// Candidate for core/ (exact conservation diagnostics) if other modules need it.
class ExactSum {
 public:
  static constexpr int n_limbs = 68;
  using Limbs = std::array<std::int64_t, n_limbs>;

  void add(double term) noexcept;
  void add(const ExactSum& other) noexcept;
  [[nodiscard]] double value() const noexcept;

  /// Limbs in canonical form (each in [0, 2^32) but the top, which is signed). Summing the canonical
  /// limbs of several sums elementwise (e.g. MPI_SUM over ranks, fewer than 2^31 of them) and calling
  /// normalize() gives their exact total.
  [[nodiscard]] std::span<std::int64_t, n_limbs> canonical_limbs() noexcept;
  void normalize() noexcept;

 private:
  Limbs limbs_{};
  std::uint32_t pending_ = 0;  // adds since the last normalize(); each adds < 2^33 to a limb
  bool has_special_ = false;
  double special_ = 0.0;  // sum of the inf / NaN terms
};

}  // namespace gravel::ic

// core: the one random number generator. Deterministic, portable, and small enough to checkpoint.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace gravel {

/// SplitMix64 (Steele, Lea & Flood 2014): a good 64-bit mixer; used to seed and to derive streams.
[[nodiscard]] constexpr std::uint64_t splitmix64(std::uint64_t& state) noexcept {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// xoshiro256** (Blackman & Vigna 2018). Unlike std::uniform_real_distribution its output is fixed by
/// this code, so runs are reproducible across compilers and its 4-word state goes into checkpoints.
class Rng {
 public:
  using State = std::array<std::uint64_t, 4>;

  explicit constexpr Rng(std::uint64_t seed = 1) noexcept {
    std::uint64_t s = seed;
    for (auto& word : state_) word = splitmix64(s);
  }
  /// An independent stream for item `index` (e.g. a particle id): the same seed and index always give
  /// the same numbers, whatever rank generates them.
  [[nodiscard]] static constexpr Rng stream(std::uint64_t seed, std::uint64_t index) noexcept {
    std::uint64_t s = seed ^ 0x6a09e667f3bcc909ULL;
    const std::uint64_t a = splitmix64(s);
    std::uint64_t t = index + 0x3c6ef372fe94f82bULL;
    return Rng(a ^ splitmix64(t));
  }

  constexpr std::uint64_t next() noexcept {
    const std::uint64_t result = rotl(state_[1] * 5, 7) * 9;
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = rotl(state_[3], 45);
    return result;
  }
  /// Uniform in [0, 1) with 53 random bits.
  constexpr double uniform() noexcept { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  constexpr double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }
  /// Standard normal deviate (Box-Muller; one of the pair is discarded to keep the state simple).
  double normal() noexcept {
    double u1 = uniform();
    while (u1 <= 0.0) u1 = uniform();
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.141592653589793 * u2);
  }

  [[nodiscard]] constexpr const State& state() const noexcept { return state_; }
  constexpr void set_state(const State& s) noexcept { state_ = s; }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }
  State state_{};
};

}  // namespace gravel

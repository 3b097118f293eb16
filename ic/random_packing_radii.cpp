#include <algorithm>
#include <cmath>
#include <type_traits>

#include "common.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/ic/random_packing.hpp"

namespace gravel::ic {
namespace {

// Radius streams are salted so that they never repeat the numbers of the centres' streams.
constexpr std::uint64_t radius_salt = 0x8f1bbcdcca62c1d6ULL;

void require_range(double min, double max) {
  detail::require(min > 0.0 && std::isfinite(min), "radii.min", "> 0", min);
  detail::require(max >= min && std::isfinite(max), "radii.max", ">= radii.min", max);
}

/// Inverse of the CDF of dN/dr ~ r^-q on [a, b] at u in [0, 1).
double power_law_radius(double a, double b, double q, double u) {
  if (std::abs(q - 1.0) < 1e-12) return a * std::pow(b / a, u);
  const double e = 1.0 - q;
  const double ae = std::pow(a, e), be = std::pow(b, e);
  return std::clamp(std::pow(ae + u * (be - ae), 1.0 / e), a, b);
}

}  // namespace

std::vector<double> sample_radii(const RadiusDistribution& radii, std::int64_t n, std::uint64_t seed) {
  detail::require(n >= 0, "n", ">= 0", static_cast<double>(n));
  const auto count = static_cast<std::size_t>(n);
  std::vector<double> out(count);
  std::visit(
      [&](const auto& d) {
        using D = std::decay_t<decltype(d)>;
        auto draw = [&](std::size_t i) { return Rng::stream(seed ^ radius_salt, i).uniform(); };
        if constexpr (std::is_same_v<D, RadiiEqual>) {
          detail::require(d.radius > 0.0 && std::isfinite(d.radius), "radii.radius", "> 0", d.radius);
          for (std::size_t i = 0; i < count; ++i) out[i] = d.radius;
        } else if constexpr (std::is_same_v<D, RadiiUniform>) {
          require_range(d.min, d.max);
          for (std::size_t i = 0; i < count; ++i) out[i] = d.min + (d.max - d.min) * draw(i);
        } else if constexpr (std::is_same_v<D, RadiiPowerLaw>) {
          require_range(d.min, d.max);
          detail::require(std::isfinite(d.exponent), "radii.exponent", "finite", d.exponent);
          for (std::size_t i = 0; i < count; ++i)
            out[i] = power_law_radius(d.min, d.max, d.exponent, draw(i));
        } else {
          detail::require(d.radii.size() == count, "radii.radii", "a list of n radii",
                          static_cast<double>(d.radii.size()));
          for (std::size_t i = 0; i < count; ++i) {
            detail::require(d.radii[i] > 0.0 && std::isfinite(d.radii[i]), "radii.radii", "> 0", d.radii[i]);
            out[i] = d.radii[i];
          }
        }
      },
      radii);
  return out;
}

}  // namespace gravel::ic

// dem: the soft-sphere contact law of pkdgrav (PHYSICS.md §2) — normal, tangential, rolling, twisting,
// cohesion — as one flat record of numbers, the form both the reference (pair_force.hpp) and the
// vectorised kernel read; a slot that is off has its flag false. contact::make_law fills it from the config
// (the one place k_t and the dashpots are derived); the per-pair stiffnesses of rolling and twisting are
// the two functions below. Plain data; no particles, no MPI.
#pragma once

#include <cmath>
#include <numbers>

namespace gravel::dem {

/// Dashpot coefficient per sqrt(reduced mass): C = factor * sqrt(mu), the Cleary (1998) relation
/// C = -2 ln(eps) sqrt(k mu / (pi^2 + ln^2 eps)) that makes a linear spring-dashpot restitute eps.
[[nodiscard]] inline double dashpot_factor(double k, double eps) {
  if (eps >= 1.0) return 0.0;
  const double l = std::log(eps);
  return -2.0 * l * std::sqrt(k / (std::numbers::pi * std::numbers::pi + l * l));
}

/// The whole law, every slot's numbers side by side.
struct Law {
  // Normal: Hooke spring and linear dashpot (§2.2); the dashpot is not clipped, as in pkdgrav.
  double k_n = 0.0;             // N/m
  double normal_damping = 0.0;  // C_n / sqrt(mu), dashpot_factor(k_n, eps_n)
  // Tangential: spring + dashpot with a Coulomb limit mu_s |F_N| (§2.3). pkdgrav's slip rule (the spring
  // is reset and only the dashpot force, capped at the limit, remains) or the Cundall-Strack rule (the
  // spring is rescaled to the limit).
  bool tangential = false, cundall_strack = false;
  double k_t = 0.0;                 // N/m
  double tangential_damping = 0.0;  // C_t / sqrt(mu), dashpot_factor(k_t, eps_t)
  double mu_s = 0.0;                // static friction
  // Rolling: spring-dashpot-slider with shape parameter beta (Zhang et al. 2017; §2.4).
  bool rolling = false;
  double mu_r = 0.0, beta_r = 0.0;
  // Twisting: spring-dashpot-slider; its limit carries pkdgrav's extra mu_s: mu_t mu_s beta R* |F_N|.
  // Only with the tangential slot (its spring and dashpot are 2 (beta R*)^2 times the tangential ones).
  bool twisting = false;
  double mu_t = 0.0, beta_t = 0.0;
  // Cohesion (Zhang et al. 2018): an attraction c (2 beta R*)^2 added to the normal force while touching.
  bool cohesion = false;
  double cohesion_c = 0.0, beta_c = 0.0;  // c in Pa
};

/// The rolling spring k_r = k_n (beta R*)^2 from k_n, and its dashpot from C_n alike: x (beta R*)^2 with
/// br = beta R* (§2.4).
[[nodiscard]] constexpr double rolling_scaled(double x, double br) {
  return x * br * br;
}

/// The twisting spring k_q = 2 k_t (beta R*)^2 from k_t, and its dashpot from C_t alike: 2 x (beta R*)^2
/// with bt = beta R* (§2.4).
[[nodiscard]] constexpr double twisting_scaled(double x, double bt) {
  return 2.0 * x * bt * bt;
}

}  // namespace gravel::dem

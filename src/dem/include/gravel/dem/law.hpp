// dem: the soft-sphere contact law of pkdgrav (PHYSICS.md §2) as slots — normal, tangential, rolling,
// twisting, cohesion — each a parameter struct, with a "none" alternative where the physics allows one.
// Plain data; no particles, no MPI.
#pragma once

#include <cmath>
#include <numbers>
#include <variant>

namespace gravel::dem {

/// Dashpot coefficient per sqrt(reduced mass): C = factor * sqrt(mu), the Cleary (1998) relation
/// C = -2 ln(eps) sqrt(k mu / (pi^2 + ln^2 eps)) that makes a linear spring-dashpot restitute eps.
[[nodiscard]] inline double dashpot_factor(double k, double eps) {
  if (eps >= 1.0) return 0.0;
  const double l = std::log(eps);
  return -2.0 * l * std::sqrt(k / (std::numbers::pi * std::numbers::pi + l * l));
}

/// Hooke spring and linear dashpot along the normal (§2.2); the dashpot is not clipped, as in pkdgrav.
struct Normal {
  double k_n = 0.0;      // N/m
  double eps_n = 1.0;    // normal restitution
  double damping = 0.0;  // C_n / sqrt(mu), from dashpot_factor(k_n, eps_n)
};

struct TangentialNone {};
/// Tangential spring + dashpot with a Coulomb limit mu_s |F_N| (§2.3). pkdgrav's slip rule (the spring is
/// reset and only the dashpot force, capped at the limit, remains) or the Cundall-Strack rule (the spring
/// is rescaled to the limit).
struct TangentialSpring {
  double k_t = 0.0;  // N/m (default 2/7 k_n)
  double eps_t = 1.0;
  double damping = 0.0;  // C_t / sqrt(mu)
  double mu_s = 0.0;     // static friction
  bool cundall_strack = false;
};
using Tangential = std::variant<TangentialNone, TangentialSpring>;

struct RollingNone {};
/// Spring-dashpot-slider rolling resistance with shape parameter beta (Zhang et al. 2017; §2.4).
struct RollingSds {
  double mu_r = 0.0;
  double beta = 0.5;
};
using Rolling = std::variant<RollingNone, RollingSds>;

struct TwistingNone {};
/// Spring-dashpot-slider twisting resistance; its limit carries pkdgrav's extra mu_s: mu_t mu_s beta R*
/// |F_N|.
struct TwistingSds {
  double mu_t = 0.0;
  double beta = 0.5;
};
using Twisting = std::variant<TwistingNone, TwistingSds>;

struct CohesionNone {};
/// Zhang et al. (2018) cohesion: an attraction c (2 beta R*)^2 added to the normal force while touching.
struct CohesionZhang {
  double c = 0.0;  // Pa: interparticle cohesive strength
  double beta = 0.5;
};
using Cohesion = std::variant<CohesionNone, CohesionZhang>;

/// The whole law: one alternative per slot.
struct Law {
  Normal normal;
  Tangential tangential = TangentialNone{};
  Rolling rolling = RollingNone{};
  Twisting twisting = TwistingNone{};
  Cohesion cohesion = CohesionNone{};
};

}  // namespace gravel::dem

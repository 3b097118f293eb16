// handoff: the momentum remap of PHYSICS.md §5.3 step 5 — velocities (and optionally spins) of the new
// core particles from the SPH core's velocity field, then the exact corrections that make the new core's
// linear and angular momentum equal to the SPH core's. Knows SPH arrays and plain sphere arrays only: no
// shapes, no ParticleSet, no MPI (the caller gathers both on one rank).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "gravel/config/keys.hpp"
#include "gravel/core/vec3.hpp"
#include "gravel/particles/sph_state.hpp"

namespace gravel::handoff {

/// How a new particle's velocity is read off the SPH core.
enum class VelocityInterpolation : std::uint8_t {
  /// The nearest SPH particle's velocity (the seed's "nearest-neighbour search"). Default: it keeps the
  /// particle-to-particle spread of a real end state's velocities, which any average over neighbours
  /// narrows (the miluphcuda giant collision of ../shared/data, 5e4 spheres: KS distance of the speeds
  /// 0.004 nearest, 0.08 Shepard, 0.06 linear; core alone 0.005, 0.31, 0.23).
  nearest,
  /// Shepard: sum_j V_j v_j W_j / sum_j V_j W_j over the k nearest, V_j = m_j / rho_j, W_j the M4 cubic
  /// spline of |x - x_j| with support kernel_support h_j. Exact for a uniform velocity only.
  shepard,
  /// Shepard plus a least-squares linear correction (the weighted fit v = a + J (x - x_bar) over the same
  /// neighbours and weights, evaluated at x): exact, to round-off, for every linear field, e.g. a rigid
  /// rotation plus translation or a homologous expansion.
  linear,
};

enum class SpinEstimate : std::uint8_t {
  none,  // spins 0 (default)
  curl,  // omega = 1/2 curl v, from the least-squares velocity gradient J over the k neighbours
};

struct RemapParams {
  VelocityInterpolation interpolation = VelocityInterpolation::nearest;
  SpinEstimate spin = SpinEstimate::none;
  int n_neighbours = static_cast<int>(
      config::keys::handoff_remap["neighbours"].integer);  // k for shepard, linear and curl; >= 4
  double kernel_support =
      config::keys::handoff_remap["kernel_support"]
          .number;        // support radius of W in smoothing lengths: 2 for Monaghan's h (W(r, h)
                          // > 0 for r < 2h), 1 if the SPH code's h is the support (miluphcuda's sml)
  bool translate = true;  // first move the new particles so that their centre of mass is the SPH core's
  bool conserve = true;   // the exact momentum and angular momentum corrections
};

/// Mass, centre of mass, momentum and angular momentum about the centre of mass of a set of particles
/// (compensated sums). For spheres, spin angular momentum (2/5) m R^2 omega is included.
struct Moments {
  double mass = 0.0;                     // kg
  Vec3 position = Vec3::Zero();          // m: centre of mass
  Vec3 velocity = Vec3::Zero();          // m/s: centre-of-mass velocity
  Vec3 momentum = Vec3::Zero();          // kg m/s
  Vec3 angular_momentum = Vec3::Zero();  // kg m^2/s, about `about` (below)
  Vec3 about = Vec3::Zero();             // m: the point L is taken about
  double momentum_scale = 0.0;           // sum m |v| [kg m/s], for relative errors when P ~ 0
  double angular_momentum_scale = 0.0;   // sum m |x - about| |v| (+ I |omega|)
};

/// Moments of the SPH particles with is_core[i] != 0 (all if is_core is empty), L about their own centre of
/// mass. Throws std::invalid_argument if is_core has the wrong size or selects no mass.
[[nodiscard]] Moments sph_core_moments(const particles::SphState& sph, std::span<const std::uint8_t> is_core);

/// Moments of spheres, L about `about` (spins may be empty = 0; radii may be empty if spins are).
[[nodiscard]] Moments sphere_moments(std::span<const Vec3> positions, std::span<const Vec3> velocities,
                                     std::span<const double> masses, std::span<const double> radii,
                                     std::span<const Vec3> spins, const Vec3& about);

/// The SPH core's velocity field sampled at `points` (no corrections): velocities, and spins if
/// params.spin == curl (else empty).
struct FieldSample {
  std::vector<Vec3> velocity;
  std::vector<Vec3> spin;
  std::size_t n_fallback = 0;  // points whose neighbours were too flat for a gradient: Shepard, spin 0
  double tree_seconds = 0.0;
  double sample_seconds = 0.0;
};
[[nodiscard]] FieldSample sample_velocity(const particles::SphState& sph,
                                          std::span<const std::uint8_t> is_core, std::span<const Vec3> points,
                                          const RemapParams& params);

/// The corrections of §5.3 step 5, in place, so that afterwards sum m v = momentum and the angular momentum
/// about `about` (orbital + (2/5) m R^2 omega) equals angular_momentum, to round-off: v += dV with
/// dV = (momentum - sum m v) / M, then v += d_omega x (x - X_new), X_new the spheres' centre of mass and
/// I_orb d_omega = angular_momentum - L_new, I_orb = sum m (|x'|^2 1 - x' x'^T), x' = x - X_new (the
/// rotation about their own centre of mass leaves the momentum unchanged). Done twice, the second pass
/// removing the round-off of the first. I_orb singular (all points on a line): least-squares d_omega.
struct Correction {
  Vec3 delta_velocity = Vec3::Zero();  // m/s, both passes
  Vec3 delta_omega = Vec3::Zero();     // rad/s, both passes
};
Correction conserve_momenta(std::span<const Vec3> positions, std::span<const double> masses,
                            std::span<const double> radii, std::span<const Vec3> spins,
                            std::span<Vec3> velocities, const Vec3& momentum, const Vec3& angular_momentum,
                            const Vec3& about);

/// Mass-weighted distribution of speeds |v - V| relative to a centre-of-mass velocity V.
struct SpeedSummary {
  double p10 = 0.0, median = 0.0, p90 = 0.0, max = 0.0;  // m/s
};

struct RemapReport {
  double mass_error = 0.0;              // (sum m_new - M_SPH) / M_SPH
  double momentum_error = 0.0;          // |P_new - P_SPH| / |P_SPH| (sum m |v| if P_SPH = 0), after
  double angular_momentum_error = 0.0;  // |L_new - L_SPH| / |L_SPH| (its scale if 0), about X_cm, after
  double momentum_error_before = 0.0;   // the same after sampling, before the corrections
  double angular_momentum_error_before = 0.0;
  Vec3 translation = Vec3::Zero();  // m added to every new position
  Correction correction;
  SpeedSummary sph_speeds, new_speeds;  // relative to each set's centre-of-mass velocity
  double speed_ks = 0.0;                // two-sample KS distance of the mass-weighted speed CDFs
  std::size_t n_fallback = 0;
  double tree_seconds = 0.0, sample_seconds = 0.0, correction_seconds = 0.0, seconds = 0.0;
};

struct Remapped {
  std::vector<Vec3> position;  // the new positions, translated if params.translate
  std::vector<Vec3> velocity;
  std::vector<Vec3> spin;  // zeros unless params.spin == curl
  RemapReport report;
};

/// §5.3 step 5 for new spheres (positions, masses, radii) standing in for the SPH core (is_core, as
/// split_core returns it; empty = every SPH particle): translate (option), sample the velocity field,
/// correct (option), report. Throws ConfigError for invalid params, std::invalid_argument for arrays of
/// the wrong size or empty sets.
[[nodiscard]] Remapped remap_momentum(const particles::SphState& sph, std::span<const std::uint8_t> is_core,
                                      std::span<const Vec3> positions, std::span<const double> masses,
                                      std::span<const double> radii, const RemapParams& params = {});

}  // namespace gravel::handoff

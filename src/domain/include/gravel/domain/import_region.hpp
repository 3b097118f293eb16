// domain: the region around one rank's particles from which it imports ghosts, and the one test that
// decides whether a remote particle lies in it. Pure geometry: no MPI, no forces.
#pragma once

#include <cstdint>
#include <limits>

#include "gravel/core/vec3.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::domain {

/// What the margin is measured from, and to.
enum class Reach : std::uint8_t {
  /// From the box of the rank's particle centres to the candidate's centre: j is imported when
  /// distance(x_j, box) <= margin. Guarantee: every j with |x_i - x_j| <= margin for some local i is
  /// present. For contacts pass margin = 2 R_max + skin (R_max over all ranks).
  centres,
  /// From the box of the rank's spheres (each centre grown by its own radius) to the candidate's surface:
  /// j is imported when distance(x_j, box) <= margin + R_j. Guarantee: every j with
  /// |x_i - x_j| <= R_i + R_j + margin for some local i is present. For contacts pass margin = skin; no
  /// global R_max is needed, and a few large spheres do not widen the layer for all the small ones.
  spheres,
};

/// Relative slack of the membership test: it accepts a few thousand ulps more than the exact test, so that
/// round-off can never drop a partner that the caller's own |x_i - x_j| <= reach test (in doubles) would
/// accept. The extra ghosts this admits are harmless (their pair test fails).
inline constexpr double kReachSlack = 1e-12;

/// One rank's import region: an axis-aligned box (empty for a rank without particles) and its margin.
struct ImportRegion {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = Vec3::Constant(-std::numeric_limits<double>::infinity());
  double margin = 0.0;  // m
  Reach reach = Reach::centres;

  /// A rank without particles has no domain: it imports nothing, whatever its margin (even infinite).
  [[nodiscard]] bool empty() const { return !(lo.array() <= hi.array()).all(); }
};

/// The region of these (local) particles: the tight box of their centres (Reach::centres), or of their
/// spheres (Reach::spheres; each bound rounded outwards, so the box contains every sphere exactly).
/// Throws Error if margin is negative or NaN (+infinity is allowed: import everything).
[[nodiscard]] ImportRegion import_region(const particles::ParticleSet& local, double margin, Reach reach);

/// True if a particle at x with this radius must be a ghost on the rank whose region this is
/// (see Reach for the test; kReachSlack for the round-off allowance). Never true for an empty region.
[[nodiscard]] bool needs(const ImportRegion& region, const Vec3& x, double radius);

/// False only if no particle inside `box` with radius <= max_radius can be needed by `region`: lets a
/// rank skip whole ranks before testing its particles one by one (never skips one that needs() accepts).
[[nodiscard]] bool may_need(const ImportRegion& region, const Vec3& box_lo, const Vec3& box_hi,
                            double max_radius);

}  // namespace gravel::domain

// handoff: a sphere packing prepared once (the HCP lattice, a random close packing of a periodic cube, or
// a ball settled under its own gravity) and carved, at one sphere size, into the shape of every resampled
// fragment (PHYSICS.md §5.3 steps 3-4). Positions and radii only: masses and velocities come from the SPH
// particles later. Uses Shape's public interface (no CGAL); knows nothing of SPH particles.
#pragma once

#include <cstdint>
#include <limits>

#include "gravel/core/vec3.hpp"
#include "gravel/handoff/aggregate.hpp"
#include "gravel/handoff/settle.hpp"
#include "gravel/handoff/shape.hpp"
#include "gravel/ic/packing.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::handoff {

class Packing {
 public:
  /// The HCP lattice of unit spheres stretched by `separation` (ic::HcpLattice).
  [[nodiscard]] static Packing hcp(double separation);
  /// A random close packing of a periodic cube (ic::random_close_packing); its own units.
  [[nodiscard]] static Packing random(const ic::RandomPacking& params, std::uint64_t seed);
  /// A ball of unit spheres settled under self-gravity (settle_ball). Throws PhysicsError if it did not
  /// come to rest or settled looser than a random loose packing.
  [[nodiscard]] static Packing settled(const SettleParams& params, std::uint64_t seed);

  [[nodiscard]] AggregateKind kind() const { return kind_; }
  /// Packing fraction of the packing carved from (the lattice's, the periodic cube's, the ball's interior).
  [[nodiscard]] double bulk_fraction() const { return bulk_fraction_; }
  /// Mean sphere volume in the packing's units (4/3 pi <r^3>).
  [[nodiscard]] double mean_sphere_volume() const { return mean_sphere_volume_; }
  /// Settled: the radius, in the packing's units, of the ball's interior (its looser surface skin left
  /// out); a shape carved from it must lie within reach() times the length of the carve's centre.
  /// Infinite for the tilings.
  [[nodiscard]] double reach() const { return reach_; }
  [[nodiscard]] const SettleReport& settle_report() const { return settled_.report; }
  /// Settled: the spheres of the ball (0 for the tilings).
  [[nodiscard]] std::size_t n_settled() const { return settled_.particles.size(); }
  [[nodiscard]] const ic::PeriodicPacking& periodic() const { return periodic_; }

  /// The spheres of the packing scaled by `length` [m per packing unit] whose centre `shape` contains;
  /// ids 0..n-1 in carve order, radius and position set, everything else zero. The tilings are anchored
  /// at `centre` plus `offset` (in [0, 1)^3) lattice periods or tiles; the settled ball is centred at
  /// `centre` (offset unused; the caller keeps the shape within reach() * length of it).
  [[nodiscard]] particles::ParticleSet carve(const Shape& shape, double length, const Vec3& centre,
                                             const Vec3& offset) const;

 private:
  AggregateKind kind_ = AggregateKind::hcp;
  double separation_ = 0.0;
  double bulk_fraction_ = 0.0;
  double mean_sphere_volume_ = 0.0;
  double reach_ = std::numeric_limits<double>::infinity();
  ic::PeriodicPacking periodic_;
  SettledBall settled_;
};

}  // namespace gravel::handoff

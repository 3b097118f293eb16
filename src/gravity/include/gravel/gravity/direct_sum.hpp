// gravity: exact O(N^2) direct summation over all ranks (ring exchange) — the reference solver.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gravel/config/config.hpp"
#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::gravity {

/// Direct summation with the softened kernels of PHYSICS.md §2.10. Every pair is evaluated exactly and
/// the sums are compensated (TwoSum), so the accelerations do not depend on how the particles are split
/// over ranks beyond ~1 ulp. It is what faster solvers are tested against.
class DirectSum {
 public:
  explicit DirectSum(config::GravityDirect params) : params_(params) {}

  /// Adds to `local.acceleration` the gravity of every particle on every rank; if `with_potential`,
  /// also sets `local.potential` (the field must exist). Collective over `comm`.
  void add_accelerations(particles::ParticleSet& local, const parallel::Communicator& comm,
                         bool with_potential);

  [[nodiscard]] const config::GravityDirect& params() const { return params_; }
  /// Pair interactions evaluated by this rank in the last call.
  [[nodiscard]] std::uint64_t pairs_last_call() const { return pairs_; }

 private:
  config::GravityDirect params_;
  std::uint64_t pairs_ = 0;
};

/// Exact accelerations at the particles `targets` (indices into `sources`) due to all of `sources`, on
/// this rank alone: the reference that tree accelerations are measured against (a sample of targets is
/// enough to measure an error distribution, at a fraction of the N^2 cost).
[[nodiscard]] std::vector<Vec3> direct_accelerations(const particles::ParticleSet& sources,
                                                     std::span<const std::size_t> targets,
                                                     const config::GravityDirect& params);

/// The same with, if asked, the potentials there (each excluding the particle itself; empty if not asked).
struct DirectField {
  std::vector<Vec3> acceleration;
  std::vector<double> potential;
};
[[nodiscard]] DirectField direct_field(const particles::ParticleSet& sources,
                                       std::span<const std::size_t> targets,
                                       const config::GravityDirect& params, bool with_potential);

}  // namespace gravel::gravity

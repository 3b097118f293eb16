// domain: orthogonal recursive bisection (ORB) of the particles over the MPI ranks, weighted by measured
// work (PHYSICS.md §4.4). Knows positions, ids and work weights; never forces.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gravel/core/vec3.hpp"
#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::domain {

/// Position along an axis, ties broken by particle id: a total order, so even coincident particles can be
/// divided between ranks.
struct SplitKey {
  double coordinate = 0.0;
  std::uint64_t id = 0;
  friend bool operator<(const SplitKey& a, const SplitKey& b) {
    return a.coordinate < b.coordinate || (a.coordinate == b.coordinate && a.id < b.id);
  }
};

/// One bisection: ranks [first, last) are split at `key` along `axis`; keys below it go to [first, mid).
struct OrbNode {
  int first = 0, mid = 0, last = 0;
  int axis = 0;
  SplitKey key;
  int left = -1, right = -1;  // child nodes (-1: that side is a single rank)
};

/// The ORB split tree, identical on every rank.
class Decomposition {
 public:
  /// Everything on rank 0 (the state before the first balance, or of a single rank).
  explicit Decomposition(int ranks = 1);

  /// Collective: bisects the particles' total work (`work[i]` of local particle i; empty: one unit each)
  /// recursively over the ranks, each split giving both halves work in proportion to their rank counts;
  /// the split axis is the longest side of the particles' bounding box. Deterministic for the same input.
  static Decomposition balance(const particles::ParticleSet& p, std::span<const double> work,
                               const parallel::Communicator& comm);

  /// The rank that owns a particle at x with this id.
  [[nodiscard]] int owner(const Vec3& x, std::uint64_t id) const;
  [[nodiscard]] int ranks() const { return ranks_; }
  [[nodiscard]] const std::vector<OrbNode>& nodes() const { return nodes_; }

  /// Flat form for checkpoints (a continued run must route particles exactly as the uninterrupted one).
  [[nodiscard]] std::vector<double> serialise() const;
  [[nodiscard]] static Decomposition deserialise(std::span<const double> data, int ranks);

 private:
  int ranks_ = 1;
  std::vector<OrbNode> nodes_;  // nodes_[0] is the root when ranks_ > 1
};

/// Collective: sends every particle (all its columns) to the rank that owns it. Afterwards each rank holds
/// exactly its particles: those it kept, in their order, then those received, by sending rank and each in
/// the sender's order (deterministic). Nothing is copied when nothing moves.
/// Returns how many particles left this rank.
std::uint64_t migrate(particles::ParticleSet& p, const Decomposition& d, const parallel::Communicator& comm);

/// Collective: sends particle i to rank destination[i] (all columns), in the same deterministic order.
void send_to(particles::ParticleSet& p, std::span<const int> destination, const parallel::Communicator& comm);

}  // namespace gravel::domain

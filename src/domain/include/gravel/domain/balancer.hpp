// domain: when to recompute the decomposition, and the step's domain sync (route, migrate, measure).
#pragma once

#include <cstdint>
#include <string>

#include "gravel/config/config.hpp"
#include "gravel/domain/decomposition.hpp"

namespace gravel::domain {

/// What the last sync did, for the log.
struct SyncStats {
  bool rebalanced = false;
  double work_imbalance = 0.0;      // (max rank work / mean) - 1, from the work the particles carry
  std::uint64_t particles_min = 0;  // particles per rank after the sync
  std::uint64_t particles_max = 0;
  std::uint64_t moved = 0;  // particles that changed rank (all ranks)
  double seconds = 0.0;
};

/// Owns the decomposition of a run and the policy of rebalancing it (config::Domain).
class Balancer {
 public:
  Balancer(config::Domain policy, int ranks);

  /// Collective. After: every particle is on the rank that owns it under the current decomposition, which
  /// was recomputed from the particles' work (Field::work, or counts if no work was measured yet) when
  /// this is the first sync, the work imbalance exceeds the threshold, or rebalance_every steps passed.
  void sync(particles::ParticleSet& p, const parallel::Communicator& comm, std::int64_t step);

  [[nodiscard]] const SyncStats& stats() const { return stats_; }
  [[nodiscard]] const Decomposition& decomposition() const { return decomposition_; }
  [[nodiscard]] std::int64_t last_rebalance() const { return last_rebalance_; }
  /// Restores the state saved with a checkpoint (same rank count only).
  void restore(Decomposition d, std::int64_t last_rebalance);

 private:
  config::Domain policy_;
  Decomposition decomposition_;
  bool have_decomposition_ = false;
  std::int64_t last_rebalance_ = -1;
  SyncStats stats_;
};

}  // namespace gravel::domain

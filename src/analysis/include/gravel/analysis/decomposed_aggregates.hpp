// analysis: the aggregates of touching spheres (aggregates.hpp) found on the domain decomposition, so that
// no rank holds more than its share of the particles. The spheres are spread over the ranks by ORB
// (domain::Decomposition, whatever their order on entry: a file's rows or a run's domains); each rank
// links its own spheres and the ghosts within linking reach of them (domain::import_ghosts with
// Reach::spheres); the pieces of an aggregate that crosses ranks are joined through the ghosts' labels,
// gathered as label pairs (as many as the ghosts); each rank sums its part of every aggregate's moments
// (CentreSums, then SpreadSums about the combined centre), and the parts are gathered and added in rank
// order. Per rank: O(N/P) particles and ghosts, O(K) aggregate records.
//
// The records are the same bits on every rank; against another rank count they differ by the rounding of
// the partial sums' grouping (relative 1e-15 or so), never in membership, which depends on the
// pairwise distances alone.
#pragma once

#include <cstdint>
#include <vector>

#include "gravel/analysis/aggregates.hpp"
#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::analysis {

struct DecomposedAggregates {
  /// This rank's spheres after the redistribution (id, mass, radius, position, velocity, and spin if any
  /// rank has it).
  particles::ParticleSet local;
  std::vector<std::uint64_t> label;   // per row of `local`: the label of its aggregate (its lowest id)
  std::vector<Aggregate> aggregates;  // all of them, heaviest first, without members; on every rank
};

/// Collective over comm: the aggregates of every rank's spheres (ids unique over all ranks) with the
/// linking gap of find_aggregates.
[[nodiscard]] DecomposedAggregates find_aggregates(const particles::ParticleSet& local, double gap,
                                                   const parallel::Communicator& comm);

}  // namespace gravel::analysis

#include "gravel/domain/balancer.hpp"

#include "gravel/core/timer.hpp"

namespace gravel::domain {

Balancer::Balancer(config::Domain policy, int ranks) : policy_(policy), decomposition_(ranks) {}

void Balancer::restore(Decomposition d, std::int64_t last_rebalance) {
  decomposition_ = std::move(d);
  have_decomposition_ = true;
  last_rebalance_ = last_rebalance;
}

void Balancer::sync(particles::ParticleSet& p, const parallel::Communicator& comm, std::int64_t step) {
  Stopwatch clock;
  stats_ = {};
  if (comm.size() > 1) {
    double work = 0.0;
    if (p.has(particles::Field::work))
      for (double w : p.work) work += w;
    const double total = comm.sum(work);
    const double mean = total / comm.size();
    stats_.work_imbalance = mean > 0.0 ? comm.max(work) / mean - 1.0 : 0.0;
    const bool due_by_step = policy_.rebalance_every > 0 && step - last_rebalance_ >= policy_.rebalance_every;
    if (!have_decomposition_ || stats_.work_imbalance > policy_.rebalance_threshold || due_by_step) {
      // Before any force evaluation there is no measured work: balance the counts.
      const bool measured = p.has(particles::Field::work) && total > 0.0;
      decomposition_ = Decomposition::balance(
          p, measured ? std::span<const double>(p.work) : std::span<const double>(), comm);
      have_decomposition_ = true;
      last_rebalance_ = step;
      stats_.rebalanced = true;
    }
    stats_.moved = comm.sum(migrate(p, decomposition_, comm));
  }
  stats_.particles_min = comm.min<std::uint64_t>(p.size());
  stats_.particles_max = comm.max<std::uint64_t>(p.size());
  stats_.seconds = clock.seconds();
}

}  // namespace gravel::domain

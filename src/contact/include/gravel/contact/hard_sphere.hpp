// contact: hard spheres as a collision model of the run (PHYSICS.md §3) — the drift of each step finds
// and resolves its collisions (merge::drift_and_collide); between collisions the spheres feel no contact
// force. Nothing but the run's counts of merges and bounces lasts from one step to the next. On several
// ranks each one resolves the collisions of all spheres, the same bits on any rank count.
#pragma once

#include <cstdint>
#include <vector>

#include "gravel/contact/collisions.hpp"
#include "gravel/merge/collide.hpp"

namespace gravel::contact {

/// What the last step's collisions did.
struct HardSphereCounts {
  std::uint64_t merges = 0, bounces = 0;  // this step
  double energy_taken = 0.0;              // J, from kinetic + potential energy, as the leapfrog counts it
  std::uint64_t pushed_apart = 0;         // overlapping pairs moved apart before the drift
};

class HardSphere final : public Collisions {
 public:
  /// G: for the escape speed and the spin check. On several ranks every rank resolves all collisions
  /// (replicated_drift.hpp); `comm` must outlive the model.
  HardSphere(const config::HardSphere& config, double G, const parallel::Communicator& comm);

  [[nodiscard]] std::vector<particles::Field> fields() const override { return {particles::Field::spin}; }
  [[nodiscard]] double choose_step(double dt, bool, std::optional<double>,
                                   const std::string&) const override {
    return dt;
  }
  [[nodiscard]] std::string describe_step(double) const override { return {}; }
  /// Half kick, then the drift with its collisions.
  void kick_drift(particles::ParticleSet& p, double dt, const parallel::Communicator& comm) override;
  [[nodiscard]] bool sync_due(const particles::ParticleSet&, double, const parallel::Communicator&) override {
    return true;
  }
  void before_sync() override {}
  void after_sync(particles::ParticleSet&, double, const parallel::Communicator&,
                  const SortParticles&) override {}
  /// No force between collisions: zero accelerations (and spin rates, if the particles carry them).
  void set_forces(particles::ParticleSet& p, double dt, const parallel::Communicator& comm) override;
  /// Says on stderr (rank 0) how many overlapping pairs the step pushed apart, if any.
  void check(std::int64_t step, double time) override;
  /// What the particles' kinetic and potential energy lost in the step's collisions (the merged bodies'
  /// internal energy and heat), as the leapfrog counts it (merge/merge_ledger.hpp).
  [[nodiscard]] CollisionTally tally() const override { return {counts_.energy_taken, 0.0, {}}; }
  /// merges and bounces since the run began (restarts included).
  [[nodiscard]] std::vector<Counter> counters() const override {
    return {{"merges", merges_total_}, {"bounces", bounces_total_}};
  }
  /// The step's merges for merges.csv.
  [[nodiscard]] EventLog take_events(std::int64_t step, double time) override;
  /// The run totals of merges and bounces.
  [[nodiscard]] std::vector<io::NamedArray> checkpoint_arrays() override;
  void restore(const std::vector<io::NamedArray>& extras, const std::string& path) override;

  [[nodiscard]] const HardSphereCounts& counts() const { return counts_; }
  /// The collisions of the last step, in the order resolved.
  [[nodiscard]] const std::vector<merge::CollisionEvent>& events() const { return events_; }

 private:
  const parallel::Communicator* comm_;
  merge::CollideParams params_;
  HardSphereCounts counts_;
  std::uint64_t merges_total_ = 0, bounces_total_ = 0;
  std::vector<merge::CollisionEvent> events_;
};

}  // namespace gravel::contact

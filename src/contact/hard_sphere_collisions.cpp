#include "gravel/contact/hard_sphere.hpp"

#include <cstdio>

#include "gravel/core/error.hpp"
#include "gravel/integrate/leapfrog.hpp"

namespace gravel::contact {

HardSphere::HardSphere(const config::HardSphere& c, double G, const parallel::Communicator& comm) {
  if (comm.size() > 1)
    throw ConfigError(
        "contacts.model = \"hard_sphere\" runs on one MPI rank so far (collisions across rank boundaries "
        "are not done yet); run it with mpirun -np 1.");
  params_.outcomes.merge = c.merge;
  params_.outcomes.bounce = c.bounce;
  params_.outcomes.merge_limit = c.merge_limit;
  params_.outcomes.spin_check = c.spin_check;
  params_.outcomes.density = c.merge_density.value_or(0.0);
  params_.restitution = {c.eps_n, c.eps_t};
  params_.overlap = c.merge_overlaps ? merge::OverlapPolicy::merge : merge::OverlapPolicy::error;
  params_.G = G;
  params_.max_bounces_per_step = c.max_bounces_per_step;
}

void HardSphere::kick_drift(particles::ParticleSet& p, double dt, const parallel::Communicator&) {
  integrate::kick(p, 0.5 * dt);
  merge::CollideReport report = merge::drift_and_collide(p, dt, params_);
  counts_ = {report.merges, report.bounces, report.dissipated, report.potential_change};
  merges_total_ += report.merges;
  bounces_total_ += report.bounces;
  events_ = std::move(report.events);
}

void HardSphere::set_forces(particles::ParticleSet& p, double, const parallel::Communicator&) {
  for (auto& a : p.acceleration) a.setZero();
  if (p.has(particles::Field::spin_rate))
    for (auto& w : p.spin_rate) w.setZero();
}

EventLog HardSphere::take_events(std::int64_t step, double time) {
  EventLog log{"merges.csv",
               "step,time_s,id,absorbed_id,mass_kg,absorbed_mass_kg,speed_m_s,escape_speed_m_s,"
               "speed_over_escape,outcome",
               {}};
  for (const merge::CollisionEvent& e : events_) {
    if (e.outcome != merge::Outcome::merge) continue;
    char row[320];
    std::snprintf(row, sizeof row, "%lld,%.17g,%llu,%llu,%.17g,%.17g,%.6e,%.6e,%.6e,%s",
                  static_cast<long long>(step), time + e.time, static_cast<unsigned long long>(e.id_a),
                  static_cast<unsigned long long>(e.id_b), e.mass_a, e.mass_b, e.speed, e.escape_speed,
                  e.escape_speed > 0.0 ? e.speed / e.escape_speed : 0.0,
                  e.overlapped ? "merge (overlap)" : "merge");
    log.rows.emplace_back(row);
  }
  events_.clear();
  return log;
}

namespace {
constexpr const char* kTotals = "hard_sphere_totals";  // merges, bounces
}  // namespace

std::vector<io::NamedArray> HardSphere::checkpoint_arrays() {
  // One row: hard spheres run on one rank.
  return {io::NamedArray{kTotals, "", 2, std::vector<std::uint64_t>{merges_total_, bounces_total_}}};
}

void HardSphere::restore(const std::vector<io::NamedArray>& extras, const std::string& path) {
  for (const auto& e : extras) {
    if (e.name != kTotals) continue;
    const auto* v = std::get_if<std::vector<std::uint64_t>>(&e.values);
    if (v == nullptr || v->size() != 2)
      throw IoError(path + ": " + kTotals + " must hold two counts (merges, bounces).");
    merges_total_ = (*v)[0], bounces_total_ = (*v)[1];
  }
}

}  // namespace gravel::contact

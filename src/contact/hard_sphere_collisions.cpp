#include "gravel/contact/hard_sphere.hpp"

#include <cstdio>
#include <span>

#include "gravel/core/error.hpp"
#include "gravel/integrate/leapfrog.hpp"
#include "replicated_drift.hpp"

namespace gravel::contact {

HardSphere::HardSphere(const config::HardSphere& c, double G, const parallel::Communicator& comm)
    : comm_(&comm) {
  params_.outcomes.merge = c.merge;
  params_.outcomes.bounce = c.bounce;
  params_.outcomes.merge_limit = c.merge_limit;
  params_.outcomes.spin_check = c.spin_check;
  params_.outcomes.density = c.merge_density.value_or(0.0);
  params_.restitution = {c.eps_n, c.eps_t};
  params_.elastic_below_escape = c.elastic_below;
  params_.overlap = c.overlap == config::HardSphere::Overlap::merge        ? merge::OverlapPolicy::merge
                    : c.overlap == config::HardSphere::Overlap::push_apart ? merge::OverlapPolicy::push_apart
                                                                           : merge::OverlapPolicy::error;
  params_.G = G;
  params_.max_bounces_per_step = c.max_bounces_per_step;
}

void HardSphere::kick_drift(particles::ParticleSet& p, double dt, const parallel::Communicator& comm) {
  integrate::kick(p, 0.5 * dt);
  merge::CollideReport report = drift_everywhere(p, dt, params_, comm);
  counts_ = {report.merges, report.bounces, report.energy_taken, report.pushed_apart};
  merges_total_ += report.merges;
  bounces_total_ += report.bounces;
  events_ = std::move(report.events);
}

void HardSphere::check(std::int64_t step, double time) {
  if (counts_.pushed_apart == 0 || !comm_->is_root()) return;
  std::fprintf(stderr,
               "step %lld, t = %.6g s: %llu overlapping pairs of hard spheres pushed apart to touching "
               "(contacts.hard_sphere.overlap = \"push_apart\").\n",
               static_cast<long long>(step), time, static_cast<unsigned long long>(counts_.pushed_apart));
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
  // The totals are the same on every rank: rank 0 writes them, as one row.
  std::vector<std::uint64_t> row;
  if (comm_->is_root()) row = {merges_total_, bounces_total_};
  return {io::NamedArray{kTotals, "", 2, std::move(row)}};
}

void HardSphere::restore(const std::vector<io::NamedArray>& extras, const std::string& path) {
  // The one row reaches one rank, whichever the rank count of the restart makes it: share it.
  std::uint64_t totals[2] = {0, 0};
  std::uint64_t rows = 0;
  for (const auto& e : extras) {
    if (e.name != kTotals) continue;
    const auto* v = std::get_if<std::vector<std::uint64_t>>(&e.values);
    if (v == nullptr || v->size() % 2 != 0)
      throw IoError(path + ": " + kTotals + " must hold two counts (merges, bounces).");
    rows += v->size() / 2;
    if (!v->empty()) totals[0] = (*v)[0], totals[1] = (*v)[1];
  }
  if (comm_->sum(rows) > 1) throw IoError(path + ": " + kTotals + " must be one row (merges, bounces).");
  comm_->max_in_place(std::span<std::uint64_t>(totals));
  merges_total_ = totals[0], bounces_total_ = totals[1];
}

}  // namespace gravel::contact

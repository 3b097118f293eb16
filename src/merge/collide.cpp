// merge::drift_and_collide — an event queue over one drift. Every body moves as x(s) = x0 + v s for s in
// [0, dt]; a collision at s = t changes the velocities of its bodies and moves their x0 back along the new
// velocity (x0 = x(t) - t v, pkdgrav's "back-drift"), so that one rule still gives every body's path.
#include "gravel/merge/collide.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <queue>
#include <span>
#include <string>
#include <vector>

#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/core/timer.hpp"
#include "merge_ledger.hpp"
#include "push_apart.hpp"
#include "sphere_grid.hpp"

namespace gravel::merge {
namespace {

using particles::Field;
using particles::ParticleSet;

struct Event {
  double time;
  std::uint64_t id_lo, id_hi;  // the order of simultaneous events: by ids, never by rows
  std::uint32_t i, j;
  std::uint32_t version_i, version_j;  // the bodies' versions when the event was predicted

  bool operator>(const Event& o) const {
    if (time != o.time) return time > o.time;
    if (id_lo != o.id_lo) return id_lo > o.id_lo;
    return id_hi > o.id_hi;
  }
};

class Drift {
 public:
  Drift(ParticleSet& p, double dt, const CollideParams& params)
      : p_(p),
        dt_(dt),
        params_(params),
        version_(p.size(), 0),
        bounces_(p.size(), 0),
        last_partner_(p.size(), kNone),
        alive_(p.size(), 1),
        grid_(p.size(), base_cell(p, dt), detail::lowest_corner(p.position)) {
    if (params.outcomes.merge || params.overlap == OverlapPolicy::merge) ledger_.emplace(p, dt, params.G);
  }

  CollideReport run() {
    Stopwatch clock;
    const auto n = static_cast<std::uint32_t>(p_.size());
    for (std::uint32_t i = 0; i < n; ++i) insert(i, 0.0);
    for (std::uint32_t i = 0; i < n; ++i) predict(i, 0.0, /*initial=*/true);
    report_.search_seconds = clock.seconds();
    clock.reset();
    while (!queue_.empty()) {
      const Event e = queue_.top();
      queue_.pop();
      if (!alive_[e.i] || !alive_[e.j] || version_[e.i] != e.version_i || version_[e.j] != e.version_j)
        continue;  // one of the bodies has collided since the event was predicted
      resolve(e);
    }
    for (std::uint32_t i = 0; i < n; ++i)
      if (alive_[i]) p_.position[i] += dt_ * p_.velocity[i];
    report_.resolve_seconds = clock.seconds();
    clock.reset();
    report_.energy_taken = report_.bounce_dissipated + (ledger_ ? ledger_->energy_taken(p_, alive_) : 0.0);
    report_.ledger_seconds = clock.seconds();
    clock.reset();
    std::vector<std::size_t> keep;
    keep.reserve(p_.size());
    for (std::uint32_t i = 0; i < n; ++i)
      if (alive_[i]) keep.push_back(i);
    if (keep.size() != p_.size()) p_.permute(std::span<const std::size_t>(keep));
    report_.resolve_seconds += clock.seconds();
    return std::move(report_);
  }

 private:
  static constexpr std::uint32_t kNone = 0xffffffffu;

  /// Closer than contact by more than round-off: two spheres moved to contact by time_of_impact touch to
  /// about 1e-16 of their distance, and must not count as overlapping.
  static bool overlap(const Vec3& r, double contact) {
    return r.squaredNorm() < contact * contact * (1.0 - 1e-10);
  }

  /// Body i's swept ball over [from, dt]: every point of its path in that interval is inside.
  void insert(std::uint32_t i, double from) {
    const double half = 0.5 * (dt_ - from);
    const Vec3 centre = p_.position[i] + (from + half) * p_.velocity[i];
    grid_.insert(i, centre, p_.radius[i] + half * p_.velocity[i].norm());
  }

  /// Events of body i with every body whose path may meet i's after time `from`.
  void predict(std::uint32_t i, double from, bool initial) {
    const double half = 0.5 * (dt_ - from);
    const Vec3 centre = p_.position[i] + (from + half) * p_.velocity[i];
    const double reach = p_.radius[i] + half * p_.velocity[i].norm();
    candidates_.clear();
    grid_.for_each_candidate(centre, reach, [&](std::uint32_t j) {
      if (j != i) candidates_.push_back(j);
    });
    std::sort(candidates_.begin(), candidates_.end());
    candidates_.erase(std::unique(candidates_.begin(), candidates_.end()), candidates_.end());
    for (const std::uint32_t j : candidates_) {
      if (initial && j < i) continue;                                // the first pass lists each pair once
      if (last_partner_[i] == j && last_partner_[j] == i) continue;  // round-off "ghost" collisions
      const Vec3 r = (p_.position[j] + from * p_.velocity[j]) - (p_.position[i] + from * p_.velocity[i]);
      const Vec3 v = p_.velocity[j] - p_.velocity[i];
      const double contact = p_.radius[i] + p_.radius[j];
      // Spheres that overlap: given so at the start (an error, or merged under the merge policy), or a
      // merge's product that has grown into a neighbour, which it takes in at once.
      const bool overlapping = overlap(r, contact);
      if (overlapping && initial) overlap_at_start(i, j);
      const double t = overlapping ? from : from + time_of_impact(r, v, contact);
      if (!(t <= dt_)) continue;
      const bool i_low = p_.id[i] < p_.id[j];
      queue_.push(
          {t, i_low ? p_.id[i] : p_.id[j], i_low ? p_.id[j] : p_.id[i], i, j, version_[i], version_[j]});
    }
  }

  void overlap_at_start(std::uint32_t i, std::uint32_t j) const {
    if (params_.overlap == OverlapPolicy::merge) return;  // merged by an event at t = 0
    const double d = (p_.position[j] - p_.position[i]).norm();
    throw PhysicsError("hard spheres: particles " + std::to_string(p_.id[i]) + " and " +
                       std::to_string(p_.id[j]) + " overlap at the start of a step (distance " +
                       format_sig(d) + " m, radii " + format_sig(p_.radius[i]) + " and " +
                       format_sig(p_.radius[j]) +
                       " m); set contacts.hard_sphere.overlap = \"merge\" or \"push_apart\", or start from "
                       "spheres apart.");
  }

  void resolve(const Event& e) {
    const std::uint32_t lo = p_.id[e.i] < p_.id[e.j] ? e.i : e.j, hi = lo == e.i ? e.j : e.i;
    const double t = e.time;
    Body a = body_at(lo, t), b = body_at(hi, t);
    const double energy_before = kinetic_energy_at(a, t) + kinetic_energy_at(b, t);
    // Overlapping spheres merge whatever the rule: a bounce needs a contact point, and an overlap here
    // was either given at the start (merge policy) or made by a merge's growth.
    const bool overlapped = overlap(b.position - a.position, a.radius + b.radius);
    Decision d = decide(a, b, params_.outcomes, params_.G);
    if (overlapped) d.outcome = Outcome::merge;
    CollisionEvent out{t, p_.id[lo], p_.id[hi], a.mass, b.mass, d.speed, d.escape_speed, d.outcome};
    out.overlapped = overlapped && d.outcome == Outcome::merge;
    grid_.remove(lo);
    grid_.remove(hi);
    if (d.outcome == Outcome::merge) {
      const Body m = merge_pair(a, b, params_.outcomes.density);
      out.dissipated = energy_before - kinetic_energy_at(m, t);
      if (ledger_) ledger_->merge(p_, lo, hi, m);
      if (p_.has(Field::color) && b.mass > a.mass) p_.color[lo] = p_.color[hi];
      set_from(lo, m, t);
      alive_[hi] = 0;
      ++report_.merges;
    } else {
      Restitution restitution = params_.restitution;
      restitution.elastic_below = params_.elastic_below_escape * d.escape_speed;
      bounce(a, b, restitution);
      out.dissipated = energy_before - kinetic_energy_at(a, t) - kinetic_energy_at(b, t);
      if (ledger_) ledger_->bounce(p_, lo, hi, a, b, t, out.dissipated);
      set_from(lo, a, t);
      set_from(hi, b, t);
      last_partner_[lo] = hi, last_partner_[hi] = lo;
      for (const std::uint32_t k : {lo, hi}) {
        if (++bounces_[k] > params_.max_bounces_per_step)
          throw PhysicsError("hard spheres: particle " + std::to_string(p_.id[k]) + " bounced more than " +
                             std::to_string(params_.max_bounces_per_step) +
                             " times in one step (contacts.hard_sphere.max_bounces_per_step); a clump is "
                             "collapsing on itself: take a smaller run.dt or allow merging.");
      }
      insert(hi, t);
      ++report_.bounces;
      if (!ledger_) report_.bounce_dissipated += out.dissipated;
    }
    insert(lo, t);
    report_.dissipated += out.dissipated;
    report_.events.push_back(out);
    predict(lo, t, false);
    if (alive_[hi]) predict(hi, t, false);
  }

  /// A body's kinetic energy at time t of the drift in the leapfrog's velocity for that time: the drift
  /// velocity is the one of mid-step, and the step's accelerations (the opening kick's, held in the
  /// particles) carry it to t. The kinetic energy an event reports lost; the energy ledger counts merges
  /// at the step's start instead (merge_ledger.hpp).
  [[nodiscard]] double kinetic_energy_at(Body b, double t) const {
    b.velocity += (t - 0.5 * dt_) * b.acceleration;
    return kinetic_energy(b);
  }

  /// Body k as it is at time t of the drift.
  [[nodiscard]] Body body_at(std::uint32_t k, double t) const {
    Body b = body_of(p_, k);
    b.position += t * b.velocity;
    return b;
  }

  /// Body k becomes `b` (at time t), with its start moved back along its new velocity.
  void set_from(std::uint32_t k, Body b, double t) {
    b.position -= t * b.velocity;
    set_body(p_, k, b);
    ++version_[k];
    last_partner_[k] = kNone;
  }

  static double base_cell(const ParticleSet& p, double dt) {
    std::vector<double> reach(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) reach[i] = p.radius[i] + 0.5 * dt * p.velocity[i].norm();
    return detail::median_cell(std::move(reach));
  }

  ParticleSet& p_;
  double dt_;
  const CollideParams& params_;
  std::vector<std::uint32_t> version_;
  std::vector<std::int64_t> bounces_;
  std::vector<std::uint32_t> last_partner_;
  std::vector<std::uint8_t> alive_;
  detail::SphereGrid grid_;
  std::optional<detail::MergeLedger> ledger_;  // when merges may happen
  std::vector<std::uint32_t> candidates_;
  std::priority_queue<Event, std::vector<Event>, std::greater<>> queue_;
  CollideReport report_;
};

}  // namespace

CollideReport drift_and_collide(particles::ParticleSet& p, double dt, const CollideParams& params) {
  p.require(Field::spin);
  const std::size_t pushed = params.overlap == OverlapPolicy::push_apart ? detail::push_apart(p) : 0;
  CollideReport report = Drift(p, dt, params).run();
  report.pushed_apart = pushed;
  return report;
}

}  // namespace gravel::merge

// Ssdem: the step's totals over all ranks, and the guard rails that stop a run (PHYSICS.md §2.7).
#include <array>
#include <cstdio>
#include <span>
#include <string>

#include "gravel/contact/ssdem.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"

namespace gravel::contact {
namespace {

std::string partner(std::uint64_t id) {
  const std::uint64_t k = boundary_id(0) - id;
  if (k < (std::uint64_t{1} << 32))
    return "boundary " + std::to_string(k) + " (walls first, then fixed spheres)";
  return "particle " + std::to_string(id);
}

/// The pair behind a worst value, from the rank that found it, on every rank.
Worst agree(const Worst& mine, double global_value, const parallel::Communicator& comm) {
  if (comm.size() == 1) return mine;
  Worst w;
  w.value = global_value;
  const int owner = comm.min(mine.value == global_value ? comm.rank() : comm.size());
  std::vector<std::uint64_t> ids = {mine.id_a, mine.id_b};
  std::vector<double> detail = {mine.detail};
  comm.broadcast(ids, owner);
  comm.broadcast(detail, owner);
  w.id_a = ids[0], w.id_b = ids[1], w.detail = detail[0];
  return w;
}

}  // namespace

void Ssdem::collect_stats(const parallel::Communicator& comm) {
  // Two reductions a step (each a wait for the slowest rank): the counts ride with the energies, exact
  // as doubles below 2^53.
  std::array<double, 4> sums = {static_cast<double>(pairs_.owned() + boundaries_.contacts().size()),
                                static_cast<double>(step_.touching), step_.dissipated, step_.stored};
  comm.sum_in_place(std::span<double>(sums));
  stats_.candidates = static_cast<std::uint64_t>(sums[0]);
  stats_.touching = static_cast<std::uint64_t>(sums[1]);
  stats_.dissipated = sums[2], stats_.stored = sums[3];
  std::array<double, 3> worst = {step_.overlap.value, step_.tunnel.value, step_.approach.value};
  comm.max_in_place(std::span<double>(worst));
  // Who it was is only worth a message when a warning or an error will name it.
  stats_.overlap =
      worst[0] > kOverlapWarning ? agree(step_.overlap, worst[0], comm) : Worst{worst[0], 0, 0, 0.0};
  stats_.tunnel = worst[1] > 0.0 ? agree(step_.tunnel, worst[1], comm) : Worst{};
  const bool too_fast = config_.max_speed && worst[2] > *config_.max_speed;
  stats_.approach = too_fast ? agree(step_.approach, worst[2], comm) : Worst{worst[2], 0, 0, worst[2]};
}

void Ssdem::check_guards(std::int64_t step, double time) const {
  char head[96];
  std::snprintf(head, sizeof head, "step %lld, t = %.6g s: ", static_cast<long long>(step), time);
  char allowed[160];
  std::snprintf(allowed, sizeof allowed, " (the contact duration is %.3g s; k_n = %.4g N/m)",
                scales_.duration, scales_.k_n);
  if (stats_.tunnel.value > 0.0) {
    char body[256];
    std::snprintf(
        body, sizeof body,
        " approach each other by %.3g m in one step, %.0f %% of their radii's sum: "
        "they could pass through each other. The run stopped; use a smaller run.dt or a stiffer k_n",
        stats_.tunnel.detail, 100.0 * stats_.tunnel.value);
    throw PhysicsError(std::string(head) + partner(stats_.tunnel.id_a) + " and " +
                       partner(stats_.tunnel.id_b) + body + allowed + ".");
  }
  if (stats_.overlap.value > kOverlapError) {
    char body[256];
    std::snprintf(body, sizeof body,
                  " overlap by %.3g m, %.0f %% of the smaller radius (the limit is %.0f %%). "
                  "The run stopped; the contacts are too soft for these speeds: raise k_n (or max_speed), or "
                  "check the initial conditions",
                  stats_.overlap.detail, 100.0 * stats_.overlap.value, 100.0 * kOverlapError);
    throw PhysicsError(std::string(head) + partner(stats_.overlap.id_a) + " and " +
                       partner(stats_.overlap.id_b) + body + allowed + ".");
  }
}

void Ssdem::watch(std::int64_t step, double time) {
  for (Seen* seen : {&interval_overlap_, &run_overlap_}) seen->offer(stats_.overlap, step, time);
  for (Seen* seen : {&interval_approach_, &run_approach_}) seen->offer(stats_.approach, step, time);
}

namespace {

std::string when(std::int64_t step, double time) {
  char text[80];
  std::snprintf(text, sizeof text, "step %lld, t = %.6g s", static_cast<long long>(step), time);
  return text;
}

}  // namespace

GuardReport Ssdem::take_guard_report() {
  GuardReport r;
  char text[512];
  const Seen& o = interval_overlap_;
  if (o.worst.value > kOverlapWarning) {
    const bool loud = o.worst.value > kOverlapLoud;
    std::snprintf(text, sizeof text,
                  "%s: %s and %s overlapped by %.3g m, %.1f %% of the smaller radius (above %.0f %%%s)",
                  when(o.step, o.time).c_str(), partner(o.worst.id_a).c_str(), partner(o.worst.id_b).c_str(),
                  o.worst.detail, 100.0 * o.worst.value, 100.0 * (loud ? kOverlapLoud : kOverlapWarning),
                  loud ? "; the run stops above 50 %: the contacts are too soft for these speeds, raise "
                         "max_speed or k_n, or lower max_overlap"
                       : "");
    r.warnings.emplace_back(text);
  }
  const Seen& a = interval_approach_;
  if (config_.max_speed && a.worst.value > *config_.max_speed) {
    const double times = a.worst.value / *config_.max_speed;
    std::snprintf(
        text, sizeof text,
        "%s: %s and %s began a contact at %.3g m/s along their line of centres, %.1f x the max_speed "
        "of %.3g m/s that k_n was derived from (its overlap can reach %.1f x max_overlap = %.1f %%)",
        when(a.step, a.time).c_str(), partner(a.worst.id_a).c_str(), partner(a.worst.id_b).c_str(),
        a.worst.value, times, *config_.max_speed, times, 100.0 * times * config_.max_overlap);
    r.warnings.emplace_back(text);
  }
  r.gauges = {{"largest_overlap", o.worst.value}, {"largest_approach_m_s", a.worst.value}};
  interval_overlap_ = Seen{}, interval_approach_ = Seen{};
  return r;
}

std::string Ssdem::guard_summary() const {
  char text[512];
  const Seen &o = run_overlap_, &a = run_approach_;
  std::string overlap = "largest overlap " + format_sig(100.0 * o.worst.value) + " % of the smaller radius";
  if (o.worst.value > kOverlapWarning)
    overlap +=
        " (" + partner(o.worst.id_a) + " and " + partner(o.worst.id_b) + ", " + when(o.step, o.time) + ")";
  std::string speed = "fastest contact start " + format_sig(a.worst.value) + " m/s";
  if (config_.max_speed) {
    std::snprintf(text, sizeof text, " (%.2f x max_speed", a.worst.value / *config_.max_speed);
    speed += text;
    if (a.worst.value > *config_.max_speed)
      speed += "; " + partner(a.worst.id_a) + " and " + partner(a.worst.id_b) + ", " + when(a.step, a.time);
    speed += ")";
  }
  return "contact guards over the run: " + overlap + "; " + speed;
}

}  // namespace gravel::contact

// Ssdem: the step's totals over all ranks, and the guard rails that stop a run (PHYSICS.md §2.7).
#include <cstdio>
#include <string>

#include "gravel/contact/ssdem.hpp"
#include "gravel/core/error.hpp"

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
  stats_.candidates = comm.sum<std::uint64_t>(pairs_.owned() + boundaries_.contacts().size());
  stats_.touching = comm.sum<std::uint64_t>(step_.touching);
  std::vector<double> sums = {step_.dissipated, step_.stored};
  comm.sum_in_place(std::span<double>(sums));
  stats_.dissipated = sums[0], stats_.stored = sums[1];
  std::vector<double> worst = {step_.overlap.value, step_.tunnel.value};
  comm.max_in_place(std::span<double>(worst));
  // Who it was is only worth a message when a warning or an error will name it.
  stats_.overlap =
      worst[0] > kOverlapWarning ? agree(step_.overlap, worst[0], comm) : Worst{worst[0], 0, 0, 0.0};
  stats_.tunnel = worst[1] > 0.0 ? agree(step_.tunnel, worst[1], comm) : Worst{};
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

}  // namespace gravel::contact

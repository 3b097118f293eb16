#include "gravel/analysis/finite_check.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <span>
#include <string>

#include "gravel/core/error.hpp"

namespace gravel::analysis {
namespace {

bool finite(const Vec3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

std::string describe(const Vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%g, %g, %g)", v.x(), v.y(), v.z());
  return buf;
}

/// False if a value of these columns is NaN or infinite, and (rarely) if their sum overflows: a NaN or an
/// infinity anywhere makes the sum non-finite. Eight sums, so that the adds do not wait on each other;
/// the particle-by-particle scan then runs only when something is wrong.
bool all_finite(std::span<const std::vector<Vec3>* const> columns) {
  double sum[8] = {};
  for (const std::vector<Vec3>* column : columns) {
    const double* x = column->data()->data();
    const std::size_t n = 3 * column->size();
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8)
      for (int l = 0; l < 8; ++l) sum[l] += x[i + l];
    for (; i < n; ++i) sum[0] += x[i];
  }
  double total = 0.0;
  for (double s : sum) total += s;
  return std::isfinite(total);
}

}  // namespace

void require_finite(const particles::ParticleSet& p, const parallel::Communicator& comm, std::int64_t step,
                    double time) {
  constexpr std::uint64_t none = std::numeric_limits<std::uint64_t>::max();
  std::uint64_t bad_id = none;
  std::string what;
  const bool spins = p.has(particles::Field::spin);
  const std::vector<Vec3>* columns[4] = {&p.position, &p.velocity, &p.acceleration, &p.spin};
  const bool clean = all_finite(std::span(columns, spins ? 4 : 3));
  for (std::size_t i = 0; i < (clean ? 0 : p.size()); ++i) {
    const char* field = nullptr;
    const Vec3* value = nullptr;
    if (!finite(p.position[i]))
      field = "position", value = &p.position[i];
    else if (!finite(p.velocity[i]))
      field = "velocity", value = &p.velocity[i];
    else if (!finite(p.acceleration[i]))
      field = "acceleration", value = &p.acceleration[i];
    else if (spins && !finite(p.spin[i]))
      field = "spin", value = &p.spin[i];
    if (field && p.id[i] < bad_id) {
      bad_id = p.id[i];
      what = std::string(field) + " " + describe(*value);
    }
  }
  const std::uint64_t worst = comm.min(bad_id);
  if (worst == none) return;
  // The owner of the lowest bad id tells everyone what it found.
  const int owner = comm.min(bad_id == worst ? comm.rank() : comm.size());
  comm.broadcast(what, owner);
  char head[128];
  std::snprintf(head, sizeof head, "step %lld, t = %.6g s: particle %llu has a non-finite ",
                static_cast<long long>(step), time, static_cast<unsigned long long>(worst));
  throw PhysicsError(std::string(head) + what +
                     "; the run stopped (try a smaller run.dt, or check the initial conditions).");
}

}  // namespace gravel::analysis

#include "gravel/analysis/finite_check.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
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

}  // namespace

void require_finite(const particles::ParticleSet& p, const parallel::Communicator& comm, std::int64_t step,
                    double time) {
  constexpr std::uint64_t none = std::numeric_limits<std::uint64_t>::max();
  std::uint64_t bad_id = none;
  std::string what;
  const bool spins = p.has(particles::Field::spin);
  for (std::size_t i = 0; i < p.size(); ++i) {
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

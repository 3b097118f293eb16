#include "gravel/integrate/kick_drift.hpp"

#include <algorithm>
#include <cstddef>

#include "gravel/integrate/leapfrog.hpp"

namespace gravel::integrate {
namespace {

// Below this many bodies one thread is quicker than waking the others.
constexpr std::size_t kThreadedBodies = 20000;

}  // namespace

void kick_drift(particles::ParticleSet& p, double h, double dt, DriftWatch* watch) {
  if (watch == nullptr) {
    kick(p, h);
    drift(p, dt);
    return;
  }
  const std::size_t n = p.size();
  const std::size_t blocks = (n + kDriftBlock - 1) / kDriftBlock;
  const bool spins = p.has(particles::Field::spin) && p.has(particles::Field::spin_rate);
  const std::span<const std::uint32_t> rows = watch->rows();
  // Plain pointers: through the members, every store into a particle would make the compiler load them
  // again (they might alias).
  Vec3* __restrict x = p.position.data();
  Vec3* __restrict v = p.velocity.data();
  Vec3* __restrict w = spins ? p.spin.data() : nullptr;
  const Vec3* __restrict a = p.acceleration.data();
  const Vec3* __restrict dw = spins ? p.spin_rate.data() : nullptr;
  const std::uint32_t* row = rows.empty() ? nullptr : rows.data();
  watch->begin(blocks, h, dt);
  const auto n_blocks = static_cast<std::ptrdiff_t>(blocks);
  // Element by element as kick and drift: the same bits, whatever the thread count.
#pragma omp parallel for schedule(static) if (n > kThreadedBodies)
  for (std::ptrdiff_t b = 0; b < n_blocks; ++b) {
    const std::size_t first = static_cast<std::size_t>(b) * kDriftBlock;
    const std::size_t end = std::min(n, first + kDriftBlock);
    for (std::size_t k = first; k < end; ++k) {
      const std::size_t r = row != nullptr ? row[k] : k;
      if (spins) w[r] += h * dw[r];
      v[r] += h * a[r];
      x[r] += dt * v[r];
    }
    watch->seen(static_cast<std::size_t>(b), first, end, p);
  }
  watch->end();
}

}  // namespace gravel::integrate

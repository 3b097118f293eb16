// Ssdem::evaluate — the pair loop (the law, templated on its slots), the sums per body, the reverse step
// for ghosts, and the guards.
#include <algorithm>
#include <cmath>
#include <omp.h>

#include "gravel/contact/ssdem.hpp"
#include "gravel/core/timer.hpp"
#include "pair_kernel.hpp"

namespace gravel::contact {
namespace {

/// The largest value of some per-pair measure and the pair that has it (ties: the smaller ids), so the
/// result does not depend on the thread count.
struct Extreme {
  double value = 0.0;
  std::uint64_t id_a = 0, id_b = 0;
  double detail = 0.0;
  void offer(double v, std::uint64_t a, std::uint64_t b, double d) {
    if (v > value || (v == value && v > 0.0 && (a < id_a || (a == id_a && b < id_b)))) *this = {v, a, b, d};
  }
  void merge(const Extreme& o) { offer(o.value, o.id_a, o.id_b, o.detail); }
};

// A pair closing by more than this fraction of R_a + R_b in one step could pass through its partner.
constexpr double kTunnelFraction = 0.25;
constexpr std::uint32_t kNoSlot = 0xffffffffu;

}  // namespace

void Ssdem::pair_pass(double dt) {
  const auto& state = bodies_.state;
  const auto& id = bodies_.id;
  ContactArrays& P = pairs_.contacts();
  const std::size_t n_pairs = P.size();
  in_contact_.resize(n_pairs);
  Extreme overlap, tunnel;

  // 1. Which candidates touch; and whether any pair closes so fast that it could pass through. That needs
  // |v_a - v_b| dt > f (R_a + R_b), so at least one body with |v| dt > f R: without one, no pair is checked.
  fast_.resize(state.size());
  int any_fast = 0;
  for (std::size_t k = 0; k < state.size(); ++k) {
    const double reach = kTunnelFraction * state[k].radius;
    fast_[k] = state[k].velocity.squaredNorm() * dt * dt > reach * reach;
    any_fast |= fast_[k];
  }
  const double* flat = reinterpret_cast<const double*>(state.data());
  const std::uint32_t* pa = P.a.data();
  const std::uint32_t* pb = P.b.data();
  std::uint8_t* touches = in_contact_.data();
#pragma omp parallel
  {
#pragma omp for schedule(static) nowait
    for (std::size_t k = 0; k < n_pairs; ++k) {
      const double* A = flat + 14 * static_cast<std::size_t>(pa[k]);
      const double* B = flat + 14 * static_cast<std::size_t>(pb[k]);
      const double dx = B[0] - A[0], dy = B[1] - A[1], dz = B[2] - A[2], sum = A[3] + B[3];
      touches[k] = dx * dx + dy * dy + dz * dz < sum * sum;
    }
    if (any_fast) {
      Extreme my_tunnel;
#pragma omp for schedule(static) nowait
      for (std::size_t k = 0; k < n_pairs; ++k) {
        if (!fast_[pa[k]] && !fast_[pb[k]]) continue;
        const BodyState& A = state[pa[k]];
        const BodyState& B = state[pb[k]];
        const Vec3 dx = B.position - A.position;
        const double d2 = dx.squaredNorm(), sum = A.radius + B.radius;
        const double approach = -(B.velocity - A.velocity).dot(dx) * dt;  // closing distance * d
        if (approach > 0.0 && approach * approach > kTunnelFraction * kTunnelFraction * sum * sum * d2) {
          const double d = std::sqrt(d2), closing = approach / d;
          if (closing > d - sum) my_tunnel.offer(closing / sum, id[pa[k]], id[pb[k]], closing);
        }
      }
#pragma omp critical
      tunnel.merge(my_tunnel);
    }
  }

  // 2. The touching list; contacts that ended lose their history (what their friction springs held is
  // dissipated: the limits vanish with the normal force). In chunks of a fixed size, so that the list and
  // the sum of what ended are the same for any thread count: count, place, then fill.
  double dissipated = 0.0, stored = 0.0;
  touching_.resize(n_pairs);
  std::uint32_t* list = touching_.data();
  std::uint32_t* age = P.age.data();
  slot_.resize(n_pairs);
  std::uint32_t* slot = slot_.data();
  constexpr std::size_t kChunkPairs = 8192;
  const std::size_t n_chunks = (n_pairs + kChunkPairs - 1) / kChunkPairs;
  chunk_start_.assign(n_chunks + 1, 0);
  chunk_ended_.assign(n_chunks, 0.0);
  const auto chunks = static_cast<std::ptrdiff_t>(n_chunks);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t c = 0; c < chunks; ++c) {
    const std::size_t begin = static_cast<std::size_t>(c) * kChunkPairs, end = std::min(n_pairs, begin + kChunkPairs);
    std::size_t count = 0;
    double ended = 0.0;
    for (std::size_t k = begin; k < end; ++k) {
      count += touches[k];
      if (!touches[k] && age[k] > 0) {
        ended += P.energy(k);
        P.set_history(k, dem::History{});
      }
    }
    chunk_start_[c + 1] = count;
    chunk_ended_[c] = ended;
  }
  for (std::size_t c = 0; c < n_chunks; ++c) {
    chunk_start_[c + 1] += chunk_start_[c];
    if (dt > 0.0) dissipated += chunk_ended_[c];
  }
  const std::size_t n_touching = chunk_start_[n_chunks];
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t c = 0; c < chunks; ++c) {
    const std::size_t begin = static_cast<std::size_t>(c) * kChunkPairs, end = std::min(n_pairs, begin + kChunkPairs);
    std::size_t t = chunk_start_[c];
    for (std::size_t k = begin; k < end; ++k) {
      const std::uint32_t touch = touches[k];
      slot[k] = touch ? static_cast<std::uint32_t>(t) : kNoSlot;
      if (touch) list[t] = static_cast<std::uint32_t>(k);  // (a store past the chunk would race)
      t += touch;
      age[k] += touch;
    }
  }
  touching_.resize(n_touching);

  // 3. The law, vectorised over blocks of touching pairs.
  results_.resize(n_touching);
  TouchingResults& r = results_;
  const detail::KernelOutput out{r.fx.data(), r.fy.data(), r.fz.data(), r.tax.data(), r.tay.data(), r.taz.data(),
                                 r.tbx.data(), r.tby.data(), r.tbz.data(), r.dissipated.data(), r.stored.data(),
                                 r.overlap_ratio.data()};
  const detail::KernelLaw law = detail::flatten(law_, dt);
  const detail::PairKernel kernel = detail::best_pair_kernels().evaluate;
  constexpr std::size_t kChunk = 512;
#pragma omp parallel for schedule(static)
  for (std::size_t first = 0; first < n_touching; first += kChunk)
    kernel(law, flat, P, touching_.data(), first, std::min(n_touching, first + kChunk), out);

  // 4. Sums per body, each in pair order: the same bits for any thread count (one thread scatters in
  // pair order; several gather each body's pairs in the same order). And the deepest overlap (ties: the
  // first in pair order, which is fixed).
  Load* loads = loads_.data();
  std::size_t deepest = n_touching;
  double ratio = 0.0;
  if (omp_get_max_threads() > 1 && n_touching > 20000) {
    const std::uint32_t* offset = incidence_offset_.data();
    const std::uint32_t* incidence = incidence_.data();
    const auto n_bodies = static_cast<std::ptrdiff_t>(loads_.size());
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t i = 0; i < n_bodies; ++i) {
      Load sum;
      for (std::uint32_t e = offset[i]; e < offset[i + 1]; ++e) {
        const std::uint32_t t = slot[incidence[e] >> 1];
        if (t == kNoSlot) continue;
        if (incidence[e] & 1u) {  // the pair's b
          sum.force.x() -= out.fx[t], sum.force.y() -= out.fy[t], sum.force.z() -= out.fz[t];
          sum.torque.x() += out.tbx[t], sum.torque.y() += out.tby[t], sum.torque.z() += out.tbz[t];
        } else {
          sum.force.x() += out.fx[t], sum.force.y() += out.fy[t], sum.force.z() += out.fz[t];
          sum.torque.x() += out.tax[t], sum.torque.y() += out.tay[t], sum.torque.z() += out.taz[t];
        }
      }
      loads[i] = sum;
    }
    for (std::size_t t = 0; t < n_touching; ++t) {
      dissipated += out.dissipated[t];
      stored += out.stored[t];
      if (out.overlap_ratio[t] > ratio) ratio = out.overlap_ratio[t], deepest = t;
    }
  } else {
    std::fill(loads_.begin(), loads_.end(), Load{});
    constexpr std::size_t kAhead = 16;  // the partner's load is often far in memory: ask for it early
    for (std::size_t t = 0; t < n_touching; ++t) {
      if (t + kAhead < n_touching) __builtin_prefetch(&loads[pb[touching_[t + kAhead]]], 1);
      const std::uint32_t k = touching_[t];
      Load& a = loads[pa[k]];
      Load& b = loads[pb[k]];
      a.force.x() += out.fx[t], a.force.y() += out.fy[t], a.force.z() += out.fz[t];
      b.force.x() -= out.fx[t], b.force.y() -= out.fy[t], b.force.z() -= out.fz[t];
      a.torque.x() += out.tax[t], a.torque.y() += out.tay[t], a.torque.z() += out.taz[t];
      b.torque.x() += out.tbx[t], b.torque.y() += out.tby[t], b.torque.z() += out.tbz[t];
      dissipated += out.dissipated[t];
      stored += out.stored[t];
      if (out.overlap_ratio[t] > ratio) ratio = out.overlap_ratio[t], deepest = t;
    }
  }
  if (deepest < n_touching) {
    const std::uint32_t k = touching_[deepest];
    overlap.offer(ratio, id[pa[k]], id[pb[k]], ratio * std::min(state[pa[k]].radius, state[pb[k]].radius));
  }
  std::uint64_t touching = n_touching;

  // Walls and fixed spheres (validation scenes only): the reference law, one body at a time.
  if (!boundaries_.empty()) {
    std::visit([&](const auto& tangential, const auto& rolling, const auto& twisting, const auto& cohesion) {
      for (BoundaryContact& c : boundaries_.contacts()) {
        const BodyState& A = state[c.body];
        dem::Geometry g;
        dem::Motion m;
        if (!boundaries_.contact(A, c.boundary, g, m)) {
          if (c.history.age > 0 && dt > 0.0) dissipated += c.history.energy;
          c.history = dem::History{};
          continue;
        }
        const dem::Response r = dem::contact_response(law_.normal, tangential, rolling, twisting, cohesion, g, m, c.history, dt);
        dissipated += r.dissipated;
        stored += r.stored;
        loads_[c.body].force += r.force;
        loads_[c.body].torque += r.torque_i;
        ++touching;
        overlap.offer(g.overlap / boundaries_.partner_radius(A, c.boundary), id[c.body], boundary_id(c.boundary), g.overlap);
      }
    }, law_.tangential, law_.rolling, law_.twisting, law_.cohesion);
  }

  step_.touching = touching;
  step_.dissipated = dissipated;
  step_.stored = stored;
  step_.overlap = {overlap.value, overlap.id_a, overlap.id_b, overlap.detail};
  step_.tunnel = {tunnel.value, tunnel.id_a, tunnel.id_b, tunnel.detail};
}

void Ssdem::evaluate(particles::ParticleSet& p, double dt, const parallel::Communicator& comm) {
  const std::size_t n = bodies_.n_local;
  Stopwatch clock;
  if (comm.size() > 1) {
    const std::vector<BodyState> ghosts = ghosts_.refresh(std::span<const BodyState>(bodies_.state.data(), n), comm);
    std::copy(ghosts.begin(), ghosts.end(), bodies_.state.begin() + static_cast<std::ptrdiff_t>(n));
  }
  stats_.exchange_seconds += clock.seconds();
  clock.reset();
  pair_pass(dt);
  stats_.pair_seconds += clock.seconds();
  clock.reset();
  if (comm.size() > 1) {
    ghosts_.add_back(std::span<const Load>(loads_.data() + n, loads_.size() - n), std::span<Load>(loads_.data(), n), comm);
  }
  stats_.exchange_seconds += clock.seconds();
#pragma omp parallel for schedule(static) if (n > 20000)
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t r = row(k);
    const BodyState& s = bodies_.state[k];
    p.acceleration[r] += loads_[k].force / s.mass;
    p.spin_rate[r] += loads_[k].torque / (0.4 * s.mass * s.radius * s.radius);
  }
  collect_stats(comm);
}

}  // namespace gravel::contact

// Ssdem::evaluate — the pair loop (the law, templated on its slots), the sums per body, the reverse step
// for ghosts, and the guards.
#include <algorithm>
#include <cmath>
#include <cstring>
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

constexpr std::uint32_t kNoSlot = 0xffffffffu;

}  // namespace

void Ssdem::pair_pass(double dt) {
  const auto& state = bodies_.state;
  const auto& id = bodies_.id;
  ContactArrays& P = pairs_.contacts();
  const std::size_t n_pairs = P.size();
  Extreme overlap, tunnel;

  // A pair could pass through its partner if it closes by more than a fraction f of R_a + R_b in one
  // step; that needs |v_a - v_b| dt > f (R_a + R_b), so at least one body with |v| dt > f R: without one,
  // no pair is checked. predict() flagged the local bodies; the ghosts are flagged here.
  if (dt != predict_dt_) flag_fast(0, bodies_.n_local, dt);
  const bool any_fast = dt > 0.0 && (flag_fast(bodies_.n_local, state.size(), dt) || any_local_fast_);

  // 1. One pass over the candidates, in chunks of a fixed size so that the touching list and the sum of
  // what ended are the same for any thread count: which pairs touch (listed from the chunk's own start,
  // the chunks then moved together); contacts that ended lose their history (what their friction springs
  // held is dissipated: the limits vanish with the normal force); pairs closing too fast.
  const double* flat = reinterpret_cast<const double*>(state.data());
  const std::uint32_t* pa = P.a.data();
  const std::uint32_t* pb = P.b.data();
  const std::uint8_t* fast = fast_.data();
  touching_.resize(n_pairs);
  std::uint32_t* list = touching_.data();
  std::uint32_t* age = P.age.data();
  constexpr std::size_t kChunkPairs = 8192;
  const std::size_t n_chunks = (n_pairs + kChunkPairs - 1) / kChunkPairs;
  chunk_start_.assign(n_chunks + 1, 0);
  chunk_ended_.assign(n_chunks, 0.0);
  const auto chunks = static_cast<std::ptrdiff_t>(n_chunks);
#pragma omp parallel
  {
    Extreme my_tunnel;
#pragma omp for schedule(static)
    for (std::ptrdiff_t c = 0; c < chunks; ++c) {
      const std::size_t begin = static_cast<std::size_t>(c) * kChunkPairs, end = std::min(n_pairs, begin + kChunkPairs);
      std::uint32_t* chunk_list = list + begin;
      std::size_t count = 0;
      double ended = 0.0;
      for (std::size_t k = begin; k < end; ++k) {
        const double* A = flat + 14 * static_cast<std::size_t>(pa[k]);
        const double* B = flat + 14 * static_cast<std::size_t>(pb[k]);
        const double dx = B[0] - A[0], dy = B[1] - A[1], dz = B[2] - A[2], sum = A[3] + B[3];
        const double d2 = dx * dx + dy * dy + dz * dz;
        if (d2 < sum * sum) {
          chunk_list[count++] = static_cast<std::uint32_t>(k);
          ++age[k];
        } else if (age[k] > 0) {
          ended += P.energy(k);
          P.set_history(k, dem::History{});
        }
        if (any_fast && (fast[pa[k]] | fast[pb[k]])) {
          const double approach = -((B[4] - A[4]) * dx + (B[5] - A[5]) * dy + (B[6] - A[6]) * dz) * dt;  // closing * d
          if (approach > 0.0 && approach * approach > kTunnelFraction * kTunnelFraction * sum * sum * d2) {
            const double d = std::sqrt(d2), closing = approach / d;
            if (closing > d - sum) my_tunnel.offer(closing / sum, id[pa[k]], id[pb[k]], closing);
          }
        }
      }
      chunk_start_[c + 1] = count;
      chunk_ended_[c] = ended;
    }
#pragma omp critical
    tunnel.merge(my_tunnel);
  }
  double dissipated = 0.0, stored = 0.0;
  for (std::size_t c = 0; c < n_chunks; ++c) {
    const std::size_t count = chunk_start_[c + 1];
    chunk_start_[c + 1] += chunk_start_[c];
    if (c > 0 && count > 0) std::memmove(list + chunk_start_[c], list + c * kChunkPairs, count * sizeof(std::uint32_t));
    if (dt > 0.0) dissipated += chunk_ended_[c];
  }
  const std::size_t n_touching = chunk_start_[n_chunks];
  touching_.resize(n_touching);

  // 2. The law, vectorised over blocks of touching pairs, in calls of kCall pairs whose sums are added in
  // order. The forces are summed per body in pair order: the same bits for any thread count (one thread
  // adds them as the kernel goes; several write them per pair, then gather each body's pairs in order).
  constexpr std::size_t kCall = 512;
  const std::size_t n_calls = (n_touching + kCall - 1) / kCall;
  call_totals_.resize(n_calls);
  const detail::KernelLaw law = detail::flatten(law_, dt);
  const detail::PairKernel kernel = detail::best_pair_kernels().evaluate;
  const auto calls = static_cast<std::ptrdiff_t>(n_calls);
  Load* loads = loads_.data();
  if (omp_get_max_threads() > 1 && n_touching > 20000) {
    results_.resize(n_touching);
    TouchingResults& r = results_;
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t i = 0; i < calls; ++i) {
      const std::size_t first = static_cast<std::size_t>(i) * kCall;
      detail::KernelOutput out{r.fx.data(), r.fy.data(), r.fz.data(), r.tax.data(), r.tay.data(), r.taz.data(),
                               r.tbx.data(), r.tby.data(), r.tbz.data(), nullptr, nullptr, nullptr};
      out.totals = &call_totals_[static_cast<std::size_t>(i)];
      kernel(law, flat, P, touching_.data(), first, std::min(n_touching, first + kCall), out);
    }
    // Each candidate's touching slot (kNoSlot: not touching), then each body's pairs in pair order.
    slot_.resize(n_pairs);
    std::uint32_t* slot = slot_.data();
    const std::uint32_t* touching = touching_.data();
#pragma omp parallel
    {
#pragma omp for schedule(static)
      for (std::size_t k = 0; k < n_pairs; ++k) slot[k] = kNoSlot;
#pragma omp for schedule(static)
      for (std::size_t t = 0; t < n_touching; ++t) slot[touching[t]] = static_cast<std::uint32_t>(t);
    }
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
          sum.force.x() -= r.fx[t], sum.force.y() -= r.fy[t], sum.force.z() -= r.fz[t];
          sum.torque.x() += r.tbx[t], sum.torque.y() += r.tby[t], sum.torque.z() += r.tbz[t];
        } else {
          sum.force.x() += r.fx[t], sum.force.y() += r.fy[t], sum.force.z() += r.fz[t];
          sum.torque.x() += r.tax[t], sum.torque.y() += r.tay[t], sum.torque.z() += r.taz[t];
        }
      }
      loads[i] = sum;
    }
  } else {
    std::fill(loads_.begin(), loads_.end(), Load{});
    for (std::ptrdiff_t i = 0; i < calls; ++i) {
      const std::size_t first = static_cast<std::size_t>(i) * kCall;
      detail::KernelOutput out{nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr,
                               nullptr, nullptr, nullptr};
      out.loads = loads;
      out.totals = &call_totals_[static_cast<std::size_t>(i)];
      kernel(law, flat, P, touching_.data(), first, std::min(n_touching, first + kCall), out);
    }
  }
  // The deepest overlap: the first in pair order of the largest.
  std::size_t deepest = n_touching;
  double ratio = 0.0;
  for (const PairTotals& t : call_totals_) {
    dissipated += t.dissipated;
    stored += t.stored;
    if (t.ratio > ratio) ratio = t.ratio, deepest = t.deepest;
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

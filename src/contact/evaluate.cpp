// Ssdem::evaluate — the pair loop (the law, templated on its slots), the sums per body, the reverse step
// for ghosts, and the guards.
#include <omp.h>
#include <algorithm>
#include <cmath>
#include <span>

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

// Above this many candidate pairs, several threads share the sweep (each body's forces then gathered).
constexpr std::size_t kThreadedPairs = 50000;

/// The fastest normal approach among the contacts begun this step (age 1) in candidates [begin, end).
Extreme fastest_start(const ContactArrays& P, std::span<const BodyState> state,
                      std::span<const std::uint64_t> id, std::size_t begin, std::size_t end) {
  Extreme approach;
  for (std::size_t k = begin; k < end; ++k) {
    if (P.age[k] != 1) continue;
    const BodyState& A = state[P.a[k]];
    const BodyState& B = state[P.b[k]];
    const Vec3 dx = B.position - A.position;
    const double d = dx.norm();
    const double speed = d > 0.0 ? -(B.velocity - A.velocity).dot(dx) / d : 0.0;
    if (speed > 0.0) approach.offer(speed, id[P.a[k]], id[P.b[k]], speed);
  }
  return approach;
}

}  // namespace

void Ssdem::pair_pass(double dt) {
  const auto& state = bodies_.state;
  const auto& id = bodies_.id;
  ContactArrays& P = pairs_.contacts();
  const std::size_t n_pairs = P.size();
  Extreme overlap, tunnel;
  // A contact that began since the records were arranged has its record among those of the pairs apart,
  // outside the stream the sweep reads. Once such contacts are a tenth of all, and a hundredth of the
  // candidates (arranging passes over every candidate), the records are arranged again: at 10^5 spheres of
  // the dense cluster every ~45 steps, and the sweep's streamed reads repay the copy (docs/performance.md).
  if (started_since_arranged_ > step_.touching / 10 + n_pairs / 100) {
    P.arrange_contacts();
    started_since_arranged_ = 0;
  }

  // A pair could pass through its partner if it closes by more than a fraction f of R_a + R_b in one
  // step; that needs |v_a - v_b| dt > f (R_a + R_b), so at least one body with |v| dt > f R: without one,
  // no pair is checked. predict() flagged the local bodies; the ghosts are flagged here.
  if (dt != predict_dt_) flag_fast(0, bodies_.n_local, dt);
  travel_ += 2.0 * std::sqrt(moved2_);
  moved2_ = 0.0;
  const bool any_fast = dt > 0.0 && (flag_fast(bodies_.n_local, state.size(), dt) || any_local_fast_);

  // 1. One sweep over the candidates: which touch, the law for those (vectorised over blocks of touching
  // pairs), the histories of contacts that ended. In chunks of a fixed size whose sums are added in
  // order, and each body's forces summed in pair order, so that the bits are the same for any thread
  // count: one thread adds the forces per body as it goes; on several, each takes a contiguous run of
  // chunks and adds those of the bodies whose first pair is in its run, and lists the others' in pair
  // order, to be added after the sweep, thread after thread. Only the seam bodies' later sides are listed:
  // a write per seam pair into an array of all candidates, gathered per body afterwards, costs more
  // (docs/performance.md).
  const std::size_t n_chunks = chunk_count();
  chunk_totals_.assign(n_chunks, PairTotals{});
  chunk_sweeps_.assign(n_chunks, SweepResult{});
  fast_pairs_.resize(n_chunks);
  for (auto& list : fast_pairs_) list.clear();
  const double* flat = reinterpret_cast<const double*>(state.data());
  const detail::PairSweep sweep = detail::best_pair_kernels().sweep;
  const std::uint8_t* fast = any_fast ? fast_.data() : nullptr;
  const int threads = omp_get_max_threads();
  // Reproducible: every body's forces gathered (by partner id), on several threads only when worth it.
  const bool threaded = threads > 1 && n_pairs > kThreadedPairs;
  PairResults& r = results_;
  detail::KernelOutput out{nullptr, nullptr, nullptr, nullptr, nullptr, nullptr,
                           nullptr, nullptr, nullptr, nullptr, nullptr, nullptr};
  const bool deferring = threaded && !reproducible_;  // the seam bodies' later sides listed (deferred_)
  if (reproducible_) {
    r.resize(n_pairs);
    double* f = r.records.data();
    out = {f, f + 1, f + 2, f + 3, f + 4, f + 5, f + 6, f + 7, f + 8, nullptr, nullptr, nullptr};
    out.force_stride = PairResults::kDoubles;
  } else if (deferring) {
    deferred_.resize(static_cast<std::size_t>(threads));
    for (auto& list : deferred_) list.clear();
  }
  if (reproducible_ || threaded) {
    if (incidence_stale_ || incidence_threads_ != threads) build_incidence(threads);
    out.shared = pair_shared_.data();
  }
  out.loads = loads_.data();  // all zero: evaluate zeroes each load as it reads it
  // The contacts begun this step, per owned chunk: their approach speed along the line of centres, which
  // the guards hold against the max_speed k_n was derived from. Read while the chunk is in cache; the
  // fastest does not depend on the order the chunks are merged in (Extreme breaks ties by the ids).
  std::vector<Extreme> chunk_approach(owned_chunks());
#pragma omp parallel num_threads(threaded ? threads : 1)
  {
    // Thread t takes the chunks build_incidence gave it; a smaller team than asked for (OMP_DYNAMIC)
    // leaves them all to its first thread, which keeps every body's pairs on one thread.
    const int t = omp_get_thread_num();
    std::size_t first = 0, last = t == 0 ? n_chunks : 0;
    if (threaded && omp_get_num_threads() == threads) {
      first = thread_chunks_[static_cast<std::size_t>(t)];
      last = thread_chunks_[static_cast<std::size_t>(t) + 1];
    }
    for (std::size_t c = first; c < last; ++c) {
      const std::size_t begin = chunk_begin(c), end = chunk_end(c);
      detail::KernelOutput mine = out;
      mine.totals = &chunk_totals_[c];
      if (deferring) mine.deferred = &deferred_[static_cast<std::size_t>(t)];
      chunk_sweeps_[c] = sweep(law_, dt, flat, P, begin, end, travel_, fast, &fast_pairs_[c], mine);
      if (c < chunk_approach.size() && chunk_sweeps_[c].started > 0)
        chunk_approach[c] = fastest_start(P, state, id, begin, end);
    }
  }
  if (deferring) {
    // Every list holds its sides in pair order, and a body's sides on later threads come later in it.
    for (const auto& list : deferred_)
      for (const DeferredLoad& d : list) d.add_to(loads_[d.body]);
  }
  if (reproducible_) {
    // Each body's pairs in partner id order; a pair touches this step if its age is > 0.
    const std::uint32_t* offset = incidence_offset_.data();
    const std::uint32_t* incidence = incidence_.data();
    const std::uint32_t* age = P.age.data();
    Load* loads = loads_.data();
    const auto n_local = static_cast<std::ptrdiff_t>(bodies_.n_local);
#pragma omp parallel for schedule(static) if (threaded)
    for (std::ptrdiff_t i = 0; i < n_local; ++i) {
      Load sum;
      for (std::uint32_t e = offset[i]; e < offset[i + 1]; ++e) {
        const std::uint32_t k = incidence[e] >> 1;
        if (age[k] == 0) continue;
        const double* f = r[k];   // force on a, torque on a, torque on b
        if (incidence[e] & 1u) {  // the pair's b
          sum.force.x() -= f[0], sum.force.y() -= f[1], sum.force.z() -= f[2];
          sum.torque.x() += f[6], sum.torque.y() += f[7], sum.torque.z() += f[8];
        } else {
          sum.force.x() += f[0], sum.force.y() += f[1], sum.force.z() += f[2];
          sum.torque.x() += f[3], sum.torque.y() += f[4], sum.torque.z() += f[5];
        }
      }
      loads[i] = sum;
    }
  }

  // 2. The sums in chunk order; the deepest overlap is the first in pair order of the largest. Owned
  // pairs only: the mirrors are counted by their owners.
  double dissipated = 0.0, stored = 0.0, ratio = 0.0;
  std::size_t deepest = n_pairs, n_touching = 0;
  for (std::size_t c = 0; c < owned_chunks(); ++c) {
    const PairTotals& t = chunk_totals_[c];
    n_touching += chunk_sweeps_[c].touching;
    stats_.tested += chunk_sweeps_[c].tested;
    if (dt > 0.0) dissipated += chunk_sweeps_[c].ended;
    dissipated += t.dissipated;
    stored += t.stored;
    if (t.ratio > ratio) ratio = t.ratio, deepest = t.deepest;
  }
  const std::uint32_t* pa = P.a.data();
  const std::uint32_t* pb = P.b.data();
  if (deepest < n_pairs) {
    overlap.offer(ratio, id[pa[deepest]], id[pb[deepest]],
                  ratio * std::min(state[pa[deepest]].radius, state[pb[deepest]].radius));
  }

  Extreme approach;
  for (const Extreme& e : chunk_approach) approach.merge(e);

  // 3. Pairs closing so fast that they could pass through each other (rare: only fast bodies' pairs).
  for (const auto& list : fast_pairs_) {
    for (const std::uint32_t k : list) {
      const BodyState& A = state[pa[k]];
      const BodyState& B = state[pb[k]];
      const Vec3 dx = B.position - A.position;
      const double d2 = dx.squaredNorm(), sum = A.radius + B.radius;
      const double approach = -(B.velocity - A.velocity).dot(dx) * dt;  // closing distance * d
      if (approach > 0.0 && approach * approach > kTunnelFraction * kTunnelFraction * sum * sum * d2) {
        const double d = std::sqrt(d2), closing = approach / d;
        if (closing > d - sum) tunnel.offer(closing / sum, id[pa[k]], id[pb[k]], closing);
      }
    }
  }
  for (const SweepResult& sweep_result : chunk_sweeps_) started_since_arranged_ += sweep_result.started;
  std::uint64_t touching = n_touching;

  // Walls and fixed spheres (validation scenes only): the reference law, one body at a time.
  if (!boundaries_.empty()) {
    dem::with_slots(law_, [&](auto tangential, auto rolling, auto twisting, auto cohesion) {
      for (BoundaryContact& c : boundaries_.contacts()) {
        const BodyState& A = state[c.body];
        dem::Geometry g;
        dem::Motion m;
        if (!boundaries_.contact(A, c.boundary, g, m)) {
          if (c.history.age > 0 && dt > 0.0) dissipated += c.history.energy;
          c.history = dem::History{};
          continue;
        }
        const dem::Response r = dem::contact_response<decltype(tangential)::value, decltype(rolling)::value,
                                                      decltype(twisting)::value, decltype(cohesion)::value>(
            law_, g, m, c.history, dt);
        dissipated += r.dissipated;
        stored += r.stored;
        loads_[c.body].force += r.force;
        loads_[c.body].torque += r.torque_i;
        ++touching;
        overlap.offer(g.overlap / boundaries_.partner_radius(A, c.boundary), id[c.body],
                      boundary_id(c.boundary), g.overlap);
      }
    });
  }

  step_.touching = touching;
  step_.dissipated = dissipated;
  step_.stored = stored;
  step_.overlap = {overlap.value, overlap.id_a, overlap.id_b, overlap.detail};
  step_.tunnel = {tunnel.value, tunnel.id_a, tunnel.id_b, tunnel.detail};
  step_.approach = {approach.value, approach.id_a, approach.id_b, approach.detail};
}

void Ssdem::evaluate(particles::ParticleSet& p, double dt, const parallel::Communicator& comm) {
  follow_rows(p);
  const std::size_t n = bodies_.n_local;
  Stopwatch clock;
  if (comm.size() > 1) {
    const std::vector<BodyState> ghosts =
        ghosts_.refresh(std::span<const BodyState>(bodies_.state.data(), n), comm);
    double moved2 = 0.0;
    for (std::size_t g = 0; g < ghosts.size(); ++g) {
      BodyState& s = bodies_.state[n + g];
      moved2 = std::max(moved2, (ghosts[g].position - s.position).squaredNorm());
      s = ghosts[g];
    }
    moved2_ = std::max(moved2_, moved2);
  }
  stats_.exchange_seconds += clock.seconds();
  clock.reset();
  pair_pass(dt);
  stats_.pair_seconds += clock.seconds();
  clock.reset();
  if (comm.size() > 1 && !reproducible_) {  // reproducible: each rank has all its bodies' pairs
    ghosts_.add_back(std::span<const Load>(loads_.data() + n, loads_.size() - n),
                     std::span<Load>(loads_.data(), n), comm);
  }
  stats_.exchange_seconds += clock.seconds();
  const Inverse* inverse = inverse_.data();
  // Each load zeroed once read, so that the next pair pass needs no pass of its own to zero them.
#pragma omp parallel for schedule(static) if (n > 20000)
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t r = row(k);
    p.acceleration[r] = loads_[k].force * inverse[k].mass;
    p.spin_rate[r] = loads_[k].torque * inverse[k].inertia;
    loads_[k] = Load{};
  }
  std::fill(loads_.begin() + static_cast<std::ptrdiff_t>(n), loads_.end(),
            Load{});  // the ghosts' (sent back)
  collect_stats(comm);
}

}  // namespace gravel::contact

#include "gravel/contact/ssdem.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "gravel/contact/history_routing.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/timer.hpp"
#include "pair_kernel.hpp"

namespace gravel::contact {
namespace {

// How far ahead a body's margin looks: a fast body keeps its list for about this many steps, unless it
// travels more than two radii in them (its margin, and its candidates, would grow without bound). Each
// fast body anywhere makes every rank rebuild when it leaves its margin: in the spray of a reaccumulation
// a look-ahead of 16 steps rebuilt every ~15 steps; 64 cut the domain phase of the first 10 minutes of
// `bench reaccumulation --n 20000` from 21.5 s to 6.6 s (docs/performance.md).
constexpr double kLookaheadSteps = 64.0;
constexpr double kLookaheadRadii = 2.0;
// A candidate pair's step against tree gravity's work unit (a particle-particle interaction), for the
// balancer: in the demo's reaccumulation on 2 ranks, 20.6 ns a candidate-step (the pair loop's time over
// the candidates) and 0.68 ns a unit of gravity (the force pass over its work), AVX-512. Without it the
// domain balanced gravity alone, and one rank's pair loop took twice the other's (sim/forces.cpp).
constexpr double kCandidateWork = 30.0;
// Leaves of the trees the pair search walks: small enough that a leaf's box stays near its spheres.
constexpr int kTreeLeafSize = 16;

/// The per-body margin: a skin in units of the body's radius, plus what it travels in a few steps.
double margin_of(const BodyState& s, const Vec3& velocity, double skin, double dt) {
  return skin * s.radius + std::min(kLookaheadSteps * velocity.norm() * dt, kLookaheadRadii * s.radius);
}

/// The fields of a body's record that change every step: its position, predicted velocity and spin, and
/// half-step spin.
inline void set_motion(BodyState& s, const Vec3& position, const Vec3& velocity, const Vec3& acceleration,
                       const Vec3& spin, const Vec3& spin_rate, double dt) {
  s.position = position;
  s.velocity = velocity + (0.5 * dt) * acceleration;
  s.spin = spin + (0.5 * dt) * spin_rate;
  s.half_spin = spin;
}
void set_motion(BodyState& s, const particles::ParticleSet& p, std::size_t r, double dt) {
  set_motion(s, p.position[r], p.velocity[r], p.acceleration[r], p.spin[r], p.spin_rate[r], dt);
}

/// Whether a body at `position` (at `reference` when the list was built), moving at `velocity`, has
/// moved, with the step dt to come, beyond its margin.
inline bool beyond_margin(const Vec3& position, const Vec3& reference, const Vec3& velocity, double margin,
                          double dt) {
  // Cheap first: both parts within half the margin need no square root.
  const double half2 = 0.25 * margin * margin;
  const double moved2 = (position - reference).squaredNorm(), ahead2 = velocity.squaredNorm() * dt * dt;
  if (moved2 <= half2 && ahead2 <= half2) return false;
  return std::sqrt(moved2) + std::sqrt(ahead2) > margin;
}

BodyState state_of(const particles::ParticleSet& p, std::size_t r, double dt) {
  BodyState s;
  set_motion(s, p, r, dt);
  s.radius = p.radius[r];
  s.mass = p.mass[r];
  return s;
}

/// Whether the body could close a pair by kTunnelFraction of its radius in one step of dt (then its
/// pairs are checked for tunnelling).
bool is_fast(const BodyState& s, double dt) {
  const double reach = kTunnelFraction * s.radius;
  return s.velocity.squaredNorm() * dt * dt > reach * reach;
}

/// A minimal copy of some bodies (positions, radii) for a tree of their own.
particles::ParticleSet positions_of(std::span<const BodyState> states, std::span<const std::uint64_t> ids) {
  particles::ParticleSet q;
  q.resize(states.size());
  for (std::size_t k = 0; k < states.size(); ++k) {
    q.id[k] = ids[k];
    q.mass[k] = states[k].mass;
    q.radius[k] = states[k].radius;
    q.position[k] = states[k].position;
  }
  return q;
}

}  // namespace

SpringScales spring_scales(const config::Ssdem& c, const particles::ParticleSet& p,
                           const parallel::Communicator& comm) {
  double m_min = INFINITY, m_max = 0.0, r_min = INFINITY;
  for (std::size_t i = 0; i < p.size(); ++i) {
    m_min = std::min(m_min, p.mass[i]);
    m_max = std::max(m_max, p.mass[i]);
    r_min = std::min(r_min, p.radius[i]);
  }
  SpringScales t;
  t.smallest_mass = comm.min(m_min);
  t.smallest_radius = comm.min(r_min);
  m_max = comm.max(m_max);
  if (!(t.smallest_mass > 0.0) || !std::isfinite(t.smallest_mass) || !(t.smallest_radius > 0.0))
    throw ConfigError(
        "contacts.ssdem: every particle needs a mass > 0 and a radius > 0 for soft-sphere contacts.");
  if (c.k_n) {
    t.k_n = *c.k_n;
  } else {
    // PHYSICS.md §2.8: the largest kinetic energy into one spring at the largest allowed overlap;
    // conservative with the heaviest mass and the smallest radius.
    const double x_max = c.max_overlap * t.smallest_radius;
    t.k_n = m_max * (*c.max_speed / x_max) * (*c.max_speed / x_max);
  }
  t.k_t = c.k_t ? *c.k_t : 2.0 / 7.0 * t.k_n;  // contacts.ssdem.k_t's derived default (config/keys.hpp)
  const double mu = 0.5 * t.smallest_mass;
  const double f = dem::dashpot_factor(t.k_n, c.eps_n);  // C_n = f sqrt(mu): (C_n / 2mu)^2 = f^2 / 4mu
  double duration = std::numbers::pi / std::sqrt((t.k_n - 0.25 * f * f) / mu);
  if (c.mu_s > 0.0 && t.k_t > 0.0)  // tangential oscillation: omega^2 = 7/2 k_t / mu (Schwartz 2012 Eq. 30)
    duration = std::min(duration, std::numbers::pi * std::sqrt(mu / (3.5 * t.k_t)));
  t.duration = duration;
  t.max_dt = duration / c.steps_per_contact;
  return t;
}

dem::Law make_law(const config::Ssdem& c, const SpringScales& scales) {
  dem::Law law;
  law.k_n = scales.k_n;
  law.normal_damping = dem::dashpot_factor(scales.k_n, c.eps_n);
  // pkdgrav: with mu_s = 0 there is no tangential force at all (PHYSICS.md §2.3), and no twisting either.
  if (c.mu_s > 0.0) {
    law.tangential = true;
    law.cundall_strack = c.cundall_strack;
    law.k_t = scales.k_t;
    law.tangential_damping = dem::dashpot_factor(scales.k_t, c.eps_t);
    law.mu_s = c.mu_s;
  }
  if (c.mu_r > 0.0) law.rolling = true, law.mu_r = c.mu_r, law.beta_r = c.beta;
  if (c.mu_t > 0.0 && law.tangential) law.twisting = true, law.mu_t = c.mu_t, law.beta_t = c.beta;
  if (c.cohesion > 0.0) law.cohesion = true, law.cohesion_c = c.cohesion, law.beta_c = c.beta;
  return law;
}

Ssdem::Ssdem(const config::Ssdem& config, const SpringScales& scales)
    : config_(config),
      scales_(scales),
      law_(make_law(config, scales)),
      boundaries_(config.walls, config.fixed) {}

bool Ssdem::rebuild_due(const particles::ParticleSet& p, double dt, const parallel::Communicator& comm) {
  follow_rows(p);
  int due = rebuild_requested_ || !built_ || p.size() != bodies_.n_local;
  if (!due && predicted_) {
    due = due_;
  } else if (!due) {
    const auto n = static_cast<std::ptrdiff_t>(bodies_.n_local);
#pragma omp parallel for schedule(static) reduction(| : due) if (n > 20000)
    for (std::ptrdiff_t k = 0; k < n; ++k) {
      const std::size_t r = row(static_cast<std::size_t>(k));
      due |= beyond_margin(p.position[r], reference_[k], p.velocity[r], margin_[k], dt);
    }
  }
  return comm.max(due) != 0;
}

std::vector<Entry> Ssdem::histories() const {
  std::vector<Entry> out;
  histories(out);
  return out;
}

void Ssdem::histories(std::vector<Entry>& out) const {
  if (!built_) {
    out = seeded_;
    return;
  }
  pairs_.touching(bodies_, law_, out);
  const std::vector<Entry> walls = boundaries_.touching(bodies_);
  out.insert(out.end(), walls.begin(), walls.end());
}

void Ssdem::rebuild(particles::ParticleSet& p, double dt, std::vector<Entry> histories,
                    const parallel::Communicator& comm, const tree::Tree* sorted) {
  Stopwatch clock;
  // Tree order for the local particles: neighbours in space are neighbours in memory.
  p.track_permutations(true);  // so that the contacts can follow the next reordering (follow_rows)
  const bool reuse =
      sorted != nullptr && (sorted->empty() ? p.size() == 0 : sorted->root().count == p.size());
  if (!reuse) local_tree_.build(p, kTreeLeafSize);
  const tree::Tree& local_tree = reuse ? *sorted : local_tree_;
  row_of_body_.clear();
  rows_seen_ = p.rows_version();
  const std::size_t n = p.size();
  bodies_.n_local = n;
  bodies_.id.assign(p.id.begin(), p.id.end());
  bodies_.state.resize(n);
  margin_.resize(n);
  reference_.resize(n);
  inverse_.resize(n);
  double margin_max = 0.0;  // a max: the same on any number of threads
  const auto n_rows = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static) reduction(max : margin_max) if (n > 20000)
  for (std::ptrdiff_t k = 0; k < n_rows; ++k) {
    bodies_.state[k] = state_of(p, k, dt);
    inverse_[k] = {1.0 / p.mass[k], 1.0 / (0.4 * p.mass[k] * p.radius[k] * p.radius[k])};
    margin_[k] = margin_of(bodies_.state[k], p.velocity[k], config_.skin, dt);
    reference_[k] = p.position[k];
    margin_max = std::max(margin_max, margin_[k]);
  }
  const bool parallel = comm.size() > 1;
  if (parallel) {
    // Every body within R_a + R_b + m_a + m_b of a local one is a ghost: the margin 2 max(m) covers it.
    ghosts_ = domain::import_ghosts(p, 2.0 * comm.max(margin_max), comm, domain::Reach::spheres);
    const particles::ParticleSet& g = ghosts_.particles();
    bodies_.id.insert(bodies_.id.end(), g.id.begin(), g.id.end());
    bodies_.state.resize(n + g.size());
    margin_.resize(n + g.size());
    for (std::size_t k = 0; k < g.size(); ++k) {
      bodies_.state[n + k] = state_of(g, k, dt);
      margin_[n + k] = margin_of(bodies_.state[n + k], g.velocity[k], config_.skin, dt);
    }
    particles::ParticleSet copy =
        positions_of(std::span(bodies_.state).subspan(n), std::span(bodies_.id).subspan(n));
    ghost_tree_.build(copy, kTreeLeafSize);
    histories = route_histories(std::move(histories), std::span(bodies_.id).first(n), comm, reproducible_);
  }
  // The pair kernel's gathers take 32-bit offsets of 16 doubles per body (pair_kernel.inc).
  if (bodies_.size() >= (std::size_t{1} << 27))
    throw ConfigError(
        "contacts: a rank holds " + std::to_string(bodies_.size()) +
        " bodies with its ghosts, more than the 134,217,727 the pair kernel indexes; use more ranks.");
  pairs_.rebuild(bodies_, margin_, local_tree, parallel ? &ghost_tree_ : nullptr, histories,
                 reproducible_ && parallel);
  if (!boundaries_.empty()) boundaries_.rebuild(bodies_, margin_, histories);
  if (parallel) drop_unpaired_ghosts(comm);
  carried_ = std::move(histories);  // its capacity, for the next sync's histories
  loads_.resize(bodies_.size());
  travel_ = 0.0, moved2_ = 0.0;  // every pair's wake is 0: all are tested next
  started_since_arranged_ = 0;   // the pair list arranged its records
  predicted_ = false;            // the bodies are new: predict() flags the fast ones again
  incidence_stale_ = true;       // built when several threads first need it (evaluate.cpp)
  built_ = true;
  rebuild_requested_ = false;
  ++stats_.rebuilds;
  stats_.broad_seconds += clock.seconds();
}

void Ssdem::drop_unpaired_ghosts(const parallel::Communicator& comm) {
  // The import took every body within twice the largest margin of this rank's box, which the fastest
  // spray sets: in the demo three ghosts in four are in no pair here, and refreshing them would be three
  // quarters of every step's exchange. The pairs keep their order (ghosts renumbered in order).
  const std::size_t n = bodies_.n_local;
  ContactArrays& P = pairs_.contacts();
  std::vector<std::uint8_t> paired(bodies_.size() - n, 0);
  for (std::size_t k = 0; k < P.size(); ++k) {
    if (P.a[k] >= n) paired[P.a[k] - n] = 1;
    if (P.b[k] >= n) paired[P.b[k] - n] = 1;
  }
  std::vector<std::uint32_t> renumbered(paired.size());
  std::size_t kept = n;
  for (std::size_t g = 0; g < paired.size(); ++g) {
    renumbered[g] = static_cast<std::uint32_t>(kept);
    if (paired[g] == 0) continue;
    bodies_.id[kept] = bodies_.id[n + g];
    bodies_.state[kept] = bodies_.state[n + g];
    margin_[kept] = margin_[n + g];
    ++kept;
  }
  bodies_.id.resize(kept);
  bodies_.state.resize(kept);
  margin_.resize(kept);
  for (std::size_t k = 0; k < P.size(); ++k) {
    if (P.a[k] >= n) P.a[k] = renumbered[P.a[k] - n];
    if (P.b[k] >= n) P.b[k] = renumbered[P.b[k] - n];
  }
  ghosts_.retain(paired, comm);
}

void Ssdem::balance_chunks(int threads) {
  // Measured on the dense cluster at 10^5 spheres: 7.5 ns a candidate and 16 ns more a contact. Equal
  // runs of chunks left the thread with the denser half 4-7 % behind the other at every step.
  constexpr std::size_t kContactCost = 2;  // in candidates
  const ContactArrays& P = pairs_.contacts();
  const std::size_t n_chunks = chunk_count();
  std::vector<std::size_t> cost(n_chunks + 1, 0);  // cost[c + 1]: of chunk c, then of chunks [0, c]
  const auto chunks = static_cast<std::ptrdiff_t>(n_chunks);
#pragma omp parallel for schedule(static) if (P.size() > 20000)
  for (std::ptrdiff_t c = 0; c < chunks; ++c) {
    const std::size_t begin = chunk_begin(static_cast<std::size_t>(c)),
                      end = chunk_end(static_cast<std::size_t>(c));
    std::size_t touching = 0;
    for (std::size_t k = begin; k < end; ++k) touching += P.age[k] > 0 ? 1 : 0;
    cost[static_cast<std::size_t>(c) + 1] = (end - begin) + kContactCost * touching;
  }
  for (std::size_t c = 0; c < n_chunks; ++c) cost[c + 1] += cost[c];
  // Thread t starts at the chunk boundary nearest to t / threads of the total cost (its runs may be empty).
  thread_chunks_.assign(static_cast<std::size_t>(threads) + 1, n_chunks);
  thread_chunks_[0] = 0;
  for (int t = 1; t < threads; ++t) {
    const double target = static_cast<double>(cost[n_chunks]) * t / threads;
    std::size_t c = thread_chunks_[static_cast<std::size_t>(t) - 1];
    while (c < n_chunks && static_cast<double>(cost[c + 1]) <= target) ++c;
    if (c < n_chunks && target - static_cast<double>(cost[c]) > static_cast<double>(cost[c + 1]) - target)
      ++c;
    thread_chunks_[static_cast<std::size_t>(t)] = c;
  }
}

void Ssdem::build_incidence(int threads) {
  const ContactArrays& P = pairs_.contacts();
  const std::size_t n_local = bodies_.n_local;
  pair_shared_.resize(P.size());
  incidence_offset_.clear();
  incidence_.clear();
  incidence_stale_ = false;
  incidence_threads_ = threads;
  balance_chunks(threads);
  if (!reproducible_) {
    // The thread whose run of chunks holds each body's first pair; a side on a later thread is deferred.
    constexpr int kNone = -1;
    std::vector<int> first_thread(bodies_.size(), kNone);
    for (int t = 0; t < threads; ++t) {
      const std::size_t end = chunk_begin(thread_chunks_[static_cast<std::size_t>(t) + 1]);
      for (std::size_t k = chunk_begin(thread_chunks_[static_cast<std::size_t>(t)]); k < end; ++k) {
        if (first_thread[P.a[k]] == kNone) first_thread[P.a[k]] = t;
        if (first_thread[P.b[k]] == kNone) first_thread[P.b[k]] = t;
        pair_shared_[k] = static_cast<std::uint8_t>((first_thread[P.a[k]] != t ? 1u : 0u) |
                                                    (first_thread[P.b[k]] != t ? 2u : 0u));
      }
    }
    return;
  }
  // Reproducible: every local body gathers all its pairs (a ghost's side is added in the sweep, and
  // never used), reordered by the partner's id, which no rank count changes (a body meets each partner
  // in one pair).
  for (std::size_t k = 0; k < P.size(); ++k)
    pair_shared_[k] = static_cast<std::uint8_t>((P.a[k] < n_local ? 1u : 0u) | (P.b[k] < n_local ? 2u : 0u));
  incidence_offset_.assign(bodies_.size() + 1, 0);
  for (std::size_t k = 0; k < P.size(); ++k) {
    if (pair_shared_[k] & 1u) ++incidence_offset_[P.a[k] + 1];
    if (pair_shared_[k] & 2u) ++incidence_offset_[P.b[k] + 1];
  }
  for (std::size_t i = 0; i < bodies_.size(); ++i) incidence_offset_[i + 1] += incidence_offset_[i];
  incidence_.resize(incidence_offset_.back());
  std::vector<std::uint32_t> next(incidence_offset_.begin(), incidence_offset_.end() - 1);
  for (std::size_t k = 0; k < P.size(); ++k) {
    const auto code = static_cast<std::uint32_t>(k << 1);
    if (pair_shared_[k] & 1u) incidence_[next[P.a[k]]++] = code;
    if (pair_shared_[k] & 2u) incidence_[next[P.b[k]]++] = code | 1u;
  }
  const auto& id = bodies_.id;
  const auto partner_id = [&](std::uint32_t code) {
    return id[(code & 1u) ? P.a[code >> 1] : P.b[code >> 1]];
  };
  for (std::size_t i = 0; i < n_local; ++i)
    std::sort(incidence_.begin() + incidence_offset_[i], incidence_.begin() + incidence_offset_[i + 1],
              [&](std::uint32_t x, std::uint32_t y) { return partner_id(x) < partner_id(y); });
}

void Ssdem::predict(const particles::ParticleSet& p, double dt) {
  follow_rows(p);
  if (std::exchange(predicted_, false) && dt == predict_dt_) return;  // the drift watch did it
  predict_dt_ = dt;
  fast_.resize(bodies_.state.size());
  const auto n = static_cast<std::ptrdiff_t>(bodies_.n_local);
  int any = 0;
  double moved2 = 0.0;
  // Only the moving fields, in place: masses and radii, and their inverses (inverse_), are those of the last
  // rebuild. They change only by a merge, and a merge changes the particle count, which forces a rebuild
  // (rebuild_due).
#pragma omp parallel for schedule(static) reduction(| : any) reduction(max : moved2) if (n > 20000)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    BodyState& s = bodies_.state[k];
    const Vec3 before = s.position;
    set_motion(s, p, row(k), dt);
    moved2 = std::max(moved2, (s.position - before).squaredNorm());
    fast_[k] = is_fast(s, dt);
    any |= fast_[k];
  }
  any_local_fast_ = any != 0;
  moved2_ = std::max(moved2_, moved2);
}

integrate::DriftWatch* Ssdem::drift_watch(const particles::ParticleSet& p) {
  follow_rows(p);
  if (!built_ || p.size() != bodies_.n_local) return nullptr;
  return this;
}

void Ssdem::begin(std::size_t blocks, double, double dt) {
  predict_dt_ = dt;
  fast_.resize(bodies_.state.size());
  drift_tally_.assign(blocks, DriftTally{});
}

void Ssdem::seen(std::size_t block, std::size_t first, std::size_t end, const particles::ParticleSet& p) {
  const Vec3* __restrict x = p.position.data();
  const Vec3* __restrict v = p.velocity.data();
  const Vec3* __restrict w = p.spin.data();
  const Vec3* __restrict a = p.acceleration.data();
  const Vec3* __restrict dw = p.spin_rate.data();
  BodyState* __restrict state = bodies_.state.data();
  DriftTally t;
  // As predict and rebuild_due, on the block the drift has just moved.
  for (std::size_t k = first; k < end; ++k) {
    const std::size_t r = row(k);
    BodyState& s = state[k];
    t.moved2 = std::max(t.moved2, (x[r] - s.position).squaredNorm());
    set_motion(s, x[r], v[r], a[r], w[r], dw[r], predict_dt_);
    fast_[k] = is_fast(s, predict_dt_);
    t.fast |= fast_[k];
    t.due |= beyond_margin(x[r], reference_[k], v[r], margin_[k], predict_dt_);
  }
  drift_tally_[block] = t;
}

void Ssdem::end() {
  DriftTally all;
  for (const DriftTally& t : drift_tally_) {
    all.fast |= t.fast, all.due |= t.due;
    all.moved2 = std::max(all.moved2, t.moved2);
  }
  any_local_fast_ = all.fast != 0;
  moved2_ = std::max(moved2_, all.moved2);
  due_ = all.due != 0;
  predicted_ = true;
}

bool Ssdem::flag_fast(std::size_t begin, std::size_t end, double dt) {
  fast_.resize(bodies_.state.size());
  int any = 0;
  for (std::size_t k = begin; k < end; ++k) {
    fast_[k] = is_fast(bodies_.state[k], dt);
    any |= fast_[k];
  }
  if (begin == 0 && end == bodies_.n_local) any_local_fast_ = any != 0, predict_dt_ = dt;
  return any != 0;
}

void Ssdem::add_work(particles::ParticleSet& p) {
  follow_rows(p);
  if (!built_ || rebuild_requested_ || !p.has(particles::Field::work) || p.size() != bodies_.n_local) return;
  const ContactArrays& P = pairs_.contacts();
  const std::size_t n = bodies_.n_local;
  std::vector<std::uint32_t> pairs(n, 0);  // candidate pairs per local body, owned and mirrored
  for (std::size_t k = 0; k < P.size(); ++k) {
    if (P.a[k] < n) ++pairs[P.a[k]];
    if (P.b[k] < n) ++pairs[P.b[k]];
  }
  for (std::size_t k = 0; k < n; ++k) p.work[row(k)] += 0.5 * kCandidateWork * pairs[k];
}

void Ssdem::follow_rows(const particles::ParticleSet& p) {
  if (!built_ || p.rows_version() == rows_seen_) return;
  const bool one_permutation = p.rows_version() == rows_seen_ + 1 &&
                               p.permutation_version() == p.rows_version() && p.size() == bodies_.n_local;
  rows_seen_ = p.rows_version();
  if (!one_permutation) {  // rows added, removed or moved twice: the list is rebuilt from the ids
    rebuild_requested_ = true;
    return;
  }
  const std::span<const std::uint32_t> original = p.last_permutation();
  std::vector<std::uint32_t> new_row(original.size());
  for (std::size_t i = 0; i < original.size(); ++i) new_row[original[i]] = static_cast<std::uint32_t>(i);
  if (row_of_body_.empty()) {
    row_of_body_ = std::move(new_row);
  } else {
    for (auto& r : row_of_body_) r = new_row[r];
  }
}

}  // namespace gravel::contact

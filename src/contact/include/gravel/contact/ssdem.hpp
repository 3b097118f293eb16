// contact: the SSDEM module (PHYSICS.md §2) — owns the pair list, the ghosts of other ranks and the contact
// histories; each step evaluates every contact once and adds the forces to the accelerations and the
// torques to the spin rates. Only constructed when [contacts] model = "ssdem"; the step drives it through
// the Collisions interface (collisions.hpp).
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "gravel/config/config.hpp"
#include "gravel/contact/bodies.hpp"
#include "gravel/contact/boundaries.hpp"
#include "gravel/contact/collisions.hpp"
#include "gravel/contact/pair_list.hpp"
#include "gravel/dem/law.hpp"
#include "gravel/domain/ghosts.hpp"
#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"
#include "gravel/tree/tree.hpp"

namespace gravel::contact {

/// What the contact pass did — for the log, the guards and the benchmarks. Counts and energies are totals
/// over all ranks; the times are this rank's, accumulated since the start.
struct ContactStats {
  std::uint64_t candidates = 0;  // pairs in the lists
  std::uint64_t touching = 0;    // contacts this step (boundary contacts included)
  Worst overlap;                 // largest overlap / smaller radius this step
  Worst tunnel;  // largest closing distance in one step / (R_a + R_b), if > 1/4 and touching soon
  /// Largest approach speed along the line of centres of the contacts begun this step [m/s] (value and
  /// detail); the pair is named only when it is above max_speed.
  Worst approach;
  double dissipated = 0.0;  // J, this step
  double stored = 0.0;      // J, in the springs after this step
  std::uint64_t rebuilds = 0;
  std::uint64_t tested = 0;       // this rank, all steps: candidates the sweep tested (the rest slept)
  double broad_seconds = 0.0;     // rebuilds: tree, ghost import, pair search, history routing
  double pair_seconds = 0.0;      // the pair loop: the law and the sums per body
  double exchange_seconds = 0.0;  // ghost refresh and add-back
};

/// Overlap guard rails (PHYSICS.md §2.7, pkdgrav's three levels): warn, warn loudly, stop.
inline constexpr double kOverlapWarning = 0.03;
inline constexpr double kOverlapLoud = 0.15;
inline constexpr double kOverlapError = 0.5;
/// A pair closing by more than this fraction of R_a + R_b in one step could pass through its partner.
inline constexpr double kTunnelFraction = 0.25;

/// The scales of the contacts for one set of particles (PHYSICS.md §2.8): the spring constants, the
/// contact duration and the step limit that follows from it.
struct SpringScales {
  double k_n = 0.0;              // N/m (given or derived)
  double k_t = 0.0;              // N/m (given or derived)
  double duration = 0.0;         // s, damped contact time of the lightest pair
  double max_dt = 0.0;           // s, duration / steps_per_contact
  double smallest_mass = 0.0;    // kg
  double smallest_radius = 0.0;  // m
};

/// Collective: k_n (given, or m_max (max_speed / (max_overlap R_min))^2), k_t (given, or 2/7 k_n: the one
/// place it is derived) and the contact duration of the lightest pair (reduced mass m_min / 2; the
/// tangential spring's period if it is shorter).
[[nodiscard]] SpringScales spring_scales(const config::Ssdem& c, const particles::ParticleSet& p,
                                         const parallel::Communicator& comm);

/// The contact law for these parameters and spring constants: the one step from the config to the
/// numbers the kernels read (the dashpots from the restitutions, the slots that are on).
[[nodiscard]] dem::Law make_law(const config::Ssdem& c, const SpringScales& scales);

/// The pair kernel's force and torques per candidate pair of one step (written for the touching ones), as
/// one record of nine doubles per pair — force on a, torque on a, torque on b — so that gathering a body's
/// pairs reads one or two cache lines per pair.
struct PairResults {
  static constexpr std::size_t kDoubles = 9;
  HugeVector<double> records;
  void resize(std::size_t n) { records.resize(n * kDoubles); }
  [[nodiscard]] const double* operator[](std::size_t k) const { return records.data() + k * kDoubles; }
};

class Ssdem final : public Collisions, private integrate::DriftWatch {
 public:
  Ssdem(const config::Ssdem& config, const SpringScales& scales);

  /// Spins and spin rates: contacts apply torques.
  static void require_fields(particles::ParticleSet& p);

  // The Collisions interface, for the step (collisions.hpp); built on the calls below.
  [[nodiscard]] std::vector<particles::Field> fields() const override;
  [[nodiscard]] double choose_step(double dt, bool automatic, std::optional<double> checkpoint_dt,
                                   const std::string& file) const override;
  [[nodiscard]] std::string describe_step(double dt) const override;
  /// integrate::kick_drift watched by drift_watch(p).
  void kick_drift(particles::ParticleSet& p, double dt, const parallel::Communicator&) override {
    integrate::kick_drift(p, 0.5 * dt, dt, drift_watch(p));
  }
  /// This module, when the pair list holds exactly the local particles: the drift then also does what
  /// predict(p, dt) and rebuild_due's test of the margins would (the same bits; they use it). Else null.
  [[nodiscard]] integrate::DriftWatch* drift_watch(const particles::ParticleSet& p);
  [[nodiscard]] bool sync_due(const particles::ParticleSet& p, double dt,
                              const parallel::Communicator& comm) override {
    return rebuild_due(p, dt, comm);
  }
  void before_sync() override { histories(carried_); }
  void after_sync(particles::ParticleSet& p, double dt, const parallel::Communicator& comm,
                  const SortParticles& sort) override {
    rebuild(p, dt, std::move(carried_), comm, sort ? sort() : nullptr);
  }
  void set_forces(particles::ParticleSet& p, double dt, const parallel::Communicator& comm) override {
    predict(p, dt);         // from a_n, before evaluate overwrites it
    evaluate(p, dt, comm);  // sets a and dw/dt: no pass that zeroes them first
  }
  /// Each local body's share of its candidate pairs (half a pair each side) at kCandidateWork a pair.
  void add_work(particles::ParticleSet& p) override;
  void check(std::int64_t step, double time) override {
    check_guards(step, time);
    watch(step, time);
  }
  [[nodiscard]] GuardReport take_guard_report() override;
  [[nodiscard]] std::string guard_summary() const override;
  [[nodiscard]] CollisionTally tally() const override {
    return {stats_.dissipated, stats_.stored, stats_.overlap};
  }
  /// The contacts of the last step (boundary contacts included), over all ranks.
  [[nodiscard]] std::vector<Counter> counters() const override { return {{"contacts", stats_.touching}}; }
  /// The histories (ids, springs); and a rebuild at the next step, as the continuation will do.
  [[nodiscard]] std::vector<io::NamedArray> checkpoint_arrays() override;
  void restore(const std::vector<io::NamedArray>& extras, const std::string& path) override;

  /// Collective: whether the pair list must be rebuilt before the contacts at the current positions can
  /// be evaluated — never built, a rebuild asked for, or a body moved (with this step to come) beyond its
  /// margin. dt: the coming step (its velocities are v_{n+1/2}).
  [[nodiscard]] bool rebuild_due(const particles::ParticleSet& p, double dt,
                                 const parallel::Communicator& comm);
  /// The next rebuild_due returns true (after a restart, a checkpoint, or a change of the particles).
  void request_rebuild() { rebuild_requested_ = true; }

  /// The contact histories, by ids, to carry through a migration (then passed to rebuild).
  [[nodiscard]] std::vector<Entry> histories() const;
  /// The same, written over `out` (its capacity reused).
  void histories(std::vector<Entry>& out) const;
  /// Collective: rebuilds the list after the particles were migrated. Searches a spatial tree over the
  /// local particles — `sorted` if given (built over p as it is now, which is then already in its
  /// order), else its own, which reorders them — imports ghosts, finds the candidate pairs, and routes
  /// `histories` (from any rank) to the rank that now holds each pair's first particle. dt: the coming
  /// step.
  void rebuild(particles::ParticleSet& p, double dt, std::vector<Entry> histories,
               const parallel::Communicator& comm, const tree::Tree* sorted = nullptr);

  /// Takes the predicted velocities and spins v + dt/2 a, w + dt/2 dw/dt of the local particles (PHYSICS.md
  /// §1: the velocities are v_{n+1/2}, the accelerations still a_n). Call before evaluate() overwrites
  /// the accelerations.
  void predict(const particles::ParticleSet& p, double dt);
  /// Collective: evaluates every contact at the current positions (after predict()) and sets the
  /// accelerations to force / m and the spin rates to torque / I (I = 2/5 m R^2), overwriting them: the
  /// other forces add theirs afterwards, and no pass has to zero them first. dt = 0 (the force evaluation
  /// before the first step) evaluates the forces without advancing the springs or counting dissipation.
  void evaluate(particles::ParticleSet& p, double dt, const parallel::Communicator& comm);
  /// Throws PhysicsError (the same on every rank) if the last evaluate() found an overlap above
  /// kOverlapError of the smaller radius or a pair about to pass through each other.
  void check_guards(std::int64_t step, double time) const;

  [[nodiscard]] const ContactStats& stats() const { return stats_; }
  [[nodiscard]] const SpringScales& scales() const { return scales_; }
  [[nodiscard]] const dem::Law& law() const { return law_; }
  [[nodiscard]] const PairList& pairs() const { return pairs_; }
  [[nodiscard]] const Bodies& bodies() const { return bodies_; }

  /// Checkpoint form of the histories (this rank's rows): ids and ages, and the spring state.
  [[nodiscard]] std::vector<Entry> checkpoint_entries() const { return histories(); }
  /// Histories read from a checkpoint: used by the next (forced) rebuild.
  void seed(std::vector<Entry> entries) {
    seeded_ = std::move(entries);
    rebuild_requested_ = true;
  }
  [[nodiscard]] std::vector<Entry> take_seeded() { return std::move(seeded_); }

  /// The same bits on any rank count (domain.reproducible): each local body's forces are summed over all
  /// its pairs in the order of its partners' ids. A pair with a ghost is then evaluated on both ranks (the
  /// owner's copy counts in the totals and the checkpoint; its history goes to both), and nothing is
  /// added back to other ranks. Slower: every pair's forces are written and gathered. Set before the
  /// first rebuild.
  void set_reproducible(bool on) { reproducible_ = on; }

 private:
  // integrate::DriftWatch: the drift's pass also predicts, and tests the margins.
  [[nodiscard]] std::span<const std::uint32_t> rows() const override { return row_of_body_; }
  void begin(std::size_t blocks, double h, double dt) override;
  void seen(std::size_t block, std::size_t first, std::size_t end, const particles::ParticleSet& p) override;
  void end() override;
  /// Follows a reordering of the local particles by someone else (a tree build: ParticleSet's row
  /// bookkeeping); if the rows changed otherwise, asks for a rebuild.
  void follow_rows(const particles::ParticleSet& p);

  /// The narrow phase, the law for every touching pair and the sums per body (evaluate.cpp).
  void pair_pass(double dt);
  /// For `threads` threads sharing the sweep: which sides of the pairs are deferred (pair_shared_: the
  /// body's first pair is on an earlier thread), after a rebuild. Reproducible: every local side, and
  /// every local body's pairs in the order of the partners' ids.
  void build_incidence(int threads);
  /// Splits the chunks among `threads` threads into runs of about equal cost (thread_chunks_), by the
  /// pairs in contact at the rebuild: a contact costs the sweep about twice a pair apart.
  void balance_chunks(int threads);
  static constexpr std::size_t kChunkPairs = 8192;  // candidates per chunk of the sweep (evaluate.cpp)
  /// The chunks: of kChunkPairs candidates each, the owned pairs' first and the mirrors' after them, so
  /// that no chunk holds both (the owned ones' give the totals).
  [[nodiscard]] std::size_t owned_chunks() const { return (pairs_.owned() + kChunkPairs - 1) / kChunkPairs; }
  [[nodiscard]] std::size_t chunk_count() const {
    return owned_chunks() + (pairs_.size() - pairs_.owned() + kChunkPairs - 1) / kChunkPairs;
  }
  /// The first candidate of chunk c (c = chunk_count(): the end).
  [[nodiscard]] std::size_t chunk_begin(std::size_t c) const {
    const std::size_t owned = owned_chunks();
    return c < owned ? c * kChunkPairs : std::min(pairs_.size(), pairs_.owned() + (c - owned) * kChunkPairs);
  }
  [[nodiscard]] std::size_t chunk_end(std::size_t c) const {
    return std::min(c < owned_chunks() ? pairs_.owned() : pairs_.size(), chunk_begin(c) + kChunkPairs);
  }
  /// fast_ for bodies [begin, end) with the step dt; whether any is fast.
  bool flag_fast(std::size_t begin, std::size_t end, double dt);
  void collect_stats(const parallel::Communicator& comm);
  /// Collective, after a rebuild's search: drops from the bodies and the ghost layer the ghosts that are
  /// in no pair of this rank.
  void drop_unpaired_ghosts(const parallel::Communicator& comm);
  [[nodiscard]] std::size_t row(std::size_t body) const {
    return row_of_body_.empty() ? body : row_of_body_[body];
  }

  config::Ssdem config_;
  SpringScales scales_;
  dem::Law law_;
  Boundaries boundaries_;
  double predict_dt_ = 0.0;
  bool predicted_ = false;  // the drift watch ran since the last predict: its state and due_ hold
  bool due_ = false;        // some local body beyond its margin (the drift watch)
  bool rebuild_requested_ = true;
  bool built_ = false;
  bool reproducible_ = false;

  Bodies bodies_;
  PairList pairs_;
  domain::Ghosts ghosts_;
  tree::Tree local_tree_, ghost_tree_;
  std::vector<double> margin_;              // per body: how far it may move before the list is rebuilt [m]
  std::vector<Vec3> reference_;             // per local body: position at the rebuild
  std::vector<std::uint32_t> row_of_body_;  // local body -> particle row (empty: the identity)
  std::uint64_t rows_seen_ = 0;             // the particles' rows_version() that row_of_body_ matches
  struct DriftTally {
    int fast = 0, due = 0;
    double moved2 = 0.0;
  };
  std::vector<DriftTally> drift_tally_;  // per block of the drift's pass
  // The histories carried through a domain sync; kept between syncs for its capacity: at 10^5 spheres a
  // fresh one faults in 18 MB of pages, 40 ms of one thread per rebuild, a fifth of the rebuild.
  std::vector<Entry> carried_;
  HugeVector<Load> loads_;  // per body (ghosts too), this step; zero between evaluates,
                            // which zero them as they read them
  /// Per local body, from the last rebuild: 1 / m and 1 / I (I = 2/5 m R^2), which turn its load into
  /// accelerations. Apart from the bodies, whose second line evaluate would otherwise read for them alone.
  struct Inverse {
    double mass, inertia;
  };
  std::vector<Inverse> inverse_;
  std::vector<std::uint8_t> fast_;  // per body: could close a pair by a quarter of its radius in a step
  bool any_local_fast_ = false;     // some local body is (predict())
  // How far the bodies may have gone since the rebuild: a pair's gap closes by at most the two bodies'
  // displacements, each at most the largest of the step, so travel_ grows by twice that per pair pass
  // (ContactArrays::wake).
  double travel_ = 0.0;
  double moved2_ = 0.0;  // the largest squared displacement of a body since the last pair pass
  std::size_t started_since_arranged_ = 0;  // contacts begun since the records were arranged (evaluate.cpp)
  // For the per-body sums on several threads (evaluate.cpp): the thread with a body's first pair adds
  // its forces as it sweeps; a later thread lists its sides of that body (deferred_), added after the
  // sweep. Reproducible: every local body's forces gathered after the sweep from its candidate pairs in
  // partner id order (k << 1 | 1 when the body is the pair's b).
  std::vector<std::uint8_t>
      pair_shared_;  // per candidate: 1 its a's side is not added in the sweep, 2 its b's
  std::vector<std::vector<DeferredLoad>> deferred_;          // per thread, this step
  std::vector<std::uint32_t> incidence_offset_, incidence_;  // reproducible: the local bodies' pairs
  bool incidence_stale_ = true;                              // the pair list changed since they were built
  int incidence_threads_ = 0;                                // the thread count they were built for
  // Several threads: thread t sweeps chunks [thread_chunks_[t], thread_chunks_[t + 1]).
  std::vector<std::size_t> thread_chunks_;
  PairResults results_;                   // reproducible: per candidate pair, this step
  std::vector<PairTotals> chunk_totals_;  // per chunk of candidates, this step (evaluate.cpp)
  std::vector<SweepResult> chunk_sweeps_;
  std::vector<std::vector<std::uint32_t>> fast_pairs_;  // per chunk: the candidates with a fast body
  std::vector<Entry> seeded_;
  struct StepRecord {
    std::uint64_t touching = 0;
    double dissipated = 0.0, stored = 0.0;
    Worst overlap, tunnel, approach;
  } step_;  // this rank, this step
  /// The guards' record (guards.cpp): the worst overlap and approach of the diagnostics interval and of
  /// the run, each with its step and time.
  struct Seen {
    Worst worst;
    std::int64_t step = 0;
    double time = 0.0;
    void offer(const Worst& w, std::int64_t s, double t) {
      if (w.value > worst.value) worst = w, step = s, time = t;
    }
  };
  Seen interval_overlap_, interval_approach_, run_overlap_, run_approach_;
  /// Records this step's worst overlap and approach (after check_guards).
  void watch(std::int64_t step, double time);
  ContactStats stats_;
};

}  // namespace gravel::contact

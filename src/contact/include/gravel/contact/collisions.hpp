// contact: the collision physics of a run behind one interface (ARCHITECTURE.md: none | ssdem, and
// hard_sphere next). The step calls it in its order — after the drift, around the domain sync, in the
// force pass, after the forces — and never asks which model it has.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gravel/config/config.hpp"
#include "gravel/integrate/kick_drift.hpp"
#include "gravel/io/named_array.hpp"
#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"
#include "gravel/tree/tree.hpp"

namespace gravel::contact {

/// The pair with the largest value of some measure (overlap, closing speed), on all ranks.
struct Worst {
  double value = 0.0;  // relative measure (0: none)
  std::uint64_t id_a = 0, id_b = 0;
  double detail = 0.0;  // the absolute size behind it [m]
};

/// What the collisions did in the last force pass, for the diagnostics: totals over all ranks.
struct CollisionTally {
  double dissipated = 0.0;  // J, this step
  double stored = 0.0;      // J, in the springs after this step
  Worst overlap;            // largest overlap / smaller radius this step
};

/// A value the model reports with each diagnostics row (largest overlap, approach speed).
struct Gauge {
  std::string name;  // column of diagnostics.csv
  double value = 0.0;
};

/// What the guards saw over one diagnostics interval.
struct GuardReport {
  std::vector<std::string> warnings;  // one sentence each, for the log
  std::vector<Gauge> gauges;
};

/// A run total the model counts (hard spheres: merges, bounces).
struct Counter {
  std::string name;
  std::uint64_t value = 0;
};

/// Rows of a CSV file the model keeps in the output directory (hard spheres: merges.csv).
struct EventLog {
  std::string file;    // "merges.csv"
  std::string header;  // its first line
  std::vector<std::string> rows;
};

/// Sorts the local particles into the tree order of this step's force pass and returns that tree (tree
/// gravity's, over the particles as they are now), or null when no force module keeps one. The force pass
/// then builds no tree of its own: one tree build per step serves gravity and the contact search.
using SortParticles = std::function<const tree::Tree*()>;

class Collisions {
 public:
  virtual ~Collisions() = default;

  /// The fields the model needs on every particle.
  [[nodiscard]] virtual std::vector<particles::Field> fields() const = 0;
  /// The step the run takes: `dt` if the model allows it, else ConfigError naming `file`; with
  /// `automatic` (run.dt = "auto"), the model's own (a restart keeps `checkpoint_dt`).
  [[nodiscard]] virtual double choose_step(double dt, bool automatic, std::optional<double> checkpoint_dt,
                                           const std::string& file) const = 0;
  /// One line for the log about the model at step dt (empty: nothing to say).
  [[nodiscard]] virtual std::string describe_step(double dt) const = 0;

  /// The opening half kick (dt/2) and the drift (dt) of a step, as this model moves the particles: the
  /// one pass of integrate::kick_drift (the contacts watch it), or, for hard spheres, a drift with its
  /// collisions found and resolved. Collective.
  virtual void kick_drift(particles::ParticleSet& p, double dt, const parallel::Communicator& comm) = 0;
  /// Collective, after the drift: whether the domain sync runs before this step's forces. Without
  /// collisions, every step; with contacts, when the pair list is rebuilt (only then do particles
  /// change rank: between rebuilds the ghosts and the list stay valid). dt: the step being taken.
  [[nodiscard]] virtual bool sync_due(const particles::ParticleSet& p, double dt,
                                      const parallel::Communicator& comm) = 0;
  /// Around a domain sync, which may move particles between ranks: before it, keeps what is keyed by
  /// particle ids (contact histories); after it, rebuilds from them. Collective. A model that searches
  /// space calls `sort` (if set) once, and searches the tree it returns when there is one.
  virtual void before_sync() = 0;
  virtual void after_sync(particles::ParticleSet& p, double dt, const parallel::Communicator& comm,
                          const SortParticles& sort) = 0;
  /// Collective: sets the accelerations (and spin rates) to the collision forces, overwriting them (zero
  /// without collisions); the other forces add theirs afterwards. dt: the step being taken, or 0 for the
  /// evaluation before the first step.
  virtual void set_forces(particles::ParticleSet& p, double dt, const parallel::Communicator& comm) = 0;
  /// After the force pass: throws PhysicsError (the same on every rank) if the step went wrong, and
  /// records what the guards saw for take_guard_report.
  virtual void check(std::int64_t step, double time) = 0;
  [[nodiscard]] virtual CollisionTally tally() const = 0;
  /// Adds to p.work (the balancer's cost per particle and step, in units of tree gravity's work: a
  /// particle-particle interaction) this model's cost per step, when it has one. Deterministic (counts,
  /// not timings), so that the domain, and the run's bits, do not depend on the machine's load.
  virtual void add_work(particles::ParticleSet& /*p*/) {}

  /// What the guards saw since the last call (warnings to log, gauges for diagnostics.csv), and starts a
  /// new interval. The same on every rank.
  [[nodiscard]] virtual GuardReport take_guard_report() { return {}; }
  /// The guards over the whole run, for its last log line ("" if the model has none).
  [[nodiscard]] virtual std::string guard_summary() const { return {}; }

  /// Run totals for the log line and extra columns of diagnostics.csv (none for most models).
  [[nodiscard]] virtual std::vector<Counter> counters() const { return {}; }
  /// This step's rows of the model's event file, taken (the next call returns the next step's); `step`
  /// and `time` are the step's number and the time its drift began.
  [[nodiscard]] virtual EventLog take_events(std::int64_t /*step*/, double /*time*/) { return {}; }

  /// The state a restart needs beyond the particles, as arrays of rows (this rank's). A run that wrote
  /// them goes on as its continuation will (contacts rebuild their list at the next step).
  [[nodiscard]] virtual std::vector<io::NamedArray> checkpoint_arrays() = 0;
  /// Takes that state back from a checkpoint's extra arrays (`path` for errors).
  virtual void restore(const std::vector<io::NamedArray>& extras, const std::string& path) = 0;
};

/// No collisions: the particles pass through each other.
class NoCollisions final : public Collisions {
 public:
  [[nodiscard]] std::vector<particles::Field> fields() const override { return {}; }
  [[nodiscard]] double choose_step(double dt, bool, std::optional<double>,
                                   const std::string&) const override {
    return dt;
  }
  [[nodiscard]] std::string describe_step(double) const override { return {}; }
  void kick_drift(particles::ParticleSet& p, double dt, const parallel::Communicator&) override {
    integrate::kick_drift(p, 0.5 * dt, dt, nullptr);
  }
  [[nodiscard]] bool sync_due(const particles::ParticleSet&, double, const parallel::Communicator&) override {
    return true;
  }
  void before_sync() override {}
  void after_sync(particles::ParticleSet&, double, const parallel::Communicator&,
                  const SortParticles&) override {}
  void set_forces(particles::ParticleSet& p, double, const parallel::Communicator&) override;
  void check(std::int64_t, double) override {}
  [[nodiscard]] CollisionTally tally() const override { return {}; }
  [[nodiscard]] std::vector<io::NamedArray> checkpoint_arrays() override { return {}; }
  void restore(const std::vector<io::NamedArray>&, const std::string&) override {}
};

/// Collective: the model [contacts] asks for, sized for these particles (the contact scales are global).
[[nodiscard]] std::unique_ptr<Collisions> make_collisions(const config::Config& config,
                                                          const particles::ParticleSet& p,
                                                          const parallel::Communicator& comm);

/// The log line describing the model [contacts] asks for ("collisions: ...").
[[nodiscard]] std::string describe(const config::Contacts& contacts);
/// The fields that model needs, without building it.
[[nodiscard]] std::vector<particles::Field> fields_of(const config::Contacts& contacts);

}  // namespace gravel::contact

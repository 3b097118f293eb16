// Simulation::start — the state at the first step: fresh from [initial], or from a checkpoint.
#include <variant>

#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/core/units.hpp"
#include "gravel/handoff/pipeline.hpp"
#include "gravel/handoff/plot_data.hpp"
#include "gravel/ic/generate.hpp"
#include "gravel/io/atomic_file.hpp"
#include "gravel/io/checkpoint.hpp"
#include "gravel/io/handoff_plot_data.hpp"
#include "gravel/io/snapshot.hpp"
#include "gravel/io/sph_input.hpp"
#include "gravel/io/ss.hpp"
#include "gravel/parallel/agree.hpp"
#include "gravel/sim/impact_scene.hpp"
#include "gravel/sim/scene.hpp"
#include "gravel/sim/simulation.hpp"

namespace gravel::sim {
namespace {

/// The handoff stage before step 0: the SPH end state of [handoff] turned into spheres on rank 0 (the
/// stages are serial); the first domain sync shares them out. With handoff.plot_dir, rank 0 also draws the
/// handoff plots there (before the run writes anything). `summary`: a line for the log.
particles::ParticleSet from_handoff(const config::Handoff& h, const parallel::Communicator& comm,
                                    std::string& summary) {
  const io::SphState sph = io::read_sph(h.input, handoff::sph_read_options(h), comm);
  handoff::PipelineResult result;
  parallel::agree(comm, [&] {
    if (comm.is_root()) result = handoff::run_pipeline(sph, handoff::pipeline_params(h));
  });
  if (!h.plot_dir.empty())
    parallel::agree(comm, [&] {
      if (comm.is_root()) io::draw_handoff_plots(h.plot_dir, handoff::plot_data(sph, result));
    });
  const handoff::PipelineReport& r = result.report;
  summary = "handoff " + h.input + ": " + std::to_string(r.n_sph) + " SPH particles -> " +
            std::to_string(r.n_out) + " (" + std::to_string(r.n_core) + " core, " +
            std::to_string(r.n_fragment) + " in " + std::to_string(r.n_fragments) + " fragments, " +
            std::to_string(r.n_spray) + " spray), " + std::to_string(r.n_overlaps) +
            " overlaps, KS distance of the speeds " + format_sig(r.ks_speed) + ", " + format_sig(r.total_s) +
            " s" + (h.plot_dir.empty() ? "" : "; plots in " + h.plot_dir);
  for (const std::string& note : r.notes) summary += "\nhandoff note: " + note;
  return std::move(result.particles);
}

/// Every rank allocates the optional fields any rank's initial particles carry (the handoff's, all on rank
/// 0, carry colour and origin), so that the first migration packs one layout everywhere.
void carry_the_same_fields(particles::ParticleSet& p, const parallel::Communicator& comm) {
  std::uint32_t mask = 0;
  for (const particles::Field f : p.fields()) mask |= 1u << static_cast<unsigned>(f);
  for (const std::uint32_t m : comm.all_gather_v<std::uint32_t>(std::span<const std::uint32_t>(&mask, 1)))
    for (unsigned f = 0; f < static_cast<unsigned>(particles::Field::count_); ++f)
      if (m & (1u << f)) p.require(static_cast<particles::Field>(f));
}

/// The impact scene, built on rank 0 (the first domain sync shares it out); `json` is impact.json's text.
particles::ParticleSet from_impact(const config::Impact& impact, const config::Config& c,
                                   const parallel::Communicator& comm, std::string& summary,
                                   std::string& json) {
  ImpactScene scene;
  parallel::agree(comm, [&] {
    if (comm.is_root()) scene = build_impact_scene(impact, config::gravitational_constant(c), c.run.seed);
  });
  summary = scene.summary;
  comm.broadcast(summary);
  json = scene.json;
  return std::move(scene.particles);
}

/// Initial particles from [initial], each rank its share (the handoff's and the impact's all on rank 0).
particles::ParticleSet initial_particles(const config::Config& c, const parallel::Communicator& comm,
                                         double& time, std::string& summary, std::string& impact_json) {
  time = 0.0;
  if (std::holds_alternative<config::FromHandoff>(c.initial)) return from_handoff(*c.handoff, comm, summary);
  if (const auto* impact = std::get_if<config::Impact>(&c.initial))
    return from_impact(*impact, c, comm, summary, impact_json);
  if (const auto* f = std::get_if<config::SnapshotFile>(&c.initial)) {
    auto snapshot = io::read_snapshot(f->path, comm);
    time = snapshot.meta.time;
    return std::move(snapshot.particles);
  }
  if (const auto* f = std::get_if<config::SsFile>(&c.initial)) {
    auto ss = io::read_ss(f->path, comm);
    time = ss.time;
    return std::move(ss.particles);
  }
  return ic::generate(c.initial, config::gravitational_constant(c), c.run.seed, comm);
}

// Names of the baselines in the checkpoint's extensible state.
constexpr const char* kAngularMomentum[3] = {"initial_angular_momentum_x", "initial_angular_momentum_y",
                                             "initial_angular_momentum_z"};
constexpr const char* kLastRebalance = "domain_last_rebalance";
constexpr const char* kDecomposition = "domain_decomposition";

}  // namespace

void Simulation::start(const StartOptions& options) {
  if (options.restart) {
    start_from_checkpoint(*options.restart);
  } else {
    start_fresh(options.overwrite);
  }
}

void Simulation::start_fresh(bool overwrite) {
  output_.check_fresh(overwrite);
  std::string handoff_summary, impact_json;
  particles_ = initial_particles(config_, comm_, clock_.time, handoff_summary, impact_json);
  carry_the_same_fields(particles_, comm_);
  clock_.step = 0;
  clock_.dt = config_.run.dt;
  setup_collisions(std::nullopt);    // may refuse the step: before anything is written
  output_.prepare_fresh(overwrite);  // only now: a bad input leaves no output folder behind
  if (escapers_.enabled()) escapers_.start_fresh(comm_);
  log_.tee_to(output_.dir() + "/log.txt");
  if (comm_.is_root() && !impact_json.empty())
    io::write_text_atomically(output_.dir() + "/impact.json", impact_json);
  require_fields();
  const std::uint64_t n_total = comm_.sum<std::uint64_t>(particles_.size());

  log_.info("gravel run " + config_.file + ": " + std::to_string(n_total) + " particles on " +
            std::to_string(comm_.size()) + " rank(s)");
  for (const auto& line : describe_modules(config_)) log_.info("  " + line);
  if (!handoff_summary.empty()) log_.info("  " + handoff_summary);
  if (const std::string line = forces_.collisions().describe_step(clock_.dt); !line.empty())
    log_.info("  " + line);

  sync_domain(0, clock_.dt);
  evaluate_forces(0.0, true);
  escapers_.measure_initial_radius(particles_, comm_);
  if (escapers_.enabled())
    log_.info("  escapers leave the run beyond " + format_sig(escapers_.radius(), 4) +
              " m from the centre of mass (" + format_sig(config_.run.escape_radius.value_or(0.0)) +
              " x the initial radius)");
  forces_.collisions().check(0, clock_.time);
  const auto budget = measure_budget();
  initial_energy_ = budget.total();
  initial_angular_momentum_ = analysis::angular_momentum_about_com(budget);
  report(budget);
  if (outcomes_.due(0)) sample_outcome();
  if (output_.snapshot_due(clock_, run_complete(clock_, config_.run)))
    output_.write_snapshot(particles_, clock_, budget);
}

void Simulation::start_from_checkpoint(const std::string& which) {
  std::string path = which;
  if (which == "latest") {
    const auto latest = output_.checkpoints().latest_valid(
        comm_, [&](const io::CheckpointSeries::Rejected& r) { log_.warn("skipping " + r.reason); });
    if (!latest.path) throw IoError(output_.checkpoints().dir() + ": no intact checkpoint to restart from.");
    path = *latest.path;
  }
  io::Checkpoint checkpoint;
  try {
    checkpoint = io::read_checkpoint(path, comm_);
  } catch (const IoError& e) {
    // Point the user at the newest intact checkpoint, if there is one.
    const auto latest = output_.checkpoints().latest_valid(comm_);
    std::string message = e.what();
    if (latest.path && *latest.path != path)
      message += " The newest intact checkpoint is " + *latest.path + " (or use --restart latest).";
    throw IoError(message);
  }
  particles_ = std::move(checkpoint.particles);
  const bool had_slow = comm_.any(particles_.has(particles::Field::slow_acceleration));
  require_fields();
  const auto& s = checkpoint.state;
  // The decomposition the run was using, if the rank count is the same (then the continuation routes
  // particles exactly as the uninterrupted run would); otherwise a fresh one at the first step.
  std::int64_t last_rebalance = -1;
  for (const auto& [name, value] : s.integers)
    if (name == kLastRebalance) last_rebalance = value;
  const bool same_ranks = checkpoint.rank_counts.size() == static_cast<std::size_t>(comm_.size());
  for (const auto& extra : checkpoint.extras) {
    if (extra.name != kDecomposition || !same_ranks || comm_.size() == 1) continue;
    std::vector<double> flat = std::get<std::vector<double>>(extra.values);
    comm_.broadcast(flat);  // on as many ranks as wrote it, rank 0 holds all the rows
    balancer_.restore(domain::Decomposition::deserialise(flat, comm_.size()), last_rebalance);
  }
  clock_ = Clock{s.step, s.time, config_.run.dt};
  setup_collisions(s.dt);
  forces_.collisions().restore(checkpoint.extras, path);
  escapers_.restore(s.doubles, clock_, path, comm_);
  rng_.set_state(s.rng_state);
  dissipated_energy_ = s.dissipated_energy;
  initial_energy_ = s.initial_energy;
  for (const auto& [name, value] : s.doubles)
    for (int k = 0; k < 3; ++k)
      if (name == kAngularMomentum[k]) initial_angular_momentum_[k] = value;

  output_.prepare_restart(clock_.step);
  outcomes_.resume(comm_, clock_.step);
  log_.tee_to(output_.dir() + "/log.txt");
  log_.info("gravel run " + config_.file + ": restarted from " + path + " at step " + std::to_string(s.step) +
            ", t = " + units::format_time(s.time) + ", " + std::to_string(checkpoint.n_total) +
            " particles on " + std::to_string(comm_.size()) + " rank(s)");
  convert_rate(had_slow);
  if (s.dt != clock_.dt)
    log_.warn("run.dt is " + units::format_time(clock_.dt) + " but the checkpoint ran with " +
              units::format_time(s.dt) + "; continuing with run.dt (the continuation is not bit-identical)");
}

void Simulation::setup_collisions(std::optional<double> checkpoint_dt) {
  contact::Collisions& collisions =
      forces_.set_collisions(contact::make_collisions(config_, particles_, comm_));
  clock_.dt = collisions.choose_step(clock_.dt, config_.run.dt_auto, checkpoint_dt, config_.file);
}

void Simulation::convert_rate(bool checkpoint_was_multi_rate) {
  const bool multi_rate = config_.substeps.max > 1;
  if (multi_rate == checkpoint_was_multi_rate) return;
  if (multi_rate) {
    forces_.compute_slow(particles_, comm_, false, 1);
    for (std::size_t i = 0; i < particles_.size(); ++i)
      particles_.acceleration[i] -= particles_.slow_acceleration[i];
  } else {
    for (std::size_t i = 0; i < particles_.size(); ++i)
      particles_.acceleration[i] += particles_.slow_acceleration[i];
  }
  log_.warn(std::string("the checkpoint ran ") + (multi_rate ? "single" : "multi") +
            "-rate and this run is " + (multi_rate ? "multi" : "single") +
            "-rate (gravity.max_substeps): gravity's share of the " +
            "accelerations was split off or added back (the continuation is not bit-identical)");
}

std::string Simulation::write_checkpoint(const char* why) {
  auto t = timers_.scope("checkpoint");
  io::CheckpointState s;
  s.step = clock_.step;
  s.time = clock_.time;
  s.dt = clock_.dt;
  s.rng_state = rng_.state();
  s.dissipated_energy = dissipated_energy_;
  s.initial_energy = initial_energy_;
  s.run_name = config_.run.name;
  s.config_text = config_.text;
  for (int k = 0; k < 3; ++k) s.doubles.emplace_back(kAngularMomentum[k], initial_angular_momentum_[k]);
  for (auto& value : escapers_.checkpoint_values()) s.doubles.push_back(std::move(value));
  s.integers.emplace_back(kLastRebalance, balancer_.last_rebalance());
  // The decomposition (the same on every rank) as rank 0's rows of an extra array.
  io::NamedArray decomposition{kDecomposition, "", 1, std::vector<double>{}};
  if (comm_.is_root()) decomposition.values = balancer_.decomposition().serialise();
  std::vector<io::NamedArray> extras = {decomposition};
  for (auto& a : forces_.collisions().checkpoint_arrays()) extras.push_back(std::move(a));
  const std::string path = output_.checkpoints().write(particles_, s, extras, comm_);
  since_checkpoint_.reset();
  progress_.clear();
  log_.info("checkpoint " + path + " (" + why + ")");
  return path;
}

}  // namespace gravel::sim

#include "gravel/sim/escapers.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <unordered_set>

#include "gravel/analysis/aggregates.hpp"
#include "gravel/core/error.hpp"
#include "gravel/gravity/leaving_sources.hpp"
#include "gravel/parallel/agree.hpp"

namespace gravel::sim {
namespace {

constexpr const char* kInitialRadius = "escape_initial_radius";

/// The particles far enough out to be, or to touch, an escaper: gathered on every rank in rank order.
struct FarSet {
  std::vector<std::uint64_t> id;
  std::vector<Vec3> position, velocity;
  std::vector<double> radius, mass, potential;

  [[nodiscard]] std::size_t size() const { return id.size(); }
};

constexpr std::size_t kPacked = 9;  // x, v, R, m, phi

FarSet gather_far(const particles::ParticleSet& p, const Vec3& centre, double inner,
                  const parallel::Communicator& comm) {
  std::vector<std::uint64_t> ids;
  std::vector<double> packed;
  const bool potentials = p.has(particles::Field::potential);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if ((p.position[i] - centre).norm() <= inner) continue;
    ids.push_back(p.id[i]);
    const Vec3& x = p.position[i];
    const Vec3& v = p.velocity[i];
    packed.insert(packed.end(), {x.x(), x.y(), x.z(), v.x(), v.y(), v.z(), p.radius[i], p.mass[i],
                                 potentials ? p.potential[i] : 0.0});
  }
  FarSet far;
  far.id = comm.all_gather_v<std::uint64_t>(ids);
  const std::vector<double> all = comm.all_gather_v<double>(packed);
  for (std::size_t k = 0; k < far.id.size(); ++k) {
    const double* q = &all[kPacked * k];
    far.position.emplace_back(q[0], q[1], q[2]);
    far.velocity.emplace_back(q[3], q[4], q[5]);
    far.radius.push_back(q[6]);
    far.mass.push_back(q[7]);
    far.potential.push_back(q[8]);
  }
  return far;
}

/// Which members of `far` touch or overlap another member (the aggregates' linking at gap 0).
std::vector<std::uint8_t> touching(const FarSet& far) {
  particles::ParticleSet spheres;
  spheres.resize(far.size());
  spheres.id = far.id, spheres.position = far.position, spheres.radius = far.radius;
  analysis::RowGroups groups(far.size());
  analysis::link_touching(spheres, 0.0, groups);
  std::vector<std::size_t> members(far.size(), 0);
  for (std::size_t k = 0; k < far.size(); ++k) ++members[groups.root(k)];
  std::vector<std::uint8_t> touches(far.size(), 0);
  for (std::size_t k = 0; k < far.size(); ++k) touches[k] = members[groups.root(k)] > 1;
  return touches;
}

}  // namespace

Escapers::Escapers(const config::Config& config, std::string path)
    : factor_(config.run.escape_radius.value_or(0.0)),
      path_(std::move(path)),
      run_name_(config.run.name),
      config_text_(config.text) {}

void Escapers::measure_initial_radius(const particles::ParticleSet& p, const parallel::Communicator& comm) {
  if (!enabled()) return;
  const Vec3 centre = analysis::measure(p, comm).centre_of_mass;
  double farthest = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    farthest = std::max(farthest, (p.position[i] - centre).norm() + p.radius[i]);
  initial_radius_ = comm.max(farthest);
}

Escapers::Retired Escapers::retire(particles::ParticleSet& p, std::vector<Vec3>& gravity_acceleration,
                                   const analysis::EnergyBudget& budget, const config::Gravity& gravity,
                                   const Clock& clock, const parallel::Communicator& comm) {
  if (!enabled() || budget.mass <= 0.0) return {};
  const Vec3 centre = budget.centre_of_mass;
  const Vec3 drift = budget.momentum / budget.mass;
  double r_max = 0.0;
  for (const double r : p.radius) r_max = std::max(r_max, r);
  r_max = comm.max(r_max);
  // A sphere touching one beyond the radius is itself beyond radius - 2 R_max.
  const FarSet far = gather_far(p, centre, radius() - 2.0 * r_max, comm);
  const std::vector<std::uint8_t> touches = touching(far);

  std::unordered_set<std::uint64_t> leaving;
  gravity::LeavingSources sources;
  for (std::size_t k = 0; k < far.size(); ++k) {
    const Vec3 d = far.position[k] - centre;
    const Vec3 u = far.velocity[k] - drift;
    const bool out = d.norm() > radius() && d.dot(u) > 0.0;
    const bool unbound = 0.5 * u.squaredNorm() + far.potential[k] > 0.0;
    if (!out || !unbound || touches[k]) continue;
    leaving.insert(far.id[k]);
    sources.mass.push_back(far.mass[k]);
    sources.radius.push_back(far.radius[k]);
    sources.position.push_back(far.position[k]);
  }
  if (leaving.empty()) return {};

  particles::ParticleSet gone;
  gone.require(p.fields());
  if (records_.particles.empty()) records_.particles.require(p.fields());
  std::vector<std::uint8_t> remove(p.size(), 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!leaving.count(p.id[i])) continue;
    remove[i] = 1;
    gone.append(p, i);
    records_.particles.append(p, i);
    records_.time.push_back(clock.time);
    records_.step.push_back(clock.step);
  }
  const analysis::EnergyBudget carried = analysis::measure(gone, comm);
  analysis::RetiredLedger batch =
      analysis::ledger_of_leaving(carried, gravity::mutual_potential_energy(gravity, sources), clock.time);
  batch.count = leaving.size();
  ledger_ = analysis::combined(ledger_, batch);

  p.erase_if(remove);
  gravity::subtract_pull(gravity, sources, p, gravity_acceleration);
  write(clock, comm);
  return {batch.count, batch.mass};
}

void Escapers::write(const Clock& clock, const parallel::Communicator& comm) const {
  io::SnapshotMeta meta;
  meta.time = clock.time;
  meta.step = clock.step;
  meta.run_name = run_name_;
  meta.config_text = config_text_;
  io::write_escapers(path_, records_, meta, comm);
}

std::vector<std::pair<std::string, double>> Escapers::checkpoint_values() const {
  std::vector<std::pair<std::string, double>> out;
  if (!enabled()) return out;
  out.emplace_back(kInitialRadius, initial_radius_);
  const std::vector<double> values = ledger_.values();
  for (std::size_t k = 0; k < values.size(); ++k)
    out.emplace_back(analysis::RetiredLedger::names()[k], values[k]);
  return out;
}

void Escapers::restore(const std::vector<std::pair<std::string, double>>& values, const Clock& clock,
                       const std::string& checkpoint, const parallel::Communicator& comm) {
  const std::int64_t step = clock.step;
  if (!enabled()) return;
  const auto& names = analysis::RetiredLedger::names();
  std::vector<double> ledger(names.size(), 0.0);
  std::size_t found = 0;
  bool radius_found = false;
  for (const auto& [name, value] : values) {
    if (name == kInitialRadius) initial_radius_ = value, radius_found = true;
    for (std::size_t k = 0; k < names.size(); ++k)
      if (name == names[k]) ledger[k] = value, ++found;
  }
  if (!radius_found)
    throw IoError(checkpoint +
                  ": holds no initial system radius, so run.escape_radius cannot be applied (the run that "
                  "wrote it did not retire escapers; restart without run.escape_radius).");
  if (found == names.size()) ledger_.set_values(ledger);
  records_ = {};
  int exists = 0;
  parallel::agree(comm, [&] { exists = comm.is_root() && std::filesystem::exists(path_); });
  exists = comm.max(exists);
  if (ledger_.count == 0 && !exists) return;
  if (!exists)
    throw IoError(path_ + ": is missing, but " + checkpoint + " counts " + std::to_string(ledger_.count) +
                  " retired escapers.");
  io::Escapers all = io::read_escapers(path_, comm);
  records_.particles.require(all.particles.fields());
  for (std::size_t i = 0; i < all.particles.size(); ++i) {
    if (all.step[i] > step) continue;  // retired after the checkpoint: they will be again
    records_.particles.append(all.particles, i);
    records_.time.push_back(all.time[i]);
    records_.step.push_back(all.step[i]);
  }
  const std::uint64_t kept = comm.sum<std::uint64_t>(records_.particles.size());
  if (kept != ledger_.count)
    throw IoError(path_ + ": holds " + std::to_string(kept) + " escapers retired by step " +
                  std::to_string(step) + ", but " + checkpoint + " counts " + std::to_string(ledger_.count) +
                  ".");
  write(clock, comm);
}

void Escapers::start_fresh(const parallel::Communicator& comm) {
  if (comm.is_root()) std::filesystem::remove(path_);
  comm.barrier();
}

}  // namespace gravel::sim

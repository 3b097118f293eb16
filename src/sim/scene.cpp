#include "gravel/sim/scene.hpp"

#include <numbers>
#include <variant>

#include "gravel/contact/collisions.hpp"
#include "gravel/core/constants.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/core/units.hpp"
#include "gravel/gravity/gravity.hpp"
#include "gravel/sim/forces.hpp"

namespace gravel::sim {
namespace {

std::string describe_body(const config::ImpactBody& b) {
  using Kind = config::ImpactBody::Kind;
  if (b.kind == Kind::snapshot) return "the snapshot " + b.file;
  if (b.kind == Kind::ss) return "the .ss file " + b.file;
  const char* kind = b.kind == Kind::hcp ? "hcp" : b.kind == Kind::random ? "random" : "settled";
  return std::string("a ") + kind + " rubble pile of " + std::to_string(b.n) + " spheres, radius " +
         format_double(b.radius) + " m";
}

std::string describe_initial(const config::Initial& initial) {
  return std::visit(
      [](const auto& c) -> std::string {
        using C = std::decay_t<decltype(c)>;
        if constexpr (std::is_same_v<C, config::UniformSphere>)
          return "uniform sphere, N = " + std::to_string(c.n);
        else if constexpr (std::is_same_v<C, config::Plummer>)
          return "Plummer sphere, N = " + std::to_string(c.n);
        else if constexpr (std::is_same_v<C, config::Kepler>)
          return "Kepler two-body orbit, e = " + format_double(c.eccentricity);
        else if constexpr (std::is_same_v<C, config::SphereCloud>)
          return "cloud of " + std::to_string(c.n) + " equal spheres, packing fraction " +
                 format_double(c.packing_fraction);
        else if constexpr (std::is_same_v<C, config::SnapshotFile>)
          return "gravel snapshot " + c.path;
        else if constexpr (std::is_same_v<C, config::SsFile>)
          return "pkdgrav .ss file " + c.path;
        else if constexpr (std::is_same_v<C, config::Impact>)
          return "impact of " + describe_body(c.impactor) + " on " + describe_body(c.target) + " at " +
                 format_double(c.speed) + " m/s, " + format_double(c.angle * 180.0 / std::numbers::pi) +
                 " degrees, starting " + format_double(c.separation) + " sums of the radii apart";
        else
          return "the handoff stage (SPH end state -> initial conditions, before step 0)";
      },
      initial);
}

}  // namespace

std::vector<std::string> describe_modules(const config::Config& c) {
  std::vector<std::string> out;
  out.push_back("initial conditions: " + describe_initial(c.initial));
  const auto solver = gravity::make_solver(c.gravity);
  out.push_back("gravity: " + gravity::describe(solver));
  out.push_back(std::string("integrator: leapfrog kick-drift-kick with spins, fixed dt = ") +
                (c.run.dt_auto ? "auto (contact duration / contacts.ssdem.steps_per_contact)"
                               : units::format_time(c.run.dt)) +
                (c.substeps.max > 1 ? "; multi-rate: gravity every k <= " + std::to_string(c.substeps.max) +
                                          " steps, k dt <= " + format_double(c.substeps.eta) +
                                          " min sqrt(R / |a_gravity|), kicking k dt / 2 at both ends"
                                    : std::string()));
  out.push_back(contact::describe(c.contacts));
  if (c.uniform_gravity != std::array<double, 3>{0, 0, 0})
    out.push_back("uniform gravity: (" + format_double(c.uniform_gravity[0]) + ", " +
                  format_double(c.uniform_gravity[1]) + ", " + format_double(c.uniform_gravity[2]) +
                  ") m/s^2");
  if (c.domain.reproducible)
    out.push_back(
        "reproducible: the same bits on any rank count (tree gravity replicated on every rank, each "
        "body's contact forces summed by partner id)");
  out.push_back("diagnostics: energy, momentum, angular momentum every " +
                std::to_string(c.diagnostics.every) + " steps; NaN check every step");
  std::string snapshots = "snapshots: HDF5 + XDMF in " + c.output.dir;
  if (c.output.snapshot_every > 0)
    snapshots += ", every " + std::to_string(c.output.snapshot_every) + " steps";
  if (c.output.snapshot_interval) snapshots += ", every " + units::format_time(*c.output.snapshot_interval);
  if (c.output.ss_copy) snapshots += ", with pkdgrav .ss copies";
  out.push_back(snapshots);
  std::string checkpoints = "checkpoints: keep " + std::to_string(c.checkpoint.keep);
  if (c.checkpoint.every > 0) checkpoints += ", every " + std::to_string(c.checkpoint.every) + " steps";
  if (c.checkpoint.wall_interval > 0)
    checkpoints += ", every " + units::format_time(c.checkpoint.wall_interval) + " of wall time";
  if (c.checkpoint.at_end) checkpoints += ", at the end and on SIGTERM/SIGINT/SIGUSR1";
  out.push_back(checkpoints);
  // The fields exactly as the run will allocate them.
  particles::ParticleSet probe;
  Forces(solver).require_fields(probe);
  probe.require(contact::fields_of(c.contacts));
  // The handoff's particles carry their material and the SPH group they came from.
  if (std::holds_alternative<config::FromHandoff>(c.initial))
    probe.require({particles::Field::spin, particles::Field::color, particles::Field::origin});
  // The impact's particles carry the body they belong to (0 target, 1 impactor).
  if (std::holds_alternative<config::Impact>(c.initial)) probe.require(particles::Field::color);
  std::vector<std::string> fields;
  probe.for_each_column(
      [&](const particles::ColumnInfo& info, const auto&) { fields.emplace_back(info.name); });
  out.push_back("particle fields: " + join(fields, ", "));
  return out;
}

}  // namespace gravel::sim

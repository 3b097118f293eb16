// contact: Ssdem as a Collisions model — its step, its log line and its checkpoint arrays.
#include <string>

#include "gravel/contact/ssdem.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/core/units.hpp"
#include "history_arrays.hpp"

namespace gravel::contact {

std::vector<particles::Field> Ssdem::fields() const {
  return {particles::Field::spin, particles::Field::spin_rate};
}

void Ssdem::require_fields(particles::ParticleSet& p) {
  p.require({particles::Field::spin, particles::Field::spin_rate});
}

double Ssdem::choose_step(double dt, bool automatic, std::optional<double> checkpoint_dt,
                          const std::string& file) const {
  // A restart keeps the step the run was using (the same particles give the same step anyway).
  if (automatic) return checkpoint_dt ? *checkpoint_dt : scales_.max_dt;
  if (dt > scales_.max_dt * (1.0 + 1e-12))
    throw ConfigError(
        file + ": run.dt = " + units::format_time(dt) + " is too large for the contacts: their duration is " +
        units::format_time(scales_.duration) + " (k_n = " + format_sig(scales_.k_n) +
        " N/m, lightest particle " + format_sig(scales_.smallest_mass) +
        " kg), so contacts.ssdem.steps_per_contact = " + format_double(config_.steps_per_contact) +
        " allows at most dt = " + units::format_time(scales_.max_dt) + " (or set run.dt = \"auto\").");
  return dt;
}

std::string Ssdem::describe_step(double dt) const {
  return "contacts: k_n = " + format_sig(scales_.k_n) + " N/m, contact duration " +
         units::format_time(scales_.duration) + ", dt = " + units::format_time(dt) + " (" +
         format_sig(scales_.duration / dt) + " steps per contact)";
}

std::vector<io::NamedArray> Ssdem::checkpoint_arrays() {
  std::vector<io::NamedArray> arrays = history_arrays(histories());
  // The continuation rebuilds its pair list from these histories at its first step; so does this run,
  // so that both go on bit-identically.
  request_rebuild();
  return arrays;
}

void Ssdem::restore(const std::vector<io::NamedArray>& extras, const std::string& path) {
  seed(histories_of(extras, path));
}

}  // namespace gravel::contact

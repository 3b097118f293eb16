#include "sph_check.hpp"

#include <cmath>

#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"

namespace gravel::io::sph {

namespace {

std::string vector_text(const Vec3& v) {
  return "(" + format_double(v.x()) + ", " + format_double(v.y()) + ", " + format_double(v.z()) + ")";
}

[[noreturn]] void reject(const std::string& file, const std::string& field, const std::string& where,
                         const std::string& value, const char* rule) {
  throw IoError(file + ": " + field + " of " + where + " is " + value + "; " + rule + ".");
}

bool positive(double x) {
  return std::isfinite(x) && x > 0.0;
}

}  // namespace

std::string particle_at(std::size_t i) {
  return "particle " + std::to_string(i);
}

void check_lengths(const SphState& state, const std::string& file) {
  const std::size_t n = state.size();
  const auto expect = [&](std::size_t rows, const char* what) {
    if (rows != n)
      throw IoError(file + ": " + what + " holds " + std::to_string(rows) + " rows but positions hold " +
                    std::to_string(n) + ".");
  };
  expect(state.velocity.size(), "velocity");
  expect(state.mass.size(), "mass");
  expect(state.density.size(), "density");
  expect(state.smoothing_length.size(), "smoothing length");
  expect(state.material.size(), "material");
  if (state.has_damage()) expect(state.damage.size(), "damage");
}

void check_values(const SphState& state, const std::string& file, const FieldNames& names,
                  const Locate& where) {
  for (std::size_t i = 0; i < state.size(); ++i) {
    if (!state.position[i].allFinite())
      reject(file, names.position, where(i), vector_text(state.position[i]), "positions must be finite");
    if (!state.velocity[i].allFinite())
      reject(file, names.velocity, where(i), vector_text(state.velocity[i]), "velocities must be finite");
    if (!positive(state.mass[i]))
      reject(file, names.mass, where(i), format_double(state.mass[i]), "masses must be finite and > 0");
    if (!positive(state.density[i]))
      reject(file, names.density, where(i), format_double(state.density[i]),
             "densities must be finite and > 0");
    if (!positive(state.smoothing_length[i]))
      reject(file, names.smoothing_length, where(i), format_double(state.smoothing_length[i]),
             "smoothing lengths must be finite and > 0");
    if (state.has_damage() && !(state.damage[i] >= 0.0 && state.damage[i] <= 1.0))
      reject(file, names.damage, where(i), format_double(state.damage[i]), "damage must be in [0, 1]");
  }
}

void apply_units(SphState& state, const SphUnits& units, const std::string& file) {
  if (!positive(units.length) || !positive(units.mass) || !positive(units.time))
    throw IoError(file + ": the units of length, mass and time must be finite and > 0, got " +
                  format_double(units.length) + " m, " + format_double(units.mass) + " kg and " +
                  format_double(units.time) + " s.");
  if (units.length == 1.0 && units.mass == 1.0 && units.time == 1.0) return;  // SI already: keep the bits
  const double speed = units.length / units.time;
  const double density = units.mass / (units.length * units.length * units.length);
  for (std::size_t i = 0; i < state.size(); ++i) {
    state.position[i] *= units.length;
    state.velocity[i] *= speed;
    state.mass[i] *= units.mass;
    state.density[i] *= density;
    state.smoothing_length[i] *= units.length;
  }
  state.time *= units.time;
}

}  // namespace gravel::io::sph

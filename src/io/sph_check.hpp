// io (internal): the checks every SPH reader and writer applies, with one-sentence errors naming the file,
// the field as the file calls it and the particle.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

#include "gravel/io/sph_input.hpp"

namespace gravel::io::sph {

/// How a file names each field in messages: "/rho" (a dataset), "column rho" (text), ...
struct FieldNames {
  std::string position, velocity, mass, density, smoothing_length, damage;
};

/// Where particle i is in the file, for messages: "particle 12" or "line 17 (particle 12)".
using Locate = std::function<std::string(std::size_t)>;

[[nodiscard]] std::string particle_at(std::size_t i);

/// Throws IoError unless every array of `state` but damage has state.size() rows and damage has that many
/// or none: "<file>: <what> holds <k> rows but positions hold <n>."
void check_lengths(const SphState& state, const std::string& file);

/// Throws IoError "<file>: <field> of <where> is <value>; <rule>." for the first particle with a
/// non-finite position or velocity, mass, density or smoothing length <= 0 (or not finite), or damage
/// outside [0, 1]. Checks particles in order, fields in the order of FieldNames.
void check_values(const SphState& state, const std::string& file, const FieldNames& names,
                  const Locate& where = particle_at);

/// Multiplies every field by its unit (velocity by length / time, density by mass / length^3). Throws
/// IoError naming `file` unless the three units are finite and > 0.
void apply_units(SphState& state, const SphUnits& units, const std::string& file);

}  // namespace gravel::io::sph

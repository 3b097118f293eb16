// particles: the end state of an SPH simulation as plain SI arrays — what io/ reads from miluphcuda, SWIFT or
// text files, what ic/ synthesises for tests and what handoff/ turns into N-body particles. Here, below all
// three, so that none of them depends on another for it. Knows no file format, no MPI and no N-body
// particles.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "gravel/core/vec3.hpp"

namespace gravel::particles {

/// One SPH snapshot, particle i in row i of every array. All arrays but `damage` have size() rows;
/// `damage` has size() rows or none. Readers guarantee finite values, mass, density and smoothing length
/// > 0 and damage in [0, 1].
struct SphState {
  std::vector<Vec3> position;            // m
  std::vector<Vec3> velocity;            // m/s
  std::vector<double> mass;              // kg
  std::vector<double> density;           // kg/m^3
  std::vector<double> smoothing_length;  // m, as the SPH code defines it (no kernel convention applied)
  std::vector<std::int32_t> material;    // material id (0 where the file has none)
  std::vector<double> damage;            // scalar damage D in [0, 1] (1 = fully damaged); empty if unknown
  double time = 0.0;                     // s: simulation time of the snapshot (0 if the file has none)
  std::string source;                    // the file it was read from ("" for a synthetic state)

  [[nodiscard]] std::size_t size() const noexcept { return position.size(); }
  [[nodiscard]] bool has_damage() const noexcept { return !damage.empty(); }

  /// Sets every array to n rows (damage too if `with_damage`, else empty), keeping existing rows.
  void resize(std::size_t n, bool with_damage) {
    position.resize(n, Vec3::Zero());
    velocity.resize(n, Vec3::Zero());
    mass.resize(n, 0.0);
    density.resize(n, 0.0);
    smoothing_length.resize(n, 0.0);
    material.resize(n, 0);
    damage.resize(with_damage ? n : 0, 0.0);
  }
};

}  // namespace gravel::particles

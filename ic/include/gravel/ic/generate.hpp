// ic: the generated kinds of config::Initial, dispatched. Reading files is io/'s business, not this one's.
#pragma once

#include <cstdint>

#include "gravel/config/config.hpp"
#include "gravel/ic/range.hpp"
#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::ic {

/// True for the kinds this module generates (uniform_sphere, plummer, kepler, sphere_cloud); false for file
/// kinds.
[[nodiscard]] bool is_generated(const config::Initial& initial) noexcept;

/// Number of particles of a generated kind (n, or 2 for kepler). Throws ConfigError for a file kind.
[[nodiscard]] std::uint64_t particle_count(const config::Initial& initial);

/// Particles `range` of the generated kind, as sampled (see each generator). G [m^3 kg^-1 s^-2] is used by
/// the kinds with velocities in equilibrium (plummer, kepler). Throws ConfigError for a file kind.
[[nodiscard]] particles::ParticleSet generate(const config::Initial& initial, double G, std::uint64_t seed,
                                              Range range);

enum class Frame {
  as_sampled,      // positions and velocities as the generator drew them
  centre_of_mass,  // shifted so the centre of mass of the whole set is at the origin and at rest
};

/// Collective: this rank's block_range share of the generated kind, by default moved into the centre-of-
/// mass frame of the whole set. Bit for bit the same particles whatever the number of ranks.
[[nodiscard]] particles::ParticleSet generate(const config::Initial& initial, double G, std::uint64_t seed,
                                              const parallel::Communicator& comm,
                                              Frame frame = Frame::centre_of_mass);

}  // namespace gravel::ic

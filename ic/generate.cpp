#include "gravel/ic/generate.hpp"

#include <type_traits>

#include "gravel/core/error.hpp"
#include "gravel/ic/centre_of_mass.hpp"
#include "gravel/ic/kepler.hpp"
#include "gravel/ic/plummer.hpp"
#include "gravel/ic/sphere_cloud.hpp"
#include "gravel/ic/uniform_sphere.hpp"

namespace gravel::ic {
namespace {

template <class Kind>
constexpr bool generated_kind =
    std::is_same_v<Kind, config::UniformSphere> || std::is_same_v<Kind, config::Plummer> ||
    std::is_same_v<Kind, config::Kepler> || std::is_same_v<Kind, config::SphereCloud>;

[[noreturn]] void not_generated(const std::string& kind, const std::string& path) {
  throw ConfigError("Initial conditions of kind '" + kind + "' are read from the file '" + path +
                    "', not generated.");
}

}  // namespace

bool is_generated(const config::Initial& initial) noexcept {
  return std::visit([](const auto& p) { return generated_kind<std::decay_t<decltype(p)>>; }, initial);
}

std::uint64_t particle_count(const config::Initial& initial) {
  return std::visit(
      [](const auto& p) -> std::uint64_t {
        using Kind = std::decay_t<decltype(p)>;
        if constexpr (std::is_same_v<Kind, config::UniformSphere> || std::is_same_v<Kind, config::Plummer> ||
                      std::is_same_v<Kind, config::SphereCloud>)
          return p.n < 0 ? 0 : static_cast<std::uint64_t>(p.n);
        else if constexpr (std::is_same_v<Kind, config::Kepler>)
          return 2;
        else if constexpr (std::is_same_v<Kind, config::SnapshotFile>)
          not_generated("snapshot", p.path);
        else if constexpr (std::is_same_v<Kind, config::SsFile>)
          not_generated("ss", p.path);
        else if constexpr (std::is_same_v<Kind, config::Impact>)
          throw ConfigError(
              "Initial conditions of kind 'impact' are assembled by the run (sim), not generated.");
        else
          throw ConfigError(
              "Initial conditions of kind 'handoff' come from the handoff stage, not generated.");
      },
      initial);
}

particles::ParticleSet generate(const config::Initial& initial, double G, std::uint64_t seed, Range range) {
  return std::visit(
      [&](const auto& p) -> particles::ParticleSet {
        using Kind = std::decay_t<decltype(p)>;
        if constexpr (std::is_same_v<Kind, config::UniformSphere>)
          return uniform_sphere(p, seed, range);
        else if constexpr (std::is_same_v<Kind, config::Plummer>)
          return plummer(p, G, seed, range);
        else if constexpr (std::is_same_v<Kind, config::Kepler>)
          return kepler(p, G, range);
        else if constexpr (std::is_same_v<Kind, config::SphereCloud>)
          return sphere_cloud(p, seed, range);
        else if constexpr (std::is_same_v<Kind, config::SnapshotFile>)
          not_generated("snapshot", p.path);
        else if constexpr (std::is_same_v<Kind, config::SsFile>)
          not_generated("ss", p.path);
        else if constexpr (std::is_same_v<Kind, config::Impact>)
          throw ConfigError(
              "Initial conditions of kind 'impact' are assembled by the run (sim), not generated.");
        else
          throw ConfigError(
              "Initial conditions of kind 'handoff' come from the handoff stage, not generated.");
      },
      initial);
}

particles::ParticleSet generate(const config::Initial& initial, double G, std::uint64_t seed,
                                const parallel::Communicator& comm, Frame frame) {
  const Range range = block_range(particle_count(initial), comm.rank(), comm.size());
  particles::ParticleSet set = generate(initial, G, seed, range);
  if (frame == Frame::centre_of_mass) to_centre_of_mass_frame(set, comm);
  return set;
}

}  // namespace gravel::ic

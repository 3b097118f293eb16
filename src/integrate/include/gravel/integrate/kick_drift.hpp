// integrate: the opening of a kick-drift-kick step in one pass over the particles, with whoever must see
// each particle's new state (the contacts) looking at it while it is still in cache.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "gravel/particles/particle_set.hpp"

namespace gravel::integrate {

/// A module that must see the particles right after the opening kick and drift (the contacts: predicted
/// velocities and the pair list's margins). kick_drift cuts the watched bodies into blocks and calls
/// seen() for each block right after kicking and drifting it, from several threads at once for different
/// blocks.
class DriftWatch {
 public:
  virtual ~DriftWatch() = default;
  /// The watched bodies' rows, body k in row rows()[k] (empty: body k is row k). Every particle is one
  /// watched body.
  [[nodiscard]] virtual std::span<const std::uint32_t> rows() const = 0;
  /// Before the pass: it has `blocks` blocks; h is the half kick, dt the drift.
  virtual void begin(std::size_t blocks, double h, double dt) = 0;
  /// Bodies [first, end), block `block`, were just kicked and drifted.
  virtual void seen(std::size_t block, std::size_t first, std::size_t end,
                    const particles::ParticleSet& p) = 0;
  /// After the pass (on the calling thread).
  virtual void end() = 0;
};

/// Bodies per block of kick_drift with a watch: the block's five columns stay in L1 for seen().
inline constexpr std::size_t kDriftBlock = 256;

/// v += h a (and spin += h spin_rate when spins exist), then x += dt v: the same bits as kick(p, h) and
/// drift(p, dt). With a watch, in the watch's body order, one block at a time, calling watch->seen.
void kick_drift(particles::ParticleSet& p, double h, double dt, DriftWatch* watch);

}  // namespace gravel::integrate

// io: pkdgrav .ss files (PHYSICS.md §8.1): raw records in file units, and their conversion to and from
// SI ParticleSets, read and written by all ranks together. Knows the format and its units, not physics.
//
// Layout: XDR (big-endian) 16-byte header {double time; int32 n; int32 magic = -1}, then n 96-byte records
// {double mass, radius, pos[3], vel[3], spin[3]; int32 color, org_idx}; file size = 16 + 96 n. pkdgrav's
// MPI-IO builds write the same layout in native (little-endian) byte order; readers accept both, telling
// them apart by which byte order makes the size match n. Reduced .ss files (magic -10101) are refused.
//
// Units: pkdgrav uses G = 1 with length 1 au and mass 1 M_sun. gravel takes au and M_sun from
// core/constants.hpp and derives the time unit T = sqrt(au^3 / (G M_sun)) from gravel's own G, so that
// G = 1 holds exactly in file units (pkdgrav's ss.h constants give G = 0.999992 instead). T is about
// 1 yr / 2 pi = 5.0226e6 s. Velocities are in au / T, spins in rad / T.
//
// Exactness: the raw layer round-trips byte for byte (read a file, write it back: identical bytes, NaN
// payloads included). File units -> SI -> file units cannot be bit-exact for every double, because the unit
// factors are not powers of two and x -> round(x * a) is not injective over a binade; each conversion is one
// correctly rounded multiplication or division, so ParticleSet -> .ss -> ParticleSet (and .ss -> SI -> .ss)
// agrees to within 2^-52 relative (1 ulp).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::io {

inline constexpr std::int32_t ss_magic_standard = -1;
inline constexpr std::int32_t ss_magic_reduced = -10101;
inline constexpr std::size_t ss_header_bytes = 16;
inline constexpr std::size_t ss_record_bytes = 96;

/// One particle as stored, in file units (M_sun, au, au/T, rad/T).
struct SsRecord {
  double mass = 0.0;
  double radius = 0.0;
  std::array<double, 3> position{};
  std::array<double, 3> velocity{};
  std::array<double, 3> spin{};
  std::int32_t color = 0;
  std::int32_t org_idx = 0;  // pkdgrav's original index; negative: member -1 - org_idx of a rigid aggregate
  friend bool operator==(const SsRecord&, const SsRecord&) = default;
};

/// A whole .ss file in file units.
struct SsFile {
  double time = 0.0;  // in T
  std::vector<SsRecord> records;
  bool big_endian = true;  // XDR; false: native little-endian (pkdgrav MPI-IO builds)
};

/// Decodes the bytes of a .ss file; `name` is used in error messages. Throws IoError naming it for a
/// buffer shorter than the header, a bad or reduced magic number, n < 0, or a size other than 16 + 96 n.
[[nodiscard]] SsFile decode_ss(std::span<const std::byte> bytes, const std::string& name);
/// The exact bytes of `file` in its byte order.
[[nodiscard]] std::vector<std::byte> encode_ss(const SsFile& file);

/// Serial whole-file read and (atomic) write of the raw layer.
[[nodiscard]] SsFile read_ss_file(const std::string& path);
void write_ss_file(const std::string& path, const SsFile& file);

/// The SI value of one file unit of each quantity.
struct SsUnits {
  double length;    // m per au
  double mass;      // kg per M_sun
  double time;      // s per T
  double velocity;  // (m/s) per (au/T)
};
[[nodiscard]] const SsUnits& ss_units();

/// Particle `i` of `set` in file units; org_idx = id (an id above 2^31 - 1 is an IoError naming `path`),
/// color = the color field or 3 (pkdgrav's default "planetesimal" green) without one, spin 0 without one.
[[nodiscard]] SsRecord to_ss_record(const particles::ParticleSet& set, std::size_t i,
                                    const std::string& path);
/// Stores `record` in SI as particle `i` of `set`, which must carry Field::spin and Field::color; the id is
/// left to the caller.
void from_ss_record(const SsRecord& record, particles::ParticleSet& set, std::size_t i);

/// A .ss file read as SI particles.
struct SsParticles {
  particles::ParticleSet particles;  // this rank's contiguous block of records; spin and color enabled
  double time = 0.0;                 // s
  std::int64_t n_total = 0;
  bool ids_from_org_idx = false;  // true: id = org_idx (all >= 0 and unique); false: id = record index
  bool big_endian = true;
};

/// Collective: each rank reads its contiguous share of records with MPI-IO, converts to SI, and validates
/// (same IoError on every rank for a bad header, size, value or mass, naming the file and particle).
[[nodiscard]] SsParticles read_ss(const std::string& path, const parallel::Communicator& comm);

/// Collective and atomic: every rank writes its particles' records at its offset (rank order) with MPI-IO,
/// big-endian; `time` in s.
void write_ss(const std::string& path, const particles::ParticleSet& local, double time,
              const parallel::Communicator& comm);

}  // namespace gravel::io

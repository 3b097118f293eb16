// io: reading SPH end states (miluphcuda HDF5, SWIFT/Gadget HDF5, plain or gzip-compressed text tables)
// into one plain SI struct, for the handoff. Knows file layouts and units, not what the handoff does.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/sph_state.hpp"

namespace gravel::io {

using particles::SphState;

enum class SphFormat {
  automatic,   // detect_sph_format()
  miluphcuda,  // root-level /x, /v, /m, /rho, /sml, /material_type (PHYSICS.md §8.3)
  swift,       // /PartType0/Coordinates, ... and the /Units group (PHYSICS.md §8.4); Gadget-2 style too
  text,        // a whitespace- or comma-separated table, plain or gzip-compressed
};

/// "auto", "miluphcuda", "swift", "text" (also "gadget" for swift); nullopt for anything else.
[[nodiscard]] std::optional<SphFormat> sph_format_from_name(std::string_view name) noexcept;
[[nodiscard]] std::string_view sph_format_name(SphFormat format) noexcept;

/// The SI value of one file unit of length, mass and time: {1e3, 1, 1} reads kilometres, kilograms,
/// seconds (and so km/s and kg/km^3). Velocities scale by length / time, densities by mass / length^3.
struct SphUnits {
  double length = 1.0;  // m
  double mass = 1.0;    // kg
  double time = 1.0;    // s
};

/// Columns of a text table by number, 0-based (the first column is 0). Used instead of the header names,
/// e.g. for miluphcuda's ASCII output, whose columns depend on its compile flags (PHYSICS.md §8.3).
struct SphColumnNumbers {
  std::size_t x = 0, y = 1, z = 2;
  std::size_t vx = 3, vy = 4, vz = 5;
  std::size_t mass = 6;
  std::size_t density = 7;
  std::size_t smoothing_length = 8;
  std::optional<std::size_t> material;  // absent: material 0
  std::optional<std::size_t> damage;    // absent: no damage
};

struct SphReadOptions {
  SphFormat format = SphFormat::automatic;
  /// Text and miluphcuda files: the units the file is in. SWIFT files: used only if the file has no
  /// /Units group (a Gadget-style file); otherwise the group's cgs factors apply.
  SphUnits units;
  /// Text only: nullopt maps columns by the names of the header line (see read_sph_text).
  std::optional<SphColumnNumbers> columns;
};

/// Which reader `path` needs, from its content: an HDF5 file (signature at offset 0 or at a user-block
/// size 512, 1024, ...) with a /PartType0 group is swift, one with a /x dataset is miluphcuda; a file that
/// is not HDF5 is text (so .txt, .dat, .csv, .gz and miluphcuda's numbered ASCII outputs all are). Throws
/// IoError if the file does not exist, if it is HDF5 but has neither layout, or if its name ends in .h5,
/// .hdf5 or .hdf but it is not HDF5.
[[nodiscard]] SphFormat detect_sph_format(const std::string& path);

/// miluphcuda HDF5 (PHYSICS.md §8.3), on the calling rank alone (plain serial H5Fopen). Required: /x, /v
/// [N, 3], /m, /rho, /sml [N], /material_type [N] (any integer type); optional: /time,
/// /DIM_root_of_damage_tensile (D^(1/3); damage = its cube). Values are multiplied by `units`.
[[nodiscard]] SphState read_miluphcuda(const std::string& path, const SphUnits& units = {});

/// SWIFT or Gadget-2 HDF5 (PHYSICS.md §8.4), serial. Group /PartType0: Coordinates, Velocities [N, 3];
/// Masses [N] (or a non-zero /Header MassTable[0]); Density or Densities; SmoothingLength or
/// SmoothingLengths; optional MaterialIDs. Float or double datasets. Units: the /Units attributes
/// "Unit length in cgs (U_L)", "Unit mass in cgs (U_M)", "Unit time in cgs (U_t)" (cgs values of one file
/// unit), or `fallback_units` (SI) if there is no /Units group. Time: /Header attribute Time. A snapshot
/// split over several files (/Header NumFilesPerSnapshot > 1) is an error.
[[nodiscard]] SphState read_swift(const std::string& path, const SphUnits& fallback_units = {});

/// A text table, plain or gzip-compressed (zlib reads both; the name does not matter), serial. Blank lines
/// and lines starting with '#' are skipped; values are separated by blanks, tabs or commas. Without
/// `columns` the columns are found by name, case-insensitively, on the header line: the first non-comment
/// line if it does not start with a number, else the last comment line before the data (its '#' removed).
/// Names: x y z; vx vy vz; m|mass; rho|density; h|sml|hsml|smoothing_length; optional
/// material|mat|material_type|material_id|materialids; optional damage. Material ids must be integers
/// (written as 3 or 3.0). Values are multiplied by `units`.
[[nodiscard]] SphState read_sph_text(const std::string& path, const std::optional<SphColumnNumbers>& columns,
                                     const SphUnits& units = {});

/// One of the above, chosen by options.format (detect_sph_format() for automatic). Serial.
/// Every reader throws IoError for a file it cannot read, a missing required field, arrays of different
/// lengths, a non-finite value, a mass, density or smoothing length <= 0, or damage outside [0, 1]: one
/// sentence naming the file, the field (dataset or column) and the particle index (0-based row; text files
/// also give the line). The returned state's `source` is `path`.
[[nodiscard]] SphState read_sph(const std::string& path, const SphReadOptions& options = {});

/// Collective: rank `root` reads `path` with read_sph(); the other ranks return an empty state (with
/// `source` set). If the read fails, every rank throws the same IoError.
[[nodiscard]] SphState read_sph(const std::string& path, const SphReadOptions& options,
                                const parallel::Communicator& comm, int root = 0);

}  // namespace gravel::io

// io: writing SPH states in the layouts sph_input.hpp reads (miluphcuda HDF5, SWIFT HDF5, text), for
// synthetic end states, fixtures and exports. Files appear complete or not at all (atomic_file.hpp).
#pragma once

#include <string>

#include "gravel/io/sph_input.hpp"
#include "gravel/particles/sph_state.hpp"

namespace gravel::io {

/// miluphcuda layout, serial, SI (the units miluphcuda runs use): /time [1], /x, /v [N, 3], /m, /rho,
/// /sml [N] (float64), /material_type [N] (int32), /DIM_root_of_damage_tensile [N] = D^(1/3) if the
/// state has damage. Throws IoError if the arrays of `state` have different lengths or the file cannot be
/// written.
void write_miluphcuda(const std::string& path, const SphState& state);

/// Which dataset names a SWIFT file uses: snapshots write plurals (Densities, SmoothingLengths), initial
/// conditions the Gadget singulars (Density, SmoothingLength) (PHYSICS.md §8.4).
enum class SwiftNames { snapshot, initial_conditions };

/// The cgs value of one unit of the file, as in SWIFT's /Units group. Default: cgs itself.
struct SwiftUnits {
  double length_cgs = 1.0;  // cm
  double mass_cgs = 1.0;    // g
  double time_cgs = 1.0;    // s
};

/// SWIFT layout, serial: /Header (NumPart_ThisFile, NumPart_Total, NumPart_Total_HighWord, MassTable,
/// Time, NumFilesPerSnapshot = 1, Dimension = 3), /Units (the five "Unit ... in cgs (U_.)" attributes),
/// /PartType0: Coordinates, Velocities [N, 3], Masses, Densit(y|ies), SmoothingLength(s) [N] as float64
/// in `units`, MaterialIDs [N] int32, ParticleIDs [N] uint64 = 1..N. Damage is not written (SWIFT has
/// none). Throws IoError as write_miluphcuda.
void write_swift(const std::string& path, const SphState& state, const SwiftUnits& units = {},
                 SwiftNames names = SwiftNames::snapshot);

/// Text table, serial: a comment line naming the source and units, then the header line
/// "# x y z vx vy vz m rho h material[ damage]" and one row per particle, values divided by `units`, each
/// the shortest decimal that reads back to the same double. Gzip-compressed if `path` ends in ".gz".
/// Throws IoError as write_miluphcuda.
void write_sph_text(const std::string& path, const SphState& state, const SphUnits& units = {});

}  // namespace gravel::io

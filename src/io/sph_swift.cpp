// io: the SWIFT / Gadget-2 HDF5 reader (PHYSICS.md §8.4): gas particles in /PartType0, units in /Units.
#include <cmath>
#include <optional>

#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/io/sph_input.hpp"
#include "h5_attributes.hpp"
#include "h5_columns.hpp"
#include "h5_file.hpp"
#include "h5_handle.hpp"
#include "sph_check.hpp"
#include "sph_h5.hpp"

namespace gravel::io {

namespace {

constexpr const char* kGas = "/PartType0";

bool has_group(hid_t file, const char* name) {
  if (H5Lexists(file, name, H5P_DEFAULT) <= 0) return false;
  H5O_info_t info;
  if (H5Oget_info_by_name2(file, name, &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0) return false;
  return info.type == H5O_TYPE_GROUP;
}

/// A numeric attribute holding one number (SWIFT writes 1-element arrays, h5py scalars).
double single_number(hid_t object, const std::string& object_name, const std::string& name,
                     const std::string& path) {
  if (!h5::has_attribute(object, name))
    throw IoError(path + ": attribute \"" + name + "\" of " + object_name + " is missing.");
  const auto values = h5::read_double_array_attribute(object, name, path);
  if (values.size() != 1)
    throw IoError(path + ": attribute \"" + name + "\" of " + object_name + " holds " +
                  std::to_string(values.size()) + " values, expected 1.");
  return values[0];
}

/// The SI units of the file: the /Units group's cgs factors, else `fallback`.
SphUnits file_units(hid_t file, const SphUnits& fallback, const std::string& path) {
  if (!has_group(file, "/Units")) return fallback;
  h5::Handle units = h5::own(H5Gopen2(file, "/Units", H5P_DEFAULT), H5Gclose, path, "open group /Units");
  SphUnits si;
  si.length = single_number(units, "/Units", "Unit length in cgs (U_L)", path) * 1e-2;  // cm -> m
  si.mass = single_number(units, "/Units", "Unit mass in cgs (U_M)", path) * 1e-3;      // g -> kg
  si.time = single_number(units, "/Units", "Unit time in cgs (U_t)", path);
  return si;
}

/// The first of `names` that is a dataset of `group`.
std::optional<std::string> first_present(hid_t group, std::initializer_list<const char*> names) {
  for (const char* name : names)
    if (h5::has_dataset(group, name)) return std::string(name);
  return std::nullopt;
}

std::string label(const std::string& name) {
  return std::string(kGas) + "/" + name;
}

}  // namespace

SphState read_swift(const std::string& path, const SphUnits& fallback_units) {
  h5::QuietErrors quiet;
  h5::Handle file = h5::open_serial(path);
  if (!has_group(file, kGas)) throw IoError(path + ": group /PartType0 (the SPH gas particles) is missing.");

  SphState state;
  state.source = path;
  std::optional<double> table_mass;
  std::optional<double> header_count;  // /Header NumPart_ThisFile[0]
  if (has_group(file, "/Header")) {
    h5::Handle header = h5::own(H5Gopen2(file, "/Header", H5P_DEFAULT), H5Gclose, path, "open group /Header");
    if (h5::has_attribute(header, "NumFilesPerSnapshot")) {
      const double files = single_number(header, "/Header", "NumFilesPerSnapshot", path);
      if (files != 1.0)
        throw IoError(path + ": the snapshot is split over " + format_double(files) +
                      " files (/Header NumFilesPerSnapshot); only single-file snapshots can be read.");
    }
    if (h5::has_attribute(header, "Time")) state.time = single_number(header, "/Header", "Time", path);
    if (h5::has_attribute(header, "NumPart_ThisFile")) {
      const auto counts = h5::read_double_array_attribute(header, "NumPart_ThisFile", path);
      if (!counts.empty()) header_count = counts[0];
    }
    if (h5::has_attribute(header, "MassTable")) {
      const auto table = h5::read_double_array_attribute(header, "MassTable", path);
      if (!table.empty() && table[0] != 0.0) table_mass = table[0];
    }
  }
  const SphUnits units = file_units(file, fallback_units, path);

  h5::Handle gas = h5::own(H5Gopen2(file, kGas, H5P_DEFAULT), H5Gclose, path, "open group /PartType0");
  sph::require_dataset(gas, "Coordinates", path, label("Coordinates"), "positions");
  const std::size_t n = sph::dataset_rows(gas, "Coordinates", 3, path, label("Coordinates"));
  if (n == 0) throw IoError(path + ": dataset /PartType0/Coordinates holds no particles.");
  const std::string reference = label("Coordinates");
  if (header_count && *header_count != static_cast<double>(n))
    throw IoError(path + ": /Header NumPart_ThisFile[0] says " + format_double(*header_count) +
                  " gas particles but " + reference + " holds " + std::to_string(n) + " rows.");

  sph::require_dataset(gas, "Velocities", path, label("Velocities"), "velocities");
  const auto masses = first_present(gas, {"Masses"});
  if (!masses && !table_mass)
    throw IoError(path + ": dataset /PartType0/Masses (masses) is missing and /Header MassTable[0] is 0.");
  const auto density = first_present(gas, {"Densities", "Density"});
  if (!density)
    throw IoError(path + ": dataset /PartType0/Densities or /PartType0/Density (densities) is missing.");
  const auto sml = first_present(gas, {"SmoothingLengths", "SmoothingLength"});
  if (!sml)
    throw IoError(path +
                  ": dataset /PartType0/SmoothingLengths or /PartType0/SmoothingLength (smoothing "
                  "lengths) is missing.");
  const auto material = first_present(gas, {"MaterialIDs"});

  sph::expect_rows(sph::dataset_rows(gas, "Velocities", 3, path, label("Velocities")), n, path,
                   label("Velocities"), reference);
  for (const auto& name : {masses, density, sml, material})
    if (name)
      sph::expect_rows(sph::dataset_rows(gas, *name, 1, path, label(*name)), n, path, label(*name),
                       reference);

  state.resize(n, false);
  sph::read_whole(gas, "Coordinates", H5T_NATIVE_DOUBLE, state.position.data(), path, reference);
  sph::read_whole(gas, "Velocities", H5T_NATIVE_DOUBLE, state.velocity.data(), path, label("Velocities"));
  if (masses)
    sph::read_whole(gas, *masses, H5T_NATIVE_DOUBLE, state.mass.data(), path, label(*masses));
  else
    state.mass.assign(n, *table_mass);
  sph::read_whole(gas, *density, H5T_NATIVE_DOUBLE, state.density.data(), path, label(*density));
  sph::read_whole(gas, *sml, H5T_NATIVE_DOUBLE, state.smoothing_length.data(), path, label(*sml));
  if (material)
    sph::read_whole(gas, *material, H5T_NATIVE_INT32, state.material.data(), path, label(*material));
  if (!std::isfinite(state.time)) throw IoError(path + ": attribute \"Time\" of /Header is not finite.");

  sph::check_values(state, path,
                    {reference, label("Velocities"), masses ? label(*masses) : "/Header MassTable[0]",
                     label(*density), label(*sml), ""});
  sph::apply_units(state, units, path);
  return state;
}

}  // namespace gravel::io

// io: SPH states written in SWIFT's HDF5 layout (PHYSICS.md §8.4), in units chosen by the caller.
#include <array>
#include <cstdint>
#include <vector>

#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/io/atomic_file.hpp"
#include "gravel/io/sph_output.hpp"
#include "h5_attributes.hpp"
#include "h5_handle.hpp"
#include "sph_check.hpp"
#include "sph_h5.hpp"

namespace gravel::io {

namespace {

void write_number(hid_t object, const std::string& name, double value, const std::string& path) {
  const std::array<double, 1> one = {value};  // SWIFT writes its scalars as 1-element arrays
  h5::write_array_attribute(object, name, std::span<const double>(one), path);
}

h5::Handle create_group(hid_t file, const char* name, const std::string& path) {
  return h5::own(H5Gcreate2(file, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, path,
                 std::string("create group ") + name);
}

std::vector<double> scaled(const std::vector<double>& values, double factor) {
  std::vector<double> out(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) out[i] = values[i] / factor;
  return out;
}

std::vector<Vec3> scaled(const std::vector<Vec3>& values, double factor) {
  std::vector<Vec3> out(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) out[i] = values[i] / factor;
  return out;
}

}  // namespace

void write_swift(const std::string& path, const SphState& state, const SwiftUnits& units, SwiftNames names) {
  sph::check_lengths(state, path);
  for (double u : {units.length_cgs, units.mass_cgs, units.time_cgs})
    if (!(u > 0.0 && std::isfinite(u)))
      throw IoError(path + ": SWIFT units must be finite and > 0, got " + format_double(u) + ".");
  // SI value of one file unit
  const double length = units.length_cgs * 1e-2;
  const double mass = units.mass_cgs * 1e-3;
  const double time = units.time_cgs;
  const std::size_t n = state.size();
  const bool snapshot = names == SwiftNames::snapshot;

  h5::QuietErrors quiet;
  write_atomically(path, [&](const std::string& temp) {
    h5::Handle file = sph::create_serial(temp, path);
    {
      h5::Handle header = create_group(file, "/Header", path);
      const std::array<std::uint64_t, 6> counts = {n, 0, 0, 0, 0, 0};
      const std::array<std::uint64_t, 6> high = {n >> 32, 0, 0, 0, 0, 0};
      const std::array<double, 6> table = {0, 0, 0, 0, 0, 0};
      h5::write_array_attribute(header, "NumPart_ThisFile", std::span<const std::uint64_t>(counts), path);
      h5::write_array_attribute(header, "NumPart_Total", std::span<const std::uint64_t>(counts), path);
      h5::write_array_attribute(header, "NumPart_Total_HighWord", std::span<const std::uint64_t>(high), path);
      h5::write_array_attribute(header, "MassTable", std::span<const double>(table), path);
      write_number(header, "Time", state.time / time, path);
      write_number(header, "NumFilesPerSnapshot", 1.0, path);
      write_number(header, "Dimension", 3.0, path);
    }
    {
      h5::Handle group = create_group(file, "/Units", path);
      write_number(group, "Unit length in cgs (U_L)", units.length_cgs, path);
      write_number(group, "Unit mass in cgs (U_M)", units.mass_cgs, path);
      write_number(group, "Unit time in cgs (U_t)", units.time_cgs, path);
      write_number(group, "Unit current in cgs (U_I)", 1.0, path);
      write_number(group, "Unit temperature in cgs (U_T)", 1.0, path);
    }
    h5::Handle gas = create_group(file, "/PartType0", path);
    const auto write_doubles = [&](const char* name, std::size_t components, const void* data) {
      sph::write_whole(gas, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, n, components, data, path);
    };
    write_doubles("Coordinates", 3, scaled(state.position, length).data());
    write_doubles("Velocities", 3, scaled(state.velocity, length / time).data());
    write_doubles("Masses", 1, scaled(state.mass, mass).data());
    write_doubles(snapshot ? "Densities" : "Density", 1,
                  scaled(state.density, mass / (length * length * length)).data());
    write_doubles(snapshot ? "SmoothingLengths" : "SmoothingLength", 1,
                  scaled(state.smoothing_length, length).data());
    sph::write_whole(gas, "MaterialIDs", H5T_STD_I32LE, H5T_NATIVE_INT32, n, 1, state.material.data(), path);
    std::vector<std::uint64_t> ids(n);
    for (std::size_t i = 0; i < n; ++i) ids[i] = i + 1;
    sph::write_whole(gas, "ParticleIDs", H5T_STD_U64LE, H5T_NATIVE_UINT64, n, 1, ids.data(), path);
    h5::check(H5Fflush(file, H5F_SCOPE_LOCAL), path, "flush the file");
  });
}

}  // namespace gravel::io

// io: the miluphcuda HDF5 reader (PHYSICS.md §8.3): root-level datasets, one row per SPH particle.
#include <cmath>

#include "gravel/core/error.hpp"
#include "gravel/io/sph_input.hpp"
#include "h5_columns.hpp"
#include "h5_file.hpp"
#include "h5_handle.hpp"
#include "sph_check.hpp"
#include "sph_h5.hpp"

namespace gravel::io {

SphState read_miluphcuda(const std::string& path, const SphUnits& units) {
  h5::QuietErrors quiet;
  h5::Handle file = h5::open_serial(path);
  const std::string root = "/";

  sph::require_dataset(file, "x", path, "/x", "positions");
  const std::size_t n = sph::dataset_rows(file, "x", 3, path, "/x");
  if (n == 0) throw IoError(path + ": dataset /x holds no particles.");
  struct Field {
    const char* name;
    const char* meaning;
    std::size_t components;
  };
  for (const Field& f : {Field{"v", "velocities", 3}, Field{"m", "masses", 1}, Field{"rho", "densities", 1},
                         Field{"sml", "smoothing lengths", 1}, Field{"material_type", "material ids", 1}}) {
    const std::string label = root + f.name;
    sph::require_dataset(file, f.name, path, label, f.meaning);
    sph::expect_rows(sph::dataset_rows(file, f.name, f.components, path, label), n, path, label, "/x");
  }
  const bool with_damage = h5::has_dataset(file, "DIM_root_of_damage_tensile");
  if (with_damage)
    sph::expect_rows(
        sph::dataset_rows(file, "DIM_root_of_damage_tensile", 1, path, "/DIM_root_of_damage_tensile"), n,
        path, "/DIM_root_of_damage_tensile", "/x");

  SphState state;
  state.source = path;
  state.resize(n, with_damage);
  sph::read_whole(file, "x", H5T_NATIVE_DOUBLE, state.position.data(), path, "/x");
  sph::read_whole(file, "v", H5T_NATIVE_DOUBLE, state.velocity.data(), path, "/v");
  sph::read_whole(file, "m", H5T_NATIVE_DOUBLE, state.mass.data(), path, "/m");
  sph::read_whole(file, "rho", H5T_NATIVE_DOUBLE, state.density.data(), path, "/rho");
  sph::read_whole(file, "sml", H5T_NATIVE_DOUBLE, state.smoothing_length.data(), path, "/sml");
  sph::read_whole(file, "material_type", H5T_NATIVE_INT32, state.material.data(), path, "/material_type");
  if (with_damage) {
    sph::read_whole(file, "DIM_root_of_damage_tensile", H5T_NATIVE_DOUBLE, state.damage.data(), path,
                    "/DIM_root_of_damage_tensile");
    for (double& d : state.damage) d = d * d * d;  // miluphcuda stores D^(1/3)
  }
  if (h5::has_dataset(file, "time")) {
    const auto rows = sph::dataset_rows(file, "time", 1, path, "/time");
    if (rows != 1)
      throw IoError(path + ": dataset /time holds " + std::to_string(rows) + " values, expected 1.");
    sph::read_whole(file, "time", H5T_NATIVE_DOUBLE, &state.time, path, "/time");
    if (!std::isfinite(state.time)) throw IoError(path + ": dataset /time is not finite.");
  }

  sph::check_values(state, path, {"/x", "/v", "/m", "/rho", "/sml", "/DIM_root_of_damage_tensile"});
  sph::apply_units(state, units, path);
  return state;
}

}  // namespace gravel::io

// io: SPH states written in miluphcuda's HDF5 layout (PHYSICS.md §8.3).
#include <cmath>
#include <vector>

#include "gravel/io/atomic_file.hpp"
#include "gravel/io/sph_output.hpp"
#include "h5_handle.hpp"
#include "sph_check.hpp"
#include "sph_h5.hpp"

namespace gravel::io {

void write_miluphcuda(const std::string& path, const SphState& state) {
  sph::check_lengths(state, path);
  h5::QuietErrors quiet;
  write_atomically(path, [&](const std::string& temp) {
    h5::Handle file = sph::create_serial(temp, path);
    const std::size_t n = state.size();
    sph::write_whole(file, "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, 1, &state.time, path);
    sph::write_whole(file, "x", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, n, 3, state.position.data(), path);
    sph::write_whole(file, "v", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, n, 3, state.velocity.data(), path);
    sph::write_whole(file, "m", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, n, 1, state.mass.data(), path);
    sph::write_whole(file, "rho", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, n, 1, state.density.data(), path);
    sph::write_whole(file, "sml", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, n, 1, state.smoothing_length.data(),
                     path);
    sph::write_whole(file, "material_type", H5T_STD_I32LE, H5T_NATIVE_INT32, n, 1, state.material.data(),
                     path);
    if (state.has_damage()) {
      std::vector<double> root(n);
      for (std::size_t i = 0; i < n; ++i) root[i] = std::cbrt(state.damage[i]);
      sph::write_whole(file, "DIM_root_of_damage_tensile", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, n, 1,
                       root.data(), path);
    }
    h5::check(H5Fflush(file, H5F_SCOPE_LOCAL), path, "flush the file");
  });
}

}  // namespace gravel::io

// io: DIR/handoff_plot_data.h5 — the handoff's input and output as plain tables for scripts/plot_handoff.py.
#include "gravel/io/handoff_plot_data.hpp"

#include <mpi.h>

#include <filesystem>

#include "gravel/core/error.hpp"
#include "gravel/io/hdf5_table.hpp"
#include "gravel/parallel/communicator.hpp"

namespace gravel::io {
namespace {

void check_lengths(const HandoffPlotSample& s, const std::string& side, const std::string& path) {
  const std::size_t n = s.position.size();
  if (s.speed.size() != n || s.mass.size() != n || s.radius.size() != n || s.is_core.size() != n ||
      s.material.size() != n)
    throw IoError(path + ": the " + side + " sample has " + std::to_string(n) + " positions but " +
                  std::to_string(s.speed.size()) + " speeds, " + std::to_string(s.mass.size()) + " masses, " +
                  std::to_string(s.radius.size()) + " radii, " + std::to_string(s.is_core.size()) +
                  " core flags and " + std::to_string(s.material.size()) + " materials.");
}

void add_sample(std::vector<NamedArray>& arrays, const std::string& side, const HandoffPlotSample& s) {
  std::vector<double> position;
  position.reserve(3 * s.position.size());
  for (const Vec3& x : s.position) position.insert(position.end(), {x.x(), x.y(), x.z()});
  arrays.push_back({side + "_position", "m", 3, std::move(position)});
  arrays.push_back({side + "_speed", "m/s", 1, s.speed});
  arrays.push_back({side + "_mass", "kg", 1, s.mass});
  arrays.push_back({side + "_radius", "m", 1, s.radius});
  arrays.push_back({side + "_is_core", "", 1, std::vector<std::int32_t>(s.is_core.begin(), s.is_core.end())});
  arrays.push_back({side + "_material", "", 1, s.material});
}

}  // namespace

std::string handoff_plot_data_path(const std::string& dir) {
  return (std::filesystem::path(dir) / "handoff_plot_data.h5").string();
}

void write_handoff_plot_data(const std::string& path, const HandoffPlotData& data) {
  check_lengths(data.input, "input", path);
  check_lengths(data.output, "output", path);
  std::vector<NamedArray> arrays;
  add_sample(arrays, "input", data.input);
  add_sample(arrays, "output", data.output);
  const Vec3& v = data.frame_velocity;
  const Attributes attributes = {{"frame_velocity", std::vector<double>{v.x(), v.y(), v.z()}},
                                 {"ks_speed", data.ks_speed},
                                 {"ks_speed_core", data.ks_speed_core},
                                 {"material_ids", data.material_ids},
                                 {"material_ks", data.material_ks},
                                 {"sph_group_masses", data.sph_group_masses},
                                 {"body_masses", data.body_masses},
                                 {"source", data.source}};
  // The caller's rank alone: the handoff's particles all live on rank 0.
  const parallel::Communicator self(MPI_COMM_SELF);
  write_table(path, arrays, attributes, self);
}

}  // namespace gravel::io

// io: the handoff's plots — DIR/handoff_plot_data.h5 (the SPH input and the output spheres with their
// speeds in the centre-of-mass frame, materials, the fragment spectrum) and scripts/plot_handoff.py, which
// draws DIR/*.png from it. Plain arrays: knows nothing of the handoff's stages (handoff/plot_data.hpp fills
// them in).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gravel/core/vec3.hpp"

namespace gravel::io {

/// One side of the handoff, one row per particle.
struct HandoffPlotSample {
  std::vector<Vec3> position;  // m
  std::vector<double> speed;   // m/s: |v - V_com|, the speed the report's KS distance compares
  std::vector<double> mass;    // kg
  std::vector<double> radius;  // m: the output's spheres; the input's equal-volume (3 m / 4 pi rho)^(1/3)
  std::vector<std::uint8_t> is_core;   // 1 core, 0 ejecta
  std::vector<std::int32_t> material;  // SPH material id
};

struct HandoffPlotData {
  HandoffPlotSample input;                 // the SPH end state
  HandoffPlotSample output;                // the spheres written
  Vec3 frame_velocity = Vec3::Zero();      // m/s: V_com, the SPH input's centre-of-mass velocity
  double ks_speed = 0.0;                   // the report's KS distance (all particles)
  double ks_speed_core = 0.0;              // and for the core alone (in the core's frame)
  std::vector<std::int64_t> material_ids;  // the materials, ascending
  std::vector<double> material_ks;         // the KS distance of each material's speeds
  /// The fragment spectrum, heaviest first [kg]: the SPH groups and the output's bodies.
  std::vector<double> sph_group_masses, body_masses;
  std::string source;  // the SPH file, for the titles
};

/// The file the data goes to and the script reads: DIR/handoff_plot_data.h5.
[[nodiscard]] std::string handoff_plot_data_path(const std::string& dir);

/// Serial (the calling rank alone), atomic: datasets input_{position,speed,mass,radius,is_core,material}
/// and the same for output_, attributes frame_velocity, ks_speed, ks_speed_core, material_ids,
/// material_ks, sph_group_masses, body_masses, source. Throws IoError naming
/// `path` if a sample's arrays differ in length or the file cannot be written.
void write_handoff_plot_data(const std::string& path, const HandoffPlotData& data);

/// Serial: creates `dir`, writes the data file there, then runs /usr/bin/python3 plot_handoff.py DIR
/// (its output goes to DIR/plot_handoff.log). Returns the PNGs' paths as the script lists them. Throws
/// IoError, one sentence naming the script or the log, if the script is missing or python, h5py or
/// matplotlib fails; the data file is left in place then.
std::vector<std::string> draw_handoff_plots(const std::string& dir, const HandoffPlotData& data);

}  // namespace gravel::io

// handoff: what the handoff plots show (io/handoff_plot_data.hpp), taken from the SPH input and the
// pipeline's result — shared by `gravel handoff --plot` and `gravel run` with handoff.plot_dir.
#pragma once

#include "gravel/handoff/pipeline.hpp"
#include "gravel/io/handoff_plot_data.hpp"
#include "gravel/particles/sph_state.hpp"

namespace gravel::handoff {

/// Positions, masses, materials, core flags and speeds |v - V_com| (V_com = result.frame_velocity, the
/// frame of the report's ks_speed) of both sides, the per-material KS distances and the spectrum; the
/// input's radii are the equal-volume (3 m / (4 pi rho))^(1/3), the output's its spheres; output ids
/// [0, n_core) are the core.
[[nodiscard]] io::HandoffPlotData plot_data(const particles::SphState& sph, const PipelineResult& result);

}  // namespace gravel::handoff

// bench: the two-sphere head-on collision of PHYSICS.md §9.1 run through the whole contact module (pair list,
// law, sums, leapfrog) — what the SSDEM validation test and `gravel accuracy contacts` measure.
#pragma once

namespace gravel::bench {

/// Spheres of 2 and 3 kg (reduced mass 1.2 kg), radius 0.5 m, approaching at 0.1 m/s along x, k_n = 1e4 N/m,
/// only the normal slot on. They touch `phase` steps (in [0, 1)) after the step that starts the run, so
/// phase 0 is a contact that begins exactly on a step and 0.5 one that begins mid-step.
struct HeadOnCase {
  double eps_n = 0.5;
  double steps_per_contact = 30.0;  // dt = analytic contact duration / this
  double phase = 0.5;
};

/// Measured by linear interpolation of the gap between steps.
struct HeadOnResult {
  double eps_n = 0.0;           // -(relative speed after) / (relative speed before)
  double duration = 0.0;        // s, from first touch to separation
  double max_overlap = 0.0;     // m, largest overlap at a step
  double momentum_error = 0.0;  // |P_after - P_before| / |p_1 before|
  double dt = 0.0;              // s
  int steps = 0;                // taken until the spheres separated
};

/// The analytic damped linear spring (PHYSICS.md §9.1) for the same case: duration pi / w1 and
/// x_max = v0 / w0 exp(-(alpha / w1) atan(w1 / alpha)).
struct HeadOnAnalytic {
  double duration = 0.0;
  double max_overlap = 0.0;
};

[[nodiscard]] HeadOnAnalytic head_on_analytic(double eps_n);

/// Runs the case on MPI_COMM_SELF. Throws std::runtime_error if the spheres have not separated after ten
/// contact durations.
[[nodiscard]] HeadOnResult head_on_collision(const HeadOnCase& c);

}  // namespace gravel::bench

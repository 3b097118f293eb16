// gravity: the solver chosen by the config ([gravity] solver), with "none" as a real alternative.
#pragma once

#include <string>
#include <variant>

#include "gravel/config/config.hpp"
#include "gravel/gravity/direct_sum.hpp"
#include "gravel/gravity/tree_gravity.hpp"

namespace gravel::gravity {

/// No self-gravity: adds nothing, allocates nothing.
struct NoGravity {
  void add_accelerations(particles::ParticleSet&, const parallel::Communicator&, bool) {}
};

using Solver = std::variant<NoGravity, DirectSum, TreeGravity>;

[[nodiscard]] Solver make_solver(const config::Gravity& config);

/// Short name for logs and `gravel check`: "none", "direct (spline softening)", ...
[[nodiscard]] std::string describe(const Solver& solver);

/// Sorts the local particles into the tree order of the solver's next force evaluation and returns that
/// tree, if the solver keeps one (tree gravity, not replicated); else null and the particles stay put.
/// Call between the drift and the force pass, which then builds no tree of its own.
[[nodiscard]] const tree::Tree* sort_particles(Solver& solver, particles::ParticleSet& p);

/// The particles will move before the solver's next force evaluation (multi-rate stepping: contact
/// steps between gravity's): drops the tree that sort_particles prepared.
void positions_will_move(Solver& solver);

/// Whether the solver computes potentials (then particles need Field::potential).
[[nodiscard]] inline bool has_potential(const Solver& solver) {
  return !std::holds_alternative<NoGravity>(solver);
}

}  // namespace gravel::gravity

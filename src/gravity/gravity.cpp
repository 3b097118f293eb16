#include "gravel/gravity/gravity.hpp"

#include "gravel/core/strings.hpp"

namespace gravel::gravity {

Solver make_solver(const config::Gravity& config) {
  return std::visit(
      [](const auto& c) -> Solver {
        using C = std::decay_t<decltype(c)>;
        if constexpr (std::is_same_v<C, config::GravityNone>)
          return NoGravity{};
        else if constexpr (std::is_same_v<C, config::GravityDirect>)
          return DirectSum(c);
        else
          return TreeGravity(c);
      },
      config);
}

const tree::Tree* sort_particles(Solver& solver, particles::ParticleSet& p) {
  auto* tree = std::get_if<TreeGravity>(&solver);
  if (tree == nullptr || !tree->reorders_particles()) return nullptr;
  tree->prepare(p);
  return &tree->tree();
}

void positions_will_move(Solver& solver) {
  if (auto* tree = std::get_if<TreeGravity>(&solver)) tree->forget_prepared();
}

std::string describe(const Solver& solver) {
  if (std::holds_alternative<NoGravity>(solver)) return "none";
  if (const auto* t = std::get_if<TreeGravity>(&solver)) {
    const auto& p = t->params();
    static const char* names[] = {"", "monopole", "quadrupole", "octupole", "hexadecapole"};
    return "Barnes-Hut tree, theta = " + format_double(p.theta) + ", multipoles to order " +
           std::to_string(p.order) + " (" + names[p.order] + "), buckets of " +
           std::to_string(p.bucket_size) + ", spline softening (2h = R_i + R_j)";
  }
  const auto& s = std::get<DirectSum>(solver).params().softening;
  return s.kernel == config::Softening::Kernel::spline ? "direct summation, spline softening (2h = R_i + R_j)"
                                                       : "direct summation, Plummer softening";
}

}  // namespace gravel::gravity

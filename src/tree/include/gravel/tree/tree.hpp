// tree: the spatial tree over one rank's particles — build, geometry, multipole moments, ball queries.
// Knows positions, masses and radii; never forces, never MPI.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gravel/particles/particle_set.hpp"
#include "gravel/tree/cell.hpp"
#include "gravel/tree/multipoles.hpp"

namespace gravel::tree {

/// Set by the caller: tree gravity passes config::GravityTree's, whose defaults are the [gravity] keys'
/// (config/keys.hpp); the tree has none of its own.
struct TreeParams {
  int bucket_size = 0;  // most particles in a leaf
  int order = 0;        // multipole order 1..4 (1: monopole only)
  double theta = 0.0;   // opening angle, for Cell::r_open
};

/// A binary spatial tree (pkdgrav-style k-d tree): each cell's tight bounding box is split at the midpoint
/// of its longest side, down to leaves (buckets) of at most `bucket_size` particles. Particles are permuted
/// into tree order, so every cell holds a contiguous range of them.
class Tree {
 public:
  /// Builds the tree over `p` and reorders `p` into tree order (all columns). Uses OpenMP threads.
  /// After: cells()[0] is the root (if p is not empty); every cell's children follow it (depth first).
  void build(particles::ParticleSet& p, const TreeParams& params);

  [[nodiscard]] const std::vector<Cell>& cells() const { return cells_; }
  [[nodiscard]] const Cell& root() const { return cells_.front(); }
  [[nodiscard]] bool empty() const { return cells_.empty(); }
  /// Indices of the leaf cells, in tree order of their particles.
  [[nodiscard]] const std::vector<std::uint32_t>& leaves() const { return leaves_; }
  /// The kernel coefficients of cell c's multipoles (terms::n_gradient_coefficients floats, see
  /// multipoles.hpp; to be used with the cell's mass and b_max).
  [[nodiscard]] const float* multipoles(std::size_t c) const {
    return &multipoles_[c * terms::n_gradient_coefficients];
  }
  [[nodiscard]] const TreeParams& params() const { return params_; }
  [[nodiscard]] int depth() const { return depth_; }
  /// For the tree order: the particle now at index i was at index original_index()[i] before build().
  [[nodiscard]] const std::vector<std::uint32_t>& original_index() const { return original_index_; }
  /// Bytes held by the tree (cells, multipoles, index), for memory reports.
  [[nodiscard]] std::size_t bytes() const;
  /// Wall time of the last build(): partition + reorder, and geometry + multipoles.
  [[nodiscard]] double build_seconds() const { return build_seconds_; }
  [[nodiscard]] double moments_seconds() const { return moments_seconds_; }

  /// Calls visit(j) for every particle j with |x_j - centre| <= radius (positions as at build time, in
  /// tree order). Visits whole cells whose box lies inside the ball without testing each particle.
  template <class Visit>
  void for_each_within(std::span<const Vec3> positions, const Vec3& centre, double radius,
                       Visit&& visit) const;

 private:
  struct Summarised {
    std::int32_t cell = -1;
    RawMoments moments{};
  };
  /// Fills geometry, r_open and multipoles of cell c and its subtree (post-order), except for subtrees
  /// already in `done`; returns c's raw moments about its centre of mass.
  RawMoments summarise(const particles::ParticleSet& p, std::int32_t c, std::span<const Summarised> done);

  TreeParams params_;
  std::vector<Cell> cells_;
  std::vector<std::uint32_t> leaves_;
  std::vector<float> multipoles_;
  std::vector<std::uint32_t> original_index_;
  int depth_ = 0;
  double build_seconds_ = 0.0;
  double moments_seconds_ = 0.0;
};

template <class Visit>
void Tree::for_each_within(std::span<const Vec3> positions, const Vec3& centre, double radius,
                           Visit&& visit) const {
  if (cells_.empty()) return;
  const double r2 = radius * radius;
  std::uint32_t stack[256];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Cell& c = cells_[stack[--top]];
    if (c.box.distance_squared(centre) > r2) continue;
    if (c.box.max_distance(centre) <= radius) {  // the whole cell is inside
      for (std::uint32_t j = c.first; j < c.first + c.count; ++j) visit(j);
      continue;
    }
    if (c.is_leaf()) {
      for (std::uint32_t j = c.first; j < c.first + c.count; ++j)
        if ((positions[j] - centre).squaredNorm() <= r2) visit(j);
      continue;
    }
    stack[top++] = static_cast<std::uint32_t>(c.right);
    stack[top++] = static_cast<std::uint32_t>(c.left);
  }
}

}  // namespace gravel::tree

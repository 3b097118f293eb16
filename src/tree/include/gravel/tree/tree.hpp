// tree: the spatial tree over one rank's particles — build, geometry, ball queries. Knows positions,
// masses and radii; never forces (gravity adds its opening radii and multipoles), never MPI.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "gravel/particles/particle_set.hpp"
#include "gravel/tree/cell.hpp"

namespace gravel::tree {

/// A binary spatial tree (pkdgrav-style k-d tree): each cell's tight bounding box is split at the midpoint
/// of its longest side, down to leaves (buckets) of at most `bucket_size` particles. Particles are permuted
/// into tree order, so every cell holds a contiguous range of them.
class Tree {
 public:
  /// A cell while the tree is being built (build.cpp's partitioner makes them): its particles and
  /// children only; the geometry is filled in once the cells are in place.
  struct Split {
    std::uint32_t first = 0, count = 0;
    std::int32_t left = -1, right = -1;
  };

  /// Builds the tree over `p` with leaves of at most `bucket_size` particles (the caller's choice: tree
  /// gravity's [gravity] bucket_size, the contacts' own) and reorders `p` into tree order (all columns,
  /// recorded by ParticleSet::permute). Uses OpenMP threads. After: cells()[0] is the root (if p is not
  /// empty); every cell's children follow it (depth first); every cell's geometry is filled in.
  /// `lent`: memory the caller rewrites after the build anyway (tree gravity's multipole coefficients of
  /// the last build), for the build's scratch if large enough: a fresh buffer faults its pages in on
  /// every build (10^6 particles: 40 MB, ~30 ms of a 0.52 s force evaluation at 2 threads).
  void build(particles::ParticleSet& p, int bucket_size, std::span<std::byte> lent = {});

  [[nodiscard]] const std::vector<Cell>& cells() const { return cells_; }
  [[nodiscard]] const Cell& root() const { return cells_.front(); }
  [[nodiscard]] bool empty() const { return cells_.empty(); }
  /// Indices of the leaf cells, in tree order of their particles.
  [[nodiscard]] const std::vector<std::uint32_t>& leaves() const { return leaves_; }
  /// Roots of the subtrees that were built in parallel, in depth-first order: disjoint, together they hold
  /// every leaf, and every cell above them is an ancestor of one. A bottom-up pass can do them in
  /// parallel, then the few cells above.
  [[nodiscard]] const std::vector<std::uint32_t>& subtree_roots() const { return subtree_roots_; }
  /// Indices into subtree_roots(), the subtree with the most particles first: the order for a dynamic
  /// schedule over them, which then ends with small ones. (In depth-first order, the last of ~20 subtrees
  /// of unequal size could leave one thread working alone for a twentieth of the pass.)
  [[nodiscard]] const std::vector<std::uint32_t>& subtrees_largest_first() const { return largest_first_; }
  [[nodiscard]] int bucket_size() const { return bucket_size_; }
  [[nodiscard]] int depth() const { return depth_; }
  /// For the tree order: the particle now at index i was at index original_index()[i] before build().
  [[nodiscard]] const std::vector<std::uint32_t>& original_index() const { return original_index_; }
  /// Bytes held by the tree (cells, index), for memory reports.
  [[nodiscard]] std::size_t bytes() const;
  /// Wall time of the last build(): partition, reorder and geometry.
  [[nodiscard]] double build_seconds() const { return build_seconds_; }

  /// Calls visit(j) for every particle j with |x_j - centre| <= radius (positions as at build time, in
  /// tree order). Visits whole cells whose box lies inside the ball without testing each particle.
  template <class Visit>
  void for_each_within(std::span<const Vec3> positions, const Vec3& centre, double radius,
                       Visit&& visit) const;

 private:
  /// Fills the geometry of cell c and its subtree (post-order), stopping at the cells in `done`.
  void summarise(const particles::ParticleSet& p, std::uint32_t c, std::span<const std::uint32_t> done);

  int bucket_size_ = 0;
  std::vector<Cell> cells_;
  std::vector<std::uint32_t> leaves_;
  std::vector<std::uint32_t> subtree_roots_;
  std::vector<std::uint32_t> largest_first_;
  std::vector<std::uint32_t> original_index_;
  // The subtrees' cells, each built by one thread into its own array, kept from one build to the next
  // (a fresh array per subtree paid its page faults in every build: 4,000 of them, 30 ms of a 10^6-particle
  // build on one thread). Only the topology, 16 bytes a cell; the geometry is filled in after.
  std::vector<std::vector<Split>> staging_;
  int depth_ = 0;
  double build_seconds_ = 0.0;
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

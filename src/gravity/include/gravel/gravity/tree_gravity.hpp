// gravity: Barnes-Hut tree gravity — the walk builds per-bucket interaction lists, SIMD kernels evaluate
// them.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "gravel/config/config.hpp"
#include "gravel/core/huge_pages.hpp"
#include "gravel/gravity/cell_moments.hpp"
#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"
#include "gravel/tree/tree.hpp"

namespace gravel::gravity {

/// What the last force evaluation did and cost (this rank).
struct TreeStats {
  double build_seconds = 0.0;               // the tree: partition, reorder into tree order, geometry
  double moments_seconds = 0.0;             // opening radii and multipoles bottom-up
  double walk_seconds = 0.0;                // interaction lists and kernels
  double exchange_seconds = 0.0;            // essential trees to and from the other ranks
  std::uint64_t bytes_sent = 0;             // essential-tree bytes sent to other ranks
  double list_thread_seconds = 0.0;         // the walks building the lists, summed over threads
  double p2p_thread_seconds = 0.0;          // the P2P kernel, summed over threads
  double m2p_thread_seconds = 0.0;          // the M2P kernel, summed over threads
  std::uint64_t particle_interactions = 0;  // P2P pairs
  std::uint64_t cell_interactions = 0;      // M2P (particle-cell) pairs
  std::size_t tree_bytes = 0;
  int depth = 0;
  const char* isa = "";  // instruction set of the kernels
};

class TreeGravity {
 public:
  explicit TreeGravity(config::GravityTree params);

  /// Adds the tree-gravity accelerations (and sets potentials if asked) to every local particle, and
  /// reorders the local particles into tree order. Collective: with several ranks, each sends every other
  /// the part of its tree that the other's domain needs (the locally essential tree, chosen by the one
  /// opening criterion), so the force error is that of a single tree. Records each particle's cost in
  /// Field::work if the particles carry it. Replicated (set_replicated): see there; the local particles
  /// keep their order.
  void add_accelerations(particles::ParticleSet& p, const parallel::Communicator& comm, bool with_potential);

  /// Replicated: every rank gathers every particle, in id order, builds the one tree over them and walks
  /// it for all, so each particle's acceleration has the same bits on any rank count
  /// (domain.reproducible). O(N) memory and traffic per rank and step; the work is not shared out.
  void set_replicated(bool on) { replicated_ = on; }
  /// Whether add_accelerations reorders the local particles (into the order of tree()).
  [[nodiscard]] bool reorders_particles() const { return !replicated_; }
  /// Not replicated: builds the tree of the next add_accelerations now, over `p` at its present
  /// positions, reordering p into tree order; add_accelerations then uses it if p's rows have not
  /// changed since (ParticleSet::rows_version), and the positions must not have either.
  void prepare(particles::ParticleSet& p);
  /// The positions will move before the next add_accelerations: a prepared tree would be stale.
  void forget_prepared() { prepared_ = false; }

  [[nodiscard]] const config::GravityTree& params() const { return params_; }
  /// Groups of at most this many particles share one walk (default 64).
  void set_group_size(int n) { group_size_ = n; }
  [[nodiscard]] const TreeStats& stats() const { return stats_; }
  [[nodiscard]] const tree::Tree& tree() const { return tree_; }
  [[nodiscard]] const CellMoments& moments() const { return moments_; }

 private:
  struct WalkTree;
  [[nodiscard]] WalkTree local_walk_tree() const;
  /// Appends the kernels' float view of some sources (positions relative to their leaf's centre).
  void add_sources(std::span<const tree::Cell> cells, std::span<const Vec3> position,
                   std::span<const double> mass, std::span<const double> radius);
  void find_groups();
  /// The tree over p (reordering p into its order), its moments, sources and groups.
  void build_local_tree(particles::ParticleSet& p);
  /// Walk and kernels for every group of the local tree, over all the given trees.
  void evaluate(particles::ParticleSet& p, bool with_potential, std::span<const WalkTree> trees);
  /// add_accelerations when replicated.
  void add_replicated(particles::ParticleSet& p, const parallel::Communicator& comm, bool with_potential);

  config::GravityTree params_;
  int group_size_ = 64;  // measured best of 16..128 for N = 1e5..1e6
  tree::Tree tree_;
  CellMoments moments_;
  TreeStats stats_;
  // The sources, relative to their leaf's centre: add_sources writes every particle of every leaf, so
  // growing them need not zero them first; the walk reads them all over, on huge pages.
  HugeBuffer<float> leaf_x_, leaf_y_, leaf_z_, mass_, radius_;
  std::vector<std::uint32_t> groups_;
  bool replicated_ = false;
  bool prepared_ = false;  // tree_ was built by prepare() over the rows of version prepared_rows_
  std::uint64_t prepared_rows_ = 0;
  particles::ParticleSet everyone_;  // replicated: every rank's particles, in tree order
};

}  // namespace gravel::gravity

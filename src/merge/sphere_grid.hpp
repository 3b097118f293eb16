// merge (internal): a hierarchical hash grid of spheres for overlap queries. Spheres of very different sizes
// (dust next to a sphere grown by many merges) each go into the level whose cell is at least their
// diameter, keyed by the cell of their centre; a query visits, on every non-empty level, the cells within
// its radius plus that level's largest radius, or the level's whole member list when that is shorter.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gravel/core/vec3.hpp"

namespace gravel::merge::detail {

class SphereGrid {
 public:
  /// `n` = number of sphere indices that may be inserted ([0, n)); `base_cell` [m] > 0 = cell size of level
  /// 0.
  SphereGrid(std::size_t n, double base_cell, const Vec3& origin);

  void insert(std::uint32_t i, const Vec3& centre, double radius);
  /// Removes i (which must be in the grid).
  void remove(std::uint32_t i);
  [[nodiscard]] bool contains(std::uint32_t i) const { return level_of_[i] != not_in_grid; }

  /// Calls visit(j) for every sphere j in the grid that may overlap the ball (centre, radius): a superset
  /// of the overlapping ones (the caller tests exactly), possibly with repeats.
  template <class Visit>
  void for_each_candidate(const Vec3& centre, double radius, Visit&& visit) const;

 private:
  static constexpr int n_levels = 64;
  static constexpr int level_offset = 32;  // level l of cell base_cell 2^l is stored at l + level_offset
  static constexpr std::uint8_t not_in_grid = 0xff;

  /// The occupied cells of a level: open addressing on the cell key (a power-of-two table, linear
  /// probing), each key owning a list of sphere indices. A cell once made is kept, empty or not, so that
  /// neither its list nor its slot is freed and allocated again as spheres move in and out during a drift.
  /// Lookups are the search's inner loop (std::unordered_map pays a modulo and a node chase for each).
  class CellTable {
   public:
    /// The list of cell `key`, or null if the cell was never made.
    [[nodiscard]] const std::vector<std::uint32_t>* find(std::uint64_t key) const {
      if (keys_.empty()) return nullptr;
      for (std::size_t s = slot(key);; s = (s + 1) & mask_) {
        if (lists_of_[s] == kEmpty) return nullptr;
        if (keys_[s] == key) return &lists_[lists_of_[s]];
      }
    }
    std::vector<std::uint32_t>& operator[](std::uint64_t key);

   private:
    static constexpr std::uint32_t kEmpty = 0xffffffffu;
    [[nodiscard]] std::size_t slot(std::uint64_t key) const {
      return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ULL) >> shift_) & mask_;
    }
    void grow();

    std::vector<std::uint64_t> keys_;
    std::vector<std::uint32_t> lists_of_;  // per slot: index into lists_, or kEmpty
    std::vector<std::vector<std::uint32_t>> lists_;
    std::size_t mask_ = 0;
    int shift_ = 0;
  };

  struct Level {
    double cell = 0.0;
    double max_radius = 0.0;  // of any sphere ever inserted (not lowered on removal)
    CellTable cells;
    std::vector<std::uint32_t> members;  // for whole-level scans
  };

  [[nodiscard]] static int level_index(double radius, double base_cell);
  [[nodiscard]] static std::int64_t cell_coordinate(double x, double cell);
  [[nodiscard]] static std::uint64_t key(std::int64_t x, std::int64_t y, std::int64_t z) {
    constexpr std::uint64_t mask = (1ULL << 21) - 1;  // wraps after 2^21 cells: only costs extra candidates
    return (static_cast<std::uint64_t>(x) & mask) << 42 | (static_cast<std::uint64_t>(y) & mask) << 21 |
           (static_cast<std::uint64_t>(z) & mask);
  }

  double base_cell_;
  Vec3 origin_;
  std::vector<Level> levels_;
  std::vector<int> active_;             // level indices with members (unordered)
  std::vector<std::uint8_t> level_of_;  // per sphere
  std::vector<std::uint64_t> key_of_;   // per sphere
  std::vector<std::uint32_t> slot_of_;  // per sphere: position in its level's members
};

template <class Visit>
void SphereGrid::for_each_candidate(const Vec3& centre, double radius, Visit&& visit) const {
  for (const int l : active_) {
    const Level& level = levels_[static_cast<std::size_t>(l)];
    const double reach = radius + level.max_radius;
    const Vec3 rel = centre - origin_;
    std::int64_t lo[3], hi[3];
    double n_cells = 1.0;
    for (int a = 0; a < 3; ++a) {
      lo[a] = cell_coordinate(rel[a] - reach, level.cell);
      hi[a] = cell_coordinate(rel[a] + reach, level.cell);
      n_cells *= static_cast<double>(hi[a] - lo[a] + 1);
    }
    if (n_cells >= static_cast<double>(level.members.size())) {
      for (const std::uint32_t j : level.members) visit(j);
      continue;
    }
    for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
      for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
        for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
          const std::vector<std::uint32_t>* in_cell = level.cells.find(key(x, y, z));
          if (in_cell == nullptr) continue;
          for (const std::uint32_t j : *in_cell) visit(j);
        }
  }
}

}  // namespace gravel::merge::detail

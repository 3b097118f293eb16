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

/// A level-0 cell for spheres of these reaches (radius, or swept radius): twice the median, or twice the
/// largest if the median is 0, or 1 m if all are 0.
[[nodiscard]] double median_cell(std::vector<double> reaches);
/// The lowest corner of the points' bounding box (the origin of a grid over them; 0 for none).
[[nodiscard]] Vec3 lowest_corner(std::span<const Vec3> points);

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
  /// probing). A slot holds its cell's first few sphere indices itself, so that a lookup — the search's
  /// inner loop, and mostly of cells with one sphere or none — touches one cache line; a fuller cell
  /// continues in an overflow list. A cell once made is kept, empty or not, as spheres move in and out.
  class CellTable {
   public:
    /// Calls visit(j) for every sphere j in cell `key`.
    template <class Visit>
    void for_each_in(std::uint64_t key, Visit&& visit) const {
      if (slots_.empty()) return;
      for (std::size_t s = slot(key);; s = (s + 1) & mask_) {
        const Slot& cell = slots_[s];
        if (cell.count == kVacant) return;
        if (cell.key != key) continue;
        const std::uint32_t held = cell.count < kHeld ? cell.count : kHeld;
        for (std::uint32_t q = 0; q < held; ++q) visit(cell.items[q]);
        if (cell.count > kHeld)
          for (const std::uint32_t j : overflow_[cell.overflow]) visit(j);
        return;
      }
    }
    void add(std::uint64_t key, std::uint32_t i);
    /// Removes i from cell `key` (where it must be).
    void remove(std::uint64_t key, std::uint32_t i);

   private:
    static constexpr std::uint32_t kHeld = 4;  // indices a slot holds itself (a slot is 32 bytes)
    static constexpr std::uint32_t kVacant = 0xffffffffu;
    struct Slot {
      std::uint64_t key = 0;
      std::uint32_t count = kVacant;     // spheres in the cell; kVacant: no cell in this slot
      std::uint32_t overflow = kVacant;  // index into overflow_ once the cell has held more than kHeld
      std::uint32_t items[kHeld] = {};
    };
    [[nodiscard]] std::size_t slot(std::uint64_t key) const {
      return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ULL) >> shift_) & mask_;
    }
    /// The slot of cell `key`, made (empty) if there is none.
    Slot& cell(std::uint64_t key);
    /// The slot of cell `key`, which must exist.
    Slot& existing(std::uint64_t key) {
      std::size_t s = slot(key);
      while (slots_[s].key != key || slots_[s].count == kVacant) s = (s + 1) & mask_;
      return slots_[s];
    }
    void grow();

    std::vector<Slot> slots_;
    std::vector<std::vector<std::uint32_t>> overflow_;
    std::size_t cells_ = 0;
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
          level.cells.for_each_in(key(x, y, z), visit);
        }
  }
}

}  // namespace gravel::merge::detail

#include "sphere_grid.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace gravel::merge::detail {

std::vector<std::uint32_t>& SphereGrid::CellTable::operator[](std::uint64_t key) {
  if (2 * (lists_.size() + 1) > keys_.size()) grow();  // load factor <= 1/2
  std::size_t s = slot(key);
  for (; lists_of_[s] != kEmpty; s = (s + 1) & mask_)
    if (keys_[s] == key) return lists_[lists_of_[s]];
  keys_[s] = key;
  lists_of_[s] = static_cast<std::uint32_t>(lists_.size());
  return lists_.emplace_back();
}

void SphereGrid::CellTable::grow() {
  const std::size_t size = keys_.empty() ? 64 : 2 * keys_.size();
  std::vector<std::uint64_t> old_keys(size, 0);
  std::vector<std::uint32_t> old_lists(size, kEmpty);
  old_keys.swap(keys_);
  old_lists.swap(lists_of_);
  mask_ = size - 1;
  shift_ = 64 - std::countr_zero(size);
  for (std::size_t o = 0; o < old_keys.size(); ++o) {
    if (old_lists[o] == kEmpty) continue;
    std::size_t s = slot(old_keys[o]);
    while (lists_of_[s] != kEmpty) s = (s + 1) & mask_;
    keys_[s] = old_keys[o];
    lists_of_[s] = old_lists[o];
  }
}

SphereGrid::SphereGrid(std::size_t n, double base_cell, const Vec3& origin)
    : base_cell_(base_cell),
      origin_(origin),
      levels_(n_levels),
      level_of_(n, not_in_grid),
      key_of_(n, 0),
      slot_of_(n, 0) {
  for (int l = 0; l < n_levels; ++l)
    levels_[static_cast<std::size_t>(l)].cell = std::ldexp(base_cell, l - level_offset);
}

int SphereGrid::level_index(double radius, double base_cell) {
  const double ratio = 2.0 * radius / base_cell;  // cell of level l holds diameters <= base_cell 2^l
  if (!(ratio > 0.0)) return 0;
  int exponent = 0;
  const double mantissa = std::frexp(ratio, &exponent);  // ratio = mantissa 2^exponent, mantissa in [0.5, 1)
  const int l = mantissa == 0.5 ? exponent - 1 : exponent;
  return std::clamp(l + level_offset, 0, n_levels - 1);
}

std::int64_t SphereGrid::cell_coordinate(double x, double cell) {
  const double c = std::floor(x / cell);
  constexpr double limit = 4.0e18;  // far beyond any useful grid, and safely inside int64
  return static_cast<std::int64_t>(std::clamp(c, -limit, limit));
}

void SphereGrid::insert(std::uint32_t i, const Vec3& centre, double radius) {
  const int l = level_index(radius, base_cell_);
  Level& level = levels_[static_cast<std::size_t>(l)];
  const Vec3 rel = centre - origin_;
  const std::uint64_t k = key(cell_coordinate(rel.x(), level.cell), cell_coordinate(rel.y(), level.cell),
                              cell_coordinate(rel.z(), level.cell));
  level.cells[k].push_back(i);
  if (level.members.empty()) active_.push_back(l);
  slot_of_[i] = static_cast<std::uint32_t>(level.members.size());
  level.members.push_back(i);
  level.max_radius = std::max(level.max_radius, radius);
  level_of_[i] = static_cast<std::uint8_t>(l);
  key_of_[i] = k;
}

void SphereGrid::remove(std::uint32_t i) {
  const int l = level_of_[i];
  Level& level = levels_[static_cast<std::size_t>(l)];
  auto& in_cell = level.cells[key_of_[i]];
  *std::find(in_cell.begin(), in_cell.end(), i) = in_cell.back();
  in_cell.pop_back();
  const std::uint32_t slot = slot_of_[i];
  const std::uint32_t last = level.members.back();
  level.members[slot] = last;
  slot_of_[last] = slot;
  level.members.pop_back();
  if (level.members.empty()) {
    active_.erase(std::find(active_.begin(), active_.end(), l));
    level.max_radius = 0.0;
  }
  level_of_[i] = not_in_grid;
}

}  // namespace gravel::merge::detail

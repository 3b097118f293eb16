#include "sphere_grid.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace gravel::merge::detail {

SphereGrid::CellTable::Slot& SphereGrid::CellTable::cell(std::uint64_t key) {
  if (2 * (cells_ + 1) > slots_.size()) grow();  // load factor <= 1/2
  std::size_t s = slot(key);
  for (; slots_[s].count != kVacant; s = (s + 1) & mask_)
    if (slots_[s].key == key) return slots_[s];
  ++cells_;
  slots_[s].key = key;
  slots_[s].count = 0;
  return slots_[s];
}

void SphereGrid::CellTable::add(std::uint64_t key, std::uint32_t i) {
  Slot& c = cell(key);
  if (c.count < kHeld) {
    c.items[c.count] = i;
  } else {
    if (c.overflow == kVacant) {
      c.overflow = static_cast<std::uint32_t>(overflow_.size());
      overflow_.emplace_back();
    }
    overflow_[c.overflow].push_back(i);
  }
  ++c.count;
}

void SphereGrid::CellTable::remove(std::uint64_t key, std::uint32_t i) {
  Slot& c = existing(key);  // a lookup only: no new cell, no growth
  std::vector<std::uint32_t>* more = c.count > kHeld ? &overflow_[c.overflow] : nullptr;
  const std::uint32_t held = std::min(c.count, kHeld);
  std::uint32_t* at = std::find(c.items, c.items + held, i);
  if (at == c.items + held) at = &*std::find(more->begin(), more->end(), i);  // i is in the overflow
  // The cell's last index takes i's place.
  if (more != nullptr) {
    *at = more->back();
    more->pop_back();
  } else {
    *at = c.items[held - 1];
  }
  --c.count;
}

void SphereGrid::CellTable::grow() {
  const std::size_t size = slots_.empty() ? 64 : 2 * slots_.size();
  std::vector<Slot> old(size);
  old.swap(slots_);
  mask_ = size - 1;
  shift_ = 64 - std::countr_zero(size);
  for (const Slot& c : old) {
    if (c.count == kVacant) continue;
    std::size_t s = slot(c.key);
    while (slots_[s].count != kVacant) s = (s + 1) & mask_;
    slots_[s] = c;
  }
}

double median_cell(std::vector<double> reaches) {
  if (reaches.empty()) return 1.0;
  const auto mid = reaches.begin() + static_cast<std::ptrdiff_t>(reaches.size() / 2);
  std::nth_element(reaches.begin(), mid, reaches.end());
  if (*mid > 0.0) return 2.0 * *mid;
  const double largest = *std::max_element(reaches.begin(), reaches.end());
  return largest > 0.0 ? 2.0 * largest : 1.0;
}

Vec3 lowest_corner(std::span<const Vec3> points) {
  Vec3 lo = points.empty() ? Vec3::Zero() : points.front();
  for (const Vec3& x : points) lo = lo.cwiseMin(x);
  return lo;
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
  level.cells.add(k, i);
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
  level.cells.remove(key_of_[i], i);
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

// tests: friends-of-friends of our own (a hash grid and union-find), to check group structure against
// code that is not the code under test.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <span>
#include <unordered_map>
#include <vector>

#include "gravel/core/vec3.hpp"

namespace gravel::testing_util {

/// Friends-of-friends labels (the smallest index of each group) at one linking length, by a hash grid.
inline std::vector<std::size_t> fof_labels(std::span<const Vec3> x, double length) {
  std::vector<std::size_t> parent(x.size());
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  const auto find = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  const auto coordinate = [&](double v) { return static_cast<long>(std::floor(v / length)); };
  const auto key = [&](long a, long b, long c) {
    return (a * 73856093L) ^ (b * 19349663L) ^ (c * 83492791L);
  };
  std::unordered_multimap<long, std::size_t> grid;
  for (std::size_t i = 0; i < x.size(); ++i)
    grid.emplace(key(coordinate(x[i].x()), coordinate(x[i].y()), coordinate(x[i].z())), i);
  for (std::size_t i = 0; i < x.size(); ++i)
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) {
          const auto [a, b] = grid.equal_range(
              key(coordinate(x[i].x()) + dx, coordinate(x[i].y()) + dy, coordinate(x[i].z()) + dz));
          for (auto it = a; it != b; ++it)
            if ((x[i] - x[it->second]).squaredNorm() < length * length) {
              const std::size_t p = find(i), q = find(it->second);
              parent[std::max(p, q)] = std::min(p, q);
            }
        }
  std::vector<std::size_t> label(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) label[i] = find(i);
  return label;
}

}  // namespace gravel::testing_util

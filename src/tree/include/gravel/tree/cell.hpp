// tree: one node of the spatial tree: its particles, bounds and mass (gravity keeps its multipoles).
#pragma once

#include <cstdint>

#include "gravel/core/vec3.hpp"
#include "gravel/tree/box.hpp"

namespace gravel::tree {

struct Cell {
  Box box;                  // tight bounding box of the cell's particles [m]
  Vec3 com = Vec3::Zero();  // centre of mass [m]
  double mass = 0.0;        // [kg]
  double b_max = 0.0;       // largest distance of a particle from com (an upper bound for inner cells) [m]
  double max_radius = 0.0;  // largest particle radius in the cell [m]
  std::uint32_t first = 0;  // particles [first, first + count) in tree order
  std::uint32_t count = 0;
  std::int32_t left = -1;  // children (-1 for a leaf); a cell's children follow it (depth-first order)
  std::int32_t right = -1;

  [[nodiscard]] bool is_leaf() const { return left < 0; }
};

}  // namespace gravel::tree

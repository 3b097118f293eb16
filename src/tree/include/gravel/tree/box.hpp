// tree: axis-aligned boxes. Geometry only.
#pragma once

#include <algorithm>
#include <limits>

#include "gravel/core/vec3.hpp"

namespace gravel::tree {

struct Box {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = Vec3::Constant(-std::numeric_limits<double>::infinity());

  void extend(const Vec3& x) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  void extend(const Box& b) {
    lo = lo.cwiseMin(b.lo);
    hi = hi.cwiseMax(b.hi);
  }
  [[nodiscard]] Vec3 centre() const { return 0.5 * (lo + hi); }
  [[nodiscard]] Vec3 extent() const { return hi - lo; }
  [[nodiscard]] bool contains(const Vec3& x) const {
    return (x.array() >= lo.array()).all() && (x.array() <= hi.array()).all();
  }
  /// Squared distance from x to the nearest point of the box (0 inside).
  [[nodiscard]] double distance_squared(const Vec3& x) const {
    const Vec3 d = (lo - x).cwiseMax(x - hi).cwiseMax(0.0);
    return d.squaredNorm();
  }
  /// Squared distance between the nearest points of two boxes (0 if they overlap).
  [[nodiscard]] double distance_squared(const Box& b) const {
    const Vec3 d = (lo - b.hi).cwiseMax(b.lo - hi).cwiseMax(0.0);
    return d.squaredNorm();
  }
  /// Largest distance from x to a point of the box (to a corner).
  [[nodiscard]] double max_distance(const Vec3& x) const {
    return (x - lo).cwiseAbs().cwiseMax((x - hi).cwiseAbs()).norm();
  }
};

}  // namespace gravel::tree

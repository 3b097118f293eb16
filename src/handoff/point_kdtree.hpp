// handoff (internal): a nanoflann k-d tree over a span of points, for the split's friends-of-friends and
// the remap's nearest neighbours.
#pragma once

#include <nanoflann.hpp>

#include <cstddef>
#include <cstdint>
#include <span>

#include "gravel/core/vec3.hpp"

namespace gravel::handoff::detail {

struct PointCloud {
  std::span<const Vec3> points;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return points.size(); }
  [[nodiscard]] double kdtree_get_pt(std::size_t i, std::size_t d) const {
    return points[i][static_cast<int>(d)];
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;  // nanoflann computes the box itself
  }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointCloud>,
                                                   PointCloud, 3, std::uint32_t>;

}  // namespace gravel::handoff::detail

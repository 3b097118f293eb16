// core: the 3-vector used everywhere. Owns nothing; knows nothing of particles or MPI.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace gravel {

/// Position, velocity, acceleration, spin: 3 contiguous doubles (sizeof == 24, no alignment padding),
/// so std::vector<Vec3> is also a plain array of 3N doubles for MPI and HDF5.
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");

}  // namespace gravel

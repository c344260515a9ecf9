// Scalar and small fixed-size types shared by the engine.
//
// mpm::Real is float32 by default; configure with -DMPM_DOUBLE=ON to build the whole engine in
// double for reference runs. All lengths are in metres, times in seconds, masses in kilograms.
#pragma once

#include <cstdint>

#include <Eigen/Core>

namespace mpm {

#ifdef MPM_DOUBLE
using Real = double;
#else
using Real = float;
#endif

using Vec3 = Eigen::Matrix<Real, 3, 1>;
using Mat3 = Eigen::Matrix<Real, 3, 3>;
using Vec4 = Eigen::Matrix<Real, 4, 1>;
using Vec3i = Eigen::Vector3i;
using Vec3d = Eigen::Vector3d;

}  // namespace mpm

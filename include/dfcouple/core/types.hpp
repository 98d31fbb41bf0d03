#pragma once
// Scalar and small-vector types used across dfcouple. Small math is Eigen's
// fixed-size types; bulk data lives in plain contiguous arrays elsewhere.
#include <Eigen/Core>

namespace dfcouple {

using real = double;
using Vec2 = Eigen::Matrix<real, 2, 1>;

/// z-component of the 2D cross product a x b (the out-of-plane moment of b about a).
[[nodiscard]] inline real cross(const Vec2& a, const Vec2& b) noexcept {
    return a.x() * b.y() - a.y() * b.x();
}

/// w ez x r: the velocity that a rotation rate w (about +z) gives a point at offset r.
[[nodiscard]] inline Vec2 cross(real w, const Vec2& r) noexcept { return Vec2(-w * r.y(), w * r.x()); }

/// The vector e turned by +90 degrees (counter-clockwise).
[[nodiscard]] inline Vec2 perp(const Vec2& e) noexcept { return Vec2(-e.y(), e.x()); }

/// Symmetric stress or strain in a plane model: the in-plane components and the
/// out-of-plane normal component (sigma_zz in plane strain, the hoop component in
/// axisymmetry). Continuum stress is tension-positive.
struct SymTensor {
    real xx = 0, yy = 0, zz = 0, xy = 0;
};

}  // namespace dfcouple

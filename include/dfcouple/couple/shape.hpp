#pragma once
// Kinematics of an interface edge (continuum -> discrete, a consistent map):
// the linear shape functions of a boundary edge and the contact velocities of
// seed Eqs. 3-7.
#include <cmath>

#include "dfcouple/core/geometry.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple {

/// Linear shape functions of edge A-B at projection parameter xi in [0, 1]:
/// N_A = 1 - xi, N_B = xi. They sum to one and interpolate any linear field exactly.
struct EdgeWeights {
    real na = 1, nb = 0;
};

[[nodiscard]] inline EdgeWeights edge_shape(real xi) noexcept { return {1 - xi, xi}; }

/// Projection parameter of p onto edge A-B, in [0, 1] (a point past an end maps to it).
[[nodiscard]] inline real edge_projection(const Vec2& a, const Vec2& b, const Vec2& p) noexcept {
    return closest_on_segment(a, b, p).xi;
}

/// Seed Eq. 6-7 as printed: N_j = (L - |p - x_j|) / L. It equals edge_shape() only for
/// p on the segment; off the segment the two weights no longer sum to one, which is
/// why dfcouple evaluates the shape functions at the projection parameter instead.
[[nodiscard]] inline EdgeWeights seed_distance_shape(const Vec2& a, const Vec2& b, const Vec2& p) noexcept {
    const real L = (b - a).norm();
    return {(L - (p - a).norm()) / L, (L - (p - b).norm()) / L};
}

/// Seed Eq. 5: velocity of the edge point at xi, interpolated from the node velocities.
[[nodiscard]] inline Vec2 edge_velocity(const Vec2& va, const Vec2& vb, real xi) noexcept {
    return (1 - xi) * va + xi * vb;
}

/// Seed Eq. 4: velocity of a particle's surface point x_c for a particle with centre
/// velocity v, rotation rate omega (about +z) and centre x_b: v + omega ez x (x_c - x_b).
[[nodiscard]] inline Vec2 surface_velocity(const Vec2& v, real omega, const Vec2& centre, const Vec2& point) noexcept {
    return v + cross(omega, point - centre);
}

/// Seed Eq. 3: V = velocity of the wall (continuum) point - velocity of the particle's
/// surface point. Positive V.n means the wall moves away from the particle.
[[nodiscard]] inline Vec2 relative_velocity(const Vec2& wall_point_velocity, const Vec2& particle_surface_velocity) noexcept {
    return wall_point_velocity - particle_surface_velocity;
}

}  // namespace dfcouple

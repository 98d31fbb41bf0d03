#pragma once
// Damping policies of the DEM integrator: the common ones of core/damping.hpp, applied
// to each component of a body's unbalanced force (contacts + gravity) with the matching
// velocity component, and to its torque with the spin (damp_body). dem::LocalDamping
// defaults to PFC's alpha = 0.7. A scene with NoDamping compiles no damping code into
// its integration loop.
#include "dfcouple/core/damping.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::dem {

using dfcouple::DampingPolicy;
using NoDamping = damping::None;

/// Local non-viscous damping with PFC's default alpha = 0.7.
struct LocalDamping : damping::Local {
    constexpr LocalDamping(real a = 0.7) noexcept : damping::Local{a} {}  // not explicit: {0.3} converts
};

/// A body's force components and torque through the policy.
template <class Damping>
void damp_body(const Damping& d, Vec2& force, real& torque, const Vec2& v, real omega) noexcept {
    force.x() = d(force.x(), v.x());
    force.y() = d(force.y(), v.y());
    torque = d(torque, omega);
}

}  // namespace dfcouple::dem

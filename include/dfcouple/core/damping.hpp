#pragma once
// The one damping concept of both reference domains, and its two policies. A policy
// is a small value (its parameters) with validate() and a noexcept call that maps one
// component of an out-of-balance force (a DEM body's F_x, F_y or torque, an FDM node's
// F_x or F_y) and the matching velocity component to the damped force; `enabled` is
// false for a policy that changes nothing, and a domain then compiles no damping code.
//
//  - Local (PFC's and FLAC's local non-viscous damping):
//        F <- F - alpha |F| sgn(v)
//    It damps accelerating motion only (a body or node in free steady motion is not
//    slowed), removes energy at every velocity reversal, is frequency independent and
//    vanishes at equilibrium, so a static solution does not depend on it; it is not
//    physical in dynamic runs. The usual quasi-static values are 0.7 (PFC) and 0.8
//    (FLAC): dem::LocalDamping and fdm::LocalDamping default to them.
//  - None: F unchanged (dynamic runs, waves, energy checks).
#include <concepts>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple {

/// The policies, in their own namespace: each domain names them with its default
/// (dem::LocalDamping, fdm::LocalDamping, dem::NoDamping, fdm::NoDamping).
namespace damping {

struct None {
    static constexpr bool enabled = false;
    void validate() const noexcept {}
    [[nodiscard]] real operator()(real f, real /*v*/) const noexcept { return f; }
};

struct Local {
    real alpha = 0.8;  ///< in [0, 1)
    static constexpr bool enabled = true;
    void validate() const {
        if (!(alpha >= 0 && alpha < 1)) fail_input("LocalDamping.alpha", alpha, "must lie in [0, 1) (PFC's usual 0.7, FLAC's 0.8)");
    }
    [[nodiscard]] real operator()(real f, real v) const noexcept {
        const real s = static_cast<real>(static_cast<int>(v > 0) - static_cast<int>(v < 0));  // sgn, branch-free
        return f - alpha * (f < 0 ? -f : f) * s;
    }
};

}  // namespace damping

/// A damping policy: a copyable value whose noexcept call maps a force component and
/// the velocity component to the damped force, with a parameter check and `enabled`.
template <class D>
concept DampingPolicy = std::copy_constructible<D> && requires(const D& d, real f, real v) {
    { d(f, v) } noexcept -> std::convertible_to<real>;
    d.validate();
    { D::enabled } -> std::convertible_to<bool>;
};

static_assert(DampingPolicy<damping::Local> && DampingPolicy<damping::None>);

}  // namespace dfcouple

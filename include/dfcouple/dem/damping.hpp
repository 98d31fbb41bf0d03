#pragma once
// Damping policies of the DEM integrator, chosen by type: a scene with NoDamping
// compiles no damping code into its integration loop.
//
//  - LocalDamping (PFC's local non-viscous damping): each component of a body's
//    unbalanced force (contacts + gravity) and its torque is reduced by
//    alpha |F_i| against the sign of the matching velocity component,
//        F_i <- F_i - alpha |F_i| sign(v_i),   T <- T - alpha |T| sign(omega).
//    alpha = 0.7 is the usual quasi-static value. It damps accelerating motion only
//    (a body in free steady motion is not slowed), needs no time scale, and is not
//    physical in dynamic runs.
//  - NoDamping: nothing.
// A policy has `params`, `validate(params)`, `static constexpr bool enabled` and, when
// enabled, a noexcept `apply(params, force, torque, v, omega)`.
#include <cmath>
#include <concepts>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::dem {

struct NoDamping {
    struct params {};
    static constexpr bool enabled = false;
    static void validate(const params&) noexcept {}
};

struct LocalDamping {
    struct params {
        real alpha = 0.7;  ///< in [0, 1)
    };
    static constexpr bool enabled = true;
    static void validate(const params& p) {
        if (!(p.alpha >= 0 && p.alpha < 1)) fail_input("LocalDamping.alpha", p.alpha, "must lie in [0, 1)");
    }
    static void apply(const params& p, Vec2& force, real& torque, const Vec2& v, real omega) noexcept {
        for (int c = 0; c < 2; ++c)
            if (v[c] != 0) force[c] -= p.alpha * std::abs(force[c]) * (v[c] > 0 ? 1 : -1);
        if (omega != 0) torque -= p.alpha * std::abs(torque) * (omega > 0 ? 1 : -1);
    }
};

/// What the Domain requires of a damping policy.
template <class P>
concept DampingPolicy = requires { typename P::params; { P::enabled } -> std::convertible_to<bool>; } &&
                        requires(const typename P::params& p) { P::validate(p); } &&
                        (!P::enabled || requires(const typename P::params& p, Vec2& f, real& t, const Vec2& v, real w) {
                            { P::apply(p, f, t, v, w) } noexcept;
                        });

}  // namespace dfcouple::dem

#pragma once
// The DEM's critical time step (the rule is documented in docs/dem.md).
//
// Per body b, with the contacts of the last force pass (normal n, tangent t, arm
// r = contact point - centre of mass, normal and shear stiffnesses kn, ks):
//   K_t = sum_c w_c (kn n n^T + ks t t^T)          translational stiffness (2 x 2)
//   k_r = sum_c w_c (kn (r x n)^2 + ks (r x t)^2)  rotational stiffness
//   omega_b^2 = lambda_max(K_t) / m + k_r / I
// with w_c = 1 for a wall contact and 2 for a contact with another body (the
// Gershgorin row of a spring between two free bodies). lambda_max(K_t)/m + k_r/I
// bounds the body's own 3 x 3 block of M^-1 K (for a PSD block matrix
// lambda_max <= lambda_max(A) + lambda_max(D)), so a disc on one wall gets its exact
// limits (kn/m normal, 3 ks/m tangential). With a normal dashpot of ratio zeta the
// central-difference limit shrinks by sqrt(1 + zeta^2) - zeta.
//   critical_dt = min_b 2 / omega_b.
// A body without contacts counts as one body contact along its worst direction, so
// that a free body's first impact is covered.
#include <algorithm>
#include <cmath>
#include <concepts>

#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/contact_hooks.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::dem {

/// A body's stiffness sums for the critical step.
/// The sums are single precision: an estimate needs a few digits, and the array (one
/// per body) is half the size.
struct BodyStiffness {
    float kxx = 0, kxy = 0, kyy = 0;  ///< K_t
    float krot = 0;                   ///< k_r

    /// Some contact with stiffness was added (else the body counts as free).
    [[nodiscard]] bool any() const noexcept { return kxx + kyy + krot > 0; }

    void add(real kn, real ks, const Vec2& n, const Vec2& arm, real weight) noexcept {
        const Vec2 t = perp(n);
        kxx += static_cast<float>(weight * (kn * n.x() * n.x() + ks * t.x() * t.x()));
        kxy += static_cast<float>(weight * (kn * n.x() * n.y() + ks * t.x() * t.y()));
        kyy += static_cast<float>(weight * (kn * n.y() * n.y() + ks * t.y() * t.y()));
        const real an = cross(arm, n), at = cross(arm, t);
        krot += static_cast<float>(weight * (kn * an * an + ks * at * at));
    }

    /// The sums of another set of contacts (a thread's) added to these.
    void merge(const BodyStiffness& o) noexcept {
        kxx += o.kxx;
        kxy += o.kxy;
        kyy += o.kyy;
        krot += o.krot;
    }

    /// lambda_max(K_t) / m + k_r / I (1/s^2), from 1/m and 1/I.
    [[nodiscard]] real omega2(real inv_mass, real inv_inertia) const noexcept {
        const real xx = kxx, xy = kxy, yy = kyy;
        const real mean = 0.5 * (xx + yy), half = 0.5 * (xx - yy);
        const real lmax = mean + std::sqrt(half * half + xy * xy);
        return lmax * inv_mass + real(krot) * inv_inertia;
    }
};

/// The shear stiffness of a law for the step estimate (contact_hooks.hpp).
template <class Law>
[[nodiscard]] real shear_stiffness_of(const typename Law::params& p, const ContactKinematics& k) noexcept {
    return hooks::shear_stiffness<Law>(p, k);
}

/// sqrt(1 + zeta^2) - zeta: the central-difference limit of a damped oscillator over 2/omega,
/// with the law's normal dashpot ratio zeta (contact_hooks.hpp; 1 without a dashpot).
template <class Law>
[[nodiscard]] real damping_step_factor(const typename Law::params& p) noexcept {
    const real z = hooks::damping_ratio<Law>(p);
    return std::sqrt(1 + z * z) - z;
}

}  // namespace dfcouple::dem

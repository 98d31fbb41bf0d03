#pragma once
// What a contact law sees and returns. The sign conventions are fixed here once:
//  - normal n: unit vector from the particle (side 1) toward the other body (side 2,
//    a wall or a second particle);
//  - overlap > 0 in contact; a normal force is positive in compression;
//  - V = velocity of side 2's material point at the contact minus velocity of the
//    particle's surface point there (seed Eq. 3, with Eq. 4 for the rotation);
//  - the returned force is F^[C] = F_n^[C] + F_s^[C] (seed Eq. 1), the force the particle
//    exerts on side 2; the particle receives -F^[C] and the moment
//    -(x^[C] - x^[B]) x F^[C] (seed Eqs. 13-14).
#include <cmath>

#include "dfcouple/core/types.hpp"

namespace dfcouple {

/// Kinematics of one contact over one step.
struct ContactKinematics {
    real overlap = 0;                  ///< normal interpenetration U^n (m, seed Eq. 2), > 0 in contact
    Vec2 normal = Vec2::UnitY();       ///< unit normal n_i (seed Eq. 2), particle -> other body
    Vec2 velocity = Vec2::Zero();      ///< V (m/s, seed Eq. 3), for rate terms (dashpots)
    Vec2 displacement = Vec2::Zero();  ///< relative displacement increment over the step (Eq. 8), for the shear spring
    real mass = 0;                     ///< effective mass (kg), for damping
    real radius = 0;                   ///< effective radius (m), for Hertzian laws
    real dt = 0;                       ///< the step (s)
};

/// The same kinematics resolved in the contact frame (n, t = perp(n)). A law may offer
/// `force_in_frame(params, state, const ContactFrame&)` beside `force()` (which then
/// resolves its ContactKinematics with ContactFrame::of): dem::Domain's disc pass builds
/// the frame directly, so the vector parts a law does not read are never computed.
struct ContactFrame {
    real overlap = 0;
    Vec2 normal = Vec2::UnitY();
    real normal_velocity = 0;      ///< V . n (m/s), < 0 while closing
    real shear_velocity = 0;       ///< V . t (m/s)
    real normal_displacement = 0;  ///< increment . n (m): seed Eq. 9
    real shear_displacement = 0;   ///< increment . t (m): seed Eq. 10, for the shear spring
    real mass = 0;
    real radius = 0;
    real dt = 0;

    [[nodiscard]] static ContactFrame of(const ContactKinematics& k) noexcept {
        const Vec2 t = perp(k.normal);
        return {k.overlap,          k.normal,           k.velocity.dot(k.normal), k.velocity.dot(t),
                k.displacement.dot(k.normal), k.displacement.dot(t), k.mass, k.radius, k.dt};
    }
};

/// Result of one contact law evaluation.
struct ContactForce {
    Vec2 force = Vec2::Zero();  ///< F^[C]: force the particle exerts on the other body (N), seed Eq. 1
    real normal = 0;            ///< normal component F^[C].n (N), positive in compression (Eq. 2, any dashpot included)
    real shear = 0;             ///< tangential component along perp(n) (N), Eqs. 11-12
    bool sliding = false;       ///< the Coulomb limit (Eq. 12) was reached this step
};

/// The common part of spring contact laws (seed Eqs. 1, 8-12): an optional normal
/// dashpot c = 2 zeta sqrt(kn m_eff) added to the elastic normal force fn (the law's
/// Eq. 2; not clipped), the shear spring of tangent stiffness kt updated incrementally
/// from the tangential part of the relative displacement (Eqs. 8-11), the Coulomb limit
/// mu |F_n| (Eq. 12, whose printed mu dF_n is read as mu |F_n|), and F^[C] assembled (Eq. 1).
[[nodiscard]] inline ContactForce spring_contact_force(real fn, real kn, real kt, real mu, real damping, real& shear,
                                                       const ContactFrame& k) noexcept {
    ContactForce out;
    if (damping > 0) fn -= 2 * damping * std::sqrt(kn * k.mass) * k.normal_velocity;  // closing adds compression
    shear -= kt * k.shear_displacement;  // Eqs. 11-12: F_s <- F_s + dF_s, dF_s = -k_s dx_s
    const real limit = mu * std::abs(fn);  // Eq. 12's cap
    if (std::abs(shear) > limit) {
        shear = std::copysign(limit, shear);
        out.sliding = true;
    }
    out.normal = fn;
    out.shear = shear;
    out.force = fn * k.normal + shear * perp(k.normal);  // Eq. 1
    return out;
}

}  // namespace dfcouple

#pragma once
// What a contact law sees and returns. The sign conventions are fixed here once:
//  - normal n: unit vector from the particle (side 1) toward the other body (side 2,
//    a wall or a second particle);
//  - overlap > 0 in contact; a normal force is positive in compression;
//  - V = velocity of side 2's material point at the contact minus velocity of the
//    particle's surface point there (seed Eq. 3, with Eq. 4 for the rotation);
//  - the returned force is F^[C], the force the particle exerts on side 2; the particle
//    receives -F^[C] (seed Eq. 13).
#include <cmath>

#include "dfcouple/core/types.hpp"

namespace dfcouple {

/// Kinematics of one contact over one step.
struct ContactKinematics {
    real overlap = 0;                  ///< normal interpenetration (m), > 0 in contact
    Vec2 normal = Vec2::UnitY();       ///< unit normal, particle -> other body
    Vec2 velocity = Vec2::Zero();      ///< V (m/s), for rate terms (dashpots)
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
    real normal_displacement = 0;  ///< increment . n (m)
    real shear_displacement = 0;   ///< increment . t (m), for the shear spring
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
    Vec2 force = Vec2::Zero();  ///< F^[C]: force the particle exerts on the other body (N)
    real normal = 0;            ///< normal component F^[C].n (N), positive in compression
    real shear = 0;             ///< tangential component along perp(n) (N)
    bool sliding = false;       ///< the Coulomb limit was reached this step
};

/// The common part of spring contact laws (seed Eqs. 8-12): an optional normal
/// dashpot c = 2 zeta sqrt(kn m_eff) added to the elastic normal force fn (not
/// clipped), the shear spring of tangent stiffness kt updated incrementally from the
/// relative displacement, the Coulomb limit mu |F_n|, and F^[C] assembled.
[[nodiscard]] inline ContactForce spring_contact_force(real fn, real kn, real kt, real mu, real damping, real& shear,
                                                       const ContactFrame& k) noexcept {
    ContactForce out;
    if (damping > 0) fn -= 2 * damping * std::sqrt(kn * k.mass) * k.normal_velocity;  // closing adds compression
    shear -= kt * k.shear_displacement;
    const real limit = mu * std::abs(fn);
    if (std::abs(shear) > limit) {
        shear = std::copysign(limit, shear);
        out.sliding = true;
    }
    out.normal = fn;
    out.shear = shear;
    out.force = fn * k.normal + shear * perp(k.normal);
    return out;
}

}  // namespace dfcouple

#pragma once
// The linear contact law (seed Eqs. 1-2, 8-12): a normal spring F_n = k_n U^n (Eq. 2)
// with an optional normal dashpot, an incremental shear spring (Eqs. 8-11), and a Coulomb
// limit mu |F_n| (Eq. 12); it returns F^[C] (Eq. 1). The domain applies -F^[C] and its
// moment to the particle (Eqs. 13-14: dem/force_sink.hpp, testing/disc_wall.hpp). The DEM's linear
// law and the particle-wall law of the coupler's tests; contact/ holds the laws that
// both the reference DEM and the coupling harnesses include (it includes core/ only).
#include <cmath>

#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/contact_hooks.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple {

struct LinearContact {
    struct params {
        real kn = 0;       ///< normal stiffness (N/m), > 0
        real ks = 0;       ///< shear stiffness (N/m), >= 0
        real mu = 0;       ///< Coulomb friction coefficient, >= 0
        real damping = 0;  ///< normal damping ratio zeta in [0, 1): dashpot c = 2 zeta sqrt(kn m_eff)
    };
    /// Per-contact history: the shear force along perp(n), kept across steps (Eq. 12).
    struct state {
        real shear = 0;
    };

    static void validate(const params& p) {
        require_positive("LinearContact.kn", p.kn);
        require_non_negative("LinearContact.ks", p.ks);
        require_non_negative("LinearContact.mu", p.mu);
        if (!(p.damping >= 0 && p.damping < 1)) fail_input("LinearContact.damping", p.damping, "must lie in [0, 1)");
    }

    [[nodiscard]] static real normal_stiffness(const params& p, const ContactKinematics& /*k*/) noexcept { return p.kn; }

    /// F^[C] on the other body. The dashpot is not clipped: with damping the total
    /// normal force may briefly pull (as LAMMPS's hooke); the Coulomb cap uses it.
    [[nodiscard]] static ContactForce force_in_frame(const params& p, state& s, const ContactFrame& k) noexcept {
        if (k.overlap <= 0) {
            s.shear = 0;
            return {};
        }
        // Eq. 2, then the dashpot, shear spring (Eqs. 8-11) and Coulomb limit mu |F_n| (Eq. 12)
        return spring_contact_force(p.kn * k.overlap, p.kn, p.ks, p.mu, p.damping, s.shear, k);
    }
    [[nodiscard]] static ContactForce force(const params& p, state& s, const ContactKinematics& k) noexcept {
        return force_in_frame(p, s, ContactFrame::of(k));
    }

    /// The dashpot's work over the step, c (V.n)^2 dt (contact_hooks.hpp).
    [[nodiscard]] static real dissipation(const params& p, const ContactKinematics& k, const ContactForce& /*f*/) noexcept {
        return hooks::ratio_dashpot_work(p.damping, p.kn, k);
    }

    /// Elastic energy stored in the contact (J): normal and shear springs.
    [[nodiscard]] static real energy(const params& p, const state& s, real overlap) noexcept {
        if (overlap <= 0) return 0;
        const real es = p.ks > 0 ? 0.5 * s.shear * s.shear / p.ks : 0;
        return 0.5 * p.kn * overlap * overlap + es;
    }
};

}  // namespace dfcouple

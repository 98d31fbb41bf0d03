#pragma once
// The peers' contact law (LAMMPS's gran/hooke/history and wall/gran hooke/history,
// ../shared/peers/README.md) as a ContactModel policy:
//   F_n = k_n delta - m_eff gamma_n (V . n)     (V . n < 0 closing adds compression)
//   F_s -= k_t (du . t), |F_s| <= mu |F_n|       (shear spring with history, Coulomb cap)
// gamma_n is the dashpot coefficient PER UNIT effective mass (1/s), so the damping
// ratio of a pair, zeta = gamma_n / (2 sqrt(k_n / m_eff)), grows with its mass. The
// dashpot is not clipped (the total normal force may briefly pull, as in LAMMPS), the
// Coulomb cap uses the normal force including damping, and there is no tangential
// damping. m_eff comes from the Domain (ContactKinematics::mass): m_i m_j/(m_i + m_j)
// for a pair, the disc's mass on a wall, as LAMMPS does.
#include <cmath>
#include <cstddef>
#include <numbers>

#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/contact_hooks.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::dem {

struct ViscousHooke {
    struct params {
        real kn = 0;       ///< normal stiffness per contact (N/m), > 0
        real kt = 0;       ///< shear stiffness per contact (N/m), >= 0
        real gamma_n = 0;  ///< normal dashpot per unit effective mass (1/s), >= 0
        real mu = 0;       ///< Coulomb friction coefficient, >= 0
    };
    /// Shear force along perp(n), kept across steps.
    struct state {
        real shear = 0;
    };

    static void validate(const params& p) {
        require_positive("ViscousHooke.kn", p.kn);
        require_non_negative("ViscousHooke.kt", p.kt);
        require_non_negative("ViscousHooke.gamma_n", p.gamma_n);
        require_non_negative("ViscousHooke.mu", p.mu);
    }

    [[nodiscard]] static real normal_stiffness(const params& p, const ContactKinematics& /*k*/) noexcept { return p.kn; }
    [[nodiscard]] static real shear_stiffness(const params& p, const ContactKinematics& /*k*/) noexcept { return p.kt; }

    [[nodiscard]] static ContactForce force_in_frame(const params& p, state& s, const ContactFrame& k) noexcept {
        if (k.overlap <= 0) {
            s.shear = 0;
            return {};
        }
        // the dashpot per unit effective mass goes into F_n; the shear spring, the Coulomb
        // cap on the damped F_n and the assembly are the common spring law's
        const real fn = p.kn * k.overlap - k.mass * p.gamma_n * k.normal_velocity;
        return spring_contact_force(fn, p.kn, p.kt, p.mu, 0, s.shear, k);
    }
    [[nodiscard]] static ContactForce force(const params& p, state& s, const ContactKinematics& k) noexcept {
        return force_in_frame(p, s, ContactFrame::of(k));
    }
    /// force_in_frame() over arrays of n contacts (law_traits.hpp, lane_law): overlap,
    /// V . n, du . t, m_eff and the normal in; the shear force updated in place (read as
    /// the old one), the force (fx, fy) out. Branch-free, so that the loop vectorizes.
    static void force_lanes(const params& p, std::size_t n, const real* __restrict overlap,
                            const real* __restrict vn, const real* __restrict us, const real* __restrict mass,
                            const real* __restrict nx, const real* __restrict ny, real* __restrict shear,
                            real* __restrict fx, real* __restrict fy) noexcept {
        const real kn = p.kn, kt = p.kt, gamma = p.gamma_n, mu = p.mu;
        for (std::size_t h = 0; h < n; ++h) {
            const bool on = overlap[h] > 0;
            const real fn = kn * overlap[h] - mass[h] * gamma * vn[h];
            const real s = shear[h] - kt * us[h];
            const real limit = mu * std::abs(fn);
            const real capped = std::abs(s) > limit ? std::copysign(limit, s) : s;
            const real fs = on ? capped : real(0);
            const real f = on ? fn : real(0);
            shear[h] = fs;
            fx[h] = f * nx[h] - fs * ny[h];
            fy[h] = f * ny[h] + fs * nx[h];
        }
    }

    /// The dashpot's work over the step, m_eff gamma_n (V.n)^2 dt (contact_hooks.hpp).
    [[nodiscard]] static real dissipation(const params& p, const ContactKinematics& k, const ContactForce& /*f*/) noexcept {
        if (!(k.overlap > 0)) return 0;
        const real vn = k.velocity.dot(k.normal);
        return k.mass * p.gamma_n * vn * vn * k.dt;
    }

    /// Elastic energy stored in the contact (J): normal and shear springs.
    [[nodiscard]] static real energy(const params& p, const state& s, real overlap) noexcept {
        if (overlap <= 0) return 0;
        const real es = p.kt > 0 ? 0.5 * s.shear * s.shear / p.kt : 0;
        return 0.5 * p.kn * overlap * overlap + es;
    }

    /// The damping ratio of a contact of effective mass m_eff: gamma_n / (2 sqrt(kn / m_eff)).
    [[nodiscard]] static real damping_ratio(const params& p, real m_eff) noexcept {
        return p.gamma_n / (2 * std::sqrt(p.kn / m_eff));
    }
    /// The normal restitution of a contact of effective mass m_eff (zeta < 1):
    /// e = exp(-pi zeta / sqrt(1 - zeta^2)).
    [[nodiscard]] static real restitution(const params& p, real m_eff) noexcept {
        const real z = damping_ratio(p, m_eff);
        return std::exp(-std::numbers::pi * z / std::sqrt(1 - z * z));
    }
    /// gamma_n that gives restitution e to a contact of effective mass m_eff.
    [[nodiscard]] static real gamma_for_restitution(real kn, real m_eff, real e) noexcept {
        const real l = std::log(e);
        const real z = -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
        return 2 * z * std::sqrt(kn / m_eff);
    }
};

}  // namespace dfcouple::dem

#pragma once
// Hertz-Mindlin contact law with the sphere formulas applied to discs, as PFC2D and
// LAMMPS (granular hertz/history) do in 2D. The forces are those of two spheres of the
// discs' radii (N), whatever the slice thickness of the domain.
//
// For two grains of one material (shear modulus G, Poisson ratio nu, E = 2G(1 + nu)):
//   1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2   ->  E* = E / (2 (1 - nu^2)) = G / (1 - nu)
//   1/G* = (2 - nu1)/G1 + (2 - nu2)/G2       ->  G* = G / (2 (2 - nu))
// and against a rigid wall (params.rigid_partner = true) E* = E/(1 - nu^2) = 2G/(1 - nu),
// G* = G/(2 - nu). The effective radius R* = r1 r2/(r1 + r2) (a wall: r) is the
// kinematics' `radius`, which dem::Domain fills in.
//
//   normal       F_n = (4/3) E* sqrt(R*) delta^{3/2}          (delta = overlap > 0)
//   stiffness    k_n = dF_n/d delta = 2 E* sqrt(R* delta)
//   shear        k_t = 8 G* sqrt(R* delta), incremental: F_s <- F_s - k_t dx.t
//   Coulomb cap  |F_s| <= mu |F_n|
//   damping      optional unclipped normal dashpot -2 zeta sqrt(k_n m_eff) V.n with the
//                current tangent k_n (zero at onset, so the force is continuous there)
//
// The shear force is not rescaled when the overlap shrinks (no Mindlin-Deresiewicz
// unloading correction), as LAMMPS's hertz/history without mindlin_rescale. At zero
// overlap both stiffnesses vanish, so dem::Domain's step estimate for a body without
// contacts gives no bound: choose the first step from the expected impact (t_c below).
// Contact duration of an undamped normal impact at relative speed v with effective mass
// m*: t_c = 2 (15/16)^{2/5} sqrt(pi) Gamma(7/5)/Gamma(9/10) (m*^2 / (R* E*^2 v))^{1/5}
// = 2.86826 (...)^{1/5} (usually quoted as 2.87).
#include <cmath>

#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/contact_hooks.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::dem {

struct HertzMindlin {
    struct params {
        real shear_modulus = 0;      ///< G of the grains (Pa), > 0
        real poisson = 0;            ///< nu of the grains, in [0, 0.5)
        real mu = 0;                 ///< Coulomb friction coefficient, >= 0
        real damping = 0;            ///< normal damping ratio zeta in [0, 1)
        bool rigid_partner = false;  ///< true: the other body is rigid (a wall): E* = 2G/(1 - nu), G* = G/(2 - nu)
    };
    /// Per-contact history: the shear force along perp(n).
    struct state {
        real shear = 0;
    };

    static void validate(const params& p) {
        require_positive("HertzMindlin.shear_modulus", p.shear_modulus);
        if (!(p.poisson >= 0 && p.poisson < 0.5)) fail_input("HertzMindlin.poisson", p.poisson, "must lie in [0, 0.5)");
        require_non_negative("HertzMindlin.mu", p.mu);
        if (!(p.damping >= 0 && p.damping < 1)) fail_input("HertzMindlin.damping", p.damping, "must lie in [0, 1)");
    }

    /// E* (Pa): G/(1 - nu) for two grains of the material, twice that against a rigid body.
    [[nodiscard]] static real effective_modulus(const params& p) noexcept {
        const real e = p.shear_modulus / (1 - p.poisson);
        return p.rigid_partner ? 2 * e : e;
    }
    /// G* (Pa): G/(2 (2 - nu)) for two grains, twice that against a rigid body.
    [[nodiscard]] static real effective_shear_modulus(const params& p) noexcept {
        const real g = p.shear_modulus / (2 * (2 - p.poisson));
        return p.rigid_partner ? 2 * g : g;
    }

    /// k_n = dF_n/d delta = 2 E* sqrt(R* delta) (N/m); 0 without overlap.
    [[nodiscard]] static real normal_stiffness(const params& p, const ContactKinematics& k) noexcept {
        if (!(k.overlap > 0)) return 0;
        return 2 * effective_modulus(p) * std::sqrt(k.radius * k.overlap);
    }
    /// k_t = 8 G* sqrt(R* delta) (N/m); 0 without overlap.
    [[nodiscard]] static real shear_stiffness(const params& p, const ContactKinematics& k) noexcept {
        if (!(k.overlap > 0)) return 0;
        return 8 * effective_shear_modulus(p) * std::sqrt(k.radius * k.overlap);
    }

    /// F^[C] on the other body.
    [[nodiscard]] static ContactForce force(const params& p, state& s, const ContactKinematics& k) noexcept {
        return force_in_frame(p, s, ContactFrame::of(k));
    }
    [[nodiscard]] static ContactForce force_in_frame(const params& p, state& s, const ContactFrame& k) noexcept {
        if (!(k.overlap > 0)) {
            s.shear = 0;
            return {};
        }
        const real a = std::sqrt(k.radius * k.overlap);  // contact half-width of the sphere formula
        const real es = effective_modulus(p);
        const real fn = (4.0 / 3.0) * es * a * k.overlap;  // (4/3) E* sqrt(R*) delta^{3/2}
        // tangent normal stiffness 2 E* a for the dashpot, shear stiffness k_t = 8 G* a
        return spring_contact_force(fn, 2 * es * a, 8 * effective_shear_modulus(p) * a, p.mu, p.damping, s.shear, k);
    }

    /// The dashpot's work over the step, c (V.n)^2 dt with c = 2 zeta sqrt(k_n m_eff)
    /// (contact_hooks.hpp).
    [[nodiscard]] static real dissipation(const params& p, const ContactKinematics& k, const ContactForce& /*f*/) noexcept {
        return hooks::ratio_dashpot_work(p.damping, normal_stiffness(p, k), k);
    }

    /// Elastic energy (J): (8/15) E* sqrt(R*) delta^{5/2} + F_s^2/(2 k_t). It needs R*, so it
    /// takes the kinematics; dem::Domain::strain_energy() (which passes only the overlap)
    /// does not see it and reports 0 for this law.
    [[nodiscard]] static real energy(const params& p, const state& s, const ContactKinematics& k) noexcept {
        if (!(k.overlap > 0)) return 0;
        const real a = std::sqrt(k.radius * k.overlap);
        const real kt = 8 * effective_shear_modulus(p) * a;
        const real shear = kt > 0 ? 0.5 * s.shear * s.shear / kt : 0;
        return (8.0 / 15.0) * effective_modulus(p) * a * k.overlap * k.overlap + shear;
    }
};

}  // namespace dfcouple::dem

#pragma once
// The DEM's energy books (DomainOptions::energy_accounts): what the contacts' friction
// and dashpots, the damping policy, bond breakage and the walls' work took out of or put
// into the bodies since construction. Owns the EnergyAccounts record and the booking of
// one law evaluation; the force pass, the bond list and the integrator add to it.
#include <cmath>

#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/contact_hooks.hpp"
#include "dfcouple/core/geometry.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/dem/law_traits.hpp"
#include "dfcouple/dem/timestep.hpp"

namespace dfcouple::dem {

/// Energy bookkeeping since construction (J); all terms >= 0 except wall_work.
struct EnergyAccounts {
    real friction = 0;       ///< slip work at the Coulomb limit: -(F_s,old + F_s) du_s / 2 - (F_s^2 - F_s,old^2) / (2 k_s)
    real dashpot = 0;        ///< viscous contact dashpots: c (V.n)^2 dt
    real local_damping = 0;  ///< work taken out by the damping policy: -(dF . v + dT omega) dt
    real bond_breakage = 0;  ///< strain energy a bond held when it broke, minus what the contact keeps
    real wall_work = 0;      ///< work done by the walls on the discs: -F^[C] . (wall point displacement)
    [[nodiscard]] real dissipated() const noexcept { return friction + dashpot + local_damping + bond_breakage; }
};

/// Friction (slip) and dashpot dissipation of one law evaluation into `energy`; the
/// dashpot's is the law's own dissipation() (core/contact_hooks.hpp);
/// shear_old is the state's shear force before it.
template <class Law>
void book_contact(EnergyAccounts& energy, const typename Law::params& p, real shear_old, const ContactKinematics& k,
                  const ContactForce& cf) noexcept {
    if constexpr (has_shear_state<Law>) {
        // the work the bodies do on the shear spring (trapezoid) minus the change of its
        // elastic energy; identically 0 on a step without slip
        if (cf.sliding) {
            const real ks = shear_stiffness_of<Law>(p, k);
            if (ks > 0) {
                const real fs = cf.shear;
                energy.friction += -0.5 * (shear_old + fs) * k.displacement.dot(perp(k.normal)) +
                                   (shear_old * shear_old - fs * fs) / (2 * ks);
            }
        }
    } else {
        (void)shear_old;
    }
    // the law's rate terms (its dashpot), as the law itself reports them
    energy.dashpot += hooks::dissipation<Law>(p, k, cf);
}

}  // namespace dfcouple::dem

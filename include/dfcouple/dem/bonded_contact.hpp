#pragma once
// A breakable contact bond (PFC's contact bond) on top of a base contact law.
//
// While bonded:
//  - normal: for overlap > 0 the base law's normal force (its dashpot included); for
//    overlap <= 0 the contact carries tension through a linear normal spring,
//    F_n = k_b overlap (< 0), with k_b = params.tension_stiffness, or when that is 0 the
//    base's normal_stiffness at zero overlap (LinearContact: k_n);
//  - shear: incremental, F_s <- F_s - k_s dx.t, with no Coulomb limit; k_s is
//    params.bond_shear_stiffness, or when that is 0 the base's shear stiffness at the
//    current kinematics (its shear_stiffness(), else params.ks, else its normal stiffness).
// The bond breaks at the first evaluation where the tensile normal force -F_n exceeds
// normal_strength or |F_s| exceeds shear_strength (forces, N). That evaluation and all
// later ones return the base law, which continues from the bond's shear force (capped
// by its Coulomb limit at once) and carries no tension. state.bond records the status.
//
// A default-constructed state is bonded: every contact is bonded when it forms. To
// model unbonded contacts set state.bond = BondStatus::broken (or use Base).
//
// Inside dem::Domain as the domain's law: the ordinary contact list evaluates a pair
// only while it overlaps and resets its state at zero overlap, so there this law
// carries no tension and every contact that forms starts bonded. For bonds that carry
// tension at any gap and are made only where asked, use the domain's bond list
// (Domain::bond, Domain::bond_touching; docs/dem.md "Bonds in the domain"), which
// evaluates the same bond model on top of any law.
#include <concepts>

#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/contact_hooks.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/contact/linear_contact.hpp"
#include "dfcouple/dem/bond_model.hpp"
#include "dfcouple/dem/timestep.hpp"

namespace dfcouple::dem {

enum class BondStatus : unsigned char { bonded, broken };

/// Base: a contact law whose state carries its shear force as `shear` (along perp(n)).
template <class Base = LinearContact>
    requires requires(typename Base::state s) {
        { s.shear } -> std::convertible_to<real>;
    }
struct BondedContact {
    using base_type = Base;
    struct params {
        typename Base::params base{};
        real normal_strength = 0;       ///< tensile force at which the bond breaks (N), > 0
        real shear_strength = 0;        ///< shear force at which the bond breaks (N), > 0
        real tension_stiffness = 0;     ///< k_b (N/m) for overlap <= 0; 0: base normal_stiffness at zero overlap
        real bond_shear_stiffness = 0;  ///< bonded shear stiffness (N/m); 0: the base's shear stiffness
    };
    struct state {
        typename Base::state base{};
        BondStatus bond = BondStatus::bonded;
        unsigned char spare[alignof(typename Base::state) - 1] = {};  ///< zero: the padding named (core/state.hpp)
    };

    static void validate(const params& p) {
        Base::validate(p.base);
        require_positive("BondedContact.normal_strength", p.normal_strength);
        require_positive("BondedContact.shear_strength", p.shear_strength);
        require_non_negative("BondedContact.tension_stiffness", p.tension_stiffness);
        require_non_negative("BondedContact.bond_shear_stiffness", p.bond_shear_stiffness);
        if (!(tension_stiffness(p) > 0))
            fail_input("BondedContact.tension_stiffness", p.tension_stiffness,
                       "must be > 0 when the base law has no stiffness at zero overlap");
    }

    /// k_b: the normal spring in tension (N/m).
    [[nodiscard]] static real tension_stiffness(const params& p) noexcept {
        if (p.tension_stiffness > 0) return p.tension_stiffness;
        ContactKinematics k0;
        k0.overlap = 0;
        return Base::normal_stiffness(p.base, k0);
    }

    /// The base's stiffness in compression, k_b in tension (a bonded contact's; the domain
    /// does not pass the state, so this is also the estimate used after breaking).
    [[nodiscard]] static real normal_stiffness(const params& p, const ContactKinematics& k) noexcept {
        return k.overlap > 0 ? static_cast<real>(Base::normal_stiffness(p.base, k)) : tension_stiffness(p);
    }
    [[nodiscard]] static real shear_stiffness(const params& p, const ContactKinematics& k) noexcept {
        return p.bond_shear_stiffness > 0 ? p.bond_shear_stiffness : shear_stiffness_of<Base>(p.base, k);
    }

    /// The base's dashpot work in compression (a bond in tension has no dashpot).
    [[nodiscard]] static real dissipation(const params& p, const ContactKinematics& k, const ContactForce& f) noexcept {
        return k.overlap > 0 ? hooks::dissipation<Base>(p.base, k, f) : real(0);
    }

    [[nodiscard]] static ContactForce force(const params& p, state& s, const ContactKinematics& k) noexcept {
        if (s.bond == BondStatus::bonded) {
            // the bond model (bond_model.hpp); the base's state is a scratch copy for its normal force
            const BondForces bf = bond_forces<Base>(p.base, s.base, k, tension_stiffness(p), shear_stiffness(p, k),
                                                    static_cast<real>(s.base.shear), p.normal_strength,
                                                    p.shear_strength);
            if (!bf.breaks()) {
                s.base.shear = bf.shear;
                ContactForce out;
                out.normal = bf.normal;
                out.shear = bf.shear;
                out.force = bf.normal * k.normal + bf.shear * perp(k.normal);
                return out;
            }
            s.bond = BondStatus::broken;  // this evaluation is the base law's
        }
        return Base::force(p.base, s.base, k);
    }
};

}  // namespace dfcouple::dem

#pragma once
// The contact bond model (PFC's contact bond), once for both of its users: the bonded
// law BondedContact (every contact bonded when it forms) and the domain's bond list
// (bonds made where asked, evaluated at any gap). Owns one evaluation; touches nothing.
//
// While intact: the normal force is the base law's in compression (its dashpot
// included, its shear ignored) and k_b overlap in tension (overlap <= 0); the shear
// force is incremental, F_s <- F_s - k_s du.t, with no Coulomb limit. The bond breaks
// at the first evaluation where the tension -F_n exceeds the normal strength, or else
// |F_s| exceeds the shear strength (forces, N).
#include <cmath>

#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/geometry.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::dem {

/// One evaluation of an intact bond.
struct BondForces {
    real normal = 0;              ///< F_n (N), > 0 in compression
    real shear = 0;               ///< F_s along perp(n) (N)
    bool breaks_tension = false;  ///< -F_n > normal strength
    bool breaks_shear = false;    ///< not in tension, and |F_s| > shear strength
    [[nodiscard]] bool breaks() const noexcept { return breaks_tension || breaks_shear; }
};

/// The bond's forces for kinematics k: base law `Law` with params `law` and a scratch
/// copy of its state (for the normal force in compression), tension stiffness kb,
/// shear stiffness ks, the last shear force fs_old and the two strengths.
template <class Law>
[[nodiscard]] BondForces bond_forces(const typename Law::params& law, typename Law::state scratch,
                                     const ContactKinematics& k, real kb, real ks, real fs_old, real normal_strength,
                                     real shear_strength) noexcept {
    BondForces out;
    if (k.overlap > 0) {
        ContactKinematics kn0 = k;
        kn0.displacement = Vec2::Zero();
        out.normal = Law::force(law, scratch, kn0).normal;
    } else {
        out.normal = kb * k.overlap;
    }
    const Vec2 t = perp(k.normal);
    out.shear = fs_old - ks * k.displacement.dot(t);
    out.breaks_tension = -out.normal > normal_strength;
    out.breaks_shear = !out.breaks_tension && std::abs(out.shear) > shear_strength;
    return out;
}

}  // namespace dfcouple::dem

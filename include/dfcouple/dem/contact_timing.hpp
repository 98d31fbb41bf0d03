#pragma once
// Contact timing (DomainOptions::correct_contact_timing; docs/dem.md, "Contact timing").
// Owns the fractions of a step by which a starting or ending contact's force jump is
// corrected; pure functions, they touch nothing.
//
// The force of a pass acts over the window [t - dt/2, t + dt/2]. A contact that starts
// tau before its first pass (tau = overlap / closing speed <= dt) should see the
// force's jump J (the law at zero overlap: a dashpot's c v, zero for a purely elastic
// law) for tau + dt/2, not dt: the first pass adds (tau/dt - 1/2) J. A contact found
// open at a pass, gap / opening speed = s <= dt after it ended, had J over the previous
// window until dt/2 - s after its end: this pass adds (1/2 - s/dt) J. Elastic parts
// are continuous and need no correction.
#include <limits>

#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::dem {

/// The law's force at zero overlap (the part that jumps) for kinematics k and state s.
template <class Law>
[[nodiscard]] Vec2 jump_force(const typename Law::params& p, const typename Law::state& s,
                              ContactKinematics k) noexcept {
    k.overlap = std::numeric_limits<real>::min();
    k.displacement = Vec2::Zero();
    typename Law::state s0 = s;
    return Law::force(p, s0, k).force;
}

/// (tau/dt - 1/2) for a contact's first pass; 0 when it cannot be a new contact (not
/// closing, or deeper than one step of approach).
[[nodiscard]] inline real onset_fraction(real overlap, const ContactKinematics& k, real dt) noexcept {
    const real closing = -k.velocity.dot(k.normal);
    if (!(closing > 0) || overlap > closing * dt) return 0;
    return overlap / (closing * dt) - 0.5;
}

/// (1/2 - s/dt) for a contact found open by gap >= 0 at opening speed `opening`; 0 when
/// it opened more than one step ago.
[[nodiscard]] inline real release_fraction(real gap, real opening, real dt) noexcept {
    if (!(opening > 0) || !(gap >= 0) || gap > opening * dt) return 0;
    return 0.5 - gap / (opening * dt);
}

}  // namespace dfcouple::dem

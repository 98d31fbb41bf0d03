#pragma once
// The optional hooks of a ContactModel (concepts.hpp), each with its default. A law
// offers a hook by declaring the member named here; a domain asks for it only through
// these functions, never by probing the law itself, so the contract is in one place.
//
//   hook (member of the law)                     default when absent
//   force_in_frame(params, state, ContactFrame)  force(params, state, ContactKinematics)
//   state.shear (the shear force along perp(n))  none: the domain keeps its own copy
//   shear_stiffness(params, kinematics)          params.ks, else normal_stiffness
//   params.damping (normal dashpot ratio zeta)   0: no dashpot in the stable step
//   energy(params, state, overlap)               0: the law stores no energy it reports
//   dissipation(params, kinematics, force)       0: the law dissipates nothing but slip
//
// dissipation() is the energy (J) the law's rate terms (dashpots) take out of the two
// bodies over the step of the evaluation, given its kinematics and its result; the
// slip work at the Coulomb limit is booked by the domain from the shear force and is
// not part of it.
#include <algorithm>
#include <cmath>
#include <concepts>

#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::hooks {

/// The law evaluates from the contact frame too (ContactFrame, force_in_frame).
template <class Law>
inline constexpr bool has_force_in_frame = requires(const typename Law::params& p, typename Law::state& s,
                                                    const ContactFrame& f) {
    { Law::force_in_frame(p, s, f) } -> std::same_as<ContactForce>;
};
/// The law's state carries its shear force as `shear` (along perp(n)).
template <class Law>
inline constexpr bool has_shear_state = requires(typename Law::state s) {
    { s.shear } -> std::convertible_to<real>;
};
/// The law's params carry a normal dashpot ratio `damping`.
template <class Law>
inline constexpr bool has_damping_ratio = requires(const typename Law::params& p) {
    { p.damping } -> std::convertible_to<real>;
};
/// The law reports its elastic energy: energy(params, state, overlap).
template <class Law>
inline constexpr bool has_energy = requires(const typename Law::params& p, const typename Law::state& s) {
    { Law::energy(p, s, real(0)) } -> std::convertible_to<real>;
};
/// The law reports what its rate terms dissipate: dissipation(params, kinematics, force).
template <class Law>
inline constexpr bool has_dissipation = requires(const typename Law::params& p, const ContactKinematics& k,
                                                 const ContactForce& f) {
    { Law::dissipation(p, k, f) } -> std::convertible_to<real>;
};

/// The state's shear force (0 for a law that keeps none).
template <class Law>
[[nodiscard]] real shear_force(const typename Law::state& s) noexcept {
    if constexpr (has_shear_state<Law>)
        return static_cast<real>(s.shear);
    else
        return 0;
}

/// The shear stiffness in effect (N/m): shear_stiffness() when the law has one, else
/// its params' ks, else the normal stiffness.
template <class Law>
[[nodiscard]] real shear_stiffness(const typename Law::params& p, const ContactKinematics& k) noexcept {
    if constexpr (requires { { Law::shear_stiffness(p, k) } -> std::convertible_to<real>; })
        return Law::shear_stiffness(p, k);
    else if constexpr (requires { { p.ks } -> std::convertible_to<real>; })
        return p.ks;
    else
        return Law::normal_stiffness(p, k);
}

/// The normal dashpot ratio zeta (0 without one).
template <class Law>
[[nodiscard]] real damping_ratio(const typename Law::params& p) noexcept {
    if constexpr (has_damping_ratio<Law>)
        return std::max(real(0), static_cast<real>(p.damping));
    else
        return 0;
}

/// Elastic energy stored in a contact at `overlap` (J); 0 for a law without energy().
template <class Law>
[[nodiscard]] real energy(const typename Law::params& p, const typename Law::state& s, real overlap) noexcept {
    if constexpr (has_energy<Law>)
        return Law::energy(p, s, overlap);
    else
        return 0;
}

/// Energy the law's rate terms took out over the step of one evaluation (J); 0 for a
/// law without dissipation().
template <class Law>
[[nodiscard]] real dissipation(const typename Law::params& p, const ContactKinematics& k,
                               const ContactForce& f) noexcept {
    if constexpr (has_dissipation<Law>)
        return Law::dissipation(p, k, f);
    else
        return 0;
}

/// The work of a normal dashpot c = 2 zeta sqrt(kn m_eff) over one step, c (V.n)^2 dt:
/// the dissipation() of the spring laws whose dashpot has a damping ratio.
[[nodiscard]] inline real ratio_dashpot_work(real zeta, real kn, const ContactKinematics& k) noexcept {
    if (!(zeta > 0)) return 0;
    const real vn = k.velocity.dot(k.normal);
    return 2 * zeta * std::sqrt(kn * k.mass) * vn * vn * k.dt;
}

}  // namespace dfcouple::hooks

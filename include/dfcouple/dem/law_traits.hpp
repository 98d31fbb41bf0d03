#pragma once
// What the DEM's passes detect of a contact law beyond the ContactModel concept:
// whether it evaluates from the contact frame, keeps its shear force in its state,
// has a dashpot ratio or an energy. Owns these traits and the shear-force slot of a
// contact record; touches nothing else.
#include <concepts>
#include <type_traits>

#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::dem {

/// The law evaluates from the contact frame too (ContactFrame, force_in_frame).
template <class Law>
inline constexpr bool frame_law = requires(const typename Law::params& p, typename Law::state& s,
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
inline constexpr bool has_damping_param = requires(const typename Law::params& p) {
    { p.damping } -> std::convertible_to<real>;
};
/// The law reports its elastic energy: energy(params, state, overlap).
template <class Law>
inline constexpr bool has_energy = requires(const typename Law::params& p, const typename Law::state& s) {
    { Law::energy(p, s, real(0)) } -> std::convertible_to<real>;
};

/// A law whose state carries its shear force as `shear` (and reports it as
/// ContactForce::shear) needs no stored copy of it: the slot is empty then.
struct NoSlot {};
template <class Law>
using shear_slot = std::conditional_t<has_shear_state<Law>, NoSlot, real>;

/// The state's shear force (0 for a law that keeps none).
template <class Law>
[[nodiscard]] real shear_of(const typename Law::state& s) noexcept {
    if constexpr (has_shear_state<Law>)
        return static_cast<real>(s.shear);
    else
        return 0;
}
/// The shear force of the last pass of a contact record C (with members s and fs).
template <class Law, class C>
[[nodiscard]] real shear_force_of(const C& c) noexcept {
    if constexpr (has_shear_state<Law>)
        return static_cast<real>(c.s.shear);
    else
        return c.fs;
}
template <class Law, class C>
void set_shear_force(C& c, real fs) noexcept {
    if constexpr (has_shear_state<Law>)
        (void)fs;  // state.shear holds it
    else
        c.fs = fs;
}

}  // namespace dfcouple::dem

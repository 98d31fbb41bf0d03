#pragma once
// The DEM's contact records and a law's optional hooks (core/contact_hooks.hpp): the
// shear-force slot a record holds for a law that keeps no shear force in its state, and
// the hooks under the names the passes use. Touches nothing else.
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/contact_hooks.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::dem {

// The contract's hooks are core's (contact_hooks.hpp); the passes name them so.
template <class Law>
inline constexpr bool frame_law = hooks::has_force_in_frame<Law>;
template <class Law>
inline constexpr bool has_shear_state = hooks::has_shear_state<Law>;
template <class Law>
inline constexpr bool has_energy = hooks::has_energy<Law>;

/// A law with a form over arrays of contacts (the disc pass's blocks, force_pass.hpp):
/// force_lanes(params, n, overlap, V . n, du . t, m_eff, nx, ny, shear, fx, fy) gives
/// contacts [0, n) their force (fx, fy) and their new shear force in `shear` (read as
/// the old), the operations of force_in_frame() contact by contact (in a loop the
/// compiler vectorizes; rounding may differ by fused multiply-adds). Its state is its
/// shear force alone. n is a multiple of 8: the disc pass pads its touching pairs to
/// whole groups of eight with lanes of any finite data, or NaN (a zero mass), whose
/// results it never reads; so a law must not trap on them.
template <class Law>
concept lane_law = requires(const typename Law::params& p, std::size_t n, const real* a, real* b) {
    Law::force_lanes(p, n, a, a, a, a, a, a, b, b, b);
};

/// A law whose state carries its shear force as `shear` (and reports it as
/// ContactForce::shear) needs no stored copy of it: the slot is empty then.
struct NoSlot {};
template <class Law>
using shear_slot = std::conditional_t<has_shear_state<Law>, NoSlot, real>;

/// The state's shear force (0 for a law that keeps none).
template <class Law>
[[nodiscard]] real shear_of(const typename Law::state& s) noexcept {
    return hooks::shear_force<Law>(s);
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

/// An open pair's all-zero record C (members s and fs): its state, its flags and its
/// shear force.
template <class Law, class C>
void clear_contact(C& c, std::uint8_t& flags) noexcept {
    c.s = typename Law::state{};
    flags = 0;
    set_shear_force<Law>(c, 0);
}

}  // namespace dfcouple::dem

#pragma once
// The optional hooks of a ConstitutiveModel (concepts.hpp), each with its default. A
// model offers a hook by declaring the member named here; a domain asks for it only
// through these names, so the contract is in one place (as contact_hooks.hpp for the
// contact laws).
//
//   hook (member of the model)       default when absent
//   prepare(params) -> constants     update() takes the params themselves
//   state.elastic() -> bool          no "plastic" output field (the model never yields)
//   state.plastic_shear (real)       no "plastic_shear" output field
//
// prepare() derives, once per material and step, the constants update() needs (moduli,
// yield surfaces), so that no zone recomputes them; update() then has an overload
// taking them. fdm::Elastic and fdm::MohrCoulomb offer it.
#include <concepts>
#include <utility>

#include "dfcouple/core/types.hpp"

namespace dfcouple::hooks {

/// The model derives per-material constants: prepare(params).
template <class C>
inline constexpr bool has_prepare = requires(const typename C::params& p) { C::prepare(p); };
/// The model's state says whether its last update stayed elastic.
template <class C>
inline constexpr bool has_yield_flag = requires(const typename C::state& s) {
    { s.elastic() } -> std::convertible_to<bool>;
};
/// The model's state accumulates a plastic shear strain.
template <class C>
inline constexpr bool has_plastic_shear = requires(const typename C::state& s) { real(s.plastic_shear); };

/// What the zone loop hands to C::update: the params, or C::prepare(params).
template <class C>
struct prepared_material {
    using type = typename C::params;
    [[nodiscard]] static const type& get(const typename C::params& p) noexcept { return p; }
};
template <class C>
    requires has_prepare<C>
struct prepared_material<C> {
    using type = decltype(C::prepare(std::declval<const typename C::params&>()));
    [[nodiscard]] static type get(const typename C::params& p) noexcept { return C::prepare(p); }
};

}  // namespace dfcouple::hooks

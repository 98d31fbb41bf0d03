#pragma once
// The C++20 concepts that make dfcouple a coupling framework.
//
// A discrete (DEM) domain and a continuum (FDM) domain never see each other: the
// coupler talks to each through the small set of operations below, and an interface
// type maps kinematics one way and loads the other way. A solver type conforms
// either through member functions of the names below (the default traits forward
// to them) or, for a foreign type that cannot be changed, by specialising
// dfcouple::discrete_traits<T> / dfcouple::continuum_traits<T>. Nothing is inherited.
//
// Each requirement is its own named concept in dfcouple::requirement, so that a
// type that does not fit gets a diagnostic naming the missing piece, e.g.
// "dfcouple::requirement::discrete_sets_wall<MyDem>" evaluated to false.
#include <concepts>
#include <cstddef>
#include <span>
#include <type_traits>

#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple {

/// One contact's load on a wall: the contact point (on the wall face) and F^[C], the
/// force the particle exerts on the wall there.
struct WallContact {
    Vec2 point = Vec2::Zero();
    Vec2 force = Vec2::Zero();
};

/// What the interface prescribes for a wall: end points and end-point velocities.
/// A point at parameter xi on the wall moves with (1 - xi) va + xi vb (seed Eq. 5).
struct WallKinematics {
    Vec2 a = Vec2::Zero(), b = Vec2::Zero();
    Vec2 va = Vec2::Zero(), vb = Vec2::Zero();
};

/// What a transfer across the interface keeps, part of its type (DESIGN: kinematics
/// continuum -> discrete are consistent, loads discrete -> continuum conservative).
///  - consistent: the transferred field is interpolated (a wall point moves with the
///    shape functions of its edge's nodes); sums are not kept;
///  - conservative: the transferred quantities' sums are kept (the nodal forces add up
///    to the wall load, and their moment to its moment where the policy says so).
/// Never send forces by a consistent map: the continuum would not receive the load the
/// particles exert.
enum class Transfer : unsigned char { consistent, conservative };

/// One interface element: the continuum boundary edge from node_a to node_b, paired
/// with one wall of the discrete domain.
struct InterfaceElement {
    std::size_t node_a = 0, node_b = 0, wall = 0;
};

// ---------------------------------------------------------------------------
// Customisation points. The primary templates forward to members; each forwarder
// is constrained, so a missing member makes the matching requirement false
// (rather than a hard error deep inside the coupler).
// ---------------------------------------------------------------------------

template <class D>
struct discrete_traits {
    static std::size_t wall_count(const D& d) requires requires { { d.wall_count() } -> std::convertible_to<std::size_t>; } { return d.wall_count(); }
    static void set_wall(D& d, std::size_t w, const WallKinematics& k) requires requires { d.set_wall(w, k); } {
        d.set_wall(w, k);
    }
    static void compute_forces(D& d) requires requires { d.compute_forces(); } { d.compute_forces(); }
    static std::span<const WallContact> wall_contacts(const D& d, std::size_t w)
        requires requires { { d.wall_contacts(w) } -> std::convertible_to<std::span<const WallContact>>; } {
        return d.wall_contacts(w);
    }
    static real wall_stiffness(const D& d, std::size_t w) requires requires { { d.wall_stiffness(w) } -> std::convertible_to<real>; } {
        return d.wall_stiffness(w);
    }
    static void integrate(D& d, real dt) requires requires { d.integrate(dt); } { d.integrate(dt); }
    static real critical_dt(const D& d) requires requires { { d.critical_dt() } -> std::convertible_to<real>; } { return d.critical_dt(); }
};

template <class C>
struct continuum_traits {
    static std::size_t node_count(const C& c) requires requires { { c.node_count() } -> std::convertible_to<std::size_t>; } { return c.node_count(); }
    static Vec2 node_position(const C& c, std::size_t i) requires requires { { c.node_position(i) } -> std::convertible_to<Vec2>; } {
        return c.node_position(i);
    }
    static Vec2 node_velocity(const C& c, std::size_t i) requires requires { { c.node_velocity(i) } -> std::convertible_to<Vec2>; } {
        return c.node_velocity(i);
    }
    static real node_mass(const C& c, std::size_t i) requires requires { { c.node_mass(i) } -> std::convertible_to<real>; } { return c.node_mass(i); }
    static void set_coupling_force(C& c, std::size_t i, const Vec2& f)
        requires requires { c.set_coupling_force(i, f); } {
        c.set_coupling_force(i, f);
    }
    static void step(C& c, real dt) requires requires { c.step(dt); } { c.step(dt); }
    static real critical_dt(const C& c) requires requires { { c.critical_dt() } -> std::convertible_to<real>; } { return c.critical_dt(); }
};

namespace requirement {

// --- DiscreteDomain ---------------------------------------------------------
/// How many walls the interface may drive.
template <class D>
concept discrete_counts_walls = requires(const D& d) {
    { discrete_traits<D>::wall_count(d) } -> std::convertible_to<std::size_t>;
};
/// The interface sets a wall's end points and velocities (continuum -> discrete).
template <class D>
concept discrete_sets_wall = requires(D& d, std::size_t w, const WallKinematics& k) {
    discrete_traits<D>::set_wall(d, w, k);
};
/// A force pass: contact detection and contact forces at the current positions.
template <class D>
concept discrete_computes_forces = requires(D& d) { discrete_traits<D>::compute_forces(d); };
/// After a force pass, the contacts acting on each wall (discrete -> continuum).
template <class D>
concept discrete_reports_wall_contacts = requires(const D& d, std::size_t w) {
    { discrete_traits<D>::wall_contacts(d, w) } -> std::convertible_to<std::span<const WallContact>>;
};
/// The normal contact stiffness acting on each wall (N/m), for the coupled stable step.
template <class D>
concept discrete_reports_wall_stiffness = requires(const D& d, std::size_t w) {
    { discrete_traits<D>::wall_stiffness(d, w) } -> std::convertible_to<real>;
};
/// Advance the particles by dt with the forces of the last pass.
template <class D>
concept discrete_integrates = requires(D& d, real dt) { discrete_traits<D>::integrate(d, dt); };
/// The stability limit of the discrete step with rigid walls (s).
template <class D>
concept discrete_reports_critical_dt = requires(const D& d) {
    { discrete_traits<D>::critical_dt(d) } -> std::convertible_to<real>;
};

// --- ContinuumDomain --------------------------------------------------------
/// How many nodes there are (interface elements index them).
template <class C>
concept continuum_counts_nodes = requires(const C& c) {
    { continuum_traits<C>::node_count(c) } -> std::convertible_to<std::size_t>;
};
/// Node positions (m): the wall end points.
template <class C>
concept continuum_reports_positions = requires(const C& c, std::size_t i) {
    { continuum_traits<C>::node_position(c, i) } -> std::convertible_to<Vec2>;
};
/// Node velocities (m/s): the wall end-point velocities.
template <class C>
concept continuum_reports_velocities = requires(const C& c, std::size_t i) {
    { continuum_traits<C>::node_velocity(c, i) } -> std::convertible_to<Vec2>;
};
/// Lumped nodal masses (kg, or kg/rad): the interface stiffness acts on them.
template <class C>
concept continuum_reports_masses = requires(const C& c, std::size_t i) {
    { continuum_traits<C>::node_mass(c, i) } -> std::convertible_to<real>;
};
/// The external force the interface applies to a node during the next step (it
/// replaces the previous coupling force of that node; other loads are untouched).
template <class C>
concept continuum_accepts_coupling_force = requires(C& c, std::size_t i, const Vec2& f) {
    continuum_traits<C>::set_coupling_force(c, i, f);
};
/// Advance nodes and zones by dt.
template <class C>
concept continuum_steps = requires(C& c, real dt) { continuum_traits<C>::step(c, dt); };
/// The stability limit of the continuum step alone (s).
template <class C>
concept continuum_reports_critical_dt = requires(const C& c) {
    { continuum_traits<C>::critical_dt(c) } -> std::convertible_to<real>;
};

// --- ContactModel -----------------------------------------------------------
/// Shared, immutable parameters of a law.
template <class P>
concept contact_has_params = requires { typename P::params; };
/// Per-contact history (e.g. the shear force); a fresh contact starts value-initialised.
template <class P>
concept contact_has_state = requires { typename P::state; } && std::is_default_constructible_v<typename P::state>;
/// The hot function: F^[C] from params, state and kinematics; it must not throw.
template <class P>
concept contact_computes_force =
    requires(const typename P::params& p, typename P::state& s, const ContactKinematics& k) {
        { P::force(p, s, k) } noexcept -> std::same_as<ContactForce>;
    };
/// The normal stiffness in effect (N/m), for stable-step estimates.
template <class P>
concept contact_reports_stiffness = requires(const typename P::params& p, const ContactKinematics& k) {
    { P::normal_stiffness(p, k) } noexcept -> std::convertible_to<real>;
};
/// Parameter check that throws dfcouple::input_error naming the field and value.
template <class P>
concept contact_validates_params = requires(const typename P::params& p) { P::validate(p); };

// --- ConstitutiveModel ------------------------------------------------------
template <class P>
concept constitutive_has_params = requires { typename P::params; };
template <class P>
concept constitutive_has_state =
    requires { typename P::state; } && std::is_default_constructible_v<typename P::state>;
/// The hot function: update the stress (tension positive) by a strain increment.
template <class P>
concept constitutive_updates_stress =
    requires(const typename P::params& p, typename P::state& s, SymTensor& sigma, const SymTensor& de) {
        { P::update(p, s, sigma, de) } noexcept;
    };
/// The largest elastic modulus in effect (Pa), K + 4G/3, for the p-wave speed.
template <class P>
concept constitutive_reports_modulus = requires(const typename P::params& p) {
    { P::wave_modulus(p) } noexcept -> std::convertible_to<real>;
};
template <class P>
concept constitutive_validates_params = requires(const typename P::params& p) { P::validate(p); };

}  // namespace requirement

/// A DEM-like domain the coupler can drive: walls set from outside, a force pass whose
/// wall loads can be read, an integration step, and its own stability limit.
template <class D>
concept DiscreteDomain =
    requirement::discrete_counts_walls<D> && requirement::discrete_sets_wall<D> &&
    requirement::discrete_computes_forces<D> && requirement::discrete_reports_wall_contacts<D> &&
    requirement::discrete_reports_wall_stiffness<D> && requirement::discrete_integrates<D> &&
    requirement::discrete_reports_critical_dt<D>;

/// An FDM-like domain the coupler can drive: nodal positions, velocities and masses to
/// read, coupling forces to set, a step, and its own stability limit.
template <class C>
concept ContinuumDomain =
    requirement::continuum_counts_nodes<C> && requirement::continuum_reports_positions<C> &&
    requirement::continuum_reports_velocities<C> && requirement::continuum_reports_masses<C> &&
    requirement::continuum_accepts_coupling_force<C> && requirement::continuum_steps<C> &&
    requirement::continuum_reports_critical_dt<C>;

namespace requirement {
/// Optional, not part of ContinuumDomain: how many zones share the edge a-b (1 for a
/// boundary edge). A continuum that tells it gets its interface elements checked for
/// lying on its boundary (EdgeWallInterface::validate); one that does not is trusted.
template <class C>
concept continuum_reports_edge_zones = requires(const C& c, std::size_t a, std::size_t b) {
    { c.edge_zone_count(a, b) } -> std::convertible_to<int>;
};

/// The interface declares its two maps: kinematics_map (continuum -> discrete) must be
/// consistent and load_map (discrete -> continuum) conservative.
template <class I>
concept interface_declares_transfers = requires {
    { I::kinematics_map } -> std::convertible_to<Transfer>;
    { I::load_map } -> std::convertible_to<Transfer>;
} && I::kinematics_map == Transfer::consistent && I::load_map == Transfer::conservative;
/// The element list: which nodes and wall each element pairs.
template <class I>
concept interface_lists_elements = requires(const I& i) {
    { i.elements() } -> std::convertible_to<std::span<const InterfaceElement>>;
};
/// Kinematics continuum -> discrete, a consistent (interpolating) map.
template <class I, class D, class C>
concept interface_maps_kinematics = requires(const I& i, const C& c, D& d) { i.apply_kinematics(c, d); };
/// Loads discrete -> continuum, a conservative map: adds weight x (nodal forces) into
/// `nodal` (one entry per continuum node).
template <class I, class D, class C>
concept interface_maps_loads = requires(I& i, const D& d, const C& c, std::span<Vec2> nodal, real weight) {
    i.accumulate_loads(d, c, nodal, weight);
};
}  // namespace requirement

/// The interface elements between a discrete domain D and a continuum domain C.
template <class I, class D, class C>
concept Interface = DiscreteDomain<D> && ContinuumDomain<C> && requirement::interface_declares_transfers<I> &&
                    requirement::interface_lists_elements<I> &&
                    requirement::interface_maps_kinematics<I, D, C> && requirement::interface_maps_loads<I, D, C>;

/// A contact law as a policy: separate params and per-contact state, a noexcept hot
/// function returning F^[C], the stiffness in effect, and a parameter check.
/// Its optional hooks (force_in_frame, state.shear, shear_stiffness, params.damping,
/// energy, dissipation) and their defaults are declared in contact_hooks.hpp.
template <class P>
concept ContactModel = requirement::contact_has_params<P> && requirement::contact_has_state<P> &&
                       requirement::contact_computes_force<P> && requirement::contact_reports_stiffness<P> &&
                       requirement::contact_validates_params<P>;

/// A constitutive law as a policy: separate params and per-zone state, a noexcept
/// stress update, the wave modulus for the stable step, and a parameter check.
/// Its optional hooks (prepare, the yield flag, the plastic shear) and their defaults
/// are declared in constitutive_hooks.hpp.
template <class P>
concept ConstitutiveModel = requirement::constitutive_has_params<P> && requirement::constitutive_has_state<P> &&
                            requirement::constitutive_updates_stress<P> &&
                            requirement::constitutive_reports_modulus<P> &&
                            requirement::constitutive_validates_params<P>;

}  // namespace dfcouple

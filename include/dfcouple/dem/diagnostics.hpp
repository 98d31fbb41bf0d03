#pragma once
// Read-only diagnostics of a dem::Domain: energies, momenta, contact counts and
// statistics, the unbalanced-force ratio and the contact network. Free functions over
// a DemView (references to the domain's parts); they change nothing. The Domain's
// member functions of the same names call them.
#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <limits>
#include <span>
#include <type_traits>

#include "dfcouple/core/concepts.hpp"
#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/geometry.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/dem/bond_list.hpp"
#include "dfcouple/dem/contact_list.hpp"
#include "dfcouple/dem/damping.hpp"
#include "dfcouple/dem/law_traits.hpp"
#include "dfcouple/dem/particles.hpp"
#include "dfcouple/dem/walls.hpp"

namespace dfcouple::dem {

/// What kind of contact a ContactInfo describes.
enum class ContactKind : unsigned char { pebble_pebble, pebble_wall };

/// One contact of the last force pass, as for_each_contact() reports it.
struct ContactInfo {
    static constexpr std::size_t no_body = static_cast<std::size_t>(-1);
    ContactKind kind = ContactKind::pebble_pebble;
    std::size_t pebble1 = 0, body1 = 0;  ///< side 1: a pebble and its body
    std::size_t side2 = 0;               ///< the other pebble (pebble_pebble) or the wall (pebble_wall)
    std::size_t body2 = no_body;         ///< body of the other pebble; no_body for a wall
    Vec2 point = Vec2::Zero();           ///< contact point: middle of the overlap, or the closest point on the wall
    Vec2 normal = Vec2::UnitY();         ///< unit normal, side 1 -> side 2
    Vec2 force = Vec2::Zero();           ///< F^[C], the force on side 2 (side 1 receives -force) (N)
    real normal_force = 0;               ///< force . normal, > 0 in compression (N)
    real shear_force = 0;                ///< force . perp(normal) (N)
    real overlap = 0;                    ///< > 0 in contact; <= 0 only for a bond held in tension (m)
    bool bonded = false;                 ///< an intact bond
};

/// Contact force and overlap statistics of the last pass (pebble-pebble, pebble-wall and bonds).
struct ContactStatistics {
    std::size_t contacts = 0;  ///< contacts counted (touching, or bonded)
    real mean_force = 0, max_force = 0;      ///< |F^[C]| (N)
    real mean_overlap = 0, max_overlap = 0;  ///< over the contacts with overlap > 0 (m)
};

/// The domain's parts, read-only.
template <class Law>
struct DemView {
    const Particles& particles;
    const ContactList<Law>& contacts;
    const BondList<Law>& bonds;
    const WallArrays& walls;
    const typename Law::params& law;
    std::span<const typename Law::params> wall_laws;  ///< indexed by walls.law
};

/// sum 1/2 m |v|^2 with the stored velocities (half a step behind the positions) (J).
[[nodiscard]] inline real translational_kinetic_energy(const Particles& P) noexcept {
    real e = 0;
    for (std::size_t b = 0; b < P.bodies.size(); ++b) e += 0.5 * P.bodies.mass[b] * P.bodies.v[b].squaredNorm();
    return e;
}
/// sum 1/2 I omega^2 (J).
[[nodiscard]] inline real rotational_kinetic_energy(const Particles& P) noexcept {
    real e = 0;
    for (std::size_t b = 0; b < P.bodies.size(); ++b)
        e += 0.5 * P.bodies.inertia[b] * P.bodies.omega[b] * P.bodies.omega[b];
    return e;
}
/// Kinetic energy at the time of the last force pass: the stored velocities advanced by
/// dt/2 with that pass's accelerations (damped, with a damping policy) (J).
template <class Damping>
[[nodiscard]] real kinetic_energy_at_pass(const Particles& P, const Damping& damp, real dt) noexcept {
    real e = 0;
    for (std::size_t b = 0; b < P.bodies.size(); ++b) {
        Vec2 f = P.bodies.force[b];
        real t = P.bodies.torque[b];
        if constexpr (Damping::enabled) damp_body(damp, f, t, P.bodies.v[b], P.bodies.omega[b]);
        const Vec2 v = P.bodies.v[b] + (0.5 * dt / P.bodies.mass[b]) * f;
        const real w = P.bodies.omega[b] + 0.5 * dt * t / P.bodies.inertia[b];
        e += 0.5 * P.bodies.mass[b] * v.squaredNorm() + 0.5 * P.bodies.inertia[b] * w * w;
    }
    return e;
}
/// -sum m g . x (J).
[[nodiscard]] inline real gravity_potential_energy(const Particles& P, const Vec2& g) noexcept {
    real e = 0;
    for (std::size_t b = 0; b < P.bodies.size(); ++b) e -= P.bodies.mass[b] * g.dot(P.bodies.x[b]);
    return e;
}
[[nodiscard]] inline Vec2 momentum(const Particles& P) noexcept {
    Vec2 p = Vec2::Zero();
    for (std::size_t b = 0; b < P.bodies.size(); ++b) p += P.bodies.mass[b] * P.bodies.v[b];
    return p;
}
/// sum m (x - o) x v + I omega about o (kg m^2/s).
[[nodiscard]] inline real angular_momentum(const Particles& P, const Vec2& o) noexcept {
    real l = 0;
    for (std::size_t b = 0; b < P.bodies.size(); ++b)
        l += P.bodies.mass[b] * cross(P.bodies.x[b] - o, P.bodies.v[b]) + P.bodies.inertia[b] * P.bodies.omega[b];
    return l;
}

/// The overlap of a pebble pair at the current positions (m).
template <class Law>
[[nodiscard]] real pair_overlap(const Particles& P, const PairContact<Law>& c) noexcept {
    return P.pr(c.i) + P.pr(c.j) - (P.px(c.j) - P.px(c.i)).norm();
}
/// F^[C] . n of a pair: the law at the current positions and the velocities at the
/// pass, with the state the last pass left and no further shear increment. Between
/// compute_forces() and integrate() that is the last pass's value (to rounding).
template <class Law>
[[nodiscard]] real pair_normal_force(const Particles& P, const typename Law::params& law,
                                     const PairContact<Law>& c) noexcept {
    const Vec2 d = P.px(c.j) - P.px(c.i);
    const real dist = d.norm();
    Vec2 ai, aj;
    const Vec2 n = dist > 0 ? Vec2(d / dist) : Vec2(Vec2::UnitX());  // coincident: +x, as the pass
    ContactKinematics k = P.pair_kinematics(c.i, c.j, n, pair_overlap<Law>(P, c), ai, aj);
    k.displacement = Vec2::Zero();
    typename Law::state s = c.s;
    return Law::force(law, s, k).normal;
}

/// Elastic energy stored in the contacts and bonds at the last pass (J); the law's part
/// is 0 for a law without `energy(params, state, overlap)`.
template <class Law>
[[nodiscard]] real strain_energy(const DemView<Law>& v) noexcept {
    real e = 0;
    if constexpr (has_energy<Law>) {
        for (std::size_t q = 0; q < v.contacts.pairs.size(); ++q)
            if (v.contacts.flags[q] == touching_bit)
                e += Law::energy(v.law, v.contacts.pairs[q].s, pair_overlap<Law>(v.particles, v.contacts.pairs[q]));
        for (const auto& c : v.contacts.walls)
            if (c.touching) e += Law::energy(v.wall_laws[v.walls.law[c.wall]], c.s, c.overlap);
    }
    e += v.bonds.energy(v.law);
    return e;
}

/// Force and overlap statistics over the contacts of the last pass (bonds included).
template <class Law>
[[nodiscard]] ContactStatistics contact_statistics(const DemView<Law>& v) noexcept {
    ContactStatistics st;
    std::size_t no = 0;
    const auto add = [&](real fn, real fs, real overlap) {
        const real f = std::hypot(fn, fs);
        ++st.contacts;
        st.mean_force += f;
        st.max_force = std::max(st.max_force, f);
        if (overlap > 0) {
            ++no;
            st.mean_overlap += overlap;
            st.max_overlap = std::max(st.max_overlap, overlap);
        }
    };
    const auto& C = v.contacts;
    for (std::size_t q = 0; q < C.pairs.size(); ++q)
        if (C.flags[q] == touching_bit)
            add(pair_normal_force<Law>(v.particles, v.law, C.pairs[q]), shear_force_of<Law>(C.pairs[q]),
                pair_overlap<Law>(v.particles, C.pairs[q]));
    for (const Bond& b : v.bonds.bonds) add(b.fn, b.fs, b.overlap);
    for (const auto& c : C.walls)
        if (c.touching) add(c.fn, shear_force_of<Law>(c), c.overlap);
    if (st.contacts > 0) st.mean_force /= static_cast<real>(st.contacts);
    if (no > 0) st.mean_overlap /= static_cast<real>(no);
    return st;
}

/// PFC's unbalanced-force ratio of the last pass: the mean over bodies of |F_b| (the
/// net force, contacts + gravity, before damping) over the mean contact force
/// magnitude. 0 at equilibrium; 0 for an empty domain, +inf when bodies carry a net
/// force but no contact has any.
template <class Law>
[[nodiscard]] real unbalanced_force_ratio(const DemView<Law>& v) noexcept {
    const BodyArrays& B = v.particles.bodies;
    if (B.size() == 0) return 0;
    real fu = 0;
    for (std::size_t b = 0; b < B.size(); ++b) fu += B.force[b].norm();
    fu /= static_cast<real>(B.size());
    const real fc = contact_statistics(v).mean_force;
    if (fc > 0) return fu / fc;
    return fu > 0 ? std::numeric_limits<real>::infinity() : 0;
}

/// Calls f(const ContactInfo&) for every touching contact of the last force pass and
/// every intact bond: pebble pairs by (i, j), then bonds by (i, j), then pebble-wall
/// contacts by (pebble, wall). Shear forces (and a bond's or a wall contact's normal
/// force) are the last pass's; point, normal, overlap and a pebble pair's normal force
/// are computed at the call (pair_normal_force), so right after compute_forces() the
/// snapshot is the last pass's, to rounding (after integrate() one step ahead).
template <class Law, class F>
    requires std::is_invocable_v<F&, const ContactInfo&>
void for_each_contact(const DemView<Law>& v, F&& f) {
    const Particles& P = v.particles;
    ContactInfo ci;
    const auto pair_info = [&](index_t i, index_t j, real fn, real fs, bool bonded) {
        const Vec2 d = P.px(j) - P.px(i);
        const real dist = d.norm();
        ci.kind = ContactKind::pebble_pebble;
        ci.pebble1 = i;
        ci.body1 = P.pbody(i);
        ci.side2 = j;
        ci.body2 = P.pbody(j);
        ci.normal = dist > 0 ? Vec2(d / dist) : Vec2(Vec2::UnitX());
        ci.overlap = P.pr(i) + P.pr(j) - dist;
        ci.point = P.px(i) + (P.pr(i) - 0.5 * ci.overlap) * ci.normal;
        ci.normal_force = fn;
        ci.shear_force = fs;
        ci.force = fn * ci.normal + fs * perp(ci.normal);
        ci.bonded = bonded;
        f(static_cast<const ContactInfo&>(ci));
    };
    const auto& C = v.contacts;
    for (std::size_t q = 0; q < C.pairs.size(); ++q)
        if (C.flags[q] == touching_bit)
            pair_info(C.pairs[q].i, C.pairs[q].j, pair_normal_force<Law>(P, v.law, C.pairs[q]),
                      shear_force_of<Law>(C.pairs[q]), false);
    for (const Bond& b : v.bonds.bonds) pair_info(b.i, b.j, b.fn, b.fs, true);
    for (const auto& c : C.walls) {
        if (!c.touching) continue;
        const WallKinematics& wk = v.walls.now[c.wall];
        const Vec2 xp = P.px(c.pebble);
        const SegmentPoint q = closest_on_segment(wk.a, wk.b, xp);
        const Vec2 d = q.point - xp;
        const real dist = d.norm();
        ci.kind = ContactKind::pebble_wall;
        ci.pebble1 = c.pebble;
        ci.body1 = P.pbody(c.pebble);
        ci.side2 = c.wall;
        ci.body2 = ContactInfo::no_body;
        ci.point = q.point;
        ci.normal = dist > 0 ? Vec2(d / dist) : Vec2(perp(wk.b - wk.a).normalized());
        ci.overlap = P.pr(c.pebble) - dist;
        ci.normal_force = c.fn;
        ci.shear_force = shear_force_of<Law>(c);
        ci.force = c.fn * ci.normal + ci.shear_force * perp(ci.normal);
        ci.bonded = false;
        f(static_cast<const ContactInfo&>(ci));
    }
}

}  // namespace dfcouple::dem

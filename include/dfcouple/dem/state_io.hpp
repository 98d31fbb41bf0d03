#pragma once
// The checks of a restored dem::Domain state (Domain::restore): every value the file
// gave is checked as the API would check it, and every index and flag against the
// arrays it refers to, before the state replaces the domain's. Owns no state: it reads
// the restored copy (as a friend, dem::StateIO<Domain>) and throws io_error naming the
// field, the index and the value; it never changes anything. docs/io.md lists the checks.
//
// Why so thorough: a state file is input like any other. A flipped bit in a pebble's
// body index, a pair's pebble index or a body's pebble range would otherwise index
// past an array at the next pass; a NaN position would show up steps later as an
// instability far from its cause; a byte other than 0 or 1 read as a bool is undefined
// behaviour.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/state.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/dem/bond_list.hpp"
#include "dfcouple/dem/contact_list.hpp"
#include "dfcouple/dem/options.hpp"
#include "dfcouple/dem/particles.hpp"
#include "dfcouple/dem/stable_step.hpp"

namespace dfcouple::dem {

/// DomainOptions as save() stores them (state_bytes: raw, padding zeroed); its three
/// flags are checked as bytes (0 or 1) before the bytes become the options.
inline void read_options(StateReader& r, DomainOptions& o) {
    std::array<unsigned char, sizeof(DomainOptions)> b{};
    r.value(b);
    const DomainOptions ref{};
    const auto at = [&ref](const bool& m) {
        return static_cast<std::size_t>(reinterpret_cast<const unsigned char*>(&m) -
                                        reinterpret_cast<const unsigned char*>(&ref));
    };
    const std::pair<const char*, std::size_t> flags[] = {{"DomainOptions.check_stable_step", at(ref.check_stable_step)},
                                                         {"DomainOptions.energy_accounts", at(ref.energy_accounts)},
                                                         {"DomainOptions.correct_contact_timing",
                                                          at(ref.correct_contact_timing)}};
    for (const auto& [name, k] : flags)
        if (b[k] > 1)
            throw io_error(fmt::format("dfcouple: dem::Domain::restore '{}': {} = {}: must be 0 or 1 (corrupt file)",
                                       r.path().string(), name, b[k]));
    std::memcpy(static_cast<void*>(&o), b.data(), sizeof o);
}

/// The checks, as a friend of the Domain D.
template <class D>
struct StateIO {
    using Law = typename D::law_type;

    /// Throws io_error at the first value of d that a valid state cannot hold.
    static void check(const D& d, const std::filesystem::path& path) {
        const Check c{path};
        check_params(d, c);
        check_bodies(d.p_, c);
        check_walls(d, c);
        check_contacts(d, c);
        check_bonds(d, c);
        const EnergyAccounts& e = d.energy_;
        // finite only: slip and damping work are evaluated at sampled velocities and
        // may dip below 0 by a rounding, so a sign check could refuse a file save() wrote
        const std::pair<const char*, real> books[] = {
            {"energy friction", e.friction},           {"energy dashpot", e.dashpot},
            {"energy local_damping", e.local_damping}, {"energy bond_breakage", e.bond_breakage},
            {"energy wall_work", e.wall_work}};
        for (const auto& [name, v] : books) c.finite(name, v);
        if (!(std::isfinite(d.time_) && d.time_ >= 0)) c.fail("time", d.time_, "must be finite and >= 0");
    }
    /// After check() and the derived arrays (1 / m, 1 / I): each value valid, the whole
    /// may still leave no step (a mass near the bottom of the double range over a
    /// stiffness: k / m overflows).
    static void check_step(const D& d, const std::filesystem::path& path) {
        const real dt = critical_step<Law>(d.p_, d.stiff_, d.law_, d.wall_laws_);
        if (!(dt > 0))
            Check{path}.fail("the critical step of the restored masses and stiffnesses", dt, "must be > 0");
    }

private:
    /// The failure of one field: "dem::Domain::restore '<path>': <field> = <value>: <why>".
    struct Check {
        const std::filesystem::path& path;
        template <class T>
        [[noreturn]] void fail(std::string_view field, const T& v, std::string_view why) const {
            throw io_error(fmt::format("dfcouple: dem::Domain::restore '{}': {} = {}: {} (corrupt file)",
                                       path.string(), field, v, why));
        }
        /// An input_error of a policy's validate(), as the io_error of the file.
        [[noreturn]] void invalid(std::string_view field, const input_error& e) const {
            throw io_error(fmt::format("dfcouple: dem::Domain::restore '{}': {}: {} (corrupt file)", path.string(),
                                       field, e.what()));
        }
        void finite(std::string_view field, real v) const {
            if (!std::isfinite(v)) fail(field, v, "must be finite");
        }
        /// Array `name` must have n entries.
        template <class V>
        void size(std::string_view name, const V& v, std::size_t n) const {
            if (v.size() != n) fail(fmt::format("the size of {}", name), v.size(), fmt::format("must be {}", n));
        }
        /// Entry k of `name`: finite (a Vec2: both components).
        void finite(std::string_view name, std::size_t k, real v) const {
            if (!std::isfinite(v)) fail(fmt::format("{}[{}]", name, k), v, "must be finite");
        }
        void finite(std::string_view name, std::size_t k, const Vec2& v) const {
            if (!(std::isfinite(v.x()) && std::isfinite(v.y())))
                fail(fmt::format("{}[{}]", name, k), fmt::format("({}, {})", v.x(), v.y()), "must be finite");
        }
        void positive(std::string_view name, std::size_t k, real v) const {
            if (!(std::isfinite(v) && v > 0)) fail(fmt::format("{}[{}]", name, k), v, "must be finite and > 0");
        }
        void index(std::string_view name, std::size_t k, std::size_t i, std::size_t n) const {
            if (i >= n) fail(fmt::format("{}[{}]", name, k), i, fmt::format("must be < {}", n));
        }
    };

    /// The law, the wall laws, the damping and the options, through the checks of the API.
    static void check_params(const D& d, const Check& c) {
        try {
            Law::validate(d.law_);
        } catch (const input_error& e) {
            c.invalid("the contact law", e);
        }
        if (d.wall_laws_.empty()) c.fail("the wall law count", 0, "must be >= 1");
        for (std::size_t k = 0; k < d.wall_laws_.size(); ++k) try {
                Law::validate(d.wall_laws_[k]);
            } catch (const input_error& e) {
                c.invalid(fmt::format("wall law {}", k), e);
            }
        try {
            d.damp_.validate();
            const DomainOptions& o = d.opt_;
            require_positive("DomainOptions.thickness", o.thickness);
            require_finite("DomainOptions.gravity x", o.gravity.x());
            require_finite("DomainOptions.gravity y", o.gravity.y());
            require_non_negative("DomainOptions.skin", o.skin);
            require_positive("DomainOptions.safety", o.safety);
            D::check_safety(o.safety, o.check_stable_step);
        } catch (const input_error& e) {
            c.invalid("the damping or the options", e);
        }
    }

    /// Bodies: every array of one length, values finite, masses, inertias and radii > 0;
    /// pebbles: each body's range [first, first + count) follows the last one's, every
    /// pebble names its body and lies where its body's centre, angle and offset put it.
    static void check_bodies(const Particles& P, const Check& c) {
        const BodyArrays& B = P.bodies;
        const std::size_t nb = B.x.size();
        c.size("body velocities", B.v, nb);
        c.size("body spins", B.omega, nb);
        c.size("body angles", B.theta, nb);
        c.size("body radii", B.radius, nb);
        c.size("body masses", B.mass, nb);
        c.size("body inertias", B.inertia, nb);
        c.size("body forces", B.force, nb);
        c.size("body torques", B.torque, nb);
        c.size("body kicks", P.kick, nb);
        for (std::size_t b = 0; b < nb; ++b) {
            c.finite("body position", b, B.x[b]);
            c.finite("body velocity", b, B.v[b]);
            c.finite("body spin", b, B.omega[b]);
            c.finite("body angle", b, B.theta[b]);
            c.finite("body force", b, B.force[b]);
            c.finite("body torque", b, B.torque[b]);
            c.positive("body radius", b, B.radius[b]);
            // the integrator multiplies by 1 / m and 1 / I: a subnormal mass would make them infinite
            for (const auto& [name, m] : {std::pair<const char*, real>{"body mass", B.mass[b]},
                                          std::pair<const char*, real>{"body inertia", B.inertia[b]}})
                if (!(std::isfinite(m) && m > 0 && std::isfinite(1 / m)))
                    c.fail(fmt::format("{}[{}]", name, b), m, "must be finite and > 0, with a finite inverse");
            const Kick& k = P.kick[b];
            if (!(std::isfinite(k.vx) && std::isfinite(k.vy) && std::isfinite(k.w)))
                c.fail(fmt::format("body kick[{}]", b), fmt::format("({}, {}, {})", k.vx, k.vy, k.w), "must be finite");
        }
        if (P.unpassed < 0 || P.unpassed > 2) c.fail("integrations since the pass", P.unpassed, "must be 0, 1 or 2");
        if (!(std::isfinite(P.last_dt) && P.last_dt >= 0)) c.fail("the last step", P.last_dt, "must be finite and >= 0");
        // the displacements since the pass: held (one per body) from the second integration on
        if (P.unpassed == 2 || !P.du.empty()) c.size("displacements since the pass", P.du, nb);
        if (P.unpassed == 2 || !P.dth.empty()) c.size("rotations since the pass", P.dth, nb);
        for (std::size_t b = 0; b < P.du.size(); ++b) c.finite("displacement since the pass", b, P.du[b]);
        for (std::size_t b = 0; b < P.dth.size(); ++b) c.finite("rotation since the pass", b, P.dth[b]);
        const PebbleArrays& Q = P.pebbles;
        const std::size_t np = Q.x.size();
        if (P.implicit) {  // every body a disc, pebble b = body b: no pebble records at all
            if (np + Q.offset.size() + Q.radius.size() + Q.body.size() + B.first_pebble.size() +
                    B.pebble_count.size() != 0)
                c.fail("pebble records while every body is its own pebble", np, "must be 0");
            return;
        }
        c.size("pebble offsets", Q.offset, np);
        c.size("pebble radii", Q.radius, np);
        c.size("pebble bodies", Q.body, np);
        c.size("first pebbles", B.first_pebble, nb);
        c.size("pebble counts", B.pebble_count, nb);
        std::uint64_t next = 0;
        for (std::size_t b = 0; b < nb; ++b) {
            if (B.first_pebble[b] != next)
                c.fail(fmt::format("first pebble[{}]", b), B.first_pebble[b],
                       fmt::format("must be {} (the pebbles of body {} follow those of the body before)", next, b));
            if (B.pebble_count[b] < 1 || B.pebble_count[b] > np - next)
                c.fail(fmt::format("pebble count[{}]", b), B.pebble_count[b],
                       fmt::format("must lie in [1, {}] (the pebbles left)", np - next));
            const real cs = std::cos(B.theta[b]), sn = std::sin(B.theta[b]);
            for (std::uint64_t p = next; p < next + B.pebble_count[b]; ++p) {
                if (Q.body[p] != b)
                    c.fail(fmt::format("pebble body[{}]", p), Q.body[p], fmt::format("must be {} (its range)", b));
                c.finite("pebble offset", p, Q.offset[p]);
                c.positive("pebble radius", p, Q.radius[p]);
                c.finite("pebble position", p, Q.x[p]);
                const Vec2& o = Q.offset[p];
                const Vec2 at = B.x[b] + Vec2(cs * o.x() - sn * o.y(), sn * o.x() + cs * o.y());
                // the integrator writes exactly this; the tolerance covers another rounding
                // of the same expression (a fused multiply-add), not a moved pebble
                if (!((Q.x[p] - at).norm() <= 1e-12 * (B.x[b].norm() + o.norm()) + 1e-300))
                    c.fail(fmt::format("pebble position[{}]", p),
                           fmt::format("({}, {}), {} m from where body {} puts it", Q.x[p].x(), Q.x[p].y(),
                                       (Q.x[p] - at).norm(), b),
                           "must follow its body");
            }
            next += B.pebble_count[b];
        }
        if (next != np) c.fail("the pebble count", np, fmt::format("must be {} (the bodies' counts)", next));
    }

    static void check_walls(const D& d, const Check& c) {
        const WallArrays& W = d.walls_;
        const std::size_t nw = W.now.size();
        c.size("wall last-pass kinematics", W.last, nw);
        c.size("wall build kinematics", W.at_build, nw);
        c.size("wall stiffnesses", W.stiffness, nw);
        c.size("wall law indices", W.law, nw);
        c.size("wall contact lists", W.contacts, nw);
        for (std::size_t w = 0; w < nw; ++w) {
            const std::pair<const char*, const WallKinematics*> kin[] = {
                {"wall", &W.now[w]}, {"wall at the last pass", &W.last[w]}, {"wall at the build", &W.at_build[w]}};
            for (const auto& [name, k] : kin) {
                c.finite(fmt::format("{} end a", name), w, k->a);
                c.finite(fmt::format("{} end b", name), w, k->b);
                c.finite(fmt::format("{} end a velocity", name), w, k->va);
                c.finite(fmt::format("{} end b velocity", name), w, k->vb);
            }
            if (!(std::isfinite(W.stiffness[w]) && W.stiffness[w] >= 0))
                c.fail(fmt::format("wall stiffness[{}]", w), W.stiffness[w], "must be finite and >= 0");
            c.index("wall law", w, W.law[w], d.wall_laws_.size());
            for (const WallContact& k : W.contacts[w]) {
                c.finite(fmt::format("wall {} contact point", w), 0, k.point);
                c.finite(fmt::format("wall {} contact force", w), 0, k.force);
            }
        }
        c.size("body stiffness sums", d.stiff_, d.p_.body_count());
        for (std::size_t b = 0; b < d.stiff_.size(); ++b) {
            const BodyStiffness& s = d.stiff_[b];
            if (!(std::isfinite(s.kxy) && s.kxx >= 0 && s.kyy >= 0 && s.krot >= 0 &&
                  std::isfinite(s.kxx + s.kyy + s.krot)))
                c.fail(fmt::format("body stiffness sum[{}]", b), fmt::format("({}, {}, {}, {})", s.kxx, s.kxy, s.kyy, s.krot),
                       "must be finite, the diagonal >= 0");
        }
    }

    /// A contact state's shear force (the laws that carry one): finite.
    template <class S>
    static void check_state(const Check& c, std::string_view name, std::size_t k, const S& s) {
        if constexpr (requires { s.base; s.bond; }) {
            check_state(c, name, k, s.base);
            const auto bond = static_cast<unsigned>(s.bond);
            if (bond > 1) c.fail(fmt::format("{}[{}] bond status", name, k), bond, "must be 0 (bonded) or 1 (broken)");
            for (const unsigned char b : s.spare)
                if (b != 0) c.fail(fmt::format("{}[{}] spare byte", name, k), unsigned{b}, "must be 0");
        } else if constexpr (requires { real(s.shear); }) {
            c.finite(fmt::format("{} shear force", name), k, s.shear);
        }
    }
    template <class Pair>
    static void check_shear_slot(const Check& c, std::string_view name, std::size_t k, const Pair& q) {
        if constexpr (std::is_same_v<std::remove_cvref_t<decltype(q.fs)>, real>)
            c.finite(fmt::format("{} shear force", name), k, q.fs);
    }

    /// The pair and wall lists: pebbles and walls in range, of two bodies, in key order;
    /// flags that can occur (touching, bonded; never both); at the build, when the lists
    /// are current, one position per pebble.
    static void check_contacts(const D& d, const Check& c) {
        const auto& C = d.c_;
        const Particles& P = d.p_;
        const std::size_t np = P.pebble_count();
        c.size("pair flags", C.flags, C.pairs.size());
        for (std::size_t q = 0; q < C.pairs.size(); ++q) {
            const auto& p = C.pairs[q];
            c.index("pair pebble j", q, p.j, np);
            if (p.i >= p.j) c.fail(fmt::format("pair pebble i[{}]", q), p.i, fmt::format("must be < pebble j {}", p.j));
            if (P.pbody(p.i) == P.pbody(p.j))
                c.fail(fmt::format("pair[{}]", q), fmt::format("({}, {})", p.i, p.j), "must join pebbles of two bodies");
            if (q > 0 && !(pair_key(C.pairs[q - 1].i, C.pairs[q - 1].j) < pair_key(p.i, p.j)))
                c.fail(fmt::format("pair[{}]", q), fmt::format("({}, {})", p.i, p.j), "must follow the pair before in key order");
            if (C.flags[q] > bonded_bit)
                c.fail(fmt::format("pair flags[{}]", q), unsigned{C.flags[q]}, "must be 0, 1 (touching) or 2 (bonded)");
            check_state(c, "pair", q, p.s);
            check_shear_slot(c, "pair", q, p);
        }
        for (std::size_t q = 0; q < C.walls.size(); ++q) {
            const auto& w = C.walls[q];
            c.index("wall pair pebble", q, w.pebble, np);
            c.index("wall pair wall", q, w.wall, d.walls_.size());
            if (q > 0 && !(pair_key(C.walls[q - 1].pebble, C.walls[q - 1].wall) < pair_key(w.pebble, w.wall)))
                c.fail(fmt::format("wall pair[{}]", q), fmt::format("({}, {})", w.pebble, w.wall),
                       "must follow the wall pair before in key order");
            unsigned char touching = 0;  // the byte, not the bool: a bool of another value is UB
            std::memcpy(&touching, &w.touching, 1);
            if (touching > 1) c.fail(fmt::format("wall pair touching[{}]", q), unsigned{touching}, "must be 0 or 1");
            if (w.side < -1 || w.side > 1) c.fail(fmt::format("wall pair side[{}]", q), int{w.side}, "must be -1, 0 or 1");
            for (const std::uint8_t b : w.spare)
                if (b != 0) c.fail(fmt::format("wall pair spare byte[{}]", q), unsigned{b}, "must be 0");
            c.finite("wall pair overlap", q, w.overlap);
            c.finite("wall pair normal force", q, w.fn);
            check_state(c, "wall pair", q, w.s);
            check_shear_slot(c, "wall pair", q, w);
        }
        if (!d.dirty_) c.size("pebble positions at the build (lists current)", C.at_build, np);
        for (std::size_t p = 0; p < C.at_build.size(); ++p)
            if (!std::isfinite(C.at_build[p].x() + C.at_build[p].y()))
                c.fail(fmt::format("pebble position at the build[{}]", p), C.at_build[p].x() + C.at_build[p].y(),
                       "must be finite");
        if (!(std::isfinite(C.build_rounding) && C.build_rounding >= 0))
            c.fail("the build rounding", C.build_rounding, "must be finite and >= 0");
        if (!(std::isfinite(C.skin) && C.skin >= 0)) c.fail("the skin", C.skin, "must be finite and >= 0");
        // +inf: not known (the skin test recomputes it); a NaN or a negative one would pass the test
        if (!(C.max_moved2 >= 0)) c.fail("the largest squared move since the build", C.max_moved2, "must be >= 0");
    }

    /// Bonds: pebbles of two bodies in range, in key order, stiffnesses and strengths > 0,
    /// forces finite; with current lists each bond's pair entry is the one find() gives
    /// and carries the bonded flag, and no other pair does.
    static void check_bonds(const D& d, const Check& c) {
        const auto& C = d.c_;
        const Particles& P = d.p_;
        const std::size_t np = P.pebble_count();
        const auto& bonds = d.bonds_.bonds;
        std::size_t mapped = 0;
        for (std::size_t k = 0; k < bonds.size(); ++k) {
            const Bond& b = bonds[k];
            c.index("bond pebble j", k, b.j, np);
            if (b.i >= b.j) c.fail(fmt::format("bond pebble i[{}]", k), b.i, fmt::format("must be < pebble j {}", b.j));
            if (b.spare != 0) c.fail(fmt::format("bond spare[{}]", k), b.spare, "must be 0");
            if (P.pbody(b.i) == P.pbody(b.j))
                c.fail(fmt::format("bond[{}]", k), fmt::format("({}, {})", b.i, b.j), "must join pebbles of two bodies");
            if (k > 0 && !(pair_key(bonds[k - 1].i, bonds[k - 1].j) < pair_key(b.i, b.j)))
                c.fail(fmt::format("bond[{}]", k), fmt::format("({}, {})", b.i, b.j), "must follow the bond before in key order");
            c.positive("bond kn", k, b.kn);
            c.positive("bond ks", k, b.ks);
            c.positive("bond normal strength", k, b.normal_strength);
            c.positive("bond shear strength", k, b.shear_strength);
            c.finite("bond normal force", k, b.fn);
            c.finite("bond shear force", k, b.fs);
            c.finite("bond overlap", k, b.overlap);
            if (b.pair != no_pair) c.index("bond pair", k, b.pair, C.pairs.size());
            if (d.dirty_) continue;  // the next pass maps the bonds again
            if (b.pair != C.find(b.i, b.j))
                c.fail(fmt::format("bond pair[{}]", k), b.pair, fmt::format("must be {} (the entry of its pebbles)", C.find(b.i, b.j)));
            if (b.pair == no_pair) continue;
            if (C.flags[b.pair] != bonded_bit)
                c.fail(fmt::format("pair flags[{}]", b.pair), unsigned{C.flags[b.pair]}, "must be 2 (the pair of a bond)");
            ++mapped;
        }
        if (d.dirty_) return;
        std::size_t flagged = 0;
        for (const std::uint8_t f : C.flags) flagged += (f & bonded_bit) ? 1 : 0;
        if (flagged != mapped)
            c.fail("the pairs flagged bonded", flagged, fmt::format("must be {} (the bonds on a pair)", mapped));
    }
};

}  // namespace dfcouple::dem

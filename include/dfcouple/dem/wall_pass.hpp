#pragma once
// dem::WallPass: the pebble-wall pass of a dem::Domain. Owns its scratch (the
// geometry of a pebble's wall candidates); reads the particles and the walls'
// kinematics, writes the bodies' sums (through ForceSink), the wall contacts' state in
// the contact list, what each wall receives (WallArrays::contacts, ::stiffness) and
// the energy books.
//
// Walls that share an end point keep one contact per vertex (walls.hpp); a contact
// that passes from one wall of a chain to the next keeps its state (hand_over); a
// pebble centre that changes sides of a wall's face between passes went through it
// (tunnelling), which stops the run.
#include <cmath>
#include <cstddef>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/geometry.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/dem/contact_list.hpp"
#include "dfcouple/dem/contact_timing.hpp"
#include "dfcouple/dem/energy_accounts.hpp"
#include "dfcouple/dem/force_pass.hpp"
#include "dfcouple/dem/force_sink.hpp"
#include "dfcouple/dem/law_traits.hpp"
#include "dfcouple/dem/particles.hpp"
#include "dfcouple/dem/timestep.hpp"
#include "dfcouple/dem/walls.hpp"

namespace dfcouple::dem {

template <class Law>
class WallPass {
public:
    using law_params = typename Law::params;
    using law_state = typename Law::state;
    using Wall = WallPair<Law>;

    /// Every pebble-wall candidate, after the pair pass (the bodies' sums are set).
    /// `step`, `time`: for the tunnelling message.
    void run(Particles& P, ContactList<Law>& C, WallArrays& W, const PassSetup<Law>& s, EnergyAccounts& E,
             std::size_t step, real time) {
        const ForceSink out{P.bodies.force.data(), P.bodies.torque.data(), s.stiff};
        std::vector<Wall>& pw = C.walls;
        std::size_t k0 = 0;
        while (k0 < pw.size()) {
            const index_t p = pw[k0].pebble;
            std::size_t k1 = k0;
            while (k1 < pw.size() && pw[k1].pebble == p) ++k1;
            const Vec2 xp = P.px(p);
            const real r = P.pr(p);
            hits_.clear();
            for (std::size_t k = k0; k < k1; ++k) {
                const WallKinematics& wk = W.now[pw[k].wall];
                hits_.push_back({pw[k].wall, disc_segment_contact(xp, r, wk.a, wk.b), true});
            }
            if (k1 - k0 > 1) {
                keep_one_contact_per_vertex(hits_, W.now, 1e-6 * r);
                hand_over(pw, W, k0, k1, 1e-6 * r);
            }
            const index_t b = P.pbody(p);
            for (std::size_t k = k0; k < k1; ++k) {
                Wall& c = pw[k];
                const WallHit& h = hits_[k - k0];
                const law_params& law = s.wall_laws[W.law[c.wall]];
                check_tunnelling(P, W, c, h, xp, step, time);
                if (!h.geometry.touching || !h.keep) {
                    if (c.touching && !h.geometry.touching && s.timing) release(P, W, law, c, h, xp, r, out);
                    c.s = law_state{};
                    c.touching = false;
                    c.overlap = 0;
                    c.fn = 0;
                    set_shear_force<Law>(c, 0);
                    continue;
                }
                const WallKinematics& wk = W.now[c.wall];
                const WallKinematics& wl = W.last[c.wall];
                const real xi = h.geometry.xi;
                const Vec2 arm = h.geometry.point - P.bodies.x[b];
                ContactKinematics ck;
                ck.overlap = h.geometry.overlap;  // U^n of seed Eq. 2
                ck.normal = h.geometry.normal;    // n_i of seed Eq. 2, pebble -> wall
                // seed Eq. 3: V = the wall point's velocity by the shape functions at xi
                // (Eq. 5) minus the pebble's surface point (Eq. 4)
                ck.velocity = ((1 - xi) * wk.va + xi * wk.vb) - P.point_velocity(b, arm);
                // seed Eq. 8's increment, from the displacements since the last pass (Eq. 5 on
                // the wall's end-point displacements), so a wall moved between passes counts
                ck.displacement = ((1 - xi) * (wk.a - wl.a) + xi * (wk.b - wl.b)) - P.point_displacement(b, arm);
                ck.mass = P.bodies.mass[b];
                ck.radius = r;
                ck.dt = P.last_dt;
                const real shear_old = shear_of<Law>(c.s);
                const real fn_old = c.fn, fs_old = shear_force_of<Law>(c);  // last pass's F^[C] parts
                const ContactForce cf = Law::force(law, c.s, ck);
                if (s.books) {
                    book_contact<Law>(E, law, shear_old, ck, cf);
                    // work of the wall on the disc over the wall's displacement since the last pass (trapezoid)
                    const Vec2 dw = (1 - xi) * (wk.a - wl.a) + xi * (wk.b - wl.b);
                    const Vec2 f_old = fn_old * ck.normal + fs_old * perp(ck.normal);
                    E.wall_work -= 0.5 * (f_old + cf.force).dot(dw);
                }
                Vec2 f = cf.force;
                if (!c.touching && s.timing) {
                    const real frac = onset_fraction(ck.overlap, ck, P.last_dt);
                    if (frac != 0) f += frac * jump_force<Law>(law, law_state{}, ck);
                }
                out.on_particle(b, arm, f);                          // seed Eqs. 13-14 on the pebble
                W.contacts[c.wall].push_back({h.geometry.point, f});  // +F^[C] on the wall, for the split
                const real kn = Law::normal_stiffness(law, ck);
                W.stiffness[c.wall] += kn;
                if (s.stiff) s.stiff[b].add(kn, shear_stiffness_of<Law>(law, ck), ck.normal, arm, 1);
                c.touching = true;
                c.overlap = ck.overlap;
                c.fn = cf.normal;
                set_shear_force<Law>(c, cf.shear);
            }
            k0 = k1;
        }
    }

    [[nodiscard]] std::size_t memory_bytes() const noexcept { return hits_.capacity() * sizeof(WallHit); }

private:
    /// A contact that passes from one wall of a chain to the next (across their shared
    /// vertex) keeps its state: the wall contact that ended hands its shear spring and last
    /// forces to the one that began, and neither counts as a release or an onset. hits_
    /// holds the pass's geometry of the pebble's candidates pw[k0, k1).
    void hand_over(std::vector<Wall>& pw, const WallArrays& W, std::size_t k0, std::size_t k1, real tol) noexcept {
        const auto now = [&](std::size_t k) { return hits_[k - k0].geometry.touching && hits_[k - k0].keep; };
        for (std::size_t k = k0; k < k1; ++k) {
            Wall& from = pw[k];
            if (!from.touching || now(k)) continue;
            const WallKinematics& wa = W.now[from.wall];
            for (std::size_t q = k0; q < k1; ++q) {
                Wall& to = pw[q];
                if (q == k || to.touching || !now(q)) continue;
                const WallKinematics& wb = W.now[to.wall];
                if (!detail::wall_has_vertex(wb, wa.a, tol) && !detail::wall_has_vertex(wb, wa.b, tol)) continue;
                to.s = from.s;
                to.fn = from.fn;
                set_shear_force<Law>(to, shear_force_of<Law>(from));
                to.touching = true;
                from.s = law_state{};
                from.touching = false;
                from.fn = 0;
                set_shear_force<Law>(from, 0);
                break;
            }
        }
    }

    /// Release correction of a pebble found apart from a wall it touched at the last pass
    /// (not a hand-over along a chain of walls: the geometry must say apart).
    static void release(const Particles& P, WallArrays& W, const law_params& law, Wall& c, const WallHit& h,
                        const Vec2& xp, real r, const ForceSink& out) {
        const Vec2 d = h.geometry.point - xp;
        const real dist = d.norm();
        if (!(dist > 0)) return;
        const index_t b = P.pbody(c.pebble);
        const WallKinematics& wk = W.now[c.wall];
        const real xi = h.geometry.xi;
        const Vec2 arm = h.geometry.point - P.bodies.x[b];
        ContactKinematics k;
        k.normal = d / dist;
        k.velocity = ((1 - xi) * wk.va + xi * wk.vb) - P.point_velocity(b, arm);
        k.mass = P.bodies.mass[b];
        k.radius = r;
        k.dt = P.last_dt;
        const real f = release_fraction(dist - r, k.velocity.dot(k.normal), P.last_dt);
        if (f == 0) return;
        const Vec2 j = f * jump_force<Law>(law, c.s, k);
        out.on_particle(b, arm, j);
        W.contacts[c.wall].push_back({h.geometry.point, j});
    }

    /// A pebble centre that changed sides of a wall's face since the last pass went
    /// through the wall (tunnelling): stop with a message.
    static void check_tunnelling(const Particles& P, const WallArrays& W, Wall& c, const WallHit& h, const Vec2& xp,
                                 std::size_t step, real time) {
        const WallKinematics& wk = W.now[c.wall];
        const real s = cross(wk.b - wk.a, xp - wk.a);
        const signed char side = s > 0 ? 1 : (s < 0 ? -1 : 0);
        const bool face = h.geometry.xi > 0 && h.geometry.xi < 1;
        if (face && c.side != 0 && side != 0 && side != c.side) {
            throw instability_error(fmt::format(
                "dfcouple: dem::Domain pebble {} of body {} went through wall {} (tunnelling) at step {} (t = {:.6g} s, "
                "dt = {:.6g} s, speed {:.6g} m/s, overlap limit {:.6g} m): the contact is too soft for the impact or "
                "the step too large",
                c.pebble, P.pbody(c.pebble), c.wall, step, time, P.last_dt, P.bodies.v[P.pbody(c.pebble)].norm(),
                P.pr(c.pebble)));
        }
        if (side != 0) c.side = side;
    }

    std::vector<WallHit> hits_;
};

}  // namespace dfcouple::dem

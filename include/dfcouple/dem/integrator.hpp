#pragma once
// dem::Integrator: the body update of a dem::Domain, semi-implicit Euler
// (v += dt F/m; x += dt v), i.e. leapfrog with the velocities half a step behind the
// positions; exact for linear and angular momentum. Owns nothing; writes the
// particles' velocities, positions, angles, kicks and pebble positions, the contact
// list's largest displacement since the build, and the damping work of the energy
// books. The damping policy (damping.hpp) acts on the unbalanced force here, before the
// update.
//
// Threads (core/parallel.hpp, parallel::reduce_chunks): the bodies in static chunks; the
// damping work summed per thread and then in thread order, so a run is deterministic
// for a given thread count.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include "dfcouple/core/parallel.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/dem/contact_list.hpp"
#include "dfcouple/dem/damping.hpp"
#include "dfcouple/dem/energy_accounts.hpp"
#include "dfcouple/dem/force_pass.hpp"
#include "dfcouple/dem/particles.hpp"

namespace dfcouple::dem {

/// What integrate found wrong with a body, if anything.
enum class BodyFault : int { none = 0, non_finite = 1, moved_too_far = 2 };

/// The outcome of one integration: the first faulty body (in index order), or none.
struct IntegrationResult {
    std::size_t body = 0;
    BodyFault fault = BodyFault::none;
};

template <class Damping>
class Integrator {
public:
    using damping_params = Damping;

    /// Advances every body by dt with the forces of the last pass. `discs`: every body is
    /// one disc at its centre and its pebble index is its own (no rotation of offsets).
    /// The first body with a fault stops the update of its own pebbles and of the bodies
    /// after it in its chunk (serially: all after it); the caller reports it.
    template <class Law>
    IntegrationResult run(Particles& P, ContactList<Law>& C, const damping_params& damp, bool books, real dt,
                          bool discs, EnergyAccounts& E) {
        const std::size_t nb = P.bodies.size();
        P.store_displacements();  // a second step without a pass: the displacements add up in du, dth
        const Pointers h = pointers(P, C);
        // bodies in static chunks; the damping work and the largest displacement summed per
        // thread, then in thread order; the first fault of each chunk, the lowest body wins
        Sums total{.damping = E.local_damping, .moved2 = 0, .bad = nb, .why = 0};
        parallel::reduce_chunks(
            nb, parallel_min, total, Sums{.damping = 0, .moved2 = 0, .bad = nb, .why = 0},
            [&](std::size_t b0, std::size_t b1, std::size_t, Sums& s) {
                const Pointers hp = h;  // local copies: they stay in registers
                const real h_dt = dt;
                const bool with_books = books, all_discs = discs;
                for (std::size_t b = b0; b < b1; ++b) {
                    const int c = advance(P, hp, damp, with_books, b, h_dt, all_discs, s.damping, s.moved2);
                    if (c != 0) {
                        s.bad = b;
                        s.why = c;
                        break;
                    }
                }
            },
            [](Sums& t, const Sums& s) {
                t.damping += s.damping;
                t.moved2 = std::max(t.moved2, s.moved2);
                if (s.bad < t.bad) {
                    t.bad = s.bad;
                    t.why = s.why;
                }
            });
        E.local_damping = total.damping;
        const real moved2 = total.moved2;  // largest squared pebble displacement since the neighbour build
        const std::size_t bad = total.bad;
        const int why = total.why;
        if (bad < nb) return {bad, static_cast<BodyFault>(why)};
        P.unpassed = std::min(P.unpassed + 1, 2);
        C.max_moved2 = h.at_build ? moved2 : std::numeric_limits<real>::infinity();
        P.last_dt = dt;
        return {};
    }

    [[nodiscard]] std::size_t memory_bytes() const noexcept { return 0; }  // holds nothing between steps

private:
    /// What a chunk of bodies sums: the damping work, the largest squared displacement,
    /// its first faulty body (nb: none) and the fault.
    struct Sums {
        real damping, moved2;
        std::size_t bad;
        int why;
    };

    /// The arrays the update touches, as plain pointers: vectorised stores may alias
    /// anything, so the vectors' data pointers would be reloaded after each.
    struct Pointers {
        Vec2 *x, *v, *du, *px;
        real *omega, *theta, *dth;
        Kick* kick;
        const Vec2* force;
        const real* torque;
        const Vec2* inverse;  ///< (1 / mass, 1 / inertia)
        const real* radius;
        const BuildPoint* at_build;  ///< pebble positions at the neighbour build; nullptr when out of date
    };
    template <class Law>
    [[nodiscard]] static Pointers pointers(Particles& P, ContactList<Law>& C) noexcept {
        const bool stored = P.unpassed >= 2;
        return {P.bodies.x.data(), P.bodies.v.data(), stored ? P.du.data() : nullptr,
                P.implicit ? nullptr : P.pebbles.x.data(), P.bodies.omega.data(), P.bodies.theta.data(),
                stored ? P.dth.data() : nullptr, P.kick.data(), P.bodies.force.data(), P.bodies.torque.data(),
                P.inverse.data(), P.bodies.radius.data(),
                C.at_build.size() == P.pebble_count() ? C.at_build.data() : nullptr};
    }

    /// Advances body b by dt; 0, or 1 for a non-finite state, 2 for a move longer than its
    /// radius (the body's pebbles are then not updated). ed: damping work; d2: the largest
    /// squared pebble displacement since the neighbour build so far.
    static int advance(const Particles& P, const Pointers& h, const damping_params& damp, bool books, std::size_t b,
                       real dt, bool discs, real& ed, real& d2) noexcept {
        Vec2 f = h.force[b];
        real t = h.torque[b];
        if constexpr (Damping::enabled) damp_body(damp, f, t, h.v[b], h.omega[b]);
        const Vec2 inv = h.inverse[b];
        const Vec2 acc = inv.x() * f;
        const real alpha = inv.y() * t;
        if constexpr (Damping::enabled) {
            if (books) {  // the damping force's work at the mid-step velocity v(t)
                const Vec2 vm = h.v[b] + (0.5 * dt) * acc;
                const real wm = h.omega[b] + 0.5 * dt * alpha;
                ed -= ((f - h.force[b]).dot(vm) + (t - h.torque[b]) * wm) * dt;
            }
        } else {
            (void)ed;
            (void)books;
        }
        const Vec2 v = h.v[b] + dt * acc;
        const real w = h.omega[b] + dt * alpha;
        h.v[b] = v;
        h.omega[b] = w;
        // the velocity at the next pass: half a step on with this step's acceleration
        h.kick[b] = Kick::of((0.5 * dt) * acc, 0.5 * dt * alpha);
        const Vec2 dx = dt * v;
        const Vec2 x0 = h.x[b];
        const real th0 = h.theta[b];
        const Vec2 x = x0 + dx;
        const real th = th0 + dt * w;
        h.x[b] = x;
        h.theta[b] = th;
        if (h.du) {
            h.du[b] += dx;
            h.dth[b] += dt * w;
        }
        // one test for all six: a NaN or an infinity anywhere makes the sum non-finite
        if (!std::isfinite(x.x() + x.y() + v.x() + v.y() + w + th)) return 1;
        if (dx.squaredNorm() > h.radius[b] * h.radius[b]) return 2;
        if (discs) {
            if (h.px) h.px[b] = x;  // no pebble arrays while every body is a disc (implicit)
            if (h.at_build) d2 = std::max(d2, (x - widen(h.at_build[b])).squaredNorm());
            return 0;
        }
        const index_t p0 = P.bodies.first_pebble[b], np = P.bodies.pebble_count[b];
        if (np == 1 && P.pebbles.offset[p0].isZero(0)) {
            h.px[p0] = x;
        } else {
            const real c = std::cos(th), s = std::sin(th);
            for (index_t p = p0; p < p0 + np; ++p) {
                const Vec2& o = P.pebbles.offset[p];
                h.px[p] = x + Vec2(c * o.x() - s * o.y(), s * o.x() + c * o.y());
            }
        }
        if (h.at_build)
            for (index_t p = p0; p < p0 + np; ++p) d2 = std::max(d2, (h.px[p] - widen(h.at_build[p])).squaredNorm());
        return 0;
    }
};

}  // namespace dfcouple::dem

#pragma once
// dem::Integrator: the body update of a dem::Domain, semi-implicit Euler
// (v += dt F/m; x += dt v), i.e. leapfrog with the velocities half a step behind the
// positions; exact for linear and angular momentum. Owns nothing; writes the
// particles' velocities, positions, angles, kicks and pebble positions, the contact
// list's largest displacement since the build, and the damping work of the energy
// books. The damping policy (damping.hpp) acts on the unbalanced force here, before the
// update.
//
// All or nothing: a step that finds a non-finite state or a move longer than a radius
// leaves the particles exactly as they were, so the caller can lower dt and go on. Two
// ways to that:
//  - the common case (every body a disc at its centre, no damping, one step since the
//    pass, the build positions known): a first sweep tests every body, from its force,
//    torque, velocity and spin and kept bounds (on |x| + |y| + theta, 1/m, 1/I and the
//    radii: Particles::extent and the rest) when those are known and every body passes,
//    else from its whole update computed and not stored; only when no body failed does
//    a second sweep write the update in place (and take the largest displacement since
//    the build). No second set of arrays is held (the price: some arrays read twice).
//  - otherwise, or when the first sweep found a fault: the update reads the particles'
//    arrays and writes its own copies of the arrays it changes (positions, velocities,
//    spins, angles, kicks, pebble positions, the displacements since the pass), which
//    are swapped in (O(1)) only when no body failed. The copies are kept for the next
//    such update, and released when the common case comes back.
//
// Threads (core/parallel.hpp, parallel::reduce_chunks): the bodies in static chunks; the
// damping work summed per thread and then in thread order, so a run is deterministic
// for a given thread count.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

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
    Vec2 velocity = Vec2::Zero();  ///< the faulty body's velocity after the update that was refused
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
        if constexpr (!Damping::enabled)
            if (discs && P.implicit && P.unpassed == 0 && C.at_build.size() == P.pebble_count()) {
                if (in_place(P, C, dt)) {
                    release_copies();
                    return {};
                }
                // some body fails: the update on copies finds the first one (and changes nothing)
                const IntegrationResult r = on_copies(P, C, damp, books, dt, discs, E);
                release_copies();
                return r;
            }
        return on_copies(P, C, damp, books, dt, discs, E);
    }

    /// The arrays the next update writes (the state before the last one); none in the
    /// common case of run().
    [[nodiscard]] std::size_t memory_bytes() const noexcept {
        std::size_t n = 0;
        const auto add = [&n](const auto& v) { n += v.capacity() * sizeof(v[0]); };
        add(x_); add(v_); add(omega_); add(theta_); add(kick_); add(px_); add(du_); add(dth_);
        return n;
    }

private:
    /// The update on copies, swapped in when no body failed.
    template <class Law>
    IntegrationResult on_copies(Particles& P, ContactList<Law>& C, const damping_params& damp, bool books, real dt,
                                bool discs, EnergyAccounts& E) {
        const std::size_t nb = P.bodies.size();
        // a second step without a pass: the displacements add up in du, dth (the first
        // one's are dt v, dt omega, the velocities before this step)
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
                // the common case, vectorized: a fault found in the chunk sends it through
                // advance() again, which finds the first faulty body (nothing is swapped in
                // then, so the stores of the bodies after it do not matter)
                if constexpr (!Damping::enabled)
                    if (all_discs && !hp.duo && !hp.px && hp.at_build) {
                        real m2 = s.moved2;
                        if (plain_discs(hp, b0, b1, h_dt, m2)) {
                            s.moved2 = m2;
                            return;
                        }
                    }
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
        const real moved2 = total.moved2;  // largest squared pebble displacement since the neighbour build
        const std::size_t bad = total.bad;
        const int why = total.why;
        if (bad < nb) return {bad, static_cast<BodyFault>(why), v_[bad]};  // nothing swapped in: P, E as they were
        E.local_damping = total.damping;
        swap_in(P);
        P.extent = std::numeric_limits<real>::infinity();  // not tracked by this update
        P.unpassed = std::min(P.unpassed + 1, 2);
        C.max_moved2 = h.at_build ? moved2 : std::numeric_limits<real>::infinity();
        P.last_dt = dt;
        return {};
    }

    /// run()'s common case: the bodies tested first (nothing stored), then, when none
    /// failed, updated in place. False (nothing changed) when some body fails.
    template <class Law>
    bool in_place(Particles& P, ContactList<Law>& C, real dt) {
        const std::size_t nb = P.bodies.size();
        real* const X = reinterpret_cast<real*>(P.bodies.x.data());
        real* const V = reinterpret_cast<real*>(P.bodies.v.data());
        real* const W = P.bodies.omega.data();
        real* const Th = P.bodies.theta.data();
        Kick* const K = P.kick.data();
        const real* const F = reinterpret_cast<const real*>(P.bodies.force.data());
        const real* const T = P.bodies.torque.data();
        const real* const I = reinterpret_cast<const real*>(P.inverse.data());
        const real* const R = P.bodies.radius.data();
        const BuildPoint* const B = C.at_build.data();
        const auto any = [nb](auto&& test) {
            bool bad = false;
            parallel::reduce_chunks(
                nb, parallel_min, bad, false, [&](std::size_t b0, std::size_t b1, std::size_t, bool& t) {
                    if (!test(b0, b1)) t = true;
                },
                [](bool& t, const bool& u) { t = t || u; });
            return bad;
        };
        // the extent unknown (a new body, a restore, an update on copies): the bounds on
        // 1/m, 1/I and the radii are taken now, and the extent by the update below
        if (!(P.extent <= extent_limit)) take_bounds(P);
        // the test: with the extent of the state known, a quick one that reads the forces,
        // torques, velocities and spins but not the positions, angles, inverse masses and
        // radii (quick_test()); when it is not known or some body does not pass, the full
        // one (full_test())
        const real rmin = P.min_radius;
        const real dt_im = dt * P.max_inverse_mass, dt_jm = dt * P.max_inverse_inertia;
        const real qlim = rmin * (1 - 1e-9) / dt, slim = extent_limit / (1 + dt);
        const bool quick = P.extent <= extent_limit && rmin >= 1e-145 &&
                           !any([&](std::size_t b0, std::size_t b1) {
                               return quick_test(F, V, T, W, b0, b1, dt_im, dt_jm, qlim, slim);
                           });
        if (!quick && any([&](std::size_t b0, std::size_t b1) {
                return full_test(F, I, V, X, T, W, Th, R, b0, b1, dt);
            }))
            return false;
        // the update in place (no body can fail now), with the largest squared
        // displacement since the build and the new extent
        Swept total{};
        parallel::reduce_chunks(
            nb, parallel_min, total, Swept{},
            [&](std::size_t b0, std::size_t b1, std::size_t, Swept& t) {
                store_sweep(F, I, V, X, T, W, Th, K, B, b0, b1, dt, t);
            },
            [](Swept& t, const Swept& u) {
                t.moved2 = std::max(t.moved2, u.moved2);
                t.extent = std::max(t.extent, u.extent);
            });
        P.unpassed = 1;
        P.extent = total.extent;
        C.max_moved2 = total.moved2;
        P.last_dt = dt;
        return true;
    }

    /// The largest extent (Particles::extent) quick_test() is used with, and its bound
    /// on (1 + dt) (|v'| + |omega'|) of a body: the six values advance() sums then add up
    /// to at most about 2e300, finite.
    static constexpr real extent_limit = 1e300;

    /// What store_sweep() takes: the largest squared displacement since the build and the
    /// extent of the new state.
    struct Swept {
        real moved2 = 0, extent = 0;
    };

    /// Particles' bounds on 1/m, 1/I and the radii (max_inverse_mass, ...), from the bodies.
    static void take_bounds(Particles& P) noexcept {
        real im = 0, jm = 0, r = std::numeric_limits<real>::infinity();
        for (std::size_t b = 0; b < P.bodies.size(); ++b) {
            im = std::max(im, P.inverse[b].x());
            jm = std::max(jm, P.inverse[b].y());
            r = std::min(r, P.bodies.radius[b]);
        }
        P.max_inverse_mass = im;
        P.max_inverse_inertia = jm;
        P.min_radius = r;
    }

    /// A test of bodies [b0, b1) that implies full_test()'s (no body at fault), from the
    /// forces, torques, velocities and spins alone (48 B a body, where the full test
    /// reads 112), with Particles::extent <= extent_limit and the kept bounds: dt_im =
    /// dt max(1/m), dt_jm = dt max(1/I), r_min the smallest radius. Per body,
    /// q = |vx| + |vy| + dt_im (|fx| + |fy|) bounds |vx'| + |vy'| after the update (to
    /// some 8 rounding errors) and p = |omega| + dt_jm |t| bounds |omega'|. It passes when
    /// q <= qlim = r_min (1 - 1e-9) / dt (so |dx| + |dy| and the move are shorter than
    /// every radius, with a margin far above the rounding; r_min >= 1e-145: no subnormal
    /// squares) and q + p <= slim = extent_limit / (1 + dt) (the new state finite). NaN
    /// or inf anywhere fails it. A fast body (near r_min / dt) fails it where the full
    /// test may pass: then the full test decides.
    [[gnu::noinline]] static bool quick_test(const real* __restrict F, const real* __restrict V,
                                             const real* __restrict T, const real* __restrict Wo, std::size_t b0,
                                             std::size_t b1, real dt_im, real dt_jm, real qlim, real slim) noexcept {
        unsigned bad = 0;
        for (std::size_t b = b0; b < b1; ++b) {
            const real q =
                std::abs(V[2 * b]) + std::abs(V[2 * b + 1]) + dt_im * (std::abs(F[2 * b]) + std::abs(F[2 * b + 1]));
            const real p = std::abs(Wo[b]) + dt_jm * std::abs(T[b]);
            bad |= unsigned(!(q <= qlim)) | unsigned(!(q + p <= slim));
        }
        return bad == 0;
    }

    void release_copies() noexcept {
        if (x_.capacity() == 0) return;
        release(x_); release(v_); release(omega_); release(theta_); release(kick_);
        release(px_); release(du_); release(dth_);
    }

    /// One disc's update without damping, the operations of advance() (b: the body).
    struct DiscUpdate {
        real ax, ay, alpha;  ///< the accelerations
        real vx, vy, w;      ///< the new velocity and spin
        real dx, dy;         ///< the move
        real x, y, th;       ///< the new position and angle
    };
    [[gnu::always_inline]] static inline DiscUpdate disc_update(const real* F, const real* I, const real* V,
                                                                const real* X, const real* T, const real* Wo,
                                                                const real* Th, std::size_t b, real dt) noexcept {
        DiscUpdate u;
        u.ax = I[2 * b] * F[2 * b];
        u.ay = I[2 * b] * F[2 * b + 1];
        u.alpha = I[2 * b + 1] * T[b];
        u.vx = V[2 * b] + dt * u.ax;
        u.vy = V[2 * b + 1] + dt * u.ay;
        u.w = Wo[b] + dt * u.alpha;
        u.dx = dt * u.vx;
        u.dy = dt * u.vy;
        u.x = X[2 * b] + u.dx;
        u.y = X[2 * b + 1] + u.dy;
        u.th = Th[b] + dt * u.w;
        return u;
    }
    /// advance()'s two tests on an update: a non-finite state (NaN fails the comparison)
    /// or a move longer than sqrt(rr). 1 when at fault.
    [[gnu::always_inline]] static inline unsigned disc_fault(const DiscUpdate& u, real rr) noexcept {
        const real sum = u.x + u.y + u.vx + u.vy + u.w + u.th;
        return unsigned(!(std::abs(sum) <= std::numeric_limits<real>::max())) |
               unsigned(u.dx * u.dx + u.dy * u.dy > rr);
    }
    /// An update of body b written into arrays (the particles' own, or the copies): the
    /// velocity, spin, half-step kick (Kick), position and angle. The squared distance
    /// from its build point B, the largest displacement's measure, is returned.
    [[gnu::always_inline]] static inline real store_update(const DiscUpdate& u, std::size_t b, real half, real* V,
                                                           real* Wo, Kick* K, real* X, real* Th,
                                                           const BuildPoint* B) noexcept {
        V[2 * b] = u.vx;
        V[2 * b + 1] = u.vy;
        Wo[b] = u.w;
        K[b].vx = static_cast<float>(half * u.ax);
        K[b].vy = static_cast<float>(half * u.ay);
        K[b].w = static_cast<float>(half * u.alpha);
        X[2 * b] = u.x;
        X[2 * b + 1] = u.y;
        Th[b] = u.th;
        const real ex = u.x - static_cast<real>(B[b].x()), ey = u.y - static_cast<real>(B[b].y());
        return ex * ex + ey * ey;
    }
    /// The bits of a value >= +0 as an integer: their order is the values' (a max of them
    /// is an integer reduction the vectorizer takes; of doubles it takes none without
    /// -ffinite-math-only).
    [[gnu::always_inline]] static inline std::int64_t order_bits(real v) noexcept {
        return std::bit_cast<std::int64_t>(v);
    }

    /// advance()'s test of discs [b0, b1) without damping, nothing stored, over the
    /// particles' own arrays: false when some body is at fault.
    [[gnu::noinline]] static bool full_test(const real* __restrict F, const real* __restrict I,
                                            const real* __restrict V, const real* __restrict X,
                                            const real* __restrict T, const real* __restrict Wo,
                                            const real* __restrict Th, const real* __restrict R, std::size_t b0,
                                            std::size_t b1, real dt) noexcept {
        unsigned bad = 0;
        for (std::size_t b = b0; b < b1; ++b) bad |= disc_fault(disc_update(F, I, V, X, T, Wo, Th, b, dt), R[b] * R[b]);
        return bad == 0;
    }

    /// The update of discs [b0, b1) without damping, written in place (the same
    /// operations per body as plain_discs()), with the largest squared displacement since
    /// the build and the extent (|x| + |y| + |theta|) of the new state taken into `out`.
    /// No test: the one before it passed. The sweep is bound by memory, not arithmetic,
    /// so it runs over blocks of bodies from the last to the first (forward within a
    /// block, which the hardware prefetcher follows): the bodies the test read last,
    /// still in the cache, are updated first (at 40 000 discs some 20 % less time than
    /// forward). Every body's update is its own and the maxima are exact, so the order
    /// changes no bit.
    [[gnu::noinline]] static void store_sweep(const real* __restrict F, const real* __restrict I,
                                              real* __restrict V, real* __restrict X, const real* __restrict T,
                                              real* __restrict Wo, real* __restrict Th, Kick* __restrict K,
                                              const BuildPoint* __restrict B, std::size_t b0, std::size_t b1, real dt,
                                              Swept& out) noexcept {
        const real half = 0.5 * dt;
        std::int64_t m2 = order_bits(out.moved2), ext = order_bits(out.extent);
        constexpr std::size_t block = 512;
        for (std::size_t c1 = b1; c1 > b0;) {
            const std::size_t c0 = c1 - std::min(block, c1 - b0);
            for (std::size_t b = c0; b < c1; ++b) {
                const DiscUpdate u = disc_update(F, I, V, X, T, Wo, Th, b, dt);
                const std::int64_t e2 = order_bits(store_update(u, b, half, V, Wo, K, X, Th, B));
                const std::int64_t es = order_bits(std::abs(u.x) + std::abs(u.y) + std::abs(u.th));
                m2 = m2 < e2 ? e2 : m2;
                ext = ext < es ? es : ext;
            }
            c1 = c0;
        }
        out.moved2 = std::bit_cast<real>(m2);
        out.extent = std::bit_cast<real>(ext);
    }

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
        const Vec2 *x, *v, *du;  ///< du: nullptr when the displacements are dt v (one step since the pass)
        const real *omega, *theta, *dth;
        Vec2 *xo, *vo, *duo, *px;  ///< the update's arrays; duo: nullptr when nothing is stored
        real *omegao, *thetao, *dtho;
        real last_dt;  ///< the step before this one (for du = last_dt v)
        Kick* kick;
        const Vec2* force;
        const real* torque;
        const Vec2* inverse;  ///< (1 / mass, 1 / inertia)
        const real* radius;
        const BuildPoint* at_build;  ///< pebble positions at the neighbour build; nullptr when out of date
    };
    template <class Law>
    [[nodiscard]] Pointers pointers(Particles& P, ContactList<Law>& C) {
        const std::size_t nb = P.bodies.size();
        const bool stored = P.unpassed >= 2, store = P.unpassed >= 1;
        x_.resize(nb); v_.resize(nb); omega_.resize(nb); theta_.resize(nb); kick_.resize(nb);
        if (!P.implicit) px_.resize(P.pebbles.size());
        if (store) {
            du_.resize(nb);
            dth_.resize(nb);
        }
        return {.x = P.bodies.x.data(), .v = P.bodies.v.data(), .du = stored ? P.du.data() : nullptr,
                .omega = P.bodies.omega.data(), .theta = P.bodies.theta.data(),
                .dth = stored ? P.dth.data() : nullptr, .xo = x_.data(), .vo = v_.data(),
                .duo = store ? du_.data() : nullptr, .px = P.implicit ? nullptr : px_.data(),
                .omegao = omega_.data(), .thetao = theta_.data(), .dtho = store ? dth_.data() : nullptr,
                .last_dt = P.last_dt, .kick = kick_.data(), .force = P.bodies.force.data(),
                .torque = P.bodies.torque.data(), .inverse = P.inverse.data(), .radius = P.bodies.radius.data(),
                .at_build = C.at_build.size() == P.pebble_count() ? C.at_build.data() : nullptr};
    }
    /// After an update without a fault: its arrays become the particles' (and the old
    /// ones the next update's).
    void swap_in(Particles& P) noexcept {
        P.bodies.x.swap(x_);
        P.bodies.v.swap(v_);
        P.bodies.omega.swap(omega_);
        P.bodies.theta.swap(theta_);
        P.kick.swap(kick_);
        if (!P.implicit) P.pebbles.x.swap(px_);
        if (P.unpassed >= 1) {
            P.du.swap(du_);
            P.dth.swap(dth_);
        }
    }

    std::vector<Vec2> x_, v_, px_, du_;
    std::vector<real> omega_, theta_, dth_;
    std::vector<Kick> kick_;

    /// advance() for bodies [b0, b1) that are discs, without damping, with no
    /// displacements to store and the build positions known, as one loop the compiler
    /// vectorizes (the components one by one: no Eigen packets in the loop). The same
    /// operations per body as advance() and the update in place (disc_update(),
    /// disc_fault()). False when some body is at fault (d2 then unchanged): advance() is
    /// to find it.
    static bool plain_discs(const Pointers& h, std::size_t b0, std::size_t b1, real dt, real& d2) noexcept {
        // the Vec2 arrays as arrays of doubles (x, y, x, y, ...: Eigen's layout)
        return plain_discs(reinterpret_cast<const real*>(h.force), reinterpret_cast<const real*>(h.inverse),
                           reinterpret_cast<const real*>(h.v), reinterpret_cast<const real*>(h.x),
                           reinterpret_cast<real*>(h.vo), reinterpret_cast<real*>(h.xo), h.torque, h.omega, h.theta,
                           h.radius, h.omegao, h.thetao, h.kick, h.at_build, b0, b1, dt, d2);
    }
    /// The same over the arrays, all distinct (restrict: else the vectorizer's run-time
    /// alias checks are too many).
    static bool plain_discs(const real* __restrict F, const real* __restrict I, const real* __restrict V,
                            const real* __restrict X, real* __restrict VO, real* __restrict XO,
                            const real* __restrict T, const real* __restrict Wo, const real* __restrict Th,
                            const real* __restrict R, real* __restrict WO, real* __restrict TO, Kick* __restrict KO,
                            const BuildPoint* __restrict B, std::size_t b0, std::size_t b1, real dt,
                            real& d2) noexcept {
        const real half = 0.5 * dt;
        std::int64_t m2 = order_bits(d2);
        unsigned bad = 0;
        for (std::size_t b = b0; b < b1; ++b) {
            const DiscUpdate u = disc_update(F, I, V, X, T, Wo, Th, b, dt);
            const std::int64_t e2 = order_bits(store_update(u, b, half, VO, WO, KO, XO, TO, B));
            bad |= disc_fault(u, R[b] * R[b]);
            m2 = m2 < e2 ? e2 : m2;
        }
        if (bad) return false;
        d2 = std::bit_cast<real>(m2);
        return true;
    }

    /// Advances body b by dt into the update's arrays; 0, or 1 for a non-finite state, 2
    /// for a move longer than its radius (the body's pebbles are then not updated). ed: damping work; d2: the largest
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
        h.vo[b] = v;
        h.omegao[b] = w;
        // the velocity at the next pass: half a step on with this step's acceleration
        h.kick[b] = Kick::of((0.5 * dt) * acc, 0.5 * dt * alpha);
        const Vec2 dx = dt * v;
        const Vec2 x0 = h.x[b];
        const real th0 = h.theta[b];
        const Vec2 x = x0 + dx;
        const real th = th0 + dt * w;
        h.xo[b] = x;
        h.thetao[b] = th;
        if (h.duo) {
            const Vec2 du0 = h.du ? h.du[b] : Vec2(h.last_dt * h.v[b]);
            const real dth0 = h.dth ? h.dth[b] : h.last_dt * h.omega[b];
            h.duo[b] = du0 + dx;
            h.dtho[b] = dth0 + dt * w;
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

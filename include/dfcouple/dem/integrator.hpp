#pragma once
// dem::Integrator: the body update of a dem::Domain, semi-implicit Euler
// (v += dt F/m; x += dt v), i.e. leapfrog with the velocities half a step behind the
// positions; exact for linear and angular momentum. Owns nothing but its thread
// scratch; writes the particles' velocities, positions, angles, kicks and pebble
// positions, the contact list's largest displacement since the build, and the damping
// work of the energy books. The damping policy (damping.hpp) acts on the unbalanced
// force here, before the update.
//
// Threads (OpenMP): the bodies in static chunks; the damping work summed per thread and
// then in thread order, so a run is deterministic for a given thread count.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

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
    /// The first body with a fault stops the update of its own pebbles (and, serially,
    /// of the bodies after it); the caller reports it.
    template <class Law>
    IntegrationResult run(Particles& P, ContactList<Law>& C, const damping_params& damp, bool books, real dt,
                          bool discs, EnergyAccounts& E) {
        const std::size_t nb = P.bodies.size();
        P.store_displacements();  // a second step without a pass: the displacements add up in du, dth
        const Pointers h = pointers(P, C);
        real moved2 = 0;  // largest squared pebble displacement since the neighbour build
        std::size_t bad = nb;
        int why = 0;
#ifdef _OPENMP
        const int nt = omp_get_max_threads();
        if (nt > 1 && nb >= parallel_min && !omp_in_parallel()) {
            // bodies in static chunks; the damping work summed per thread, then in thread order
            thread_damping_.assign(static_cast<std::size_t>(nt), 0);
            std::vector<std::size_t> first(static_cast<std::size_t>(nt), nb);
            std::vector<int> code(static_cast<std::size_t>(nt), 0);
            std::vector<real> moved(static_cast<std::size_t>(nt), 0);
            int team = 1;
#pragma omp parallel num_threads(nt)
            {
                const auto t = static_cast<std::size_t>(omp_get_thread_num());
#pragma omp single nowait
                team = omp_get_num_threads();
                // the thread's sums in locals: slots next to another thread's would share
                // a cache line that both write on every body
                real ed = 0, d2 = 0;
#pragma omp for schedule(static)
                for (std::size_t b = 0; b < nb; ++b) {
                    const int c = advance(P, h, damp, books, b, dt, discs, ed, d2);
                    if (c != 0 && first[t] == nb) {
                        first[t] = b;
                        code[t] = c;
                    }
                }
                thread_damping_[t] = ed;
                moved[t] = d2;
            }
            for (std::size_t t = 0; t < static_cast<std::size_t>(team); ++t) {
                E.local_damping += thread_damping_[t];
                moved2 = std::max(moved2, moved[t]);
                if (first[t] < bad) {
                    bad = first[t];
                    why = code[t];
                }
            }
        } else
#endif
        {
            for (std::size_t b = 0; b < nb; ++b) {
                why = advance(P, h, damp, books, b, dt, discs, E.local_damping, moved2);
                if (why != 0) {
                    bad = b;
                    break;
                }
            }
        }
        if (bad < nb) return {bad, static_cast<BodyFault>(why)};
        P.unpassed = std::min(P.unpassed + 1, 2);
        C.max_moved2 = h.at_build ? moved2 : std::numeric_limits<real>::infinity();
        P.last_dt = dt;
        return {};
    }

    [[nodiscard]] std::size_t memory_bytes() const noexcept { return thread_damping_.capacity() * sizeof(real); }

private:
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

    std::vector<real> thread_damping_;
};

}  // namespace dfcouple::dem

#pragma once
// The stable-step estimate of a dem::Domain over its bodies (the rule is timestep.hpp's):
// max_b omega_b^2 from the stiffness sums of the last refreshing pass. Free functions
// over the particles and the sums; they touch nothing.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/parallel.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/dem/force_pass.hpp"
#include "dfcouple/dem/particles.hpp"
#include "dfcouple/dem/timestep.hpp"

namespace dfcouple::dem {

/// omega_b^2 of body b (timestep.hpp): from its stiffness sums, or for a body without
/// contacts one body contact of the stiffest law (pebble or any wall law) along the
/// worst direction.
template <class Law>
[[nodiscard]] real body_omega2(const Particles& P, const std::vector<BodyStiffness>& stiff,
                               const typename Law::params& law, std::span<const typename Law::params> wall_laws,
                               std::size_t b) noexcept {
    const Vec2 inv = P.inverse[b];
    if (stiff[b].any()) return stiff[b].omega2(inv.x(), inv.y());
    ContactKinematics k0;
    k0.radius = P.bodies.radius[b];
    k0.mass = P.bodies.mass[b];
    real k = std::max(Law::normal_stiffness(law, k0), shear_stiffness_of<Law>(law, k0));
    for (const auto& w : wall_laws) k = std::max({k, Law::normal_stiffness(w, k0), shear_stiffness_of<Law>(w, k0)});
    const real rb = P.bodies.radius[b];
    return 2 * k * (inv.x() + rb * rb * inv.y());
}

/// max_b omega_b^2; its body (the lowest of equal ones) in *which when not null.
template <class Law>
[[nodiscard]] real max_omega2(const Particles& P, const std::vector<BodyStiffness>& stiff,
                              const typename Law::params& law, std::span<const typename Law::params> wall_laws,
                              std::size_t* which) {
    const std::size_t nb = P.bodies.size();
    struct Max {
        real w2 = 0;
        std::size_t body = 0;
    };
    // the largest omega^2 of bodies [b0, b1) and its first body, into (w2, wb)
    const auto sweep = [&](std::size_t b0, std::size_t b1, real& w2, std::size_t& wb) {
        for (std::size_t b = b0; b < b1; ++b) {
            const real o2 = body_omega2<Law>(P, stiff, law, wall_laws, b);
            if (o2 > w2) {
                w2 = o2;
                wb = b;
            }
        }
    };
    // chunks in body order, then the threads' maxima in order: the serial result
    Max best;
    parallel::reduce_chunks(
        nb, parallel_min, best, Max{},
        [&](std::size_t b0, std::size_t b1, std::size_t, Max& m) { sweep(b0, b1, m.w2, m.body); },
        [](Max& t, const Max& m) {
            if (m.w2 > t.w2) t = m;
        });
    const real w2 = best.w2;
    const std::size_t wb = best.body;
    if (which) *which = wb;
    return w2;
}

/// The stable-step estimate (s): the damping factor of the most heavily damped law
/// (pebble or wall) times 2 / max omega_b; +inf without bodies.
template <class Law>
[[nodiscard]] real critical_step(const Particles& P, const std::vector<BodyStiffness>& stiff,
                                 const typename Law::params& law, std::span<const typename Law::params> wall_laws) {
    const real w2 = max_omega2<Law>(P, stiff, law, wall_laws, nullptr);
    real f = damping_step_factor<Law>(law);
    for (const auto& w : wall_laws) f = std::min(f, damping_step_factor<Law>(w));
    return w2 > 0 ? f * 2 / std::sqrt(w2) : std::numeric_limits<real>::infinity();
}

}  // namespace dfcouple::dem

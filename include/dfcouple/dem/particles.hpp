#pragma once
// dem::Particles: the storage of a dem::Domain's bodies and pebbles (bodies.hpp) and
// what the passes need of their motion: 1/m and 1/I, the half-step kick to the
// velocity at the pass, and the displacement since the last force pass. Owns these
// arrays; the force pass reads them, the integrator and the renumbering write them.
//
// Displacement since the last pass: after exactly one integrate() (every step()) a
// body moved by dt v and turned by dt omega, its velocities as they are now, so
// nothing is stored. After none it did not move. After several, or when a velocity
// is set in between, du and dth hold the sums (store_displacements()), and the pass
// releases them.
//
// While every body is a disc added by add_disc (no clump yet), pebble p is body p at
// its centre and the pebble arrays stay empty (`implicit`): the bodies' arrays serve.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/geometry.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/dem/bodies.hpp"

namespace dfcouple::dem {

/// A pebble position at the neighbour build, in single precision (the skin test needs
/// a few digits).
using BuildPoint = Eigen::Matrix<float, 2, 1, Eigen::DontAlign>;
[[nodiscard]] inline Vec2 widen(const BuildPoint& p) noexcept { return Vec2(p.x(), p.y()); }

/// (dt/2) x the last step's linear and angular acceleration, per body: the velocity at
/// the next pass is v + kick. The kick is small against v, so single precision is plenty.
struct Kick {
    float vx = 0, vy = 0, w = 0;
    [[nodiscard]] Vec2 v() const noexcept { return Vec2(vx, vy); }
    [[nodiscard]] static Kick of(const Vec2& dv, real dw) noexcept {
        return {static_cast<float>(dv.x()), static_cast<float>(dv.y()), static_cast<float>(dw)};
    }
};

/// The displacement since the last pass: scale (du[b] + dth[b] x arm).
struct Displacements {
    const Vec2* du;
    const real* dth;
    real scale;
    bool velocities;  ///< du, dth are the bodies' v and omega
};

struct Particles {
    BodyArrays bodies;
    PebbleArrays pebbles;
    std::vector<Vec2> inverse;  ///< (1 / mass, 1 / inertia) per body: the integrator multiplies
    std::vector<Kick> kick;
    std::vector<Vec2> du;   ///< displacement since the last pass, when stored (displacements())
    std::vector<real> dth;  ///< rotation since the last pass, when stored
    int unpassed = 0;       ///< integrate() calls since the last pass: 0, 1, 2 (2 or more: du, dth hold them)
    real last_dt = 0;       ///< the step of the last integrate() (s)
    bool implicit = true;   ///< every body so far is a disc from add_disc: no pebble records
    bool discs = false;     ///< every body is one pebble at its centre, pebble index = body index (update_discs())
    /// An upper bound of |x| + |y| + |theta| over the bodies, +inf when not known: set by
    /// the integrator's update in place (integrator.hpp), which reads it; a new body, a
    /// restore and the update on copies make it unknown (a renumbering keeps it).
    real extent = std::numeric_limits<real>::infinity();
    /// While the extent is finite, also known (the update in place takes them when it
    /// finds the extent unknown): the largest 1/m and 1/I and the smallest radius over the
    /// bodies. Only a new body or a restore changes those, and both make the extent unknown.
    real max_inverse_mass = std::numeric_limits<real>::infinity();
    real max_inverse_inertia = std::numeric_limits<real>::infinity();
    real min_radius = 0;

    [[nodiscard]] std::size_t body_count() const noexcept { return bodies.size(); }
    [[nodiscard]] std::size_t pebble_count() const noexcept { return implicit ? bodies.size() : pebbles.size(); }
    [[nodiscard]] const Vec2& px(index_t p) const noexcept { return implicit ? bodies.x[p] : pebbles.x[p]; }
    [[nodiscard]] real pr(index_t p) const noexcept { return implicit ? bodies.radius[p] : pebbles.radius[p]; }
    [[nodiscard]] index_t pbody(index_t p) const noexcept { return implicit ? p : pebbles.body[p]; }
    [[nodiscard]] std::span<const Vec2> positions() const noexcept {
        return implicit ? std::span<const Vec2>(bodies.x) : std::span<const Vec2>(pebbles.x);
    }
    [[nodiscard]] std::span<const real> radii() const noexcept {
        return implicit ? std::span<const real>(bodies.radius) : std::span<const real>(pebbles.radius);
    }
    /// Pebble bodies for the neighbour grid; nullptr while pebble p is body p.
    [[nodiscard]] const index_t* pebble_bodies() const noexcept { return implicit ? nullptr : pebbles.body.data(); }

    [[nodiscard]] Vec2 pass_velocity(std::size_t b) const noexcept { return bodies.v[b] + kick[b].v(); }
    [[nodiscard]] real pass_spin(std::size_t b) const noexcept { return bodies.omega[b] + kick[b].w; }

    [[nodiscard]] Displacements displacements() const noexcept {
        if (unpassed >= 2) return {du.data(), dth.data(), 1, false};
        return {bodies.v.data(), bodies.omega.data(), unpassed == 1 ? last_dt : real(0), true};
    }
    /// From "one step since the pass" to stored sums (du = dt v, dth = dt omega).
    void store_displacements() {
        if (unpassed != 1) return;
        const std::size_t nb = bodies.size();
        du.resize(nb);
        dth.resize(nb);
        for (std::size_t b = 0; b < nb; ++b) {
            du[b] = last_dt * bodies.v[b];
            dth[b] = last_dt * bodies.omega[b];
        }
        unpassed = 2;
    }
    /// After a force pass: the stored displacements are consumed.
    void passed() noexcept {
        if (unpassed >= 2) {
            release(du);
            release(dth);
        }
        unpassed = 0;
    }
    /// Displacement of the material point at `arm` of body b since the last pass.
    [[nodiscard]] Vec2 point_displacement(index_t b, const Vec2& arm) const noexcept {
        const Displacements D = displacements();
        return D.scale * (D.du[b] + cross(D.dth[b], arm));
    }
    /// Velocity at the time of the pass of the material point at `arm` of body b.
    [[nodiscard]] Vec2 point_velocity(index_t b, const Vec2& arm) const noexcept {
        return pass_velocity(b) + cross(pass_spin(b), arm);
    }

    /// Kinematics of pebble pair (i, j) at the current positions, normal n (i -> j) and
    /// overlap given; the arms from the bodies' centres to the contact point (the middle
    /// of the overlap) into ai, aj.
    [[nodiscard]] ContactKinematics pair_kinematics(index_t i, index_t j, const Vec2& n, real overlap, Vec2& ai,
                                                    Vec2& aj) const noexcept {
        const real ri = pr(i), rj = pr(j);
        const Vec2 xc = px(i) + (ri - 0.5 * overlap) * n;
        const index_t bi = pbody(i), bj = pbody(j);
        ai = xc - bodies.x[bi];
        aj = xc - bodies.x[bj];
        ContactKinematics k;
        k.overlap = overlap;
        k.normal = n;
        k.velocity = point_velocity(bj, aj) - point_velocity(bi, ai);
        k.displacement = point_displacement(bj, aj) - point_displacement(bi, ai);
        const real mi = bodies.mass[bi], mj = bodies.mass[bj];
        k.mass = mi * mj / (mi + mj);
        k.radius = ri * rj / (ri + rj);
        k.dt = last_dt;
        return k;
    }

    /// Room for `nb` bodies and, when clumps are coming, `np` pebbles.
    void reserve(std::size_t nb, std::size_t np) {
        for (auto* v : {&bodies.x, &bodies.v, &bodies.force}) v->reserve(nb);
        for (auto* v : {&bodies.omega, &bodies.theta, &bodies.radius, &bodies.mass, &bodies.inertia, &bodies.torque})
            v->reserve(nb);
        kick.reserve(nb);
        inverse.reserve(nb);
        if (np > 0) {  // discs alone keep no pebble arrays (implicit)
            bodies.first_pebble.reserve(nb);
            bodies.pebble_count.reserve(nb);
            pebbles.x.reserve(np);
            pebbles.offset.reserve(np);
            pebbles.radius.reserve(np);
            pebbles.body.reserve(np);
        }
    }

    /// A disc body (its pebble record only once a clump exists); returns its index.
    index_t push_disc(const Vec2& x, real radius, real m, const Vec2& v, real omega) {
        const auto b = static_cast<index_t>(bodies.size());
        if (!implicit) {
            bodies.first_pebble.push_back(static_cast<index_t>(pebbles.size()));
            bodies.pebble_count.push_back(1);
            pebbles.push(x, Vec2::Zero(), radius, b);
        }
        bodies.push(x, v, omega, 0, radius, m, 0.5 * m * radius * radius);
        grow();
        return b;
    }
    /// A clump body of the given pebbles (centres relative to the centre of mass).
    template <class Pebbles>
    index_t push_clump(const Pebbles& local, const Vec2& x, real angle, real bound, real m, real j, const Vec2& v,
                       real omega) {
        make_pebbles_explicit();
        const auto b = static_cast<index_t>(bodies.size());
        bodies.first_pebble.push_back(static_cast<index_t>(pebbles.size()));
        bodies.pebble_count.push_back(static_cast<index_t>(local.size()));
        bodies.push(x, v, omega, angle, bound, m, j);
        for (const auto& [offset, radius] : local) pebbles.push(x + rotate(offset, angle), offset, radius, b);
        grow();
        return b;
    }

    void update_discs() noexcept {
        discs = implicit || pebbles.size() == bodies.size();
        if (implicit) return;
        for (std::size_t b = 0; discs && b < bodies.size(); ++b)
            discs = bodies.first_pebble[b] == b && bodies.pebble_count[b] == 1 && pebbles.offset[b].isZero(0) &&
                    pebbles.radius[b] == bodies.radius[b];
    }

    /// 1/m and 1/I from the masses (after a restore).
    void update_inverse() {
        inverse.resize(bodies.size());
        for (std::size_t b = 0; b < bodies.size(); ++b) inverse[b] = Vec2(1 / bodies.mass[b], 1 / bodies.inertia[b]);
    }

    /// Bytes held (capacities).
    [[nodiscard]] std::size_t memory_bytes() const noexcept {
        std::size_t n = 0;
        const auto add = [&n](const auto& v) { n += v.capacity() * sizeof(v[0]); };
        add(bodies.x); add(bodies.v); add(bodies.omega); add(bodies.theta); add(bodies.radius);
        add(bodies.mass); add(bodies.inertia); add(bodies.force); add(bodies.torque);
        add(bodies.first_pebble); add(bodies.pebble_count);
        add(pebbles.x); add(pebbles.offset); add(pebbles.radius); add(pebbles.body);
        add(du); add(dth); add(inverse); add(kick);
        return n;
    }

    template <class IO, class P>
    static void io(IO& s, P& p) {
        s.vector(p.bodies.x);
        s.vector(p.bodies.v);
        s.vector(p.bodies.omega);
        s.vector(p.bodies.theta);
        s.vector(p.bodies.radius);
        s.vector(p.bodies.mass);
        s.vector(p.bodies.inertia);
        s.vector(p.bodies.force);
        s.vector(p.bodies.torque);
        s.vector(p.bodies.first_pebble);
        s.vector(p.bodies.pebble_count);
        s.vector(p.pebbles.x);
        s.vector(p.pebbles.offset);
        s.vector(p.pebbles.radius);
        s.vector(p.pebbles.body);
        s.flag(p.implicit, "the every-body-a-disc flag");
        s.vector(p.du);
        s.vector(p.dth);
        s.vector(p.kick);
        s.value(p.unpassed);
        s.value(p.last_dt);
        if constexpr (!std::is_const_v<P>) p.extent = std::numeric_limits<real>::infinity();  // not stored
    }

private:
    void grow() {
        extent = std::numeric_limits<real>::infinity();
        inverse.emplace_back(1 / bodies.mass.back(), 1 / bodies.inertia.back());
        store_displacements();
        if (unpassed >= 2) {  // a new body has not moved since the last pass
            du.back() = Vec2::Zero();
            dth.back() = 0;
        }
        kick.emplace_back();
    }
    /// Before the first clump: every disc gets its pebble record (at its centre).
    void make_pebbles_explicit() {
        if (!implicit) return;
        const std::size_t nb = bodies.size();
        pebbles.x = bodies.x;
        pebbles.offset.assign(nb, Vec2::Zero());
        pebbles.radius = bodies.radius;
        pebbles.body.resize(nb);
        bodies.first_pebble.resize(nb);
        bodies.pebble_count.assign(nb, 1);
        for (std::size_t b = 0; b < nb; ++b) pebbles.body[b] = bodies.first_pebble[b] = static_cast<index_t>(b);
        implicit = false;
    }
};

}  // namespace dfcouple::dem

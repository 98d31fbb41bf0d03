#pragma once
// dfcouple::dem::Domain: the reference 2D DEM of discs and clumps against segment
// walls. It satisfies dfcouple::DiscreteDomain, so the coupler drives it directly.
//
//   Domain<ContactLaw = LinearContact, Damping = NoDamping>
//
// - Bodies (discs and clumps) and their pebbles in structure-of-arrays storage
//   (bodies.hpp, clump.hpp); masses are density x area x thickness.
// - Walls: segments with moving end points (walls.hpp), one contact per shared vertex.
// - Neighbours: cell grid + Verlet lists with a skin (neighbours.hpp); the law's
//   per-contact state is kept across steps and across rebuilds.
// - Contacts: every contact goes through one routine that applies -F^[C] to side 1
//   and +F^[C] to side 2 at one point (walls record F^[C]), so action-reaction and
//   moment balance hold by construction.
// - Shear increments come from the relative DISPLACEMENT of the contact points since
//   the last force pass (a wall's own displacement included: the coupler holds walls
//   still during substeps and moves them between windows); dashpots from velocities
//   at the time of the pass: the stored velocities (half a step behind the positions)
//   advanced by dt/2 with the previous step's acceleration, which makes the dashpot
//   second-order accurate (the restitution error falls as dt^2, not dt).
// - Integration: semi-implicit Euler (v += dt F/m; x += dt v), i.e. leapfrog with
//   velocities half a step behind positions; exact for linear and angular momentum.
// - Time step: critical_dt() (timestep.hpp); integrate() refuses dt > safety x
//   critical_dt() unless DomainOptions::check_stable_step is false, and stops with an
//   instability_error naming the body when the state turns non-finite, a body moves
//   more than its radius in one step, or a pebble goes through a wall (tunnelling).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <span>
#include <vector>

#include "dfcouple/core/concepts.hpp"
#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/geometry.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/couple/linear_contact.hpp"
#include "dfcouple/dem/bodies.hpp"
#include "dfcouple/dem/clump.hpp"
#include "dfcouple/dem/damping.hpp"
#include "dfcouple/dem/neighbours.hpp"
#include "dfcouple/dem/timestep.hpp"
#include "dfcouple/dem/walls.hpp"

namespace dfcouple::dem {

struct DomainOptions {
    real thickness = 1;              ///< slice thickness (m): masses and inertias are per this thickness
    Vec2 gravity = Vec2::Zero();     ///< (m/s^2)
    real skin = 0;                   ///< Verlet skin (m); 0: half the smallest pebble radius
    real safety = 0.8;               ///< a step may be at most safety x critical_dt()
    bool check_stable_step = true;   ///< false: no refusal (stability studies); runaway is still detected
};

template <ContactModel Law = LinearContact, DampingPolicy Damping = NoDamping>
class Domain {
public:
    using law_type = Law;
    using damping_type = Damping;
    using law_params = typename Law::params;
    using law_state = typename Law::state;
    using damping_params = typename Damping::params;

    explicit Domain(law_params law, DomainOptions options = {}, damping_params damping = {})
        : law_(law), wall_law_(law), damp_(damping), opt_(options) {
        Law::validate(law_);
        Damping::validate(damp_);
        require_positive("DomainOptions.thickness", opt_.thickness);
        require_finite("DomainOptions.gravity x", opt_.gravity.x());
        require_finite("DomainOptions.gravity y", opt_.gravity.y());
        require_non_negative("DomainOptions.skin", opt_.skin);
        require_positive("DomainOptions.safety", opt_.safety);
    }

    // --- building ---------------------------------------------------------------------
    /// A disc of radius r and density rho (kg/m^3) centred at x; returns its body index.
    std::size_t add_disc(const Vec2& x, real radius, real density, const Vec2& v = Vec2::Zero(), real omega = 0) {
        require_positive("dem::Domain disc radius", radius);
        require_positive("dem::Domain disc density", density);
        check_point("dem::Domain disc centre", x);
        const real m = density * opt_.thickness * std::numbers::pi * radius * radius;
        const auto b = static_cast<index_t>(bodies_.size());
        bodies_.push(x, v, omega, 0, radius, m, 0.5 * m * radius * radius, static_cast<index_t>(pebbles_.size()), 1);
        pebbles_.push(x, Vec2::Zero(), radius, b);
        grow_body_arrays();
        dirty_ = true;
        return b;
    }

    /// A clump of the template's pebbles, rigid, of density rho: its centre of mass (the
    /// centroid of the pebbles' union) is placed at x and the template is turned by
    /// `angle`. Mass and inertia are those of the union (clump.hpp). Returns its body index.
    std::size_t add_clump(const ClumpTemplate& shape, const Vec2& x, real angle, real density,
                          const Vec2& v = Vec2::Zero(), real omega = 0) {
        require_positive("dem::Domain clump density", density);
        require_finite("dem::Domain clump angle", angle);
        check_point("dem::Domain clump centre", x);
        const AreaProperties ap = union_properties(shape.pebbles);
        const real m = density * opt_.thickness * ap.area;
        const real j = density * opt_.thickness * ap.polar;
        real bound = 0;
        for (const Pebble& p : shape.pebbles) bound = std::max(bound, (p.centre - ap.centroid).norm() + p.radius);
        const auto b = static_cast<index_t>(bodies_.size());
        bodies_.push(x, v, omega, angle, bound, m, j, static_cast<index_t>(pebbles_.size()),
                     static_cast<index_t>(shape.pebbles.size()));
        for (const Pebble& p : shape.pebbles) {
            const Vec2 local = p.centre - ap.centroid;
            pebbles_.push(x + rotate(local, angle), local, p.radius, b);
        }
        grow_body_arrays();
        dirty_ = true;
        return b;
    }

    /// A wall from a to b (two-sided; a disc touches its face and its end points).
    std::size_t add_wall(const Vec2& a, const Vec2& b) {
        check_point("dem::Domain wall end a", a);
        check_point("dem::Domain wall end b", b);
        if (!((b - a).norm() > 0)) fail_input("dem::Domain wall length", (b - a).norm(), "must be > 0");
        walls_.push(a, b);
        dirty_ = true;
        return walls_.size() - 1;
    }

    /// Separate law parameters for pebble-wall contacts (seed Table 1 has its own wall
    /// stiffnesses); by default they are the pebble-pebble parameters.
    void set_wall_contact_params(const law_params& p) {
        Law::validate(p);
        wall_law_ = p;
    }

    void set_velocity(std::size_t b, const Vec2& v) { bodies_.v.at(b) = v; }
    void set_spin(std::size_t b, real omega) { bodies_.omega.at(b) = omega; }

    // --- DiscreteDomain -----------------------------------------------------------------
    [[nodiscard]] std::size_t wall_count() const noexcept { return walls_.size(); }

    void set_wall(std::size_t w, const WallKinematics& k) {
        require_index("dem::Domain wall", w, walls_.size());
        check_point("dem::Domain wall end a", k.a);
        check_point("dem::Domain wall end b", k.b);
        walls_.now[w] = k;
    }

    /// A force pass at the current positions: neighbour lists (rebuilt if needed),
    /// contact forces, wall loads, the stiffness sums of the critical step.
    void compute_forces() {
        if (dirty_ || needs_rebuild()) rebuild();
        const std::size_t nb = bodies_.size();
        for (std::size_t b = 0; b < nb; ++b) {
            v_pass_[b] = bodies_.v[b] + (0.5 * last_dt_) * acc_[b];
            w_pass_[b] = bodies_.omega[b] + 0.5 * last_dt_ * alpha_[b];
            bodies_.force[b] = bodies_.mass[b] * opt_.gravity;
            bodies_.torque[b] = 0;
            stiff_[b] = {};
        }
        for (std::size_t w = 0; w < walls_.size(); ++w) {
            walls_.contacts[w].clear();
            walls_.stiffness[w] = 0;
        }
        pair_contacts();
        wall_contacts_pass();
        x_last_ = bodies_.x;
        th_last_ = bodies_.theta;
        walls_.last = walls_.now;
        ++passes_;
    }

    [[nodiscard]] std::span<const WallContact> wall_contacts(std::size_t w) const { return walls_.contacts.at(w); }
    [[nodiscard]] real wall_stiffness(std::size_t w) const { return walls_.stiffness.at(w); }

    /// Advance the bodies by dt with the forces of the last pass (damping applied here).
    void integrate(real dt) {
        if (!(std::isfinite(dt) && dt > 0)) fail_input("dem::Domain step dt", dt, "must be finite and > 0");
        if (opt_.check_stable_step) {
            const real crit = critical_dt();
            if (dt > opt_.safety * crit) {
                throw input_error(fmt::format(
                    "dfcouple: dem::Domain step dt = {:.6g} s exceeds the stable limit safety x critical_dt = {:.6g} x "
                    "{:.6g} = {:.6g} s (body {} limits it); reduce dt, or set DomainOptions.check_stable_step = false "
                    "for a stability study",
                    dt, opt_.safety, crit, opt_.safety * crit, critical_body()));
            }
        }
        const std::size_t nb = bodies_.size();
        for (std::size_t b = 0; b < nb; ++b) {
            Vec2 f = bodies_.force[b];
            real t = bodies_.torque[b];
            if constexpr (Damping::enabled) Damping::apply(damp_, f, t, bodies_.v[b], bodies_.omega[b]);
            acc_[b] = f / bodies_.mass[b];
            alpha_[b] = t / bodies_.inertia[b];
            bodies_.v[b] += dt * acc_[b];
            bodies_.omega[b] += dt * alpha_[b];
            const Vec2 dx = dt * bodies_.v[b];
            bodies_.x[b] += dx;
            bodies_.theta[b] += dt * bodies_.omega[b];
            if (!bodies_.x[b].allFinite() || !bodies_.v[b].allFinite() || !std::isfinite(bodies_.omega[b]) ||
                !std::isfinite(bodies_.theta[b])) {
                throw instability_error(fmt::format(
                    "dfcouple: dem::Domain body {} has a non-finite state at step {} (t = {:.6g} s, dt = {:.6g} s): "
                    "the run is unstable; reduce dt (critical_dt estimate {:.6g} s)",
                    b, steps_, time_, dt, critical_dt()));
            }
            if (dx.norm() > bodies_.radius[b]) {
                throw instability_error(fmt::format(
                    "dfcouple: dem::Domain body {} moved {:.6g} m in one step, more than its radius {:.6g} m, at step "
                    "{} (t = {:.6g} s, dt = {:.6g} s, speed {:.6g} m/s): the run is unstable or the step too large "
                    "(critical_dt estimate {:.6g} s)",
                    b, dx.norm(), bodies_.radius[b], steps_, time_, dt, bodies_.v[b].norm(), critical_dt()));
            }
            const index_t p0 = bodies_.first_pebble[b], np = bodies_.pebble_count[b];
            if (np == 1 && pebbles_.offset[p0].isZero(0)) {
                pebbles_.x[p0] = bodies_.x[b];
            } else {
                const real c = std::cos(bodies_.theta[b]), s = std::sin(bodies_.theta[b]);
                for (index_t p = p0; p < p0 + np; ++p) {
                    const Vec2& o = pebbles_.offset[p];
                    pebbles_.x[p] = bodies_.x[b] + Vec2(c * o.x() - s * o.y(), s * o.x() + c * o.y());
                }
            }
        }
        time_ += dt;
        last_dt_ = dt;
        ++steps_;
    }

    /// One DEM step: a force pass, then integration by dt.
    void step(real dt) {
        compute_forces();
        integrate(dt);
    }

    /// The stability limit estimate of the last force pass (s), rule in timestep.hpp.
    [[nodiscard]] real critical_dt() const {
        const real w2 = max_omega2(nullptr);
        const real f = std::min(damping_step_factor<Law>(law_), damping_step_factor<Law>(wall_law_));
        return w2 > 0 ? f * 2 / std::sqrt(w2) : std::numeric_limits<real>::infinity();
    }
    /// The body that limits critical_dt().
    [[nodiscard]] std::size_t critical_body() const {
        std::size_t b = 0;
        (void)max_omega2(&b);
        return b;
    }

    // --- state --------------------------------------------------------------------------
    [[nodiscard]] std::size_t body_count() const noexcept { return bodies_.size(); }
    [[nodiscard]] std::size_t pebble_count() const noexcept { return pebbles_.size(); }
    [[nodiscard]] const BodyArrays& bodies() const noexcept { return bodies_; }
    [[nodiscard]] const PebbleArrays& pebbles() const noexcept { return pebbles_; }
    [[nodiscard]] const WallKinematics& wall(std::size_t w) const { return walls_.now.at(w); }
    [[nodiscard]] Vec2 position(std::size_t b) const { return bodies_.x.at(b); }
    [[nodiscard]] Vec2 velocity(std::size_t b) const { return bodies_.v.at(b); }
    [[nodiscard]] real spin(std::size_t b) const { return bodies_.omega.at(b); }
    [[nodiscard]] real angle(std::size_t b) const { return bodies_.theta.at(b); }
    [[nodiscard]] real mass(std::size_t b) const { return bodies_.mass.at(b); }
    [[nodiscard]] real inertia(std::size_t b) const { return bodies_.inertia.at(b); }
    /// Unbalanced force of the last pass (contacts + gravity, before damping) (N).
    [[nodiscard]] Vec2 force(std::size_t b) const { return bodies_.force.at(b); }
    [[nodiscard]] real torque(std::size_t b) const { return bodies_.torque.at(b); }
    [[nodiscard]] const law_params& contact_params() const noexcept { return law_; }
    [[nodiscard]] const law_params& wall_contact_params() const noexcept { return wall_law_; }
    [[nodiscard]] const DomainOptions& options() const noexcept { return opt_; }
    [[nodiscard]] real time() const noexcept { return time_; }
    [[nodiscard]] std::size_t step_count() const noexcept { return steps_; }
    [[nodiscard]] std::size_t neighbour_builds() const noexcept { return builds_; }
    [[nodiscard]] real skin() const noexcept { return skin_; }

    // --- energy and diagnostics ---------------------------------------------------------
    /// sum 1/2 m |v|^2 with the stored velocities (half a step behind the positions) (J).
    [[nodiscard]] real translational_kinetic_energy() const noexcept {
        real e = 0;
        for (std::size_t b = 0; b < bodies_.size(); ++b) e += 0.5 * bodies_.mass[b] * bodies_.v[b].squaredNorm();
        return e;
    }
    /// sum 1/2 I omega^2 (J).
    [[nodiscard]] real rotational_kinetic_energy() const noexcept {
        real e = 0;
        for (std::size_t b = 0; b < bodies_.size(); ++b)
            e += 0.5 * bodies_.inertia[b] * bodies_.omega[b] * bodies_.omega[b];
        return e;
    }
    [[nodiscard]] real kinetic_energy() const noexcept { return translational_kinetic_energy() + rotational_kinetic_energy(); }
    /// Kinetic energy at the time of the last force pass: the stored velocities advanced
    /// by dt/2 with that pass's (undamped) accelerations, for energy balances of
    /// leapfrog runs. Call it right after compute_forces(), dt = the step in use (J).
    [[nodiscard]] real kinetic_energy_at_pass(real dt) const noexcept {
        real e = 0;
        for (std::size_t b = 0; b < bodies_.size(); ++b) {
            const Vec2 v = bodies_.v[b] + (0.5 * dt / bodies_.mass[b]) * bodies_.force[b];
            const real w = bodies_.omega[b] + 0.5 * dt * bodies_.torque[b] / bodies_.inertia[b];
            e += 0.5 * bodies_.mass[b] * v.squaredNorm() + 0.5 * bodies_.inertia[b] * w * w;
        }
        return e;
    }
    /// Elastic energy stored in the contacts at the last pass (J); 0 for a law without
    /// `energy(params, state, overlap)`.
    [[nodiscard]] real strain_energy() const noexcept {
        real e = 0;
        if constexpr (requires(const law_state& s) { { Law::energy(law_, s, real(0)) } -> std::convertible_to<real>; }) {
            for (const PairContact& c : pp_)
                if (c.touching) e += Law::energy(law_, c.s, c.overlap);
            for (const WallPair& c : pw_)
                if (c.touching) e += Law::energy(wall_law_, c.s, c.overlap);
        }
        return e;
    }
    /// -sum m g . x (J), zero without gravity.
    [[nodiscard]] real gravity_potential_energy() const noexcept {
        real e = 0;
        for (std::size_t b = 0; b < bodies_.size(); ++b) e -= bodies_.mass[b] * opt_.gravity.dot(bodies_.x[b]);
        return e;
    }
    /// Pebble-pebble contacts of the last pass (bodies in contact at two pebble pairs count twice).
    [[nodiscard]] std::size_t contact_count() const noexcept {
        std::size_t n = 0;
        for (const PairContact& c : pp_) n += c.touching ? 1 : 0;
        return n;
    }
    /// Pebble-wall contacts of the last pass (after the one-per-vertex rule).
    [[nodiscard]] std::size_t wall_contact_count() const noexcept {
        std::size_t n = 0;
        for (const WallPair& c : pw_) n += c.touching ? 1 : 0;
        return n;
    }
    /// Coordination number (2 N_pp + N_pw) / N_bodies: contacts per body, a wall contact
    /// counted once (at its body), a body-body contact at both bodies.
    [[nodiscard]] real coordination_number() const noexcept {
        if (bodies_.size() == 0) return 0;
        return static_cast<real>(2 * contact_count() + wall_contact_count()) / static_cast<real>(bodies_.size());
    }
    [[nodiscard]] Vec2 momentum() const noexcept {
        Vec2 p = Vec2::Zero();
        for (std::size_t b = 0; b < bodies_.size(); ++b) p += bodies_.mass[b] * bodies_.v[b];
        return p;
    }
    /// sum m (x - o) x v + I omega about o (kg m^2/s).
    [[nodiscard]] real angular_momentum(const Vec2& o = Vec2::Zero()) const noexcept {
        real l = 0;
        for (std::size_t b = 0; b < bodies_.size(); ++b)
            l += bodies_.mass[b] * cross(bodies_.x[b] - o, bodies_.v[b]) + bodies_.inertia[b] * bodies_.omega[b];
        return l;
    }

private:
    struct PairContact {
        index_t i = 0, j = 0;  ///< pebbles, i < j
        law_state s{};
        real overlap = 0;
        bool touching = false;
    };
    struct WallPair {
        index_t pebble = 0, wall = 0;
        law_state s{};
        real overlap = 0;
        bool touching = false;
        signed char side = 0;  ///< side of the wall's line the pebble centre was on at the last pass (0: unknown)
    };

    static void check_point(const char* field, const Vec2& x) {
        require_finite(fmt::format("{} x", field), x.x());
        require_finite(fmt::format("{} y", field), x.y());
    }

    void grow_body_arrays() {
        x_last_.push_back(bodies_.x.back());
        th_last_.push_back(bodies_.theta.back());
        stiff_.emplace_back();
        acc_.push_back(Vec2::Zero());
        alpha_.push_back(0);
        v_pass_.push_back(bodies_.v.back());
        w_pass_.push_back(bodies_.omega.back());
    }

    [[nodiscard]] bool needs_rebuild() const noexcept {
        const real half = 0.5 * skin_;
        real dp = 0;
        for (std::size_t p = 0; p < pebbles_.size(); ++p)
            dp = std::max(dp, (pebbles_.x[p] - p_at_build_[p]).squaredNorm());
        dp = std::sqrt(dp);
        if (dp > half) return true;
        real dw = 0;
        for (std::size_t w = 0; w < walls_.size(); ++w)
            dw = std::max({dw, (walls_.now[w].a - walls_.at_build[w].a).norm(),
                           (walls_.now[w].b - walls_.at_build[w].b).norm()});
        return dp + dw > skin_;
    }

    void rebuild() {
        if (opt_.skin > 0) {
            skin_ = opt_.skin;
        } else {
            real rmin = std::numeric_limits<real>::infinity();
            for (real r : pebbles_.radius) rmin = std::min(rmin, r);
            skin_ = std::isfinite(rmin) ? 0.5 * rmin : 0;
        }
        grid_.build(pebbles_, walls_, skin_, cand_pp_, cand_pw_);
        // carry the history of pairs that stay candidates (both lists sorted by key)
        new_pp_.clear();
        std::size_t o = 0;
        for (const PairCandidate& c : cand_pp_) {
            const std::uint64_t key = pair_key(c.i, c.j);
            while (o < pp_.size() && pair_key(pp_[o].i, pp_[o].j) < key) ++o;
            if (o < pp_.size() && pair_key(pp_[o].i, pp_[o].j) == key)
                new_pp_.push_back(pp_[o]);
            else
                new_pp_.push_back(PairContact{c.i, c.j, law_state{}, 0, false});
        }
        pp_.swap(new_pp_);
        new_pw_.clear();
        o = 0;
        for (const WallCandidate& c : cand_pw_) {
            const std::uint64_t key = pair_key(c.pebble, c.wall);
            while (o < pw_.size() && pair_key(pw_[o].pebble, pw_[o].wall) < key) ++o;
            if (o < pw_.size() && pair_key(pw_[o].pebble, pw_[o].wall) == key)
                new_pw_.push_back(pw_[o]);
            else
                new_pw_.push_back(WallPair{c.pebble, c.wall, law_state{}, 0, false, 0});
        }
        pw_.swap(new_pw_);
        p_at_build_ = pebbles_.x;
        walls_.at_build = walls_.now;
        dirty_ = false;
        ++builds_;
    }

    /// The one place a contact force acts on a body: the body at `b` receives `sign` F^[C]
    /// at `arm` from its centre of mass (sign -1 for side 1, the particle; +1 for side 2).
    void apply(index_t b, const Vec2& arm, const Vec2& f, real sign) noexcept {
        bodies_.force[b] += sign * f;
        bodies_.torque[b] += sign * cross(arm, f);
    }

    /// Displacement of the material point at `arm` of body b since the last pass.
    [[nodiscard]] Vec2 point_displacement(index_t b, const Vec2& arm) const noexcept {
        return (bodies_.x[b] - x_last_[b]) + cross(bodies_.theta[b] - th_last_[b], arm);
    }
    /// Velocity at the time of the pass of the material point at `arm` of body b.
    [[nodiscard]] Vec2 point_velocity(index_t b, const Vec2& arm) const noexcept {
        return v_pass_[b] + cross(w_pass_[b], arm);
    }

    void pair_contacts() noexcept {
        for (PairContact& c : pp_) {
            const Vec2 d = pebbles_.x[c.j] - pebbles_.x[c.i];
            const real ri = pebbles_.radius[c.i], rj = pebbles_.radius[c.j];
            const real reach = ri + rj;
            const real d2 = d.squaredNorm();
            if (d2 >= reach * reach || d2 <= 0) {
                c.s = law_state{};
                c.touching = false;
                c.overlap = 0;
                continue;
            }
            const real dist = std::sqrt(d2);
            const Vec2 n = d / dist;
            const real overlap = reach - dist;
            const Vec2 xc = pebbles_.x[c.i] + (ri - 0.5 * overlap) * n;  // middle of the overlap
            const index_t bi = pebbles_.body[c.i], bj = pebbles_.body[c.j];
            const Vec2 ai = xc - bodies_.x[bi], aj = xc - bodies_.x[bj];
            ContactKinematics k;
            k.overlap = overlap;
            k.normal = n;
            k.velocity = point_velocity(bj, aj) - point_velocity(bi, ai);
            k.displacement = point_displacement(bj, aj) - point_displacement(bi, ai);
            const real mi = bodies_.mass[bi], mj = bodies_.mass[bj];
            k.mass = mi * mj / (mi + mj);
            k.radius = ri * rj / (ri + rj);
            k.dt = last_dt_;
            const ContactForce cf = Law::force(law_, c.s, k);
            apply(bi, ai, cf.force, -1);
            apply(bj, aj, cf.force, +1);
            const real kn = Law::normal_stiffness(law_, k), ks = shear_stiffness_of<Law>(law_, k);
            stiff_[bi].add(kn, ks, n, ai, 2);
            stiff_[bj].add(kn, ks, n, aj, 2);
            c.touching = true;
            c.overlap = overlap;
        }
    }

    void wall_contacts_pass() {
        std::size_t k0 = 0;
        while (k0 < pw_.size()) {
            const index_t p = pw_[k0].pebble;
            std::size_t k1 = k0;
            while (k1 < pw_.size() && pw_[k1].pebble == p) ++k1;
            const Vec2 xp = pebbles_.x[p];
            const real r = pebbles_.radius[p];
            hits_.clear();
            for (std::size_t k = k0; k < k1; ++k) {
                const WallKinematics& wk = walls_.now[pw_[k].wall];
                hits_.push_back({pw_[k].wall, disc_segment_contact(xp, r, wk.a, wk.b), true});
            }
            if (k1 - k0 > 1) keep_one_contact_per_vertex(hits_, walls_.now, 1e-6 * r);
            const index_t b = pebbles_.body[p];
            for (std::size_t k = k0; k < k1; ++k) {
                WallPair& c = pw_[k];
                const WallHit& h = hits_[k - k0];
                check_tunnelling(c, h, xp);
                if (!h.geometry.touching || !h.keep) {
                    c.s = law_state{};
                    c.touching = false;
                    c.overlap = 0;
                    continue;
                }
                const WallKinematics& wk = walls_.now[c.wall];
                const WallKinematics& wl = walls_.last[c.wall];
                const real xi = h.geometry.xi;
                const Vec2 arm = h.geometry.point - bodies_.x[b];
                ContactKinematics ck;
                ck.overlap = h.geometry.overlap;
                ck.normal = h.geometry.normal;
                ck.velocity = ((1 - xi) * wk.va + xi * wk.vb) - point_velocity(b, arm);  // seed Eq. 5
                ck.displacement = ((1 - xi) * (wk.a - wl.a) + xi * (wk.b - wl.b)) - point_displacement(b, arm);
                ck.mass = bodies_.mass[b];
                ck.radius = r;
                ck.dt = last_dt_;
                const ContactForce cf = Law::force(wall_law_, c.s, ck);
                apply(b, arm, cf.force, -1);
                walls_.contacts[c.wall].push_back({h.geometry.point, cf.force});
                const real kn = Law::normal_stiffness(wall_law_, ck);
                walls_.stiffness[c.wall] += kn;
                stiff_[b].add(kn, shear_stiffness_of<Law>(wall_law_, ck), ck.normal, arm, 1);
                c.touching = true;
                c.overlap = ck.overlap;
            }
            k0 = k1;
        }
    }

    /// A pebble centre that changed sides of a wall's face since the last pass went
    /// through the wall (tunnelling): stop with a message.
    void check_tunnelling(WallPair& c, const WallHit& h, const Vec2& xp) {
        const WallKinematics& wk = walls_.now[c.wall];
        const real s = cross(wk.b - wk.a, xp - wk.a);
        const signed char side = s > 0 ? 1 : (s < 0 ? -1 : 0);
        const bool face = h.geometry.xi > 0 && h.geometry.xi < 1;
        if (face && c.side != 0 && side != 0 && side != c.side) {
            throw instability_error(fmt::format(
                "dfcouple: dem::Domain pebble {} of body {} went through wall {} (tunnelling) at step {} (t = {:.6g} s, "
                "dt = {:.6g} s, speed {:.6g} m/s, overlap limit {:.6g} m): the contact is too soft for the impact or "
                "the step too large",
                c.pebble, pebbles_.body[c.pebble], c.wall, steps_, time_, last_dt_,
                bodies_.v[pebbles_.body[c.pebble]].norm(), pebbles_.radius[c.pebble]));
        }
        if (side != 0) c.side = side;
    }

    /// max_b omega_b^2 (timestep.hpp); its body in *which.
    [[nodiscard]] real max_omega2(std::size_t* which) const {
        real w2 = 0;
        ContactKinematics k0;
        for (std::size_t b = 0; b < bodies_.size(); ++b) {
            k0.radius = bodies_.radius[b];
            k0.mass = bodies_.mass[b];
            real o2 = 0;
            if (stiff_[b].contacts > 0) {
                o2 = stiff_[b].omega2(bodies_.mass[b], bodies_.inertia[b]);
            } else {  // one body contact along the worst direction
                const real k = std::max({Law::normal_stiffness(law_, k0), shear_stiffness_of<Law>(law_, k0),
                                         Law::normal_stiffness(wall_law_, k0), shear_stiffness_of<Law>(wall_law_, k0)});
                const real rb = bodies_.radius[b];
                o2 = 2 * k * (1 / bodies_.mass[b] + rb * rb / bodies_.inertia[b]);
            }
            if (o2 > w2) {
                w2 = o2;
                if (which) *which = b;
            }
        }
        return w2;
    }

    law_params law_, wall_law_;
    [[no_unique_address]] damping_params damp_;
    DomainOptions opt_;
    BodyArrays bodies_;
    PebbleArrays pebbles_;
    WallArrays walls_;
    std::vector<Vec2> x_last_;
    std::vector<real> th_last_;
    std::vector<BodyStiffness> stiff_;
    std::vector<Vec2> acc_, v_pass_;     ///< last step's acceleration; velocity at the pass
    std::vector<real> alpha_, w_pass_;
    std::vector<Vec2> p_at_build_;
    std::vector<PairContact> pp_, new_pp_;
    std::vector<WallPair> pw_, new_pw_;
    std::vector<PairCandidate> cand_pp_;
    std::vector<WallCandidate> cand_pw_;
    std::vector<WallHit> hits_;
    CellGrid grid_;
    bool dirty_ = true;
    real skin_ = 0;
    real time_ = 0;
    real last_dt_ = 0;
    std::size_t steps_ = 0, passes_ = 0, builds_ = 0;
};

static_assert(DiscreteDomain<Domain<>>);
static_assert(DiscreteDomain<Domain<LinearContact, LocalDamping>>);

}  // namespace dfcouple::dem

#pragma once
// DiscWallDomain: the smallest DiscreteDomain a test can write. Discs that touch
// segment walls only (no disc-disc contacts), with the linear contact law, gravity
// and central-difference integration of translation and rotation. The coupler's
// tests run on it; the reference DEM (dem/) is the full domain.
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "dfcouple/core/concepts.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/geometry.hpp"
#include "dfcouple/contact/linear_contact.hpp"
#include "dfcouple/couple/shape.hpp"

namespace dfcouple::testing {

class DiscWallDomain {
public:
    using law = LinearContact;

    explicit DiscWallDomain(law::params contact, Vec2 gravity = Vec2::Zero()) : p_(contact), g_(gravity) {
        law::validate(p_);
    }

    /// A disc of radius r and mass m (moment of inertia m r^2 / 2) at x.
    std::size_t add_disc(const Vec2& x, real radius, real mass, const Vec2& v = Vec2::Zero(), real omega = 0) {
        require_positive("DiscWallDomain disc radius", radius);
        require_positive("DiscWallDomain disc mass", mass);
        x_.push_back(x);
        xl_.push_back(x);
        v_.push_back(v);
        w_.push_back(omega);
        th_.push_back(0);
        thl_.push_back(0);
        r_.push_back(radius);
        m_.push_back(mass);
        f_.push_back(Vec2::Zero());
        t_.push_back(0);
        state_.resize(x_.size() * walls_.size());
        return x_.size() - 1;
    }

    /// A wall from a to b (two-sided; a disc touches its face and its end points).
    std::size_t add_wall(const Vec2& a, const Vec2& b) {
        if (!((b - a).norm() > 0)) fail_input("DiscWallDomain wall length", (b - a).norm(), "must be > 0");
        walls_.push_back({a, b, Vec2::Zero(), Vec2::Zero()});
        wall_last_.push_back({a, b, Vec2::Zero(), Vec2::Zero()});
        contacts_.emplace_back();
        stiffness_.push_back(0);
        impulse_.push_back(Vec2::Zero());
        // state_ is indexed disc * wall_count + wall: rebuild for the new wall count
        std::vector<law::state> s(x_.size() * walls_.size());
        state_.swap(s);
        return walls_.size() - 1;
    }

    // --- DiscreteDomain ---------------------------------------------------------
    [[nodiscard]] std::size_t wall_count() const noexcept { return walls_.size(); }
    void set_wall(std::size_t w, const WallKinematics& k) {
        require_index("DiscWallDomain wall", w, walls_.size());
        walls_[w] = k;
    }

    void compute_forces() {
        const std::size_t nw = walls_.size();
        for (std::size_t w = 0; w < nw; ++w) {
            contacts_[w].clear();
            stiffness_[w] = 0;
        }
        for (std::size_t i = 0; i < x_.size(); ++i) {
            f_[i] = Vec2::Zero();
            t_[i] = 0;
            for (std::size_t w = 0; w < nw; ++w) {
                const WallKinematics& k = walls_[w];
                law::state& s = state_[i * nw + w];
                const DiscSegmentContact g = disc_segment_contact(x_[i], r_[i], k.a, k.b);
                if (!g.touching) {
                    s = {};
                    continue;
                }
                const Vec2 arm = g.point - x_[i];
                const WallKinematics& kl = wall_last_[w];
                const Vec2 wall_disp = (1 - g.xi) * (k.a - kl.a) + g.xi * (k.b - kl.b);
                const Vec2 disc_disp = (x_[i] - xl_[i]) + cross(th_[i] - thl_[i], arm);
                ContactKinematics ck;
                ck.overlap = g.overlap;
                ck.normal = g.normal;
                ck.velocity = relative_velocity(edge_velocity(k.va, k.vb, g.xi),
                                                surface_velocity(v_[i], w_[i], x_[i], g.point));
                ck.displacement = wall_disp - disc_disp;
                ck.mass = m_[i];
                ck.radius = r_[i];
                const ContactForce cf = law::force(p_, s, ck);
                f_[i] -= cf.force;  // the particle receives -F^[C] (seed Eq. 13)
                t_[i] -= cross(arm, cf.force);  // seed Eq. 14
                contacts_[w].push_back({g.point, cf.force});
                stiffness_[w] += law::normal_stiffness(p_, ck);
            }
        }
        xl_ = x_;
        thl_ = th_;
        wall_last_ = walls_;
    }

    [[nodiscard]] std::span<const WallContact> wall_contacts(std::size_t w) const { return contacts_[w]; }
    [[nodiscard]] real wall_stiffness(std::size_t w) const { return stiffness_[w]; }

    void integrate(real dt) {
        for (std::size_t w = 0; w < walls_.size(); ++w)
            for (const WallContact& c : contacts_[w]) impulse_[w] += dt * c.force;
        for (std::size_t i = 0; i < x_.size(); ++i) {
            v_[i] += dt * (f_[i] / m_[i] + g_);
            w_[i] += dt * t_[i] / inertia(i);
            x_[i] += dt * v_[i];
            th_[i] += dt * w_[i];
            if (!x_[i].allFinite() || !std::isfinite(w_[i]))
                throw instability_error(fmt::format("dfcouple: DiscWallDomain disc {} left the finite range", i));
        }
    }

    /// 2 / omega_max per disc: normal kn / m, tangential 3 ks / m (translation and
    /// rotation of a disc on a shear spring), times its contact count (at least one).
    [[nodiscard]] real critical_dt() const {
        real w2 = 0;
        const std::size_t nw = walls_.size();
        for (std::size_t i = 0; i < x_.size(); ++i) {
            std::size_t nc = 0;
            for (std::size_t w = 0; w < nw; ++w)
                if (disc_segment_contact(x_[i], r_[i], walls_[w].a, walls_[w].b).touching) ++nc;
            w2 = std::max(w2, static_cast<real>(std::max<std::size_t>(nc, 1)) * std::max(p_.kn, 3 * p_.ks) / m_[i]);
        }
        return w2 > 0 ? 2 / std::sqrt(w2) : std::numeric_limits<real>::infinity();
    }

    // --- state and diagnostics --------------------------------------------------
    [[nodiscard]] std::size_t disc_count() const noexcept { return x_.size(); }
    [[nodiscard]] Vec2 position(std::size_t i) const { return x_.at(i); }
    [[nodiscard]] Vec2 velocity(std::size_t i) const { return v_.at(i); }
    [[nodiscard]] real spin(std::size_t i) const { return w_.at(i); }
    [[nodiscard]] real mass(std::size_t i) const { return m_.at(i); }
    [[nodiscard]] real inertia(std::size_t i) const { return 0.5 * m_[i] * r_[i] * r_[i]; }
    [[nodiscard]] real kinetic_energy() const {
        real e = 0;
        for (std::size_t i = 0; i < x_.size(); ++i) e += 0.5 * m_[i] * v_[i].squaredNorm() + 0.5 * inertia(i) * w_[i] * w_[i];
        return e;
    }
    /// Contact spring energy at the state of the last force pass plus gravity's potential (J).
    [[nodiscard]] real potential_energy() const {
        real e = 0;
        const std::size_t nw = walls_.size();
        for (std::size_t i = 0; i < x_.size(); ++i) {
            e -= m_[i] * g_.dot(x_[i]);
            for (std::size_t w = 0; w < nw; ++w) {
                const DiscSegmentContact g = disc_segment_contact(x_[i], r_[i], walls_[w].a, walls_[w].b);
                e += law::energy(p_, state_[i * nw + w], g.overlap);
            }
        }
        return e;
    }
    [[nodiscard]] Vec2 momentum() const {
        Vec2 p = Vec2::Zero();
        for (std::size_t i = 0; i < x_.size(); ++i) p += m_[i] * v_[i];
        return p;
    }
    /// Total impulse the discs have exerted on wall w over all steps (N s).
    [[nodiscard]] Vec2 wall_impulse(std::size_t w) const { return impulse_.at(w); }

private:
    law::params p_;
    Vec2 g_;
    std::vector<Vec2> x_, xl_, v_, f_;
    std::vector<real> w_, th_, thl_, r_, m_, t_;
    std::vector<WallKinematics> walls_, wall_last_;
    std::vector<std::vector<WallContact>> contacts_;
    std::vector<real> stiffness_;
    std::vector<Vec2> impulse_;
    std::vector<law::state> state_;
};

static_assert(DiscreteDomain<DiscWallDomain>);

}  // namespace dfcouple::testing

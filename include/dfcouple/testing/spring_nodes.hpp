#pragma once
// SpringNodes: the smallest ContinuumDomain a test can write. Point masses on
// anchor springs (each node tied to its initial position) and on springs between
// nodes, with gravity, integrated by central differences. It stands in for a
// continuum when a test checks the coupler or an interface; a user writing a
// continuum of their own can read it as a template of the concept.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::testing {

class SpringNodes {
public:
    explicit SpringNodes(Vec2 gravity = Vec2::Zero()) : g_(gravity) {}

    /// A node of mass m at x, tied to x by an anchor spring of stiffness (kx, ky) (N/m).
    std::size_t add_node(const Vec2& x, real mass, const Vec2& anchor_stiffness = Vec2::Zero()) {
        require_positive("SpringNodes node mass", mass);
        require_non_negative("SpringNodes anchor stiffness x", anchor_stiffness.x());
        require_non_negative("SpringNodes anchor stiffness y", anchor_stiffness.y());
        x_.push_back(x);
        x0_.push_back(x);
        v_.push_back(Vec2::Zero());
        m_.push_back(mass);
        ka_.push_back(anchor_stiffness);
        fc_.push_back(Vec2::Zero());
        impulse_.push_back(Vec2::Zero());
        return x_.size() - 1;
    }

    /// A linear spring of stiffness k between nodes i and j, at rest at the current distance.
    void add_spring(std::size_t i, std::size_t j, real k) {
        require_index("SpringNodes spring node i", i, x_.size());
        require_index("SpringNodes spring node j", j, x_.size());
        require_positive("SpringNodes spring stiffness", k);
        springs_.push_back({i, j, k, (x_[j] - x_[i]).norm()});
    }

    /// Local non-viscous damping (FLAC's form): each force component is reduced by
    /// alpha |F| against the sign of the node's velocity. alpha in [0, 1); 0 = undamped.
    void set_local_damping(real alpha) {
        if (!(alpha >= 0 && alpha < 1)) fail_input("SpringNodes local damping", alpha, "must lie in [0, 1)");
        alpha_ = alpha;
    }

    void set_velocity(std::size_t i, const Vec2& v) { v_.at(i) = v; }
    void set_position(std::size_t i, const Vec2& x) { x_.at(i) = x; }

    // --- ContinuumDomain --------------------------------------------------------
    [[nodiscard]] std::size_t node_count() const noexcept { return x_.size(); }
    [[nodiscard]] Vec2 node_position(std::size_t i) const { return x_[i]; }
    [[nodiscard]] Vec2 node_velocity(std::size_t i) const { return v_[i]; }
    [[nodiscard]] real node_mass(std::size_t i) const { return m_[i]; }
    void set_coupling_force(std::size_t i, const Vec2& f) { fc_[i] = f; }

    void step(real dt) {
        std::vector<Vec2> f(x_.size(), Vec2::Zero());
        for (std::size_t i = 0; i < x_.size(); ++i)
            f[i] = -ka_[i].cwiseProduct(x_[i] - x0_[i]) + m_[i] * g_ + fc_[i];
        for (const Spring& s : springs_) {
            const Vec2 d = x_[s.j] - x_[s.i];
            const real L = d.norm();
            const Vec2 fs = s.k * (L - s.rest) * d / L;  // on i, toward j when stretched
            f[s.i] += fs;
            f[s.j] -= fs;
        }
        for (std::size_t i = 0; i < x_.size(); ++i) {
            if (alpha_ > 0)
                for (int c = 0; c < 2; ++c)
                    if (v_[i][c] != 0) f[i][c] -= alpha_ * std::abs(f[i][c]) * (v_[i][c] > 0 ? 1 : -1);
            v_[i] += dt * f[i] / m_[i];
            x_[i] += dt * v_[i];
            impulse_[i] += dt * fc_[i];
        }
    }

    /// 2 / omega_max with omega_max^2 bounded by Gershgorin's rows of M^-1 K.
    [[nodiscard]] real critical_dt() const {
        std::vector<real> row(x_.size(), 0);
        for (std::size_t i = 0; i < x_.size(); ++i) row[i] = ka_[i].maxCoeff();
        for (const Spring& s : springs_) {
            row[s.i] += 2 * s.k;
            row[s.j] += 2 * s.k;
        }
        real w2 = 0;
        for (std::size_t i = 0; i < x_.size(); ++i) w2 = std::max(w2, row[i] / m_[i]);
        return w2 > 0 ? 2 / std::sqrt(w2) : std::numeric_limits<real>::infinity();
    }

    // --- diagnostics ------------------------------------------------------------
    /// Kinetic energy with the stored (half-step) velocities (J).
    [[nodiscard]] real kinetic_energy() const {
        real e = 0;
        for (std::size_t i = 0; i < x_.size(); ++i) e += 0.5 * m_[i] * v_[i].squaredNorm();
        return e;
    }
    /// Energy of the anchor and node springs plus gravity's potential (J).
    [[nodiscard]] real potential_energy() const {
        real e = 0;
        for (std::size_t i = 0; i < x_.size(); ++i) {
            const Vec2 u = x_[i] - x0_[i];
            e += 0.5 * (ka_[i].x() * u.x() * u.x() + ka_[i].y() * u.y() * u.y()) - m_[i] * g_.dot(x_[i]);
        }
        for (const Spring& s : springs_) {
            const real dl = (x_[s.j] - x_[s.i]).norm() - s.rest;
            e += 0.5 * s.k * dl * dl;
        }
        return e;
    }
    [[nodiscard]] Vec2 momentum() const {
        Vec2 p = Vec2::Zero();
        for (std::size_t i = 0; i < x_.size(); ++i) p += m_[i] * v_[i];
        return p;
    }
    /// Total coupling impulse the node has received over all steps (N s).
    [[nodiscard]] Vec2 received_impulse(std::size_t i) const { return impulse_.at(i); }

private:
    struct Spring {
        std::size_t i, j;
        real k, rest;
    };
    Vec2 g_;
    real alpha_ = 0;
    std::vector<Vec2> x_, x0_, v_, ka_, fc_, impulse_;
    std::vector<real> m_;
    std::vector<Spring> springs_;
};

}  // namespace dfcouple::testing

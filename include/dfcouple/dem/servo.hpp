#pragma once
// A stress servo for a wall or a rigid platen of walls (PFC's servo mechanism).
//
// The platen (one or more walls, moving as one rigid body in translation) is driven
// along `direction` (unit, pointing into the sample) at
//     v = G (sigma_target - sigma),   G = alpha A / (K dt),   |v| <= max_speed,
// where sigma = -sum_c F^[C] . direction / A is the compressive stress the pebbles
// exert on the platen in the last force pass (F^[C] is the force on the wall),
// A = length x thickness (the walls' total length unless `area` is given), K the sum
// of the normal contact stiffnesses on the platen (wall_stiffness), dt the step and
// alpha < 1 the relaxation factor: with K the platen's stiffness, one step of speed v
// changes sigma by about alpha (sigma_target - sigma), so the stress approaches the
// target geometrically without overshoot while the stiffness estimate holds. Without
// contacts (K = 0) the platen moves at max_speed toward the sample.
//
// Call update() between compute_forces() and integrate(): it moves the platen's walls
// by v dt and gives them the velocity v (for the contact dashpots and the shear
// increments of the next pass).
//
//   dem::WallServo servo({top}, {.target_stress = 2e4, .direction = {0, -1}, .max_speed = 0.05});
//   for (...) { d.compute_forces(); servo.update(d, dt); d.integrate(dt); }
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/concepts.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::dem {

struct ServoParams {
    real target_stress = 0;               ///< compressive stress to reach (Pa), >= 0
    Vec2 direction = Vec2(0, -1);         ///< unit direction of platen motion into the sample
    real max_speed = 0;                   ///< velocity limit (m/s), > 0
    real gain_factor = 0.5;               ///< alpha in (0, 1]
    real area = 0;                        ///< A (m^2); 0: total wall length x the domain's thickness
};

class WallServo {
public:
    WallServo(std::vector<std::size_t> walls, const ServoParams& p) : walls_(std::move(walls)), p_(p) {
        if (walls_.empty()) throw input_error("dfcouple: WallServo needs at least one wall");
        require_non_negative("ServoParams.target_stress", p_.target_stress);
        require_positive("ServoParams.max_speed", p_.max_speed);
        require_non_negative("ServoParams.area", p_.area);
        if (!(p_.gain_factor > 0 && p_.gain_factor <= 1))
            fail_input("ServoParams.gain_factor", p_.gain_factor, "must lie in (0, 1]");
        const real len = p_.direction.norm();
        if (!(std::isfinite(len) && std::abs(len - 1) < 1e-9))
            fail_input("ServoParams.direction |d|", len, "must be a unit vector");
    }

    [[nodiscard]] const std::vector<std::size_t>& walls() const noexcept { return walls_; }
    [[nodiscard]] const ServoParams& params() const noexcept { return p_; }
    void set_target_stress(real s) {
        require_non_negative("ServoParams.target_stress", s);
        p_.target_stress = s;
    }

    /// A (m^2).
    template <class Domain>
    [[nodiscard]] real area(const Domain& d) const {
        if (p_.area > 0) return p_.area;
        real len = 0;
        for (std::size_t w : walls_) len += (d.wall(w).b - d.wall(w).a).norm();
        return len * d.options().thickness;
    }

    /// Compressive stress on the platen of the last force pass (Pa).
    template <class Domain>
    [[nodiscard]] real stress(const Domain& d) const {
        real f = 0;
        for (std::size_t w : walls_)
            for (const WallContact& c : d.wall_contacts(w)) f -= c.force.dot(p_.direction);
        return f / area(d);
    }

    /// Sets the platen speed from the last pass and moves its walls by v dt; returns v
    /// (m/s along direction, > 0 into the sample).
    template <class Domain>
    real update(Domain& d, real dt) {
        if (!(std::isfinite(dt) && dt > 0)) fail_input("WallServo.update dt", dt, "must be finite and > 0");
        real k = 0;
        for (std::size_t w : walls_) k += d.wall_stiffness(w);
        const real a = area(d);
        const real err = p_.target_stress - stress(d);
        real v = p_.max_speed;
        if (k > 0) v = std::clamp(p_.gain_factor * a / (k * dt) * err, -p_.max_speed, p_.max_speed);
        speed_ = v;
        const Vec2 u = v * p_.direction;
        for (std::size_t w : walls_) {
            WallKinematics wk = d.wall(w);
            wk.a += dt * u;
            wk.b += dt * u;
            wk.va = wk.vb = u;
            d.set_wall(w, wk);
        }
        return v;
    }
    /// The speed of the last update (m/s).
    [[nodiscard]] real speed() const noexcept { return speed_; }

private:
    std::vector<std::size_t> walls_;
    ServoParams p_;
    real speed_ = 0;
};

}  // namespace dfcouple::dem

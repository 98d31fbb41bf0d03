#pragma once
// The two-body coupled scene: one disc resting under gravity on a wall whose two end
// nodes hang on anchor springs. In small oscillations it is a two-degree-of-freedom
// mass-spring system (node pair 2M on springs 2K, disc m on the contact spring kn)
// with closed-form frequencies, so a coupled integrator can be checked against it.
// The coupler's tests and benchmark share it; a user can check an own coupler with it.
#include <array>
#include <cmath>

#include "dfcouple/core/geometry.hpp"
#include "dfcouple/couple/interface.hpp"
#include "dfcouple/testing/disc_wall.hpp"
#include "dfcouple/testing/spring_nodes.hpp"

namespace dfcouple::testing {

struct TwoBodyParams {
    real node_mass = 10;      ///< M, each node (kg)
    real anchor = 1e4;        ///< K, each node's anchor spring, both directions (N/m)
    real disc_mass = 1;       ///< m (kg)
    real kn = 1e4;            ///< contact normal stiffness (N/m)
    real radius = 0.01;       ///< disc radius (m)
    real g = 9.81;            ///< gravity on the disc (m/s^2)
    real half_length = 0.05;  ///< half the wall's length (m)
};

/// A small-oscillation mode: omega^2 and the disc/node amplitude ratio.
struct TwoBodyMode {
    real omega2 = 0, ratio = 0;
};

/// Closed form: stiffness [[2K + kn, -kn], [-kn, kn]], masses diag(2M, m).
[[nodiscard]] inline TwoBodyMode two_body_mode(const TwoBodyParams& p, bool high) {
    const real a = (2 * p.anchor + p.kn) / (2 * p.node_mass), b = p.kn / (2 * p.node_mass);
    const real d = p.kn / p.disc_mass;
    const real tr = a + d, det = a * d - b * d;
    const real w2 = 0.5 * (tr + (high ? 1 : -1) * std::sqrt(tr * tr - 4 * det));
    return {w2, (2 * p.anchor + p.kn - 2 * p.node_mass * w2) / p.kn};
}

struct TwoBodyScene {
    TwoBodyParams p;
    DiscWallDomain dem;
    SpringNodes fdm;
    EdgeWallInterface<> iface;

    /// Node and disc displaced by a_n and a_p from the static equilibrium. Without
    /// anchors the nodes are free; without gravity the disc starts just touching.
    TwoBodyScene(const TwoBodyParams& params, real a_n, real a_p, bool anchored = true, bool gravity = true)
        : p(params),
          dem(LinearContact::params{params.kn, 0, 0, 0}, gravity ? Vec2(0, -params.g) : Vec2::Zero()) {
        const Vec2 ks = anchored ? Vec2(p.anchor, p.anchor) : Vec2::Zero();
        const real h = p.half_length;
        const real yn = (anchored ? node_y_eq() : 0) + a_n;
        fdm.add_node(Vec2(-h, 0), p.node_mass, ks);
        fdm.add_node(Vec2(h, 0), p.node_mass, ks);
        fdm.set_position(0, Vec2(-h, yn));
        fdm.set_position(1, Vec2(h, yn));
        dem.add_wall(Vec2(-h, yn), Vec2(h, yn));
        dem.add_disc(Vec2(0, yn - a_n + p.radius - (gravity ? overlap_eq() : 0) + a_p), p.radius, p.disc_mass);
        iface.add(0, 1, 0);
    }

    [[nodiscard]] real node_y_eq() const { return -p.disc_mass * p.g / (2 * p.anchor); }
    [[nodiscard]] real overlap_eq() const { return p.disc_mass * p.g / p.kn; }
    [[nodiscard]] real disc_y_eq() const { return node_y_eq() + p.radius - overlap_eq(); }
    [[nodiscard]] real disc_y() const { return dem.position(0).y(); }

    /// Node springs, gravity on the disc, and the contact spring from the current disc
    /// and node positions (J).
    [[nodiscard]] real potential() const {
        const DiscSegmentContact c =
            disc_segment_contact(dem.position(0), p.radius, fdm.node_position(0), fdm.node_position(1));
        const real contact = c.touching ? 0.5 * p.kn * c.overlap * c.overlap : 0;
        return fdm.potential_energy() + p.disc_mass * p.g * dem.position(0).y() + contact;
    }
    /// The stored velocities: disc, node 0, node 1.
    [[nodiscard]] std::array<Vec2, 3> velocities() const {
        return {dem.velocity(0), fdm.node_velocity(0), fdm.node_velocity(1)};
    }
    [[nodiscard]] real kinetic(const std::array<Vec2, 3>& v) const {
        return 0.5 * p.disc_mass * v[0].squaredNorm() + 0.5 * p.node_mass * (v[1].squaredNorm() + v[2].squaredNorm());
    }
    /// Total energy with the stored (half-step) velocities (J).
    [[nodiscard]] real energy() const { return potential() + kinetic(velocities()); }
};

}  // namespace dfcouple::testing

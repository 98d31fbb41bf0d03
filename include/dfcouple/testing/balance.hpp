#pragma once
// Invariant checks for the interface, usable from any test framework: force,
// moment and power balance between the loads the discrete side puts on the walls
// and the nodal forces the continuum receives. Each residual is relative,
// normalised by the sum of the magnitudes involved (not by the net sum), so that
// cancelling loads cannot make a check flaky: 1e-12 means round-off.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

#include "dfcouple/core/concepts.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/couple/shape.hpp"

namespace dfcouple::testing {

/// A force at a point, with the velocity of that point (for power).
struct PointLoad {
    Vec2 point = Vec2::Zero();
    Vec2 force = Vec2::Zero();
    Vec2 velocity = Vec2::Zero();
};

namespace detail {
[[nodiscard]] inline real relative(real residual, real scale) noexcept { return scale > 0 ? std::abs(residual) / scale : 0; }
}  // namespace detail

/// |sum F(applied) - sum F(nodal)| / (sum |F| over both sides).
[[nodiscard]] inline real force_residual(std::span<const PointLoad> applied, std::span<const PointLoad> nodal) {
    Vec2 s = Vec2::Zero();
    real scale = 0;
    for (const PointLoad& p : applied) {
        s += p.force;
        scale += p.force.norm();
    }
    for (const PointLoad& p : nodal) {
        s -= p.force;
        scale += p.force.norm();
    }
    return detail::relative(s.norm(), scale);
}

/// Moment balance about point o: |sum (x - o) x F (applied) - sum (nodal)| /
/// (sum |x - o| |F| over both sides).
[[nodiscard]] inline real moment_residual(std::span<const PointLoad> applied, std::span<const PointLoad> nodal,
                                          const Vec2& o) {
    real s = 0, scale = 0;
    for (const PointLoad& p : applied) {
        s += cross(p.point - o, p.force);
        scale += (p.point - o).norm() * p.force.norm();
    }
    for (const PointLoad& p : nodal) {
        s -= cross(p.point - o, p.force);
        scale += (p.point - o).norm() * p.force.norm();
    }
    return detail::relative(s, scale);
}

/// Power balance: |sum F.v (applied) - sum F.v (nodal)| / (sum |F| |v| over both sides).
[[nodiscard]] inline real power_residual(std::span<const PointLoad> applied, std::span<const PointLoad> nodal) {
    real s = 0, scale = 0;
    for (const PointLoad& p : applied) {
        s += p.force.dot(p.velocity);
        scale += p.force.norm() * p.velocity.norm();
    }
    for (const PointLoad& p : nodal) {
        s -= p.force.dot(p.velocity);
        scale += p.force.norm() * p.velocity.norm();
    }
    return detail::relative(s, scale);
}

/// The two sides of an interface at the current state.
struct InterfaceLoads {
    std::vector<PointLoad> applied;  ///< scaled contact forces at the contact points, with the wall point velocity
    std::vector<PointLoad> nodal;    ///< the interface's nodal forces at the nodes, with the node velocity
};

/// Collect both sides for an interface of the EdgeWallInterface kind (it must expose
/// slice()); the interface is copied, so its statistics are not touched.
template <class I, DiscreteDomain D, ContinuumDomain C>
    requires Interface<I, D, C>
[[nodiscard]] InterfaceLoads interface_loads(I interface, const D& d, const C& c) {
    using ct = continuum_traits<C>;
    InterfaceLoads out;
    std::vector<Vec2> nodal(ct::node_count(c), Vec2::Zero());
    interface.accumulate_loads(d, c, std::span<Vec2>(nodal), 1.0);
    std::vector<bool> seen(nodal.size(), false);
    for (const InterfaceElement& e : interface.elements()) {
        const Vec2 a = ct::node_position(c, e.node_a), b = ct::node_position(c, e.node_b);
        const Vec2 va = ct::node_velocity(c, e.node_a), vb = ct::node_velocity(c, e.node_b);
        for (const WallContact& w : discrete_traits<D>::wall_contacts(d, e.wall)) {
            const real xi = edge_projection(a, b, w.point);
            out.applied.push_back({w.point, interface.slice().factor(w.point) * w.force, edge_velocity(va, vb, xi)});
        }
        for (std::size_t n : {e.node_a, e.node_b}) {
            if (seen[n]) continue;
            seen[n] = true;
            out.nodal.push_back({ct::node_position(c, n), nodal[n], ct::node_velocity(c, n)});
        }
    }
    return out;
}

/// The worst balance residuals over a run, collected at every exchange: pass it to
/// Coupler::set_exchange_observer (it is called with the domains, the interface and the
/// substep index). The moment is taken about the centroid of the interface nodes, so
/// its scale is the interface's own size.
///
///   testing::BalanceMonitor balance;
///   coupler.set_exchange_observer(std::ref(balance));
///   ... run ...
///   CHECK(balance.force <= 1e-12);
struct BalanceMonitor {
    real force = 0;           ///< worst force_residual
    real moment = 0;          ///< worst moment_residual about the nodes' centroid
    real power = 0;           ///< worst power_residual
    std::size_t exchanges = 0;  ///< exchanges seen
    std::size_t loaded = 0;     ///< exchanges with at least one wall contact

    template <class D, class C, class I>
    void operator()(const D& d, const C& c, const I& interface, int /*substep*/) {
        ++exchanges;
        const InterfaceLoads l = interface_loads(interface, d, c);
        if (l.applied.empty()) return;
        ++loaded;
        Vec2 o = Vec2::Zero();
        for (const PointLoad& p : l.nodal) o += p.point;
        o /= static_cast<real>(l.nodal.size());
        force = std::max(force, force_residual(l.applied, l.nodal));
        moment = std::max(moment, moment_residual(l.applied, l.nodal, o));
        power = std::max(power, power_residual(l.applied, l.nodal));
    }
};

}  // namespace dfcouple::testing

#pragma once
// Small geometric helpers shared by the interface mappings and by discrete
// domains: the closest point of a segment, and the disc-segment contact.
#include <algorithm>

#include "dfcouple/core/types.hpp"

namespace dfcouple {

/// The point of segment a-b closest to p, with its projection parameter xi in [0, 1]
/// (xi = 0 at a, 1 at b). A point beyond an end projects onto that end: that is the
/// end-cap contact, not a clamp of bad input. A zero-length segment returns xi = 0.
struct SegmentPoint {
    real xi = 0;
    Vec2 point = Vec2::Zero();
};

[[nodiscard]] inline SegmentPoint closest_on_segment(const Vec2& a, const Vec2& b, const Vec2& p) noexcept {
    const Vec2 e = b - a;
    const real ee = e.squaredNorm();
    real xi = ee > 0 ? (p - a).dot(e) / ee : real(0);
    xi = std::clamp(xi, real(0), real(1));
    return {xi, a + xi * e};
}

/// Geometry of a disc (centre c, radius r) touching segment a-b.
/// normal points from the disc centre toward the wall (perp(b - a) for a centre on it,
/// within 1e-12 r); the contact point lies on the
/// wall (the closest point of the segment), so one point serves the particle's torque
/// and the split of the wall load onto the edge nodes.
struct DiscSegmentContact {
    bool touching = false;
    real overlap = 0;  ///< r - distance, > 0 when touching
    real xi = 0;       ///< projection parameter of the contact point on a-b
    Vec2 normal = Vec2::Zero();
    Vec2 point = Vec2::Zero();
};

[[nodiscard]] inline DiscSegmentContact disc_segment_contact(const Vec2& c, real r, const Vec2& a,
                                                             const Vec2& b) noexcept {
    const SegmentPoint q = closest_on_segment(a, b, c);
    const Vec2 d = q.point - c;
    const real dist = d.norm();
    DiscSegmentContact out;
    out.xi = q.xi;
    out.point = q.point;
    if (!(dist < r)) return out;  // apart
    out.touching = true;
    out.overlap = r - dist;
    // a centre on the wall (within 1e-12 r: the projection's round-off) has no direction
    // to it: the normal is then the wall's left normal perp(b - a), so the disc is pushed
    // to the wall's right (documented, deterministic; a contact is never missed)
    const Vec2 e = b - a;
    out.normal = dist > 1e-12 * r                ? Vec2(d / dist)
                 : e.squaredNorm() > 0           ? Vec2(perp(e) / e.norm())
                                                 : Vec2(Vec2::UnitX());
    return out;
}

}  // namespace dfcouple

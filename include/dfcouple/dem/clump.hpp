#pragma once
// Clumps: rigid groups of overlapping discs ("pebbles"). Their mass properties are
// those of the UNION of the pebbles (overlaps counted once), per unit area:
//  - two pebbles: exact lens formulas (two circular segments cut off by the common chord);
//  - any number: Green's theorem on the union's boundary, which is made of the arcs of
//    each circle not covered by another disc. The arc integrands are trigonometric
//    polynomials of degree <= 4; each arc is cut into pieces of at most pi/8 and
//    integrated by 8-point Gauss-Legendre, whose error bound there is ~1e-20 of the
//    magnitude: the result is exact to round-off (relative error ~1e-14).
// Two- and three-pebble templates give angular grains.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>
#include <utility>
#include <vector>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::dem {

/// One disc of a clump template: centre in the template frame and radius.
struct Pebble {
    Vec2 centre = Vec2::Zero();
    real radius = 0;
};

/// Geometric properties of a plane region (per unit area density).
struct AreaProperties {
    real area = 0;                   ///< (m^2)
    Vec2 centroid = Vec2::Zero();    ///< (m)
    real polar = 0;                  ///< polar second moment about the centroid (m^4)
};

/// A clump shape: pebbles in a template frame (any origin; the clump's centre of mass
/// is the union's centroid, computed when the clump is added).
struct ClumpTemplate {
    std::vector<Pebble> pebbles;
};

namespace detail {

/// Properties of a disc, about the origin: area, first moment, polar moment.
struct Moments {
    real area = 0;
    Vec2 first = Vec2::Zero();
    real polar = 0;  ///< about the origin
    Moments& operator+=(const Moments& o) {
        area += o.area;
        first += o.first;
        polar += o.polar;
        return *this;
    }
    Moments& operator-=(const Moments& o) {
        area -= o.area;
        first -= o.first;
        polar -= o.polar;
        return *this;
    }
};

inline Moments disc_moments(const Vec2& c, real r) {
    const real a = std::numbers::pi * r * r;
    return {a, a * c, a * r * r / 2 + a * c.squaredNorm()};
}

/// The circular segment of the disc (c, R) beyond the chord at signed distance `a`
/// from c along the unit axis u (a in (-R, R)); moments about the origin.
/// Half-angle alpha = acos(a / R): area R^2 (alpha - sin alpha cos alpha), first moment
/// (2/3) R^3 sin^3 alpha along u, polar moment about c
/// R^4 alpha / 2 - a^3 R sin alpha / 2 - a R^3 sin^3 alpha / 6 (valid for either sign of a).
inline Moments segment_moments(const Vec2& c, real R, const Vec2& u, real a) {
    const real alpha = std::acos(std::clamp(a / R, real(-1), real(1)));
    const real s = std::sin(alpha), co = std::cos(alpha);
    const real area = R * R * (alpha - s * co);
    const Vec2 first_rel = (2.0 / 3.0) * R * R * R * s * s * s * u;
    const real polar_rel = R * R * R * R * alpha / 2 - a * a * a * R * s / 2 - a * R * R * R * s * s * s / 6;
    Moments m;
    m.area = area;
    m.first = area * c + first_rel;
    m.polar = polar_rel + 2 * c.dot(first_rel) + c.squaredNorm() * area;
    return m;
}

inline AreaProperties to_properties(const Moments& m) {
    AreaProperties p;
    p.area = m.area;
    p.centroid = m.first / m.area;
    p.polar = m.polar - m.area * p.centroid.squaredNorm();
    return p;
}

inline void check_pebbles(std::span<const Pebble> pebbles) {
    if (pebbles.empty()) fail_input("clump pebble count", 0, "must be >= 1");
    for (std::size_t i = 0; i < pebbles.size(); ++i) {
        require_positive(fmt::format("clump pebble {} radius", i), pebbles[i].radius);
        require_finite(fmt::format("clump pebble {} centre x", i), pebbles[i].centre.x());
        require_finite(fmt::format("clump pebble {} centre y", i), pebbles[i].centre.y());
    }
}

}  // namespace detail

/// Exact properties of the union of two discs (lens formulas). Apart discs give the sum,
/// a disc inside the other gives the larger one.
[[nodiscard]] inline AreaProperties two_disc_properties(const Pebble& p1, const Pebble& p2) {
    const Pebble q[2] = {p1, p2};
    detail::check_pebbles(q);
    const Vec2 origin = 0.5 * (p1.centre + p2.centre);  // moments about a near point, for round-off
    const Vec2 c1 = p1.centre - origin, c2 = p2.centre - origin;
    const real r1 = p1.radius, r2 = p2.radius;
    const real d = (c2 - c1).norm();
    detail::Moments m;
    if (d >= r1 + r2) {
        m += detail::disc_moments(c1, r1);
        m += detail::disc_moments(c2, r2);
    } else if (d <= std::abs(r1 - r2)) {
        m += r1 >= r2 ? detail::disc_moments(c1, r1) : detail::disc_moments(c2, r2);
    } else {
        const Vec2 u = (c2 - c1) / d;
        const real a1 = (d * d + r1 * r1 - r2 * r2) / (2 * d);  // chord's distance from c1 along u
        const real a2 = d - a1;                                 // from c2 along -u
        m += detail::disc_moments(c1, r1);
        m += detail::disc_moments(c2, r2);
        m -= detail::segment_moments(c1, r1, u, a1);   // the lens = the two segments
        m -= detail::segment_moments(c2, r2, -u, a2);
    }
    AreaProperties p = detail::to_properties(m);
    p.centroid += origin;
    return p;
}

/// Properties of the union of any number of discs by Green's theorem on the uncovered
/// arcs (see the file comment; exact to round-off).
[[nodiscard]] inline AreaProperties union_properties_by_arcs(std::span<const Pebble> pebbles) {
    detail::check_pebbles(pebbles);
    constexpr real two_pi = 2 * std::numbers::pi;
    // 8-point Gauss-Legendre on [-1, 1]
    constexpr real gx[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
    constexpr real gw[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
    Vec2 origin = Vec2::Zero();
    for (const Pebble& p : pebbles) origin += p.centre;
    origin /= static_cast<real>(pebbles.size());

    detail::Moments m;
    std::vector<std::pair<real, real>> covered;
    const std::size_t n = pebbles.size();
    for (std::size_t i = 0; i < n; ++i) {
        const Vec2 ci = pebbles[i].centre - origin;
        const real ri = pebbles[i].radius;
        covered.clear();
        bool hidden = false;
        for (std::size_t j = 0; j < n && !hidden; ++j) {
            if (j == i) continue;
            const Vec2 cj = pebbles[j].centre - origin;
            const real rj = pebbles[j].radius;
            const real d = (cj - ci).norm();
            if (d >= ri + rj) continue;  // apart
            if (d + ri <= rj) {          // circle i inside disc j (identical discs: the lower index stays)
                const bool same = d == 0 && ri == rj;
                if (!same || j < i) hidden = true;
                continue;
            }
            if (d + rj <= ri) continue;  // disc j inside disc i: no arc of i covered
            const real phi0 = std::atan2(cj.y() - ci.y(), cj.x() - ci.x());
            const real beta = std::acos(std::clamp((d * d + ri * ri - rj * rj) / (2 * d * ri), real(-1), real(1)));
            real s = std::fmod(phi0 - beta, two_pi);
            if (s < 0) s += two_pi;
            const real e = s + 2 * beta;
            if (e <= two_pi) {
                covered.emplace_back(s, e);
            } else {
                covered.emplace_back(s, two_pi);
                covered.emplace_back(0, e - two_pi);
            }
        }
        if (hidden) continue;
        std::sort(covered.begin(), covered.end());
        // integrate over the complement of the covered intervals in [0, 2 pi)
        auto integrate_arc = [&](real p0, real p1) {
            if (!(p1 > p0)) return;
            const int pieces = std::max(1, static_cast<int>(std::ceil((p1 - p0) / (std::numbers::pi / 8))));
            const real h = (p1 - p0) / pieces;
            for (int k = 0; k < pieces; ++k) {
                const real mid = p0 + (k + 0.5) * h;
                for (int q = 0; q < 8; ++q) {
                    const real phi = mid + (q < 4 ? -gx[q] : gx[q - 4]) * h / 2;
                    const real w = gw[q % 4] * h / 2;
                    const real c = std::cos(phi), sn = std::sin(phi);
                    const real x = ci.x() + ri * c, y = ci.y() + ri * sn;
                    const real dx = -ri * sn, dy = ri * c;  // d/dphi
                    m.area += w * 0.5 * (x * dy - y * dx);
                    m.first.x() += w * 0.5 * x * x * dy;
                    m.first.y() -= w * 0.5 * y * y * dx;
                    m.polar += w * (x * x * x * dy - y * y * y * dx) / 3;
                }
            }
        };
        real at = 0;
        for (const auto& [s, e] : covered) {
            if (s > at) integrate_arc(at, s);
            at = std::max(at, e);
        }
        if (at < two_pi) integrate_arc(at, two_pi);
    }
    AreaProperties p = detail::to_properties(m);
    p.centroid += origin;
    return p;
}

/// Properties of the union of the pebbles: exact lens formulas for one or two pebbles,
/// the arc integration for more.
[[nodiscard]] inline AreaProperties union_properties(std::span<const Pebble> pebbles) {
    detail::check_pebbles(pebbles);
    if (pebbles.size() == 1) {
        const real a = std::numbers::pi * pebbles[0].radius * pebbles[0].radius;
        return {a, pebbles[0].centre, a * pebbles[0].radius * pebbles[0].radius / 2};
    }
    if (pebbles.size() == 2) return two_disc_properties(pebbles[0], pebbles[1]);
    return union_properties_by_arcs(pebbles);
}

// --- templates ----------------------------------------------------------------------

/// Two equal pebbles of radius r whose centres are `spacing` apart (0 < spacing < 2r for
/// an overlapping pair), along the template's x axis.
[[nodiscard]] inline ClumpTemplate two_pebble_clump(real r, real spacing) {
    require_positive("two_pebble_clump radius", r);
    require_positive("two_pebble_clump spacing", spacing);
    return {{{Vec2(-spacing / 2, 0), r}, {Vec2(spacing / 2, 0), r}}};
}

/// Three equal pebbles of radius r: one at the apex, two at distance `spacing` from it,
/// `apex_angle` apart (pi/3: an equilateral triangle; pi: a straight chain).
[[nodiscard]] inline ClumpTemplate three_pebble_clump(real r, real spacing, real apex_angle = std::numbers::pi / 3) {
    require_positive("three_pebble_clump radius", r);
    require_positive("three_pebble_clump spacing", spacing);
    if (!(apex_angle > 0 && apex_angle <= std::numbers::pi))
        fail_input("three_pebble_clump apex_angle", apex_angle, "must lie in (0, pi]");
    const real h = apex_angle / 2;
    return {{{Vec2::Zero(), r},
             {spacing * Vec2(std::cos(-h), std::sin(-h)), r},
             {spacing * Vec2(std::cos(h), std::sin(h)), r}}};
}

}  // namespace dfcouple::dem

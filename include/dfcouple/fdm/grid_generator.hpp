#pragma once
// Structured grids: nx x ny zones over (nx + 1) x (ny + 1) nodes, node (i, j) at index
// j (nx + 1) + i, zone (i, j) at j nx + i with nodes (i, j), (i+1, j), (i+1, j+1), (i, j+1).
//
//   auto xs = fdm::graded_axis(0.0, 10.0, 20, 4.0);   // 20 zones, the last 4x the first
//   auto ys = fdm::graded_axis(-5.0, 0.0, 10);
//   fdm::Mesh m = fdm::rectangle_grid(xs, ys);
//   fdm::Mesh ring = fdm::structured_grid(20, 20, [](std::size_t i, std::size_t j) { ... });
//   fdm::Mesh f = fdm::footing_grid({.footing = 1, .zones_footing = 20, .width = 20, .depth = 10});
//   fdm::Mesh w = fdm::mapped_grid(bottom, right, top, left, 12, 20);   // sides along polylines
//
// Groups: node groups "left" (i = 0), "right" (i = nx), "bottom" (j = 0), "top" (j = ny),
// and edge groups of the same names (zone edges along those sides; the domain finds
// their outward side from the zone that owns them).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/fdm/mesh.hpp"

namespace dfcouple::fdm {

/// Node index of grid node (i, j) in a grid with nx zones along i.
[[nodiscard]] constexpr std::size_t grid_node(std::size_t nx, std::size_t i, std::size_t j) noexcept {
    return j * (nx + 1) + i;
}

/// Zone index of grid zone (i, j) in a grid with nx zones along i.
[[nodiscard]] constexpr std::size_t grid_zone(std::size_t nx, std::size_t i, std::size_t j) noexcept {
    return j * nx + i;
}

/// n + 1 coordinates from x0 to x1 whose zone sizes grow geometrically so that the
/// last zone is `ratio` times the first (ratio = 1: uniform; ratio < 1: finer at x1).
[[nodiscard]] inline std::vector<real> graded_axis(real x0, real x1, std::size_t n, real ratio = 1.0) {
    require_finite("graded_axis x0", x0);
    require_finite("graded_axis x1", x1);
    if (!(x1 > x0)) fail_input("graded_axis x1", x1, fmt::format("must be > x0 = {}", x0));
    if (n == 0) fail_input("graded_axis n", n, "must be >= 1 (the number of zones)");
    require_positive("graded_axis ratio", ratio);
    std::vector<real> x(n + 1);
    const real q = n > 1 ? std::pow(ratio, 1.0 / static_cast<real>(n - 1)) : 1.0;
    real sum = 0, h = 1;
    for (std::size_t k = 0; k < n; ++k, h *= q) sum += h;
    const real h0 = (x1 - x0) / sum;
    x[0] = x0;
    h = h0;
    for (std::size_t k = 1; k <= n; ++k, h *= q) x[k] = x[k - 1] + h;
    x[n] = x1;  // exactly
    return x;
}

/// A structured grid of nx x ny zones whose node (i, j) sits at map(i, j). The map must
/// give counter-clockwise zones (i to the right of j, as x is of y).
template <class Map>
[[nodiscard]] Mesh structured_grid(std::size_t nx, std::size_t ny, Map&& map) {
    if (nx == 0) fail_input("structured_grid nx", nx, "must be >= 1");
    if (ny == 0) fail_input("structured_grid ny", ny, "must be >= 1");
    Mesh m;
    for (std::size_t j = 0; j <= ny; ++j)
        for (std::size_t i = 0; i <= nx; ++i) m.add_node(Vec2(map(i, j)));
    for (std::size_t j = 0; j < ny; ++j)
        for (std::size_t i = 0; i < nx; ++i)
            m.add_zone({grid_node(nx, i, j), grid_node(nx, i + 1, j), grid_node(nx, i + 1, j + 1),
                        grid_node(nx, i, j + 1)});
    std::vector<std::size_t> left, right, bottom, top;
    std::vector<Edge> eleft, eright, ebottom, etop;
    for (std::size_t j = 0; j <= ny; ++j) {
        left.push_back(grid_node(nx, 0, j));
        right.push_back(grid_node(nx, nx, j));
    }
    for (std::size_t i = 0; i <= nx; ++i) {
        bottom.push_back(grid_node(nx, i, 0));
        top.push_back(grid_node(nx, i, ny));
    }
    for (std::size_t j = 0; j < ny; ++j) {
        eleft.push_back({grid_node(nx, 0, j + 1), grid_node(nx, 0, j)});
        eright.push_back({grid_node(nx, nx, j), grid_node(nx, nx, j + 1)});
    }
    for (std::size_t i = 0; i < nx; ++i) {
        ebottom.push_back({grid_node(nx, i, 0), grid_node(nx, i + 1, 0)});
        etop.push_back({grid_node(nx, i + 1, ny), grid_node(nx, i, ny)});
    }
    m.add_node_group("left", std::move(left));
    m.add_node_group("right", std::move(right));
    m.add_node_group("bottom", std::move(bottom));
    m.add_node_group("top", std::move(top));
    m.add_edge_group("left", std::move(eleft));
    m.add_edge_group("right", std::move(eright));
    m.add_edge_group("bottom", std::move(ebottom));
    m.add_edge_group("top", std::move(etop));
    return m;
}

/// A rectangular grid over the tensor product of increasing coordinates xs and ys
/// (e.g. from graded_axis).
[[nodiscard]] inline Mesh rectangle_grid(std::span<const real> xs, std::span<const real> ys) {
    if (xs.size() < 2) fail_input("rectangle_grid xs size", xs.size(), "must be >= 2");
    if (ys.size() < 2) fail_input("rectangle_grid ys size", ys.size(), "must be >= 2");
    for (std::size_t k = 1; k < xs.size(); ++k)
        if (!(xs[k] > xs[k - 1])) fail_input(fmt::format("rectangle_grid xs[{}]", k), xs[k], "must increase");
    for (std::size_t k = 1; k < ys.size(); ++k)
        if (!(ys[k] > ys[k - 1])) fail_input(fmt::format("rectangle_grid ys[{}]", k), ys[k], "must increase");
    return structured_grid(xs.size() - 1, ys.size() - 1,
                           [&](std::size_t i, std::size_t j) { return Vec2(xs[i], ys[j]); });
}

/// n + 1 coordinates from x0 to x1 whose first zone is h0 and whose zone sizes then
/// grow by a constant factor q >= 1 (found by bisection). Needs n h0 <= x1 - x0
/// (q = 1 is uniform); an input_error otherwise.
[[nodiscard]] inline std::vector<real> graded_axis_from(real x0, real x1, real h0, std::size_t n) {
    require_finite("graded_axis_from x0", x0);
    require_finite("graded_axis_from x1", x1);
    if (!(x1 > x0)) fail_input("graded_axis_from x1", x1, fmt::format("must be > x0 = {}", x0));
    require_positive("graded_axis_from h0", h0);
    if (n == 0) fail_input("graded_axis_from n", n, "must be >= 1 (the number of zones)");
    const real L = x1 - x0;
    const auto length = [&](real q) {  // h0 (1 + q + ... + q^(n-1))
        real sum = 0, h = h0;
        for (std::size_t k = 0; k < n; ++k, h *= q) sum += h;
        return sum;
    };
    if (length(1.0) > L * (1 + 1e-12))
        fail_input("graded_axis_from h0", h0,
                   fmt::format("is too large: {} zones of it already exceed the length {} (use fewer zones or a "
                               "smaller first zone)",
                               n, L));
    if (n == 1) {  // one zone spans the length: h0 must be it
        if (!(std::abs(h0 - L) <= 1e-12 * L))
            fail_input("graded_axis_from h0", h0, fmt::format("must equal the length {} when n = 1", L));
        return {x0, x1};
    }
    real lo = 1, hi = 2;
    while (length(hi) < L) hi *= 2;
    for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
        const real mid = 0.5 * (lo + hi);
        (length(mid) < L ? lo : hi) = mid;
    }
    const real q = 0.5 * (lo + hi);
    std::vector<real> x(n + 1);
    x[0] = x0;
    real h = h0;
    for (std::size_t k = 1; k <= n; ++k, h *= q) x[k] = x[k - 1] + h;
    x[n] = x1;  // exactly
    return x;
}

/// The smallest zone count n for which graded_axis_from(x0, x0 + length, h0, n) grows
/// by a factor of at most `growth` (> 1) from zone to zone (one fewer, growing slightly
/// faster, when n zones of h0 would not fit into the length).
[[nodiscard]] inline std::size_t graded_zone_count(real length, real h0, real growth) {
    require_positive("graded_zone_count length", length);
    require_positive("graded_zone_count h0", h0);
    if (!(growth > 1) || !std::isfinite(growth)) fail_input("graded_zone_count growth", growth, "must be finite and > 1");
    std::size_t n = 1;
    real sum = h0, h = h0;
    while (sum < length * (1 - 1e-12)) {
        h *= growth;
        sum += h;
        ++n;
    }
    // n zones of h0 must fit (growth >= 1); one fewer then grows a little faster
    if (n > 1 && static_cast<real>(n) * h0 > length * (1 + 1e-12)) --n;
    return n;
}

/// A graded grid for a footing on a soil surface y = 0, its axis at x = 0 (the
/// symmetry plane in plane strain, the axis in axisymmetry). The footing spans
/// 0 <= x <= footing in zones_footing zones whose width shrinks geometrically from
/// the axis to the edge by edge_ratio (1: uniform), so the footing edge, where the
/// stress is singular, sits on a node line in the finest zones (size h). Zones of
/// size h then continue over fine_beyond footings beyond the edge and fine_depth
/// footings below the surface, and from there grow geometrically (factor <= growth)
/// out to x = width and down to y = -depth.
/// Groups (besides left, right, bottom, top): node group "footing" (the top nodes
/// with x <= footing, the edge node included) and edge group "footing"; node and
/// edge group "surface" (the free top surface beyond the footing).
struct FootingGridSpec {
    real footing = 1;               ///< m, > 0: half width (strip, half symmetry) or radius
    std::size_t zones_footing = 10; ///< zones across the footing, >= 1
    real fine_beyond = 0.5;         ///< fine zones beyond the edge, in footings, >= 0
    real fine_depth = 1.5;          ///< depth of the fine region, in footings, > 0
    real width = 20;                ///< m, >= the fine region + 2 h
    real depth = 10;                ///< m, >= the fine region + 2 h
    real growth = 1.15;             ///< largest zone-to-zone size ratio outside, > 1
    real edge_ratio = 1;            ///< zone width at the axis over that at the edge, >= 1
};

[[nodiscard]] inline Mesh footing_grid(const FootingGridSpec& s) {
    require_positive("footing_grid footing", s.footing);
    if (s.zones_footing == 0) fail_input("footing_grid zones_footing", s.zones_footing, "must be >= 1");
    require_non_negative("footing_grid fine_beyond", s.fine_beyond);
    require_non_negative("footing_grid fine_depth", s.fine_depth);
    if (!(s.edge_ratio >= 1) || !std::isfinite(s.edge_ratio))
        fail_input("footing_grid edge_ratio", s.edge_ratio, "must be finite and >= 1 (1: uniform under the footing)");
    const std::vector<real> xin = graded_axis(0, s.footing, s.zones_footing, 1 / s.edge_ratio);
    const real h = xin[s.zones_footing] - xin[s.zones_footing - 1];
    // whole fine zones: the fine region ends on a node line
    const auto nb = static_cast<std::size_t>(std::llround(s.fine_beyond * s.footing / h));
    const auto nd = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(s.fine_depth * s.footing / h)));
    const real xf = s.footing + h * static_cast<real>(nb), yf = h * static_cast<real>(nd);
    if (!(s.width >= xf + 2 * h))
        fail_input("footing_grid width", s.width,
                   fmt::format("must be >= the fine region's width {} m plus two fine zones ({} m)", xf, 2 * h));
    if (!(s.depth >= yf + 2 * h))
        fail_input("footing_grid depth", s.depth,
                   fmt::format("must be >= the fine region's depth {} m plus two fine zones ({} m)", yf, 2 * h));
    std::vector<real> xs = xin, ys;
    for (std::size_t k = 1; k <= nb; ++k) xs.push_back(s.footing + h * static_cast<real>(k));
    const auto xo = graded_axis_from(xf, s.width, h, graded_zone_count(s.width - xf, h, s.growth));
    xs.insert(xs.end(), xo.begin() + 1, xo.end());
    const auto yo = graded_axis_from(yf, s.depth, h, graded_zone_count(s.depth - yf, h, s.growth));
    for (auto it = yo.rbegin(); it != yo.rend(); ++it) ys.push_back(-*it);
    for (std::size_t k = nd; k-- > 0;) ys.push_back(-h * static_cast<real>(k));
    ys.back() = 0;
    Mesh m = rectangle_grid(xs, ys);
    const std::size_t nx = xs.size() - 1, ny = ys.size() - 1;
    std::vector<std::size_t> foot, surf;
    std::vector<Edge> efoot, esurf;
    for (std::size_t i = 0; i <= nx; ++i) (i <= s.zones_footing ? foot : surf).push_back(grid_node(nx, i, ny));
    for (std::size_t i = 0; i < nx; ++i)
        (i < s.zones_footing ? efoot : esurf).push_back({grid_node(nx, i + 1, ny), grid_node(nx, i, ny)});
    m.add_node_group("footing", std::move(foot));
    m.add_node_group("surface", std::move(surf));
    m.add_edge_group("footing", std::move(efoot));
    m.add_edge_group("surface", std::move(esurf));
    return m;
}

/// An open polyline: its vertices in order.
using Polyline = std::vector<Vec2>;

/// n + 1 points along a polyline, every vertex among them: the n zones are shared
/// among the segments in proportion to their lengths (largest remainder, at least one
/// per segment) and spaced evenly within a segment. Needs n >= the segment count.
[[nodiscard]] inline std::vector<Vec2> polyline_points(std::span<const Vec2> line, std::size_t n,
                                                       std::string_view name = "polyline") {
    if (line.size() < 2) fail_input(fmt::format("{} vertex count", name), line.size(), "must be >= 2");
    const std::size_t ns = line.size() - 1;
    if (n < ns)
        fail_input(fmt::format("{} zone count", name), n,
                   fmt::format("must be >= its {} segments (every vertex becomes a node)", ns));
    std::vector<real> len(ns);
    real total = 0;
    for (std::size_t k = 0; k < ns; ++k) {
        len[k] = (line[k + 1] - line[k]).norm();
        if (!(len[k] > 0))
            fail_input(fmt::format("{} segment {} length", name, k), len[k], "must be > 0 (repeated vertex)");
        total += len[k];
    }
    std::vector<std::size_t> cnt(ns);
    std::vector<real> target(ns);
    std::size_t sum = 0;
    for (std::size_t k = 0; k < ns; ++k) {
        target[k] = static_cast<real>(n) * len[k] / total;
        cnt[k] = std::max<std::size_t>(1, static_cast<std::size_t>(std::floor(target[k])));
        sum += cnt[k];
    }
    while (sum < n) {  // the segment furthest below its share gets a zone
        std::size_t best = 0;
        for (std::size_t k = 1; k < ns; ++k)
            if (target[k] - static_cast<real>(cnt[k]) > target[best] - static_cast<real>(cnt[best])) best = k;
        ++cnt[best];
        ++sum;
    }
    while (sum > n) {  // the segment furthest above its share (with more than one) gives one up
        std::size_t best = ns;
        for (std::size_t k = 0; k < ns; ++k)
            if (cnt[k] > 1 && (best == ns || static_cast<real>(cnt[k]) - target[k] >
                                                 static_cast<real>(cnt[best]) - target[best]))
                best = k;
        --cnt[best];
        --sum;
    }
    std::vector<Vec2> p;
    p.reserve(n + 1);
    for (std::size_t k = 0; k < ns; ++k)
        for (std::size_t m = 0; m < cnt[k]; ++m)
            p.push_back(line[k] + (line[k + 1] - line[k]) * (static_cast<real>(m) / static_cast<real>(cnt[k])));
    p.push_back(line[ns]);
    return p;
}

/// A structured grid of nx x ny zones whose boundary follows four polylines, so that
/// every polyline vertex is a boundary node and every boundary edge lies on its
/// polyline (e.g. an interface edge exactly on a column wall). bottom runs from the
/// corner (0, 0) to (nx, 0), right from (nx, 0) to (nx, ny), top from (0, ny) to
/// (nx, ny), left from (0, 0) to (0, ny), with the region to the left of bottom
/// (counter-clockwise); shared corners must coincide (to 1e-9 of the extent). The
/// interior follows by transfinite (Coons) interpolation in the normalised arc
/// lengths of the side points, which keeps the sides exactly. Groups as
/// structured_grid. A zone the interpolation makes non-convex (a region too far
/// from a quadrilateral for this map) is the Mesh's input_error naming the zone.
[[nodiscard]] inline Mesh mapped_grid(const Polyline& bottom, const Polyline& right, const Polyline& top,
                                      const Polyline& left, std::size_t nx, std::size_t ny) {
    if (nx == 0) fail_input("mapped_grid nx", nx, "must be >= 1");
    if (ny == 0) fail_input("mapped_grid ny", ny, "must be >= 1");
    const std::vector<Vec2> B = polyline_points(bottom, nx, "mapped_grid bottom");
    const std::vector<Vec2> T = polyline_points(top, nx, "mapped_grid top");
    const std::vector<Vec2> L = polyline_points(left, ny, "mapped_grid left");
    const std::vector<Vec2> R = polyline_points(right, ny, "mapped_grid right");
    real extent = 0;
    for (const auto* side : {&B, &T, &L, &R})
        for (const Vec2& x : *side) extent = std::max(extent, (x - B[0]).norm());
    const auto corner = [&](const char* what, const Vec2& a, const Vec2& b) {
        if (!((a - b).norm() <= 1e-9 * extent))
            fail_input(fmt::format("mapped_grid corner {}", what), fmt::format("({}, {}) vs ({}, {})", a.x(), a.y(), b.x(), b.y()),
                       "the two sides that meet there must share the point");
    };
    corner("(0, 0): bottom[0], left[0]", B.front(), L.front());
    corner("(nx, 0): bottom[last], right[0]", B.back(), R.front());
    corner("(0, ny): top[0], left[last]", T.front(), L.back());
    corner("(nx, ny): top[last], right[last]", T.back(), R.back());
    const auto arc = [](const std::vector<Vec2>& p) {
        std::vector<real> s(p.size(), 0);
        for (std::size_t k = 1; k < p.size(); ++k) s[k] = s[k - 1] + (p[k] - p[k - 1]).norm();
        for (real& v : s) v /= s.back();
        return s;
    };
    const std::vector<real> sb = arc(B), st = arc(T), sl = arc(L), sr = arc(R);
    const Vec2 c00 = B.front(), c10 = B.back(), c01 = T.front(), c11 = T.back();
    return structured_grid(nx, ny, [&](std::size_t i, std::size_t j) -> Vec2 {
        if (j == 0) return B[i];
        if (j == ny) return T[i];
        if (i == 0) return L[j];
        if (i == nx) return R[j];
        // (xi, eta) where the line bottom(i)-top(i) in xi meets left(j)-right(j) in eta
        const real db = st[i] - sb[i], dl = sr[j] - sl[j];
        const real den = 1 - db * dl;
        const real xi = (sb[i] + sl[j] * db) / den, eta = (sl[j] + sb[i] * dl) / den;
        return (1 - eta) * B[i] + eta * T[i] + (1 - xi) * L[j] + xi * R[j] -
               ((1 - xi) * (1 - eta) * c00 + xi * (1 - eta) * c10 + (1 - xi) * eta * c01 + xi * eta * c11);
    });
}

}  // namespace dfcouple::fdm

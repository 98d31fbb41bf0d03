#pragma once
// Structured grids: nx x ny zones over (nx + 1) x (ny + 1) nodes, node (i, j) at index
// j (nx + 1) + i, zone (i, j) at j nx + i with nodes (i, j), (i+1, j), (i+1, j+1), (i, j+1).
//
//   auto xs = fdm::graded_axis(0.0, 10.0, 20, 4.0);   // 20 zones, the last 4x the first
//   auto ys = fdm::graded_axis(-5.0, 0.0, 10);
//   fdm::Mesh m = fdm::rectangle_grid(xs, ys);
//   fdm::Mesh ring = fdm::structured_grid(20, 20, [](std::size_t i, std::size_t j) { ... });
//
// Groups: node groups "left" (i = 0), "right" (i = nx), "bottom" (j = 0), "top" (j = ny),
// and edge groups of the same names (zone edges along those sides; the domain finds
// their outward side from the zone that owns them).
#include <cmath>
#include <cstddef>
#include <span>
#include <utility>
#include <vector>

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

}  // namespace dfcouple::fdm

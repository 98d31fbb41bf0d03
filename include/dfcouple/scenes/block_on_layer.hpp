#pragma once
// The block on an elastic layer: the pieces its scenes share (examples/block_on_layer.cpp,
// the scene tests, bench/coupled_block.cpp).
//
//   scenes::LayerSpec layer{.width = 2, .depth = 1, .zones_x = 40, .zones_y = 20};
//   auto soil = scenes::make_layer<fdm::Domain<fdm::Elastic>>(layer, {.E = 10e6, .nu = 0.3}, 2000.0);
//   auto discs = scenes::hex_pack({0, 1}, {2, 1.2}, 0.01);     // disc centres, radius 0.01
//   for (const Vec2& x : discs) grains.add_disc(x, 0.01, 2650);
//
// The layer: a rectangle [x0, x0 + width] x [-depth, 0] of zones_x x zones_y zones
// (fdm::rectangle_grid, so the groups "top", "bottom", "left", "right"), on a rigid
// base (bottom fixed in x and y), with smooth rollers on its sides (left and right
// fixed in x), under gravity (0, -g). Zero initial stress: the layer settles under its
// own weight too. In axisymmetry x is the radius and "left" at x0 = 0 is the axis.
//
// The closed forms of its oedometric states (M = E (1 - nu) / ((1 + nu)(1 - 2 nu)), the
// constrained modulus: with rollers on both sides and a uniform load the layer is in
// one-dimensional compression):
//   surface settlement under a uniform surface pressure q:  q H / M,
//   surface settlement under its own weight rho g:           rho g H^2 / (2 M).
// It owns these formulas and the layer's supports; it touches the domains only through
// their public API.
#include <cmath>
#include <cstddef>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/fdm/boundary.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/fdm/mesh.hpp"

namespace dfcouple::scenes {

struct LayerSpec {
    real x0 = 0;             ///< left edge (m); the axis in axisymmetry (x0 = 0)
    real width = 2;          ///< W (m)
    real depth = 1;          ///< H (m); the surface is at y = 0, the base at y = -H
    std::size_t zones_x = 40;
    std::size_t zones_y = 20;
    real gravity = 9.81;     ///< g (m/s^2), >= 0; acts along -y

    void validate() const {
        require_finite("LayerSpec.x0", x0);
        require_positive("LayerSpec.width", width);
        require_positive("LayerSpec.depth", depth);
        if (zones_x < 1) fail_input("LayerSpec.zones_x", zones_x, "must be >= 1");
        if (zones_y < 1) fail_input("LayerSpec.zones_y", zones_y, "must be >= 1");
        require_non_negative("LayerSpec.gravity", gravity);
    }
};

/// The constrained (oedometric) modulus M = E (1 - nu) / ((1 + nu)(1 - 2 nu)) (Pa).
[[nodiscard]] inline real oedometric_modulus(real E, real nu) {
    require_positive("oedometric_modulus E", E);
    if (!(nu > -1 && nu < 0.5)) fail_input("oedometric_modulus nu", nu, "must lie in (-1, 0.5)");
    return E * (1 - nu) / ((1 + nu) * (1 - 2 * nu));
}

/// Surface settlement of the oedometric layer (m, > 0 downwards) under a uniform surface
/// pressure q (Pa) plus its own weight (density rho, gravity g): q H / M + rho g H^2 / (2 M).
[[nodiscard]] inline real oedometric_settlement(real q, real H, real M, real rho, real g) noexcept {
    return q * H / M + rho * g * H * H / (2 * M);
}

/// The layer's mesh: spec.zones_x x spec.zones_y equal zones.
[[nodiscard]] inline fdm::Mesh layer_mesh(const LayerSpec& spec) {
    spec.validate();
    std::vector<real> xs, ys;
    for (std::size_t i = 0; i <= spec.zones_x; ++i)
        xs.push_back(spec.x0 + spec.width * static_cast<real>(i) / static_cast<real>(spec.zones_x));
    for (std::size_t j = 0; j <= spec.zones_y; ++j)
        ys.push_back(-spec.depth + spec.depth * static_cast<real>(j) / static_cast<real>(spec.zones_y));
    xs.back() = spec.x0 + spec.width;
    ys.back() = 0;
    return fdm::rectangle_grid(xs, ys);
}

/// Fixes the layer's supports (base xy, sides x) and sets gravity on a soil built on a
/// mesh with the groups of fdm::rectangle_grid.
template <class Soil>
void support_layer(Soil& soil, const LayerSpec& spec) {
    spec.validate();
    soil.fix("bottom", fdm::Fix::xy);
    soil.fix("left", fdm::Fix::x);
    soil.fix("right", fdm::Fix::x);
    soil.set_gravity(Vec2(0, -spec.gravity));
}

/// The layer of spec with material 0 `material` and `density` (kg/m^3), supported.
template <class Soil>
[[nodiscard]] Soil make_layer(const LayerSpec& spec, const typename Soil::params& material, real density) {
    Soil soil(layer_mesh(spec), material, density);
    support_layer(soil, spec);
    return soil;
}

/// Centres of equal discs of radius r in a hexagonal (triangular) packing, touching,
/// that fit in the box [lo, hi]: rows 2r sqrt(3)/2 apart from lo.y + r, each row from
/// lo.x + r (odd rows shifted by r), no disc outside the box. Row by row from the bottom.
[[nodiscard]] inline std::vector<Vec2> hex_pack(const Vec2& lo, const Vec2& hi, real r) {
    require_positive("hex_pack radius", r);
    if (!(hi.x() - lo.x() >= 2 * r)) fail_input("hex_pack box width", hi.x() - lo.x(), fmt::format("must be >= 2 r = {}", 2 * r));
    if (!(hi.y() - lo.y() >= 2 * r)) fail_input("hex_pack box height", hi.y() - lo.y(), fmt::format("must be >= 2 r = {}", 2 * r));
    const real dy = r * std::sqrt(real(3));
    std::vector<Vec2> out;
    for (std::size_t row = 0;; ++row) {
        const real y = lo.y() + r + dy * static_cast<real>(row);
        if (y + r > hi.y() + 1e-12 * r) break;
        const real shift = (row % 2 == 1) ? r : 0;
        for (std::size_t i = 0;; ++i) {
            const real x = lo.x() + r + shift + 2 * r * static_cast<real>(i);
            if (x + r > hi.x() + 1e-12 * r) break;
            out.emplace_back(x, y);
        }
    }
    return out;
}

}  // namespace dfcouple::scenes

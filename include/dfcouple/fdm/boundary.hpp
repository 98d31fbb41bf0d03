#pragma once
// Boundary-condition vocabulary of the FDM domain: which velocity components a
// condition fixes, the nodal forces of a uniform traction on an edge, and the
// geostatic (K0) initial stress field.
#include <cstdint>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::fdm {

/// Velocity components a condition acts on.
enum class Fix : std::uint8_t { none = 0, x = 1, y = 2, xy = 3 };

[[nodiscard]] constexpr bool fixes_x(Fix f) noexcept { return (static_cast<unsigned>(f) & 1U) != 0; }
[[nodiscard]] constexpr bool fixes_y(Fix f) noexcept { return (static_cast<unsigned>(f) & 2U) != 0; }

/// The two nodal forces of a uniform traction t (Pa) on the edge a-b: t L / 2 each per
/// unit thickness; per radian (axisymmetric) the consistent t L (2 r_a + r_b) / 6 and
/// t L (r_a + 2 r_b) / 6 with r = x.
struct EdgeLoad {
    Vec2 fa = Vec2::Zero(), fb = Vec2::Zero();
};
template <class Geometry>
[[nodiscard]] EdgeLoad edge_load(const Vec2& xa, const Vec2& xb, const Vec2& t) noexcept {
    const real L = (xb - xa).norm();
    if constexpr (Geometry::axisymmetric)
        return {t * (L * (2 * xa.x() + xb.x()) / 6), t * (L * (xa.x() + 2 * xb.x()) / 6)};
    else
        return {t * (L / 2), t * (L / 2)};
}

/// Geostatic stress below a horizontal surface at y = surface_y under gravity in -y:
/// sigma_yy = -gamma (surface_y - y), sigma_xx = sigma_zz = K0 sigma_yy, sigma_xy = 0
/// (tension positive). gamma = rho g is the unit weight (N/m^3).
struct GeostaticStress {
    real unit_weight = 0, surface_y = 0, k0 = 1;
    [[nodiscard]] SymTensor operator()(const Vec2& x) const noexcept {
        const real syy = -unit_weight * (surface_y - x.y());
        return {k0 * syy, syy, k0 * syy, 0};
    }
};

[[nodiscard]] inline GeostaticStress geostatic_stress(real unit_weight, real surface_y, real k0) {
    require_non_negative("geostatic_stress unit_weight", unit_weight);
    require_finite("geostatic_stress surface_y", surface_y);
    require_non_negative("geostatic_stress k0", k0);
    return {unit_weight, surface_y, k0};
}

}  // namespace dfcouple::fdm

#pragma once
// Geometry policies of the FDM domain: PlaneStrain (per unit thickness, eps_zz = 0,
// sigma_zz tracked) and Axisymmetric (axis x = 0, x = r, y = z, per radian, hoop strain
// rate u_r / r). A policy says how a sub-zone triangle weighs its integrals (the radius
// of its centroid, or 1), what the out-of-plane strain rate is, and which normal
// components form the volumetric strain.
//
// In SymTensor terms: xx, yy, xy are the in-plane components (rr, zz, rz in
// axisymmetry) and zz is the out-of-plane one (sigma_zz, or the hoop sigma_thth).
#include <concepts>
#include <cstddef>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::fdm {

struct PlaneStrain {
    static constexpr bool axisymmetric = false;
    static constexpr const char* name = "plane strain";
    /// Integration weight of a triangle whose nodes have radii summing to sum_x (1: per
    /// unit thickness).
    [[nodiscard]] static constexpr real weight(real /*sum_x*/) noexcept { return 1; }
    /// Out-of-plane strain rate of a triangle (sum of nodal v_x, sum of nodal x): zero.
    [[nodiscard]] static constexpr real out_of_plane_rate(real /*sum_vx*/, real /*sum_x*/) noexcept { return 0; }
    /// Volumetric part of a strain (rate or increment): eps_xx + eps_yy.
    [[nodiscard]] static constexpr real volumetric(const SymTensor& e) noexcept { return e.xx + e.yy; }
    /// Adds dv to the volumetric part, shared by the normal components it is made of.
    static constexpr void add_volumetric(SymTensor& e, real dv) noexcept {
        e.xx += 0.5 * dv;
        e.yy += 0.5 * dv;
    }
    static void check_node(std::size_t, const Vec2&) {}
};

struct Axisymmetric {
    static constexpr bool axisymmetric = true;
    static constexpr const char* name = "axisymmetric";
    /// A triangle's integrals per radian carry its centroid radius (sum_x / 3).
    [[nodiscard]] static constexpr real weight(real sum_x) noexcept { return sum_x / 3; }
    /// Hoop strain rate v_r / r over the triangle: mean nodal v_r over mean radius (exact
    /// for v_r = a r, and zero-safe on the axis since sum_x > 0 for a real triangle).
    [[nodiscard]] static constexpr real out_of_plane_rate(real sum_vx, real sum_x) noexcept { return sum_vx / sum_x; }
    /// eps_rr + eps_zz + eps_thth.
    [[nodiscard]] static constexpr real volumetric(const SymTensor& e) noexcept { return e.xx + e.yy + e.zz; }
    static constexpr void add_volumetric(SymTensor& e, real dv) noexcept {
        e.xx += dv / 3;
        e.yy += dv / 3;
        e.zz += dv / 3;
    }
    /// Nodes must lie at r = x >= 0.
    static void check_node(std::size_t i, const Vec2& x) {
        if (!(x.x() >= 0))
            fail_input(fmt::format("fdm node {} x (the radius, axisymmetric)", i), x.x(),
                       "must be >= 0: the axis is x = 0");
    }
};

/// What fdm::Domain needs of a geometry policy (PlaneStrain and Axisymmetric are the
/// two there are; the concept gives a readable error for a type that does not fit).
template <class G>
concept GeometryPolicy = requires(const SymTensor& ce, SymTensor& e, real r, std::size_t i, const Vec2& x) {
    { G::axisymmetric } -> std::convertible_to<bool>;
    { G::name } -> std::convertible_to<const char*>;
    { G::weight(r) } noexcept -> std::convertible_to<real>;
    { G::out_of_plane_rate(r, r) } noexcept -> std::convertible_to<real>;
    { G::volumetric(ce) } noexcept -> std::convertible_to<real>;
    { G::add_volumetric(e, r) } noexcept;
    G::check_node(i, x);
};

static_assert(GeometryPolicy<PlaneStrain> && GeometryPolicy<Axisymmetric>);

}  // namespace dfcouple::fdm

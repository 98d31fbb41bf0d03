#pragma once
// VTK output of an FDM domain: one .vtu (UnstructuredGrid) of its zones and nodes.
//
//   fdm::zone_vtu(domain).write("out/zones_0010.vtu");     // add fields before write()
//   series.add(t, "zones_0010.vtu");                        // io::PvdWriter time series
//
// Point fields: displacement, velocity (m, m/s). Cell fields: stress (the zone stress,
// tension positive; zz = sigma_zz in plane strain, the hoop stress in axisymmetry),
// sigma_xy, and the maximum shear stress (s_max - s_min) / 2 over the three principal
// stresses. Points are the current positions (x0 + u).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "dfcouple/core/types.hpp"
#include "dfcouple/io/vtk_grid.hpp"

namespace dfcouple::fdm {

/// Principal stresses of a plane-model stress: {max, mid, min} over the two in-plane
/// principal values and zz (tension positive).
[[nodiscard]] inline std::array<real, 3> principal_stresses(const SymTensor& s) noexcept {
    const real c = 0.5 * (s.xx + s.yy), h = 0.5 * (s.xx - s.yy), R = std::sqrt(h * h + s.xy * s.xy);
    std::array<real, 3> p{c + R, c - R, s.zz};
    std::sort(p.begin(), p.end(), [](real a, real b) { return a > b; });
    return p;
}

/// Maximum shear stress (s_max - s_min) / 2 (Pa); with compression positive the
/// geotechnical (sigma_1 - sigma_3) / 2.
[[nodiscard]] inline real max_shear_stress(const SymTensor& s) noexcept {
    const auto p = principal_stresses(s);
    return 0.5 * (p[0] - p[2]);
}

/// A VtuWriter over the domain's zones with displacement, velocity, stress, sigma_xy and
/// max_shear_stress; the caller may add fields and then write().
template <class Domain>
[[nodiscard]] io::VtuWriter zone_vtu(const Domain& d) {
    const std::size_t nn = d.node_count(), nz = d.zone_count();
    std::vector<Vec2> x(nn), u(nn), v(nn);
    for (std::size_t i = 0; i < nn; ++i) {
        x[i] = d.node_position(i);
        u[i] = d.node_displacement(i);
        v[i] = d.node_velocity(i);
    }
    std::vector<SymTensor> s(nz);
    std::vector<real> sxy(nz), tau(nz);
    for (std::size_t z = 0; z < nz; ++z) {
        s[z] = d.zone_stress(z);
        sxy[z] = s[z].xy;
        tau[z] = max_shear_stress(s[z]);
    }
    io::VtuWriter w(x, d.mesh().zones());
    w.point_vector("displacement", u).point_vector("velocity", v);
    w.cell_tensor("stress", s).cell_scalar("sigma_xy", sxy).cell_scalar("max_shear_stress", tau);
    return w;
}

}  // namespace dfcouple::fdm

#pragma once
// Output of an FDM domain: one .vtu (UnstructuredGrid) of its zones and nodes, a .pvd
// time series of them. (Histories: io/history.hpp, with the probes of fdm/history.hpp.)
//
//   fdm::zone_vtu(domain).write("out/zones_0010.vtu");     // add fields before write()
//   fdm::ZoneSeries series("out", "soil");                  // out/soil.pvd
//   series.write(domain);                                   // out/soil_0000.vtu, listed in the .pvd
//
// Point fields: displacement, velocity (m, m/s). Cell fields: stress (the zone stress,
// tension positive; zz = sigma_zz in plane strain, the hoop stress in axisymmetry),
// sigma_xy, the maximum shear stress (s_max - s_min) / 2 over the three principal
// stresses, "material" (the zone's material index, for a domain that has them); and, for a constitutive state that reports them, "plastic" (the fraction
// of the zone's four triangles that yielded in the last update) and "plastic_shear"
// (their mean accumulated plastic shear strain). Points are the current positions
// (x0 + u).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <type_traits>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/constitutive_hooks.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/io/pvd.hpp"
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
    if constexpr (requires { d.zone_material(std::size_t{0}); }) {
        std::vector<real> material(nz);
        for (std::size_t z = 0; z < nz; ++z) material[z] = static_cast<real>(d.zone_material(z));
        w.cell_scalar("material", material);
    }
    using Model = typename std::decay_t<decltype(d)>::constitutive_type;
    if constexpr (hooks::has_yield_flag<Model>) {  // core/constitutive_hooks.hpp
        std::vector<real> plastic(nz);
        for (std::size_t z = 0; z < nz; ++z)
            for (int t = 0; t < 4; ++t) plastic[z] += d.triangle_state(z, t).elastic() ? 0.0 : 0.25;
        w.cell_scalar("plastic", plastic);
    }
    if constexpr (hooks::has_plastic_shear<Model>) {
        std::vector<real> eps(nz);
        for (std::size_t z = 0; z < nz; ++z)
            for (int t = 0; t < 4; ++t) eps[z] += 0.25 * d.triangle_state(z, t).plastic_shear;
        w.cell_scalar("plastic_shear", eps);
    }
    return w;
}

/// A .pvd time series of zone .vtu files: <dir>/<stem>.pvd lists <stem>_0000.vtu,
/// <stem>_0001.vtu, ... (in <dir>, created if missing), each at the domain's time().
/// io_error naming the path when a file cannot be written.
class ZoneSeries {
public:
    ZoneSeries(const std::filesystem::path& dir, std::string stem)
        : dir_(make_dir(dir)), stem_(std::move(stem)), pvd_(dir_ / (stem_ + ".pvd")) {}

    /// Writes the domain's zones (zone_vtu) as the next file of the series and lists it;
    /// returns the file's path.
    template <class Domain>
    std::filesystem::path write(const Domain& d) {
        const std::string name = fmt::format("{}_{:04d}.vtu", stem_, pvd_.entries().size());
        const std::filesystem::path path = dir_ / name;
        zone_vtu(d).write(path);
        pvd_.add(d.time(), name);
        return path;
    }
    [[nodiscard]] const std::filesystem::path& pvd_path() const noexcept { return pvd_.path(); }
    [[nodiscard]] std::size_t size() const noexcept { return pvd_.entries().size(); }

private:
    static std::filesystem::path make_dir(const std::filesystem::path& dir) {
        std::error_code ec;
        std::filesystem::create_directories(dir, ec);
        if (ec) throw io_error(fmt::format("dfcouple: fdm::ZoneSeries: cannot create '{}': {}", dir.string(), ec.message()));
        return dir;
    }
    std::filesystem::path dir_;
    std::string stem_;
    io::PvdWriter pvd_;
};

}  // namespace dfcouple::fdm

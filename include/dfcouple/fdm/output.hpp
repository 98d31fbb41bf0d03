#pragma once
// Output of an FDM domain: one .vtu (UnstructuredGrid) of its zones and nodes, a .pvd
// time series of them, and CSV histories of chosen quantities.
//
//   fdm::zone_vtu(domain).write("out/zones_0010.vtu");     // add fields before write()
//   fdm::ZoneSeries series("out", "soil");                  // out/soil.pvd
//   series.write(domain);                                   // out/soil_0000.vtu, listed in the .pvd
//   fdm::History h("out/history.csv");
//   h.add("ratio", [&] { return domain.unbalanced_force_ratio(); });
//   h.record(domain);                                       // a row: step, time, ratio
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
#include <functional>
#include <optional>
#include <span>
#include <type_traits>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/io/csv.hpp"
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
    using State = std::decay_t<decltype(d.triangle_state(0, 0))>;
    if constexpr (requires(const State& st) { st.elastic(); }) {
        std::vector<real> plastic(nz);
        for (std::size_t z = 0; z < nz; ++z)
            for (int t = 0; t < 4; ++t) plastic[z] += d.triangle_state(z, t).elastic() ? 0.0 : 0.25;
        w.cell_scalar("plastic", plastic);
    }
    if constexpr (requires(const State& st) { real(st.plastic_shear); }) {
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

/// A CSV history of chosen quantities: columns "step", "time", then one per add()ed
/// quantity, one row per record(). The file is opened (and its header written) at the
/// first record(); add() after that is a state_error. Rows reach the file at once
/// (a history you can follow while the run goes); close() reports a failed write.
class History {
public:
    explicit History(std::filesystem::path path) : path_(std::move(path)) {}

    /// A named quantity, evaluated at every record().
    History& add(std::string name, std::function<real()> quantity) {
        if (csv_)
            throw state_error(fmt::format("dfcouple: fdm::History '{}': add(\"{}\") after the first record(); add "
                                          "every quantity before recording",
                                          path_.string(), name));
        if (!quantity) fail_input(fmt::format("fdm::History quantity \"{}\"", name), "empty", "must be callable");
        names_.push_back(std::move(name));
        quantities_.push_back(std::move(quantity));
        return *this;
    }

    /// One row: the domain's step_count() and time(), then each quantity.
    template <class Domain>
    void record(const Domain& d) {
        if (!csv_) {
            std::vector<std::string> cols{"step", "time"};
            cols.insert(cols.end(), names_.begin(), names_.end());
            csv_.emplace(path_, std::move(cols));
        }
        row_.assign({static_cast<real>(d.step_count()), d.time()});
        for (const auto& q : quantities_) row_.push_back(q());
        csv_->row(std::span<const real>(row_));
    }
    /// Closes the file; io_error naming the path if anything failed to reach it.
    void close() {
        if (csv_) csv_->close();
    }
    [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
    [[nodiscard]] std::size_t rows() const noexcept { return csv_ ? csv_->rows() : 0; }

private:
    std::filesystem::path path_;
    std::vector<std::string> names_;
    std::vector<std::function<real()>> quantities_;
    std::optional<io::CsvWriter> csv_;
    std::vector<real> row_;
};

}  // namespace dfcouple::fdm

// The stone column unit cell (scenes/stone_column.hpp, docs/stone-column.md): a granular
// column (DEM) in soft clay (FDM, Mohr-Coulomb), loaded by a rigid platen to a target
// settlement. For each column diameter it writes the vertical stress against settlement
// (the seed's Fig. 3) as CSV into the output folder and prints the stress at S = 5, 10
// and 15 mm, the run's cost and the interface balances.
//
//   dfcouple_stone_column [--diameter 0.04 0.05 0.06] [--settlement 0.015] [--out out/stone_column] ...
//   dfcouple_stone_column --help
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "dfcouple/fdm/geometry.hpp"
#include "dfcouple/io/csv.hpp"
#include "dfcouple/scenes/stone_column.hpp"
#include "dfcouple/testing/balance.hpp"

namespace {

using namespace dfcouple;

struct Options {
    std::vector<double> diameters{0.040};
    double settlement = 0.015;
    std::string geometry = "axisymmetric";
    std::string out = "out/stone_column";
    scenes::StoneColumnSpec spec;
};

template <class G>
int run(const Options& opt, double D) {
    using clock = std::chrono::steady_clock;
    scenes::StoneColumnSpec spec = opt.spec;
    spec.column_diameter = D;
    const auto t0 = clock::now();
    scenes::StoneColumn<G> cell(spec);
    const scenes::EquilibriumResult settle = cell.install();
    const auto t1 = clock::now();
    const std::size_t discs = cell.scene().dem().body_count(), zones = cell.scene().soil().zone_count();
    std::fprintf(stderr,
                 "D = %.0f mm: %zu discs (porosity %.3f), %zu zones; installed in %zu steps (ratios DEM %.2e, clay "
                 "%.2e%s), %.1f s\n",
                 D * 1e3, discs, cell.packing().porosity, zones, settle.steps, settle.dem_ratio, settle.fdm_ratio,
                 settle.converged ? "" : ", NOT converged", std::chrono::duration<double>(t1 - t0).count());

    testing::BalanceMonitor balance;
    cell.scene().coupler().set_exchange_observer(std::ref(balance));
    const std::filesystem::path dir = std::filesystem::path(opt.out) / fmt::format("D{:.0f}", D * 1e3);
    std::filesystem::create_directories(dir);
    io::CsvWriter csv(dir / "stress_settlement.csv", {"settlement_mm", "stress_kPa", "time_s", "step"});
    csv.row({0.0, cell.column_stress() / 1e3, cell.scene().time(), 0.0});
    const double report = 0.0005;  // a row every 0.5 mm
    double next = report;
    std::vector<double> at{0.005, 0.010, 0.015};
    std::vector<double> stress_at;
    std::size_t steps = 0;
    while (cell.settlement() < opt.settlement) {
        cell.advance();
        ++steps;
        if (cell.settlement() >= next) {
            csv.row({cell.settlement() * 1e3, cell.column_stress() / 1e3, cell.scene().time(),
                     static_cast<double>(steps)});
            next += report;
            std::fprintf(stderr, "  S = %5.2f mm  stress %7.2f kPa  ratios %.2e / %.2e  %zu steps\r",
                         cell.settlement() * 1e3, cell.column_stress() / 1e3,
                         cell.scene().dem().unbalanced_force_ratio(), cell.scene().soil().unbalanced_force_ratio(),
                         steps);
        }
        while (!at.empty() && cell.settlement() >= at.front()) {
            stress_at.push_back(cell.column_stress());
            at.erase(at.begin());
        }
    }
    csv.close();
    const auto t2 = clock::now();
    const double wall = std::chrono::duration<double>(t2 - t1).count();
    std::fprintf(stderr, "\n");
    fmt::print("D = {:.0f} mm ({}): stress at S = 5, 10, 15 mm:", D * 1e3, G::name);
    for (double s : stress_at) fmt::print(" {:.1f}", s / 1e3);
    fmt::print(" kPa; loading {} steps of {:.3g} s in {:.1f} s ({:.3g} particle-steps/s, {:.3g} zone-steps/s); "
               "balances force {:.1e}, moment {:.1e}, power {:.1e}; {}\n",
               steps, cell.dt(), wall, static_cast<double>(discs * steps) / wall,
               static_cast<double>(zones * steps) / wall, balance.force, balance.moment, balance.power,
               (dir / "stress_settlement.csv").string());
    return balance.force <= 1e-12 && balance.moment <= 1e-12 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) try {
    Options opt;
    CLI::App app{"dfcouple stone column unit cell: a DEM column in FDM clay, loaded by a rigid platen"};
    app.add_option("--diameter", opt.diameters, "column diameters (m); a list runs each")->capture_default_str();
    app.add_option("--settlement", opt.settlement, "target platen settlement (m)")->capture_default_str();
    app.add_option("--geometry", opt.geometry, "axisymmetric (the unit cell) or plane (a strip)")
        ->check(CLI::IsMember({"axisymmetric", "plane"}))
        ->capture_default_str();
    app.add_option("--rate", opt.spec.rate, "platen speed (m/s)")->capture_default_str();
    app.add_option("--thickness", opt.spec.slice_thickness, "DEM slice thickness t (m)")->capture_default_str();
    app.add_option("--interface-friction", opt.spec.interface_friction, "particle-clay friction coefficient")
        ->capture_default_str();
    app.add_option("--zone-size", opt.spec.zone_size, "clay zone size (m)")->capture_default_str();
    app.add_option("--d-min", opt.spec.d_min, "smallest particle diameter (m)")->capture_default_str();
    app.add_option("--d-max", opt.spec.d_max, "largest particle diameter (m)")->capture_default_str();
    app.add_option("--seed", opt.spec.seed, "packing seed")->capture_default_str();
    app.add_option("--grain-density", opt.spec.grain_density,
                   "grain density (kg/m^3); a quasi-static answer does not depend on it")
        ->capture_default_str();
    app.add_option("--porosity", opt.spec.porosity, "installed column porosity (2D)")->capture_default_str();
    app.add_option("--out", opt.out, "output folder")->capture_default_str();
    CLI11_PARSE(app, argc, argv);
    if (!(opt.settlement > 0)) fail_input("--settlement", opt.settlement, "must be > 0");
    int rc = 0;
    for (const double D : opt.diameters) {
        scenes::StoneColumnSpec s = opt.spec;
        s.column_diameter = D;
        s.validate();  // every diameter checked before any run starts
    }
    for (const double D : opt.diameters)
        rc |= opt.geometry == "plane" ? run<fdm::PlaneStrain>(opt, D) : run<fdm::Axisymmetric>(opt, D);
    return rc;
} catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
}

// The stone column unit cell (scenes/stone_column.hpp, docs/stone-column.md): a granular
// column (DEM) in soft clay (FDM, Mohr-Coulomb), loaded by a rigid platen to a target
// settlement: the main job of the project (scripts/run.sh runs it and the figures).
//
// For each column diameter, into <out>/D<mm>/:
//   stress_settlement.csv   the history, a row every 0.25 mm: stress (Fig. 3), the
//                           unbalanced ratios and the kinetic share (quasi-static?), the
//                           contact count and largest contact force (Fig. 6), overlaps,
//                           particles escaped past the platen, the pressure cells (Fig. 5),
//                           the bonds broken so far (bonded and breakable grains)
//   edge_S<mm>.csv          the column edge's lateral displacement against depth (Fig. 4)
//   column_stress_S<mm>.csv the vertical stress in the column against depth (Fig. 5)
//   particles_S<mm>.vtp, contacts_S<mm>.vtp, zones_S<mm>.vtu   snapshots (Figs. 6, 7)
//   summary.json            wall time, steps, throughput, interface share, stresses
//   checkpoint.state        with --checkpoint-every; --restart continues from it
// at S = 0, 5, 10 and 15 mm (the snapshots: those up to the target settlement).
//
//   dfcouple_stone_column [--diameter 0.04 0.05 0.06] [--settlement 0.015] [--out out/stone_column] ...
//   dfcouple_stone_column --help
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/os.h>
#include <fmt/ranges.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "dfcouple/dem/output.hpp"
#include "dfcouple/fdm/geometry.hpp"
#include "dfcouple/fdm/output.hpp"
#include "dfcouple/io/csv.hpp"
#include "dfcouple/scenes/stone_column.hpp"
#include "dfcouple/scenes/stone_column_probes.hpp"
#include "dfcouple/scenes/stone_column_twin.hpp"
#include "dfcouple/testing/balance.hpp"

namespace {

using namespace dfcouple;
namespace fs = std::filesystem;
using clock_type = std::chrono::steady_clock;

struct Options {
    std::vector<double> diameters{0.040};
    double settlement = 0.015;
    std::string geometry = "axisymmetric";
    std::string outer = "wall";
    std::string grains = "clumps";
    double bond_strength = 0;  // N; given only with --grains breakable
    std::string out = "out/stone_column";
    double checkpoint_every = 0;  // m of settlement; 0: none
    std::string restart;
    int threads = 0;
    bool quiet = false;
    double twin_modulus = 0;  // Pa; > 0: also the FDM-only twin with an elastic column
    double twin_settlement = 0.002;
    scenes::StoneColumnSpec spec;
};

constexpr double row_every = 0.00025;  // a history row every 0.25 mm
constexpr double pc_band = 0.020;      // the pressure cells average over 20 mm of depth
// the pressure cells (the seed names PC1, PC2, PC4 without their depths): 1/8, 1/4 and
// 1/2 of the column's length below the surface, inside, at the foot of and below the
// bulging zone
constexpr double pc_depth[3] = {0.050, 0.100, 0.200};
constexpr double snapshot_at[4] = {0, 0.005, 0.010, 0.015};

const std::vector<std::string> history_columns{
    "settlement_mm", "stress_kPa",   "time_s",       "step",        "dem_ratio", "clay_ratio", "kinetic_share",
    "contacts",      "max_contact_force_N", "mean_overlap", "max_overlap", "above_platen", "top_bulge_mm",
    "pc1_kPa",       "pc2_kPa",      "pc4_kPa",      "bonds_broken"};

/// The rows of an earlier run's history up to loading step `last` (a restart keeps them).
std::vector<std::vector<double>> rows_until(const fs::path& csv, double last) {
    std::vector<std::vector<double>> rows;
    std::ifstream in(csv);
    if (!in) return rows;
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
        std::vector<double> r;
        std::stringstream ss(line);
        for (std::string cell; std::getline(ss, cell, ',');) r.push_back(std::stod(cell));
        if (r.size() == history_columns.size() && r[3] <= last) rows.push_back(r);
    }
    return rows;
}

std::string tag(double s) { return fmt::format("S{:02.0f}", s * 1e3); }

template <class G>
void write_snapshot(const scenes::StoneColumn<G>& cell, const fs::path& dir, double s) {
    const std::string t = tag(s);
    dem::write_particles_vtp(cell.scene().dem(), dir / ("particles_" + t + ".vtp"));
    dem::write_contacts_vtp(cell.scene().dem(), dir / ("contacts_" + t + ".vtp"));
    fdm::zone_vtu(cell.scene().soil()).write(dir / ("zones_" + t + ".vtu"));
    io::CsvWriter edge(dir / ("edge_" + t + ".csv"), {"depth_mm", "ur_mm"});
    for (const scenes::EdgePoint& p : scenes::edge_profile(cell)) edge.row(p.depth * 1e3, p.ur * 1e3);
    edge.close();
    io::CsvWriter col(dir / ("column_stress_" + t + ".csv"), {"depth_mm", "stress_kPa"});
    const double H = cell.spec().height;
    // bands from just below the platen (sections above it cross no contact) to the base
    const double top = std::max(0.0, -cell.platen_level());
    for (double z = top + pc_band / 2; z <= H - pc_band / 2 + 1e-12; z += 0.010)
        col.row(z * 1e3, scenes::column_stress_at(cell, z, pc_band) / 1e3);
    col.close();
}

/// The FDM-only twin (scenes/stone_column_twin.hpp) to opt.twin_settlement: twin.csv.
template <class G>
void run_twin(const Options& opt, const scenes::StoneColumnSpec& spec, const fs::path& dir) {
    const auto t0 = clock_type::now();
    scenes::StoneColumnTwin<G> twin(spec, opt.twin_modulus);
    const fdm::LoadSettlement r = twin.load(opt.twin_settlement);
    io::CsvWriter csv(dir / "twin.csv", {"settlement_mm", "stress_kPa"});
    csv.row(0.0, 0.0);
    for (const fdm::LoadPoint& p : r.curve) csv.row(p.settlement * 1e3, p.pressure / 1e3);
    csv.close();
    fmt::print("D = {:.0f} mm FDM-only twin, elastic column E = {:.3g} MPa: stress at S =", spec.column_diameter * 1e3,
               opt.twin_modulus / 1e6);
    for (double s : {0.0005, 0.001, 0.002})
        for (const fdm::LoadPoint& p : r.curve)
            if (p.settlement >= s * (1 - 1e-9)) {
                fmt::print(" {:.1f} mm: {:.1f} kPa,", s * 1e3, p.pressure / 1e3);
                break;
            }
    fmt::print(" {} steps in {:.1f} s; {}\n", r.steps, std::chrono::duration<double>(clock_type::now() - t0).count(),
               (dir / "twin.csv").string());
}

template <class G>
int run(const Options& opt, double D) {
    scenes::StoneColumnSpec spec = opt.spec;
    spec.column_diameter = D;
    const auto t0 = clock_type::now();
    scenes::StoneColumn<G> cell(spec);
    const fs::path dir = fs::path(opt.out) / fmt::format("D{:.0f}", D * 1e3);
    fs::create_directories(dir);
    const fs::path history = dir / "stress_settlement.csv", checkpoint = dir / "checkpoint.state";
    std::vector<std::vector<double>> kept;
    if (!opt.restart.empty()) {
        cell.restore(opt.restart);
        kept = rows_until(history, static_cast<double>(cell.scene().step_count() - cell.install_steps()));
        std::fprintf(stderr, "D = %.0f mm: restarted from %s at S = %.3f mm (step %zu), %zu history rows kept\n",
                     D * 1e3, opt.restart.c_str(), cell.settlement() * 1e3, cell.scene().step_count(), kept.size());
    } else {
        const scenes::EquilibriumResult settle = cell.install();
        std::fprintf(stderr,
                     "D = %.0f mm: %zu grains (porosity %.3f), %zu zones; installed in %zu DEM steps and %zu coupled "
                     "steps (ratios DEM %.2e, clay %.2e%s), %.1f s\n",
                     D * 1e3, cell.scene().dem().body_count(), cell.installed_porosity(),
                     cell.scene().soil().zone_count(), cell.dem_settle_steps(), settle.steps, settle.dem_ratio, settle.fdm_ratio,
                     settle.converged ? "" : ", NOT converged",
                     std::chrono::duration<double>(clock_type::now() - t0).count());
    }
    if (opt.twin_modulus > 0) run_twin<G>(opt, spec, dir);
    const auto t1 = clock_type::now();
    const std::size_t discs = cell.scene().dem().body_count(), zones = cell.scene().soil().zone_count();

    testing::BalanceMonitor balance;
    cell.scene().coupler().set_exchange_observer(std::ref(balance));
    CouplerPhaseTimes phases;
    cell.scene().coupler().set_phase_times(&phases);

    io::CsvWriter csv(history, history_columns);
    for (const auto& r : kept) csv.row(std::span<const double>(r));
    const auto loading_step = [&] { return cell.scene().step_count() - cell.install_steps(); };
    const auto row = [&] {
        const scenes::ColumnProbe p = scenes::probe(cell);
        std::vector<double> r{p.settlement * 1e3, p.stress / 1e3, cell.scene().time(),
                              static_cast<double>(loading_step()), p.dem_ratio, p.clay_ratio, p.kinetic_share(),
                              static_cast<double>(p.contacts), p.max_contact_force, p.mean_overlap, p.max_overlap,
                              static_cast<double>(p.above_platen), p.top_bulge * 1e3};
        for (double z : pc_depth) r.push_back(scenes::column_stress_at(cell, z, pc_band) / 1e3);
        r.push_back(static_cast<double>(cell.scene().dem().broken_bond_count()));
        csv.row(std::span<const double>(r));
        kept.push_back(r);
        return p;
    };
    // row k is written at the first step with S >= k * row_every (a restart resumes the count)
    auto k = static_cast<long>(std::lround(cell.settlement() / row_every));
    if (opt.restart.empty()) {
        row();
        write_snapshot(cell, dir, 0);
    }
    const long every = opt.checkpoint_every > 0 ? std::max(1L, std::lround(opt.checkpoint_every / row_every)) : 0;
    const std::size_t steps0 = loading_step();
    double last_print = 0;
    while (cell.settlement() < opt.settlement) {
        cell.advance();
        if (cell.settlement() < static_cast<double>(k + 1) * row_every) continue;
        ++k;
        const scenes::ColumnProbe p = row();
        for (double s : snapshot_at)
            if (s > 0 && std::lround(s / row_every) == k) write_snapshot(cell, dir, s);
        if (every > 0 && k % every == 0) cell.save(checkpoint);
        const double el = std::chrono::duration<double>(clock_type::now() - t1).count();
        if (!opt.quiet && (el - last_print >= 1 || cell.settlement() >= opt.settlement)) {
            last_print = el;
            const double done = (cell.settlement() * 1e3) / (opt.settlement * 1e3);
            const double sps = static_cast<double>(loading_step() - steps0) / el;
            std::fprintf(stderr,
                         "  S = %5.2f mm  stress %6.1f kPa  ratios %.1e / %.1e  KE share %.1e  %6.0f steps/s  "
                         "%5.1f s, %5.1f s left\n",
                         p.settlement * 1e3, p.stress / 1e3, p.dem_ratio, p.clay_ratio, p.kinetic_share(), sps, el,
                         done > 0 ? el * (1 - done) / done : 0.0);
        }
    }
    csv.close();
    const double wall = std::chrono::duration<double>(clock_type::now() - t1).count();
    const double install_wall = std::chrono::duration<double>(t1 - t0).count();
    const std::size_t steps = loading_step() - steps0;

    std::vector<double> stress_at, broken_at;  // from the rows at 5, 10, 15 mm
    for (double s : {0.005, 0.010, 0.015})
        for (const auto& r : kept)
            if (std::lround(r[0] / (row_every * 1e3)) == std::lround(s / row_every)) {
                stress_at.push_back(r[1]);
                broken_at.push_back(r.back());
                break;
            }
    const auto& grains = cell.scene().dem();
    // bonds broken by the installation: the first row's count (bonds made at a gap pull
    // their pair together at once, docs/stone-column.md)
    const double broken_install = kept.empty() ? 0.0 : kept.front().back();
    const std::size_t broken = grains.broken_bond_count(), bonds_made = grains.bond_count() + broken;
    const double share = phases.total() > 0 ? phases.interface() / phases.total() : 0;
    fmt::print("D = {:.0f} mm ({}): stress at S = 5, 10, 15 mm:", D * 1e3, G::name);
    for (double s : stress_at) fmt::print(" {:.1f}", s);
    fmt::print(" kPa; install {:.1f} s, loading {} steps of {:.3g} s in {:.1f} s ({:.3g} particle-steps/s, {:.3g} "
               "zone-steps/s, interface share {:.3f}); balances force {:.1e}, moment {:.1e}, power {:.1e}; {}\n",
               install_wall, steps, cell.dt(), wall, static_cast<double>(discs * steps) / wall,
               static_cast<double>(zones * steps) / wall, share, balance.force, balance.moment, balance.power,
               dir.string());
    if (spec.grains != scenes::GrainKind::clumps)
        fmt::print("D = {:.0f} mm: {} grains, {} bonds of strength {} N, {} broken ({} in tension, {} in shear; {} "
                   "by the installation; at S = 5, 10, 15 mm: {})\n",
                   D * 1e3, scenes::grain_kind_name(spec.grains), bonds_made,
                   scenes::StoneColumn<G>::bond_params(spec).normal_strength, broken, grains.broken_bonds_tension(),
                   grains.broken_bonds_shear(), broken_install, fmt::join(broken_at, ", "));
    auto js = fmt::output_file((dir / "summary.json").string());
    js.print("{{\"diameter_m\":{},\"geometry\":\"{}\",\"discs\":{},\"zones\":{},\"install_steps\":{},"
             "\"dem_settle_steps\":{},\"install_wall_s\":{:.3f},\"loading_steps\":{},\"loading_wall_s\":{:.3f},\"dt_s\":{},"
             "\"particle_steps_per_s\":{:.4g},\"zone_steps_per_s\":{:.4g},\"interface_share\":{:.4f},"
             "\"balance_force\":{:.3g},\"balance_moment\":{:.3g},\"balance_power\":{:.3g},\"stress_kPa_at_mm\":{{",
             D, G::name, discs, zones, cell.install_steps(), cell.dem_settle_steps(), install_wall, steps, wall, cell.dt(),
             static_cast<double>(discs * steps) / wall, static_cast<double>(zones * steps) / wall, share,
             balance.force, balance.moment, balance.power);
    for (std::size_t i = 0; i < stress_at.size(); ++i) js.print("{}\"{}\":{:.2f}", i ? "," : "", 5 * (i + 1), stress_at[i]);
    js.print("}},\"grains\":\"{}\",\"bond_strength_N\":{},\"bonds\":{},\"bonds_broken\":{},"
             "\"bonds_broken_tension\":{},\"bonds_broken_shear\":{},\"bonds_broken_at_mm\":{{\"0\":{:.0f},",
             scenes::grain_kind_name(spec.grains),
             spec.grains == scenes::GrainKind::clumps ? 0.0 : scenes::StoneColumn<G>::bond_params(spec).normal_strength,
             bonds_made, broken, grains.broken_bonds_tension(), grains.broken_bonds_shear(), broken_install);
    for (std::size_t i = 0; i < broken_at.size(); ++i) js.print("{}\"{}\":{:.0f}", i ? "," : "", 5 * (i + 1), broken_at[i]);
    js.print("}},\"spec\":{{");
    bool first = true;
    for (const auto& [name, field] : scenes::StoneColumnSpec::real_fields()) {
        js.print("{}\"{}\":{}", first ? "" : ",", name, spec.*field);
        first = false;
    }
    js.print(",\"seed\":{},\"pebbles_per_grain\":{},\"outer_boundary\":\"{}\",\"grains\":\"{}\"}}}}\n", spec.seed,
             spec.pebbles_per_grain, spec.outer_boundary == scenes::OuterBoundary::membrane ? "membrane" : "wall",
             scenes::grain_kind_name(spec.grains));
    js.close();
    return balance.force <= 1e-12 && balance.moment <= 1e-12 && balance.power <= 1e-12 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) try {
    Options opt;
    scenes::StoneColumnSpec& s = opt.spec;
    CLI::App app{"dfcouple stone column unit cell: a DEM column in FDM clay, loaded by a rigid platen "
                 "(docs/stone-column.md)"};
    app.add_option("--diameter", opt.diameters, "column diameters D (m); a list runs each")->capture_default_str();
    app.add_option("--settlement", opt.settlement, "target platen settlement (m)")->capture_default_str();
    app.add_option("--geometry", opt.geometry, "axisymmetric (the unit cell) or plane (a plane-strain strip)")
        ->check(CLI::IsMember({"axisymmetric", "plane"}))
        ->capture_default_str();
    app.add_option("--outer", opt.outer,
                   "the clay's outer boundary: wall (smooth rigid, the unit cell) or membrane (a radial pressure "
                   "--outer-pressure over the geostatic K0 gamma z, the laboratory cell)")
        ->check(CLI::IsMember({"wall", "membrane"}))
        ->capture_default_str();
    app.add_option("--outer-pressure", s.outer_pressure, "membrane: the cell pressure over the geostatic one (Pa)")
        ->capture_default_str();
    app.add_option("--rate", s.rate, "platen speed (m/s)")->capture_default_str();
    app.add_option("--thickness", s.slice_thickness, "DEM slice thickness t (m)")->capture_default_str();
    app.add_option("--interface-friction", s.interface_friction, "particle-clay friction coefficient")
        ->capture_default_str();
    app.add_option("--zone-size", s.zone_size, "clay zone size at the column edge and near the surface (m)")
        ->capture_default_str();
    app.add_option("--radial-growth", s.radial_growth, "growth of the clay zone widths outward (1: uniform)")
        ->capture_default_str();
    app.add_option("--fine-depth", s.fine_depth, "depth of uniform clay zones below the surface (m)")
        ->capture_default_str();
    app.add_option("--vertical-growth", s.vertical_growth, "growth of the clay zone heights below fine-depth")
        ->capture_default_str();
    app.add_option("--d-min", s.d_min, "smallest particle diameter (m)")->capture_default_str();
    app.add_option("--d-max", s.d_max, "largest particle diameter (m)")->capture_default_str();
    app.add_option("--seed", s.seed, "packing seed")->capture_default_str();
    app.add_option("--grain-density", s.grain_density,
                   "grain density (kg/m^3); a quasi-static answer does not depend on it")
        ->capture_default_str();
    app.add_option("--pebbles-per-grain", s.pebbles_per_grain,
                   "grains: 1 discs, 2 rigid pairs of touching discs, 3 pairs and triples (angular clumps)")
        ->capture_default_str();
    app.add_option("--grains", opt.grains,
                   "how a grain's pebbles hold together: clumps (rigid), bonded (separate discs joined by contact "
                   "bonds that never break in the run) or breakable (bonds of --bond-strength, a crushing study)")
        ->check(CLI::IsMember({"clumps", "bonded", "breakable"}))
        ->capture_default_str();
    auto* bond_strength = app.add_option(
        "--bond-strength", opt.bond_strength,
        "breakable grains: the bonds' normal (tensile) and shear strength, a force (N) per slice as the DEM's contact "
        "forces");
    app.add_option("--porosity", s.porosity, "installed column porosity (2D)")->capture_default_str();
    app.add_option("--safety", s.safety, "time step as a fraction of the coupled stable window")->capture_default_str();
    app.add_option("--substeps", s.substeps, "DEM steps per coupled step (1-64; the FDM steps once a window)")
        ->capture_default_str();
    app.add_option("--threads", opt.threads, "OpenMP threads (0: OMP_NUM_THREADS or all cores)")->capture_default_str();
    app.add_option("--out", opt.out, "output folder (one subfolder per diameter)")->capture_default_str();
    app.add_option("--checkpoint-every", opt.checkpoint_every,
                   "write <out>/D<mm>/checkpoint.state every this much settlement (m, a multiple of 0.25 mm; 0: never)")
        ->capture_default_str();
    app.add_option("--restart", opt.restart,
                   "continue from this checkpoint (one diameter; every model option as in the run that wrote it)");
    app.add_flag("--quiet", opt.quiet, "no progress lines on stderr");
    app.add_option("--twin-modulus", opt.twin_modulus,
                   "also run the FDM-only twin whose column is elastic with this Young's modulus (Pa; 0: no twin)")
        ->capture_default_str();
    app.add_option("--twin-settlement", opt.twin_settlement, "the twin's platen settlement (m)")->capture_default_str();
    CLI11_PARSE(app, argc, argv);
    s.outer_boundary = opt.outer == "membrane" ? scenes::OuterBoundary::membrane : scenes::OuterBoundary::rigid_wall;
    s.grains = opt.grains == "bonded"      ? scenes::GrainKind::bonded
               : opt.grains == "breakable" ? scenes::GrainKind::breakable
                                           : scenes::GrainKind::clumps;
    if (s.grains == scenes::GrainKind::breakable) {
        if (bond_strength->count() == 0) fail_input("--bond-strength", "(none)", "must be given with --grains breakable");
        require_positive("--bond-strength", opt.bond_strength);
        s.bond_strength = opt.bond_strength;
    } else if (bond_strength->count() > 0) {
        fail_input("--bond-strength", opt.bond_strength,
                   fmt::format("is used with --grains breakable only, not {}", opt.grains));
    }

    if (!(opt.settlement > 0)) fail_input("--settlement", opt.settlement, "must be > 0");
    if (!(opt.checkpoint_every >= 0)) fail_input("--checkpoint-every", opt.checkpoint_every, "must be >= 0");
    if (opt.threads < 0) fail_input("--threads", opt.threads, "must be >= 0");
    if (!(opt.twin_modulus >= 0)) fail_input("--twin-modulus", opt.twin_modulus, "must be >= 0");
    if (!(opt.twin_settlement > 0)) fail_input("--twin-settlement", opt.twin_settlement, "must be > 0");
    if (!opt.restart.empty()) {
        if (opt.diameters.size() != 1)
            fail_input("--restart", opt.restart, "continues one run: give the one --diameter it was written with");
        if (!fs::is_regular_file(opt.restart)) fail_input("--restart", opt.restart, "is not a file");
    }
    for (const double D : opt.diameters) {  // every diameter checked before any run starts
        scenes::StoneColumnSpec c = opt.spec;
        c.column_diameter = D;
        c.validate();
    }
    {  // the output folder must be writable before any step
        std::error_code ec;
        fs::create_directories(opt.out, ec);
        const fs::path probe = fs::path(opt.out) / ".write_test";
        std::ofstream f(probe);
        if (ec || !f) fail_input("--out", opt.out, "cannot be created or written");
        f.close();
        fs::remove(probe, ec);
    }
#ifdef _OPENMP
    if (opt.threads > 0) omp_set_num_threads(opt.threads);
#endif
    int rc = 0;
    for (const double D : opt.diameters)
        rc |= opt.geometry == "plane" ? run<fdm::PlaneStrain>(opt, D) : run<fdm::Axisymmetric>(opt, D);
    return rc;
} catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
}

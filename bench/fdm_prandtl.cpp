// bench_fdm_prandtl: speed against accuracy of the FDM domain on Prandtl's problem, a
// smooth rigid strip footing on weightless Tresca clay (q_ult = (2 + pi) c_u), the
// published set-up of ../shared/reference/continuum.md (G = 0.1 GPa, K = 0.2 GPa,
// c = 0.1 MPa, half symmetry, far side 20 m and bottom 10 m from the axis, half width
// 1 m), on graded footing grids from coarse to fine, with the physical masses and
// with mass scaling (every zone at its own critical step). One JSON line per run:
// zones (n), steps, loop_s / wall_s, q_ult and the relative error against
// (2 + pi) c_u. The footing moves a fixed fraction of the edge zone's size per step
// (the rate that keeps the response quasi-static scales with it): families "physical"
// and "mass_scaled" at 1e-4 h_edge per step (so they differ only in how the soil
// equilibrates), "mass_scaled_fast" at 4e-4 h_edge (a quarter of the steps, to show
// the error a too fast footing adds).
//
//   bench_fdm_prandtl [max zones across the half footing, default 40]
//   (meshes of 4, 6, 8, 12, 16, 24, 32, 40 zones across, up to the maximum)
//   bench_fdm_prandtl --quick [max]   (quick: up to 6 zones across unless given, the
//   families physical and mass_scaled; every line "quick": true)
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bench.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/footing.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/fdm/mohr_coulomb.hpp"

using namespace dfcouple;

namespace {

constexpr real G = 0.1e9, K = 0.2e9, c_u = 0.1e6, rho = 2000.0, edge_ratio = 4;

struct Run {
    std::size_t zones = 0, steps = 0;
    double loop_s = 0, wall_s = 0;
    real q = 0, settlement = 0, settlement_per_step = 0;
    bool plateau = false;
};

Run run(std::size_t zones_footing, bool mass_scaling, real per_edge_zone) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<real> under = fdm::graded_axis(0, 1, zones_footing, 1.0 / edge_ratio);
    const real settlement_per_step = per_edge_zone * (under[zones_footing] - under[zones_footing - 1]);
    const real nu = (3 * K - 2 * G) / (2 * (3 * K + G));
    using Soil = fdm::Domain<fdm::MohrCoulomb, fdm::PlaneStrain, fdm::LocalDamping, fdm::Mixed>;
    Soil soil(fdm::footing_grid({.footing = 1, .zones_footing = zones_footing, .fine_beyond = 0.2, .fine_depth = 0.3,
                                 .width = 20, .depth = 10, .growth = 1.15, .edge_ratio = edge_ratio}),
              {.E = 2 * G * (1 + nu), .nu = nu, .cohesion = c_u, .friction = 0, .dilation = 0}, rho);
    soil.fix("bottom", fdm::Fix::xy);
    soil.fix("left", fdm::Fix::x);
    soil.fix("right", fdm::Fix::x);
    if (mass_scaling) soil.enable_mass_scaling(1.0);
    fdm::RigidFooting footing(soil, "footing", 1.0, fdm::FootingBase::smooth);
    const auto t1 = std::chrono::steady_clock::now();
    const fdm::LoadSettlement r = fdm::load_settlement(
        footing, {.settlement_per_step = settlement_per_step, .max_settlement = 0.08, .ramp_steps = 1000,
                  .record_every = 100, .plateau_window = 0.01, .plateau_tolerance = 2e-3});
    const auto t2 = std::chrono::steady_clock::now();
    Run out;
    out.zones = soil.zone_count();
    out.steps = r.steps;
    out.loop_s = std::chrono::duration<double>(t2 - t1).count();
    out.wall_s = std::chrono::duration<double>(t2 - t0).count();
    out.q = r.limit_pressure;
    out.settlement = r.curve.back().settlement;
    out.plateau = r.plateau;
    out.settlement_per_step = settlement_per_step;
    return out;
}

}  // namespace

int main(int argc, char** argv) {
    const bool quick = bench::parse_quick(argc, argv);
    std::size_t max_nf = quick ? 6 : 40;
    if (argc > 1) {
        char* end = nullptr;
        const unsigned long v = std::strtoul(argv[1], &end, 10);
        if (end == argv[1] || *end != '\0' || v < 4) {
            std::fprintf(stderr, "bench_fdm_prandtl: max zones across '%s' must be an integer >= 4\n", argv[1]);
            return 2;
        }
        max_nf = static_cast<std::size_t>(v);
    }
    const real reference = (2 + std::numbers::pi) * c_u;
    const int threads = bench::env_threads();
    bench::note("fdm_prandtl: smooth strip footing, q_ult vs (2 + pi) c_u = {:.6g} Pa\n", reference);
    bench::note("{:>17} {:>4} {:>7} {:>8} {:>9} {:>12} {:>9} {:>8}\n", "mode", "nf", "zones", "steps", "loop_s",
                "q_ult (Pa)", "error", "plateau");
    struct Mode {
        const char* name;
        bool scaled;
        real per_edge_zone;
    };
    for (const Mode m : {Mode{"physical", false, 1e-4}, Mode{"mass_scaled", true, 1e-4},
                         Mode{"mass_scaled_fast", true, 4e-4}})
        for (const std::size_t nf : {4, 6, 8, 12, 16, 24, 32, 40}) {
            if (nf > max_nf || (quick && m.per_edge_zone != 1e-4)) break;
            const bool scaled = m.scaled;
            const Run r = run(nf, scaled, m.per_edge_zone);
            const real err = std::abs(r.q / reference - 1);
            const char* mode = m.name;
            bench::JsonLine line;
            line.add("bench", "fdm_prandtl")
                .add("code", "dfcouple")
                .add("case", fmt::format("{}_nf{}", mode, nf))
                .add("family", mode)
                .add("n", r.zones)
                .add("steps", r.steps)
                .add("threads", threads)
                .add("loop_s", r.loop_s)
                .add("wall_s", r.wall_s)
                .add("rate", static_cast<double>(r.zones) * static_cast<double>(r.steps) / r.loop_s)
                .add("error", err)
                .add("zones_footing", nf)
                .add("q_ult", r.q)
                .add("q_ref", reference)
                .add("signed_error", r.q / reference - 1)
                .add("plateau", r.plateau)
                .add("settlement", r.settlement)
                .add("mass_scaling", scaled)
                .add("settlement_per_step", r.settlement_per_step)
                .add("load1", bench::load_average());
            if (quick) line.add("quick", true);
            line.print();
            bench::note("{:>17} {:>4} {:>7} {:>8} {:>9.3f} {:>12.6g} {:>8.2f}% {:>8}\n", mode, nf, r.zones, r.steps,
                        r.loop_s, r.q, 100 * err, r.plateau ? "yes" : "NO");
        }
    return 0;
}

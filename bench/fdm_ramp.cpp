// bench_fdm_ramp: mass scaling in a path-dependent plastic problem. A flexible strip
// footing (a uniform pressure on the half width 1 m, half symmetry) on the weightless
// Tresca clay of the published footing problem (fdm::tresca_footing_soil) is loaded
// to 0.8 of its collapse pressure (2 + pi) c_u along a linear ramp of N steps, held
// to equilibrium, unloaded over N steps and held again (fdm::pressure_cycle). Yield
// starts near the edge at pi c_u (0.61 of collapse), so the soil keeps a residual
// settlement, and how much depends on the path: a load applied too fast overshoots
// (the soil's inertia) and flows plastically further than the static path. The
// elastic part of the answer does not depend on the masses; this does.
//
// Each ramp length N runs with the physical masses and with mass scaling (the same
// local damping, alpha = 0.8). error: the relative difference of the residual
// settlement from that of the longest physical-mass ramp (the static path's answer);
// the load-phase settlement is reported beside it. One scene per mesh,
// "ramp_nf<zones across>" (scripts/plot_fdm_ramp.py draws error against N).
// The grid: fdm::footing_grid with 4 or 8 zones across the half width (graded 2:1
// towards the edge), 10 m wide, 5 m deep.
//
//   bench_fdm_ramp           ramps of 1 to 100000 steps, 4 and 8 zones across
//   bench_fdm_ramp --quick   1 to 30000 steps, 4 zones across (every line "quick": true)
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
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

constexpr real load_fraction = 0.8;

struct Result {
    fdm::PressureCycle cycle;
    std::size_t zones = 0;
    double loop_s = 0, wall_s = 0;
};

Result run(std::size_t nf, bool mass_scaling, std::size_t ramp) {
    const auto t0 = std::chrono::steady_clock::now();
    using Soil = fdm::Domain<fdm::MohrCoulomb, fdm::PlaneStrain, fdm::LocalDamping, fdm::Mixed>;
    Soil soil = fdm::tresca_footing_soil<Soil>(fdm::footing_grid({.footing = 1, .zones_footing = nf,
                                                                  .fine_beyond = 0.5, .fine_depth = 0.5,
                                                                  .width = 10, .depth = 5, .growth = 1.3,
                                                                  .edge_ratio = 2}));
    if (mass_scaling) soil.enable_mass_scaling(1.0);
    const auto t1 = std::chrono::steady_clock::now();
    Result r;
    r.cycle = fdm::pressure_cycle(soil, "footing", "footing",
                                  {.pressure = load_fraction * fdm::prandtl_factor * fdm::TrescaFootingSoil{}.c,
                                   .ramp_steps = ramp,
                                   .hold_ratio = 1e-5,
                                   .hold_max_steps = 400'000});
    const auto t2 = std::chrono::steady_clock::now();
    r.zones = soil.zone_count();
    r.loop_s = std::chrono::duration<double>(t2 - t1).count();
    r.wall_s = std::chrono::duration<double>(t2 - t0).count();
    return r;
}

}  // namespace

int main(int argc, char** argv) {
    const bool quick = bench::parse_quick(argc, argv);
    if (argc > 1) {
        std::fprintf(stderr, "bench_fdm_ramp: unknown argument '%s' (usage: bench_fdm_ramp [--quick])\n", argv[1]);
        return 2;
    }
    const int threads = bench::env_threads();
    const std::vector<std::size_t> meshes = quick ? std::vector<std::size_t>{4} : std::vector<std::size_t>{4, 8};
    const std::vector<std::size_t> ramps =
        quick ? std::vector<std::size_t>{1, 100, 1000, 3000, 30000}
              : std::vector<std::size_t>{1, 3, 10, 30, 100, 300, 1000, 3000, 10000, 30000, 100000};
    for (const std::size_t nf : meshes) {
        bench::note("fdm_ramp: flexible strip to {} of (2 + pi) c_u and back, ramps of N steps, {} zones across\n",
                    load_fraction, nf);
        // the reference first: the longest physical-mass ramp
        struct Point {
            bool scaled;
            std::size_t ramp;
            Result r;
        };
        std::vector<Point> points;
        for (const bool scaled : {false, true})
            for (auto it = ramps.rbegin(); it != ramps.rend(); ++it)
                points.push_back({scaled, *it, run(nf, scaled, *it)});
        const real reference = points.front().r.cycle.residual_settlement;
        const real reference_loaded = points.front().r.cycle.loaded_settlement;
        // the static path's value estimated from the two longest physical ramps, with the
        // error taken to fall as 1/N (as it does over the longest ramps measured)
        const real n1 = static_cast<real>(points[1].ramp), n0 = static_cast<real>(points[0].ramp);
        const real static_estimate =
            (n0 * reference - n1 * points[1].r.cycle.residual_settlement) / (n0 - n1);
        bench::note("residual settlement of the longest ramp {:.5f} mm; 1/N extrapolation {:.5f} mm ({:+.2f} %)\n",
                    1e3 * reference, 1e3 * static_estimate, 100 * (reference / static_estimate - 1));
        bench::note("{:>12} {:>6} {:>8} {:>8} {:>12} {:>12} {:>9} {:>9}\n", "masses", "N", "steps", "loop_s",
                    "loaded (mm)", "residual(mm)", "error", "converged");
        for (const Point& p : points) {
            const fdm::PressureCycle& c = p.r.cycle;
            const real err = c.residual_settlement / reference - 1;
            const char* masses = p.scaled ? "mass_scaled" : "physical";
            bench::JsonLine line;
            line.add("bench", "fdm_ramp")
                .add("code", "dfcouple")
                .add("case", fmt::format("{}_nf{}_N{}", masses, nf, p.ramp))
                .add("family", masses)
                .add("scene", fmt::format("ramp_nf{}", nf))
                .add("mass_scaling", p.scaled)
                .add("ramp_steps", p.ramp)
                .add("zones_footing", nf)
                .add("n", p.r.zones)
                .add("steps", c.steps)
                .add("hold_steps", c.hold_steps)
                .add("threads", threads)
                .add("loop_s", p.r.loop_s)
                .add("wall_s", p.r.wall_s)
                .add("error", std::abs(err))
                .add("signed_error", err)
                .add("residual_settlement", c.residual_settlement)
                .add("loaded_settlement", c.loaded_settlement)
                .add("loaded_error", c.loaded_settlement / reference_loaded - 1)
                .add("reference_residual", reference)
                .add("reference_ramp", ramps.back())
                .add("static_estimate", static_estimate)
                .add("error_vs_static", c.residual_settlement / static_estimate - 1)
                .add("load_fraction", load_fraction)
                .add("converged", c.converged)
                .add("load1", bench::load_average());
            if (quick) line.add("quick", true);
            line.print();
            bench::note("{:>12} {:>6} {:>8} {:>8.2f} {:>12.4f} {:>12.4f} {:>+8.2f}% {:>9}\n", masses, p.ramp, c.steps,
                        p.r.loop_s, 1e3 * c.loaded_settlement, 1e3 * c.residual_settlement, 100 * err,
                        c.converged ? "yes" : "NO");
        }
    }
    return 0;
}

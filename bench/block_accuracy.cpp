// bench_block_accuracy: speed against accuracy of the coupled block on an elastic layer,
// the full-width block of tests/test_block_on_layer.cpp and examples/block_on_layer.cpp
// (docs/scenes.md, "The block on an elastic layer"): hexagonally packed discs between
// frictionless side walls on a plane-strain elastic layer W x H = 1 x 0.5 m (E = 10 MPa,
// nu = 0.3, rho = 2000 kg/m^3, rigid base, rollers on the sides, gravity, local damping
// on both sides), the block 0.1932 m high (11 rows of 10 mm discs), contacts kn = 1e6 N/m,
// ks = 5e5 N/m, disc-disc mu = 0.5, interface and side walls frictionless.
//
// Reference: the analytic oedometric settlement s = (q H + rho g H^2 / 2) / M, with
// q = the block's weight / W of the run's own packing and M = E (1 - nu) / ((1 + nu)
// (1 - 2 nu)): with rollers on both sides the layer is in one-dimensional compression,
// and the trapezoidal mean of the surface settlement (scenes::surface_settlement) does
// not depend on how the discrete load is spread (reciprocity), so the reference holds
// for every particle and zone size. error = |s_measured / s - 1|.
//
// Swept: disc radius r (the packing refilled to the same height), zones across the
// layer (zones_y = zones_x / 2), DEM substeps per coupled step, the split policy
// (ShapeFunctionSplit, OmegaSplit) and the equilibrium criterion (both unbalanced-force
// ratios <= tol). The criteria are stages of one run: the scene is stepped to 1e-2,
// the settlement read, then on to 1e-3, 1e-4 and 1e-5 (run_to_equilibrium checks every 10
// steps from a multiple of 10, so each stage is the run a direct call with that tol
// would make); loop_s and wall_s are cumulative, set-up included in wall_s.
// Case `<split>_r<mm>_z<zones_x>_n<substeps>_tol<tol>`, family `<split>_n<substeps>`.
// A run that fails is written with error null: "unstable": true for an instability_error,
// "refused": true when a domain's stable-step guard refuses the scene's step (an
// input_error from dem::Domain: with small discs the coupled window, estimated before
// the contacts form, can exceed the discs' own limit at the first contact), the message
// in "failure"; "converged": false when max_steps pass first.
//
// Full sweep: r in {20, 10, 5} mm, 10, 20, 40 zones across, substeps 1, 2, 4, both
// splits, except r = 5 mm on 40 zones or with 4 substeps (the dearest settings).
// Usage: bench_block_accuracy [--quick]   (quick: r in {20, 10} mm, 10 and 20 zones
// across, substeps 1 and 4; every line "quick": true)
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "bench.hpp"
#include "dfcouple/dfcouple.hpp"
#include "dfcouple/scenes/block_on_layer.hpp"
#include "dfcouple/scenes/block_parts.hpp"
#include "dfcouple/scenes/scene.hpp"

using namespace dfcouple;
namespace bench = dfcouple::bench;

namespace {

using Grains = dem::Domain<LinearContact, dem::LocalDamping>;
using Soil = fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::LocalDamping>;

constexpr const char* bench_name = "block_accuracy";
constexpr double g = 9.81, rho_soil = 2000, rho_grain = 2650;
constexpr double width = 1.0, depth = 0.5;
// the test's block: 11 rows of 10 mm discs, 10 sqrt(3) r + 2 r high
const double block_height = 10 * std::sqrt(3.0) * 0.01 + 2 * 0.01;
const fdm::Elastic::params clay{.E = 10e6, .nu = 0.3};
const LinearContact::params law{.kn = 1e6, .ks = 5e5, .mu = 0.5, .damping = 0};
constexpr std::size_t max_steps = 400000;

struct Setting {
    double r = 0.01;
    std::size_t zones_x = 20;
    int substeps = 1;
};

template <class Split>
void run_setting(const char* split_name, const Setting& s, const std::vector<double>& tols) {
    const bench::Timer wall;
    const scenes::LayerSpec layer{.width = width, .depth = depth, .zones_x = s.zones_x, .zones_y = s.zones_x / 2};
    dem::DomainOptions o;
    o.gravity = Vec2(0, -g);
    o.energy_accounts = false;
    Grains grains(law, o, dem::LocalDamping{0.7});
    (void)scenes::add_side_walls(grains, layer, 0.3);
    for (const Vec2& x : scenes::hex_pack(Vec2(0, 0), Vec2(width, block_height), s.r)) grains.add_disc(x, s.r, rho_grain);
    double weight = 0;
    for (std::size_t b = 0; b < grains.body_count(); ++b) weight += grains.mass(b) * g;
    const std::size_t discs = grains.body_count();
    const double M = scenes::oedometric_modulus(clay.E, clay.nu);
    const double expected = scenes::oedometric_settlement(weight / width, depth, M, rho_soil, g);

    using Scene = scenes::Scene<Grains, Soil, Split, PlaneSlice>;
    Scene scene(scenes::make_layer<Soil>(layer, clay, rho_soil), std::move(grains), PlaneSlice{}, Split{},
                scenes::SceneOptions{.coupler = CouplerOptions{.substeps = s.substeps}});
    const scenes::EdgeWalls& top = scene.couple("top", law, scenes::ParticleSide::right_of_edges(), {.friction = 0.0});

    double loop_s = 0;
    std::size_t steps = 0;
    bool unstable = false, refused = false, converged = true;
    std::string failure;
    for (const double tol : tols) {
        scenes::EquilibriumResult eq;
        if (!unstable && !refused && converged) {
            const bench::Timer loop;
            try {
                eq = scene.run_to_equilibrium({.ratio = tol, .max_steps = max_steps - steps});
                converged = eq.converged;
            } catch (const instability_error& e) {
                unstable = true;
                failure = e.what();
            } catch (const input_error& e) {
                refused = true;
                failure = e.what();
            }
            loop_s += loop.seconds();
            steps = scene.step_count();
            if (!failure.empty())
                bench::note("  {} r {} zones {} n {}: {}\n", split_name, s.r, s.zones_x, s.substeps, failure);
        }
        const bool ok = !unstable && !refused && converged;
        const double settlement = ok ? scenes::surface_settlement(scene.soil(), top.nodes) : bench::no_error;
        const std::string family = fmt::format("{}_n{}", split_name, s.substeps);
        bench::Record rec{.bench = bench_name,
                          .case_name = fmt::format("{}_r{:g}_z{}_tol{:g}", family, 1e3 * s.r, s.zones_x, tol),
                          .family = family,
                          .n = static_cast<std::int64_t>(discs + s.zones_x * layer.zones_y),
                          .steps = static_cast<std::int64_t>(steps),
                          .threads = bench::env_threads(),
                          .loop_s = loop_s,
                          .wall_s = wall.seconds(),
                          .error = ok ? std::abs(settlement / expected - 1) : bench::no_error};
        bench::record(rec)
            .add("split", split_name)
            .add("radius", s.r)
            .add("discs", discs)
            .add("zones_x", s.zones_x)
            .add("zones_y", layer.zones_y)
            .add("zones", s.zones_x * layer.zones_y)
            .add("substeps", s.substeps)
            .add("tol", tol)
            .add("settlement", settlement)
            .add("reference", expected)
            .add("reference_kind", "analytic (q H + rho g H^2 / 2) / M")
            .add("signed_error", ok ? settlement / expected - 1 : bench::no_error)
            .add("dem_ratio", eq.dem_ratio)
            .add("fdm_ratio", eq.fdm_ratio)
            .add("converged", converged)
            .add("unstable", unstable)
            .add("refused", refused)
            .add("failure", failure)
            .add("load1", bench::load_average())
            .print();
        bench::note("{:<14} {:>5g} {:>4} {:>3} {:>8g} {:>6} {:>8} {:>10.3e} {:>9.3f}{}\n", split_name, 1e3 * s.r,
                    s.zones_x, s.substeps, tol, discs, steps, rec.error, loop_s,
                    unstable ? "  unstable" : refused ? "  refused" : (converged ? "" : "  not converged"));
    }
}

}  // namespace

int main(int argc, char** argv) try {
    const bench::Timer total;
    const bool quick = bench::parse_quick_only(argc, argv, "bench_block_accuracy");
    const std::vector<double> radii = quick ? std::vector<double>{0.02, 0.01} : std::vector<double>{0.02, 0.01, 0.005};
    const std::vector<std::size_t> zones =
        quick ? std::vector<std::size_t>{10, 20} : std::vector<std::size_t>{10, 20, 40};
    const std::vector<int> substeps = quick ? std::vector<int>{1, 4} : std::vector<int>{1, 2, 4};
    const std::vector<double> tols{1e-2, 1e-3, 1e-4, 1e-5};
    bench::note("bench_block_accuracy: full-width block on an oedometric layer, settlement against "
                "(q H + rho g H^2 / 2) / M\n");
    bench::note("{:<14} {:>5} {:>4} {:>3} {:>8} {:>6} {:>8} {:>10} {:>9}\n", "split", "r mm", "zx", "n", "tol", "discs",
                "steps", "error", "loop_s");
    for (const double r : radii)
        for (const std::size_t z : zones)
            for (const int n : substeps) {
                // the 5 mm block (2189 discs) costs 10-60 s a setting: its two cheapest meshes and
                // substeps only, so that the full sweep stays within a few minutes
                if (r < 0.0075 && (z > 20 || n > 2)) continue;
                const Setting s{.r = r, .zones_x = z, .substeps = n};
                run_setting<ShapeFunctionSplit>("shape", s, tols);
                run_setting<OmegaSplit>("omega", s, tols);
            }
    bench::note("bench_block_accuracy: done in {:.1f} s\n", total.seconds());
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_block_accuracy: %s\n", e.what());
    return 1;
}

// Coupled-step benchmark: the granular block of tests/test_granular_block.cpp at size
// (scenes/granular_block.hpp): 10 175 bonded discs (r = 1 cm, 51 rows, 4 m wide, on the
// middle fifth) on a plane-strain elastic layer of 200 x 50 zones (20 m x 5 m, 0.1 m
// zones, rigid base, rollers on the sides, gravity, local damping on both sides), for
// 1 and 2 OpenMP threads (omp_set_num_threads; a build without OpenMP runs 1 only).
//
// Each thread count builds a fresh scene (the layer in its geostatic K0 state, so that
// it does not first sag under its own weight), settles it for some hundred coupled steps
// (the block lands and loads the interface, the neighbour lists are built), then times, in `rounds` interleaved
// rounds (machine speed drifts, so each round has all three and the medians are taken):
//   coupled  `steps` coupled steps at one fixed dt (Coupler::step via scenes::Scene),
//            with the coupler's phase account on (Coupler::set_phase_times: wall-clock
//            laps inside step(), so the interface work is measured where it runs, on
//            the live state, not replayed);
//   dem      a copy of the scene's DEM, as it is after the coupled block, stepped alone
//            `steps` times: compute_forces + integrate at the same dt, the walls fixed
//            where the last coupled step put them;
//   fdm      a copy of the scene's FDM stepped alone `steps` times at the same dt (its
//            coupling forces stay those of the last coupled step: the same work per step).
// The copies hold the same bodies, contacts, bonds and zones as the coupled run at that
// moment; the scene itself is only ever stepped coupled, so its block stays at rest on
// the layer (stepping the scene's own domains apart would let the layer move under
// walls the DEM does not see move, and the block would bounce).
//
// One JSON line per thread count (bench.hpp's fields; n = discs + zones, so rate is
// particle-steps + zone-steps per second of the coupled loop):
//   coupled_step_s, dem_alone_step_s, fdm_alone_step_s  medians over the rounds (s/step)
//   overhead_ratio   coupled_step_s / (dem_alone_step_s + fdm_alone_step_s), target <= 1.10
//   *_cpu_step_s, overhead_ratio_cpu  the same in processor time (std::clock, all threads):
//                    on a shared machine wall-clock time includes waiting for a core
//   interface_share  (apply_kinematics + accumulate_loads + setting the coupling forces)
//                    / the coupled step, from the phase account; target <= 0.05 (the
//                    edge-wall builder runs once at set-up and is not in it)
//   stable_share     the coupler's stable-step estimate per step / the coupled step
//   discrete_share, continuum_share  the domains' own work inside the coupled step
//   loop_s           all coupled timed steps; wall_s the whole case, set-up included
//   received_over_weight  vertical load the layer received / the block's weight
//
// Usage: bench_coupled_block [--quick|quick] [threads]   (quick: shorter settle, fewer
// steps and rounds, every line "quick": true; threads: that thread count alone instead
// of 1 and 2)
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "bench.hpp"
#include "dfcouple/couple/coupler.hpp"
#include "dfcouple/dem/damping.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/fdm/boundary.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/scenes/block_on_layer.hpp"
#include "dfcouple/scenes/granular_block.hpp"
#include "dfcouple/scenes/scene.hpp"

using namespace dfcouple;
namespace bench = dfcouple::bench;

namespace {

constexpr const char* bench_name = "coupled_block";

using Grains = dem::Domain<LinearContact, dem::LocalDamping>;
using Soil = fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::LocalDamping>;
using BlockScene = scenes::Scene<Grains, Soil>;

constexpr double g = 9.81;
const scenes::LayerSpec layer{.x0 = 0, .width = 20, .depth = 5, .zones_x = 200, .zones_y = 50, .gravity = g};
const fdm::Elastic::params soil_material{.E = 50e6, .nu = 0.3};
constexpr double rho_soil = 2000;
const LinearContact::params law{.kn = 5e7, .ks = 2.5e7, .mu = 0.5, .damping = 0};
const scenes::GranularBlockSpec block{.x0 = 8, .width = 4, .height = 0.89, .base = 0, .radius = 0.01,
                                      .density = 2650, .bond = {.normal_strength = 1e5, .shear_strength = 1e5}};

struct Plan {
    const char* name = "full";
    std::int64_t settle = 0, steps = 0;
    int rounds = 0;
};

void run_case(int threads, const Plan& plan) {
#ifdef _OPENMP
    omp_set_num_threads(threads);
#endif
    const bench::Timer wall;
    dem::DomainOptions o;
    o.gravity = Vec2(0, -g);
    o.energy_accounts = false;
    Soil layer_soil = scenes::make_layer<Soil>(layer, soil_material, rho_soil);
    // the layer starts in its geostatic (K0, oedometric) state, so the block lands at once
    layer_soil.initialize_stress(fdm::geostatic_stress(rho_soil * g, 0, soil_material.nu / (1 - soil_material.nu)));
    BlockScene scene(std::move(layer_soil), Grains(law, o, dem::LocalDamping{0.7}));
    const scenes::GranularBlock blk = scenes::add_granular_block(scene.dem(), block);
    (void)scene.couple("top", law, scenes::ParticleSide::right_of_edges());
    scene.dem().compute_forces();  // the bonded packing's stiffness sums before the first default_dt()
    const std::size_t discs = scene.dem().body_count(), zones = scene.soil().zone_count();

    // settle at the default step, then one fixed dt for every timed block
    for (std::int64_t s = 0; s < plan.settle; ++s) scene.step();
    const double dt = scene.default_dt();

    Grains& dem = scene.dem();
    Soil& soil = scene.soil();
    CouplerPhaseTimes phases;
    const bench::InterleavedTimes times = bench::interleave(
        plan.rounds, plan.steps,
        [&](std::int64_t n) {
            scene.coupler().set_phase_times(&phases);
            for (std::int64_t s = 0; s < n; ++s) scene.step(dt);
            scene.coupler().set_phase_times(nullptr);
        },
        // the domains alone, on copies of their present state (the scene's own run
        // goes on undisturbed: stepping the scene's domains apart would let the layer
        // move under walls that the DEM does not see move, and the block would bounce)
        [&](std::int64_t n) {
            Grains d = dem;
            for (std::int64_t s = 0; s < n; ++s) {
                d.compute_forces();
                d.integrate(dt);
            }
            bench::do_not_optimize(d.unbalanced_force_ratio());
        },
        [&](std::int64_t n) {
            Soil f = soil;
            for (std::int64_t s = 0; s < n; ++s) f.step(dt);
            bench::do_not_optimize(f.unbalanced_force_ratio());
        });
    const double loop_s = times.coupled_total_s;
    // the run ends on a coupled step, so the last exchange is the current load
    scene.step(dt);
    const ExchangeRecord& rec = scene.coupler().last_exchange();
    const double received = -rec.continuum_impulse.y() / rec.dt;
    const double weight = blk.mass * g;

    const double c = bench::median(times.coupled), d = bench::median(times.discrete), f = bench::median(times.continuum);
    const double total = phases.total();
    const char* wait_policy = std::getenv("OMP_WAIT_POLICY");
    // a quick run is its own family, so that its lines never mix with a full run's
    const std::string family = std::string(plan.name) == "full" ? "granular_block" : "granular_block_quick";
    const std::int64_t timed = static_cast<std::int64_t>(plan.rounds) * plan.steps;
    const bench::Record rec_line{.bench = bench_name,
                                 .case_name = fmt::format("{}_t{}", family, threads),
                                 .family = family,
                                 .n = static_cast<std::int64_t>(discs + zones),
                                 .steps = timed,
                                 .threads = threads,
                                 .loop_s = loop_s,
                                 .wall_s = wall.seconds()};
    bench::JsonLine j = bench::record(rec_line);
    j.add("discs", discs)
        .add("zones", zones)
        .add("bonds", dem.bond_count())
        .add("broken_bonds", dem.broken_bond_count())
        .add("interface_walls", scene.interface().elements().size())
        .add("wall_contacts", dem.wall_contact_count())
        .add("plan", plan.name)
        .add("rounds", plan.rounds)
        .add("steps_per_round", plan.steps)
        .add("settle_steps", plan.settle)
        .add("dt", dt);
    bench::add_overhead(j, times)
        .add("interface_share", phases.interface() / total)
        .add("stable_share", phases.stable_step / total)
        .add("discrete_share", phases.discrete / total)
        .add("continuum_share", phases.continuum / total)
        .add("interface_step_s", phases.interface() / static_cast<double>(phases.steps))
        .add("kinematics_step_s", phases.kinematics / static_cast<double>(phases.steps))
        .add("loads_step_s", phases.loads / static_cast<double>(phases.steps))
        .add("coupling_step_s", phases.coupling / static_cast<double>(phases.steps))
        .add("stable_step_s", phases.stable_step / static_cast<double>(phases.steps))
        .add("coupled_step_min_s", *std::min_element(times.coupled.begin(), times.coupled.end()))
        .add("coupled_step_max_s", *std::max_element(times.coupled.begin(), times.coupled.end()))
        .add("received_over_weight", received / weight)
        .add("dem_ratio", dem.unbalanced_force_ratio())
        .add("omp_wait_policy", wait_policy ? wait_policy : "default")
        .add("load1", bench::load_average());
    j.print();
    bench::note("coupled_block threads {}: {} discs, {} zones; coupled {:.4g} ms/step, DEM alone {:.4g} + FDM alone "
                "{:.4g} ms/step, overhead ratio {:.4f} (processor time {:.4f}); interface share {:.4f}, stable-step "
                "share {:.4f}; received / weight {:.6f}\n",
                threads, discs, zones, 1e3 * c, 1e3 * d, 1e3 * f, c / (d + f),
                times.overhead_ratio_cpu(), phases.interface() / total,
                phases.stable_step / total, received / weight);
}

}  // namespace

int main(int argc, char** argv) try {
    bool quick = bench::parse_quick(argc, argv);
    int only = 0;  // a thread count given on the command line: run that one alone
    for (int a = 1; a < argc; ++a) {
        const std::string arg = argv[a];
        if (arg == "quick") {  // the older spelling of --quick
            quick = bench::quick_flag() = true;
        } else if (const int t = std::atoi(arg.c_str()); t > 0) {
            only = t;
        } else {
            std::fprintf(stderr, "bench_coupled_block: unknown argument '%s' (usage: [--quick] [threads])\n", argv[a]);
            return 2;
        }
    }
    const Plan plan = quick ? Plan{.name = "quick", .settle = 300, .steps = 20, .rounds = 3}
                            : Plan{.name = "full", .settle = 1500, .steps = 200, .rounds = 7};
#ifdef _OPENMP
    const std::vector<int> thread_counts = only > 0 ? std::vector<int>{only} : std::vector<int>{1, 2};
#else
    const std::vector<int> thread_counts{1};
    bench::note("built without OpenMP: 1 thread only\n");
#endif
    for (const int th : thread_counts) run_case(th, plan);
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_coupled_block: %s\n", e.what());
    return 1;
}

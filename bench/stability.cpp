// Where the methods fail, charted: for each scene the largest step that stays stable,
// measured by bisection with every stable-step check off, against the step the code
// predicts; and volumetric locking of the plain discretization near nu = 0.5.
//
//   dem_discs   a dense pile of polydisperse discs (dem::pack_by_expansion, porosity 0.2)
//               in a box under gravity, LinearContact without dashpot, no damping:
//               predicted = dem::Domain::critical_dt() after the first force pass;
//   dem_clumps  the same packing with touching discs grouped into rigid clumps of up to 3
//               pebbles (dem::add_grouped_discs);
//   fdm_layer   an elastic layer (20 x 10 square zones, fixed base, rollers), from random
//               nodal velocities, no damping, nu = 0.3 and the near-incompressible clay
//               nu = 0.45, 0.49, 0.499: predicted = fdm::Domain::critical_dt();
//   coupled_block        the full-width block of discs on a layer of coarse zones (the
//                        scene of bench/minimal_set.cpp, small);
//   coupled_light_nodes  a block of 1 cm discs on small (2.5 mm), light surface zones (the
//                        interface term of couple/stable_step.hpp rules);
//               both with local damping on both sides (the scenes as they are run):
//               predicted = the coupled window (smallest over a reference run at half of
//               it), with and without the interface term omega_I^2 (two lines per scene);
//   locking     the Lame quarter ring (inner radius a = 1, outer b = 2, internal pressure
//               p = 100 kPa, plane strain, 8 x 6 zones) solved with mass scaling: u_r(a)
//               against the closed form (1 + nu) p a^2 ((1 - 2 nu) a + b^2 / a) / (E (b^2 -
//               a^2)), mixed (fdm::Mixed) against plain (fdm::ConstantStrain), nu from 0.3 to
//               0.4999.
//
// Stable over N steps: no runaway stop (instability_error) and the kinetic energy stays
// below 1e3 times the largest of a reference run at half the predicted step (the DEM and
// coupled scenes, whose motion is their own settling) or 1e4 times its start (the FDM
// layer, set moving at random). Bisection from [0.5, 4] x predicted, 8 halvings (0.5 %).
//
// One JSON line per point (docs/bench.md): family = scene, case = <scene>_<variant>, n =
// bodies or zones, steps = N of each trial, loop_s = the trials' stepping time, and
//   dt_predicted, dt_measured (the largest stable step found), ratio = measured /
//   predicted (> 1: the prediction is safe), interface_term (coupled lines), nu (FDM);
//   locking lines: nu, discretization, u_ratio = u_r(a) / closed form, error = |u_ratio - 1|.
//
// Usage: bench_stability [--quick]   (quick: shorter trials, fewer halvings; < 60 s)
// It owns its scenes and measurements; it touches the library only through its public API
// and writes only to stdout (JSON lines) and stderr (a table).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "bench.hpp"
#include "dfcouple/couple/coupler.hpp"
#include "dfcouple/couple/stable_step.hpp"
#include "dfcouple/dem/damping.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/dem/grouping.hpp"
#include "dfcouple/dem/packing.hpp"
#include "dfcouple/fdm/discretization.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/scenes/block_on_layer.hpp"
#include "dfcouple/scenes/block_parts.hpp"
#include "dfcouple/scenes/scene.hpp"

using namespace dfcouple;
namespace bench = dfcouple::bench;

namespace {

constexpr const char* bench_name = "stability";
constexpr double g = 9.81;

struct Plan {
    bool quick = false;
    std::int64_t dem_steps = 3000, fdm_steps = 2000, coupled_steps = 3000;
    int halvings = 8;
};

/// The largest factor f in [lo, hi] for which stable(f) holds, by bisection (stable(lo)
/// is checked, and hi must be unstable; else hi is returned with found = false).
struct Threshold {
    double factor = 0;
    bool bracketed = true;
    double loop_s = 0;
};

Threshold bisect(const std::function<bool(double)>& stable, int halvings, double lo = 0.5, double hi = 4) {
    Threshold t;
    const bench::Timer timer;
    if (!stable(lo)) {
        t.factor = 0;  // unstable already at half the prediction
    } else if (stable(hi)) {
        t.factor = hi;
        t.bracketed = false;
    } else {
        for (int k = 0; k < halvings; ++k) {
            const double mid = 0.5 * (lo + hi);
            (stable(mid) ? lo : hi) = mid;
        }
        t.factor = lo;
    }
    t.loop_s = timer.seconds();
    return t;
}

void print_point(const std::string& family, const std::string& variant, std::int64_t n, std::int64_t steps,
                 double dt_pred, const Threshold& t, const std::function<void(bench::JsonLine&)>& extra) {
    const bench::Record rec{.bench = bench_name,
                            .case_name = fmt::format("{}_{}", family, variant),
                            .family = family,
                            .n = n,
                            .steps = steps,
                            .threads = bench::env_threads(),
                            .loop_s = t.loop_s,
                            .wall_s = t.loop_s};
    bench::JsonLine j = bench::record(rec);
    j.add("variant", variant)
        .add("dt_predicted", dt_pred)
        .add("dt_measured", t.factor * dt_pred)
        .add("ratio", t.factor)
        .add("bracketed", t.bracketed);
    extra(j);
    j.print();
    bench::note("{:22s} {:14s} n = {:6d}: predicted {:.4e} s, measured {:.4e} s, ratio {:.3f}{} ({:.1f} s)\n", family,
                variant, n, dt_pred, t.factor * dt_pred, t.factor, t.bracketed ? "" : " (not bracketed)", t.loop_s);
}

// ------------------------------------------------------------------ DEM piles

using Pile = dem::Domain<LinearContact, dem::NoDamping>;
const LinearContact::params pile_law{.kn = 1e6, .ks = 5e5, .mu = 0.5, .damping = 0};

/// The pile's domain: the box's floor and sides, the discs (or clumps of up to 3), its
/// first force pass done (the stiffness sums of critical_dt()), every step check off.
Pile make_pile(const dem::Packing& p, double width, bool clumps) {
    dem::DomainOptions o;
    o.gravity = Vec2(0, -g);
    o.energy_accounts = false;
    o.check_stable_step = false;
    Pile d(pile_law, o);
    d.add_wall(Vec2(-0.01, 0), Vec2(width + 0.01, 0));
    d.add_wall(Vec2(0, 0), Vec2(0, 2 * width));
    d.add_wall(Vec2(width, 0), Vec2(width, 2 * width));
    if (clumps)
        (void)dem::add_grouped_discs(d, p.centres, p.radii, 3, 2650.0);
    else
        dem::add_packing(d, p, 2650.0);
    d.compute_forces();
    return d;
}

/// The largest kinetic energy over `steps` steps of dt from `d` (a copy), or +inf when a
/// runaway stop came or the energy passed `limit`.
double max_kinetic(Pile d, double dt, std::int64_t steps, double limit) {
    double e = 0;
    try {
        for (std::int64_t k = 0; k < steps; ++k) {
            d.step(dt);
            if (k % 10 == 0) e = std::max(e, d.kinetic_energy());
            if (e > limit) return std::numeric_limits<double>::infinity();
        }
    } catch (const instability_error&) {
        return std::numeric_limits<double>::infinity();
    }
    return e;
}

void dem_piles(const Plan& plan) {
    const double width = 0.2;
    dem::PackingSpec spec{.polygon = {Vec2(0, 0), Vec2(width, 0), Vec2(width, 0.1), Vec2(0, 0.1)},
                          .count = plan.quick ? 200u : 400u,
                          .rmin = plan.quick ? 0.0032 : 0.0024,
                          .rmax = plan.quick ? 0.0048 : 0.0036,
                          .radii = {},
                          .seed = 7};
    const dem::Packing packed = dem::pack_by_expansion(spec, 0.2);
    for (const bool clumps : {false, true}) {
        const Pile proto = make_pile(packed, width, clumps);
        const double pred = proto.critical_dt();
        // the reference: half the prediction; its energy is the pile's settling
        double mass = 0;
        for (std::size_t b = 0; b < proto.body_count(); ++b) mass += proto.mass(b);
        const double floor = 1e-9 * mass * g * spec.rmax;  // a pile that does not move at all
        const double ref = max_kinetic(proto, 0.5 * pred, plan.dem_steps, std::numeric_limits<double>::infinity());
        const double limit = 1e3 * std::max(ref, floor);
        const Threshold t = bisect(
            [&](double f) { return std::isfinite(max_kinetic(proto, f * pred, plan.dem_steps, limit)); }, plan.halvings);
        print_point(clumps ? "dem_clumps" : "dem_discs", "critical_dt", static_cast<std::int64_t>(proto.body_count()),
                    plan.dem_steps, pred, t, [&](bench::JsonLine& x) {
                        x.add("bodies", proto.body_count())
                            .add("pebbles", proto.pebble_count())
                            .add("contacts", proto.contact_count())
                            .add("wall_contacts", proto.wall_contact_count())
                            .add("quick", plan.quick);
                    });
    }
}

// ------------------------------------------------------------------ FDM layer

template <class Soil>
Soil fdm_layer(double nu) {
    const scenes::LayerSpec layer{.width = 1.0, .depth = 0.5, .zones_x = 20, .zones_y = 10, .gravity = 0};
    Soil d(scenes::layer_mesh(layer), {.E = 10e6, .nu = nu}, 2000.0);
    scenes::support_layer(d, layer);
    d.set_check_stable_step(false);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1, 1);
    for (std::size_t i = 0; i < d.node_count(); ++i) d.set_node_velocity(i, Vec2(1e-6 * u(rng), 1e-6 * u(rng)));
    return d;
}

template <class Soil>
bool fdm_stable(const Soil& proto, double dt, std::int64_t steps) {
    Soil d = proto;
    const double e0 = d.kinetic_energy();
    try {
        for (std::int64_t k = 0; k < steps; ++k) {
            d.step(dt);
            if (d.kinetic_energy() > 1e4 * e0) return false;
        }
    } catch (const instability_error&) {
        return false;
    }
    return true;
}

void fdm_layers(const Plan& plan) {
    using Soil = fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::NoDamping>;
    for (const double nu : {0.3, 0.45, 0.49, 0.499}) {
        const Soil proto = fdm_layer<Soil>(nu);
        const double pred = proto.critical_dt();
        const Threshold t =
            bisect([&](double f) { return fdm_stable(proto, f * pred, plan.fdm_steps); }, plan.halvings);
        print_point(nu == 0.3 ? "fdm_layer" : "fdm_incompressible", fmt::format("nu{}", nu),
                    static_cast<std::int64_t>(proto.zone_count()), plan.fdm_steps, pred, t, [&](bench::JsonLine& x) {
                        x.add("nu", nu).add("p_wave_speed", proto.p_wave_speed()).add("quick", plan.quick);
                    });
    }
}

// ------------------------------------------------------------------ coupled block

using Grains = dem::Domain<LinearContact, dem::LocalDamping>;
using Soil = fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::LocalDamping>;
using Block = scenes::Scene<Grains, Soil>;

struct CoupledSpec {
    const char* name;
    double width, depth;
    std::vector<double> xs, ys;  ///< the layer's node lines
    double block_x0, block_width, block_height, radius;
    LinearContact::params law;
    double rho_soil = 2000;
};

/// Node lines from a to b, zones of about h (at least one), appended to xs.
std::vector<double> axis(double a, double b, double h, std::vector<double> xs = {}) {
    const auto n = static_cast<std::size_t>(std::max(1.0, std::round((b - a) / h)));
    if (xs.empty()) xs.push_back(a);
    for (std::size_t k = 1; k <= n; ++k) xs.push_back(k == n ? b : a + (b - a) * static_cast<double>(k) / n);
    return xs;
}

Block make_block(const CoupledSpec& s, bool checks) {
    Soil soil(fdm::rectangle_grid(s.xs, s.ys), {.E = 1e6, .nu = 0.3}, s.rho_soil);
    scenes::support_layer(soil, {.x0 = 0, .width = s.width, .depth = s.depth, .gravity = g});
    soil.set_check_stable_step(checks);
    dem::DomainOptions o;
    o.gravity = Vec2(0, -g);
    o.energy_accounts = false;
    o.check_stable_step = checks;
    Grains grains(s.law, o, dem::LocalDamping{0.7});
    // discs sunk 1 micron into the surface: the contacts (and the interface term) from the first step
    for (const Vec2& x : scenes::hex_pack(Vec2(s.block_x0, -1e-6), Vec2(s.block_x0 + s.block_width, s.block_height),
                                          s.radius))
        grains.add_disc(x, s.radius, 2650.0);
    Block b(std::move(soil), std::move(grains), PlaneSlice{}, ShapeFunctionSplit{},
            {.coupler = {.substeps = 1, .check_stable_step = checks}});
    (void)b.couple("top", s.law, scenes::ParticleSide::right_of_edges(), {.friction = 0.5});
    return b;
}

double coupled_kinetic(const Block& b) {
    return b.dem().kinetic_energy() + b.soil().kinetic_energy();
}

/// The largest kinetic energy over `steps` coupled steps of dt, +inf past `limit` or at a stop.
double block_max_kinetic(const CoupledSpec& s, double dt, std::int64_t steps, double limit,
                         CoupledStableStep* worst = nullptr) {
    Block b = make_block(s, false);
    double e = 0;
    try {
        for (std::int64_t k = 0; k < steps; ++k) {
            b.step(dt);
            if (worst && b.coupler().last_exchange().stable.window < worst->window)
                *worst = b.coupler().last_exchange().stable;
            if (k % 10 == 0) e = std::max(e, coupled_kinetic(b));
            if (e > limit) return std::numeric_limits<double>::infinity();
        }
    } catch (const instability_error&) {
        return std::numeric_limits<double>::infinity();
    }
    return e;
}

void coupled_blocks(const Plan& plan) {
    std::vector<CoupledSpec> specs;
    {
        CoupledSpec s{.name = "coupled_block", .width = 0.5, .depth = 0.25, .xs = {}, .ys = {}, .block_x0 = 0.1,
                      .block_width = 0.3, .block_height = 0.06, .radius = 0.005,
                      .law = {.kn = 1e6, .ks = 5e5, .mu = 0.5, .damping = 0}};
        s.xs = axis(0, s.width, 0.025);
        s.ys = axis(-s.depth, 0, 0.025);
        specs.push_back(s);
    }
    {
        // the scene of tests/test_scene_failures.cpp's threshold made lighter still: 2.5 mm
        // zones of a 1000 kg/m^3 soil under a block of 1 cm discs with stiff contacts (the
        // light surface nodes carry the wall stiffness: omega_I^2 is 10 x omega_C^2 + omega_D^2)
        CoupledSpec s{.name = "coupled_light_nodes", .width = 0.6, .depth = 0.3, .xs = {}, .ys = {}, .block_x0 = 0.2,
                      .block_width = 0.2, .block_height = 0.1, .radius = 0.01,
                      .law = {.kn = 1e8, .ks = 5e7, .mu = 0.5, .damping = 0}, .rho_soil = 1000};
        const double fine = 0.0025, coarse = 0.025, x0 = 0.2, x1 = 0.4;
        s.xs = axis(0, x0 - 2 * fine, coarse);
        s.xs = axis(x0 - 2 * fine, x1 + 2 * fine, fine, s.xs);
        s.xs = axis(x1 + 2 * fine, s.width, coarse, s.xs);
        s.ys = axis(-s.depth, -0.02, coarse);
        s.ys = axis(-0.02, 0, fine, s.ys);
        specs.push_back(s);
    }
    for (const CoupledSpec& s : specs) {
        Block b0 = make_block(s, true);
        const CoupledStableStep start = b0.stable_step();
        // the reference at half the starting window: its smallest window is the prediction
        CoupledStableStep worst = start;
        const double ref = block_max_kinetic(s, 0.5 * start.window, plan.coupled_steps,
                                             std::numeric_limits<double>::infinity(), &worst);
        const double limit = 1e3 * ref;
        const double with_i = worst.window;
        const double without_i = coupled_stable_step(worst.continuum, worst.discrete, 0, 1).window;
        // one bisection in absolute dt, reported against both predictions
        const Threshold t = bisect(
            [&](double f) { return std::isfinite(block_max_kinetic(s, f * with_i, plan.coupled_steps, limit)); },
            plan.halvings);
        const auto n = static_cast<std::int64_t>(b0.dem().body_count() + b0.soil().zone_count());
        const double wc2 = std::pow(omega_of_critical_dt(worst.continuum), 2);
        const double wd2 = std::pow(omega_of_critical_dt(worst.discrete), 2);
        for (const bool term : {true, false}) {
            const double pred = term ? with_i : without_i;
            Threshold tt = t;
            tt.factor = t.factor * with_i / pred;
            print_point(s.name, term ? "with_interface" : "without_interface", n, plan.coupled_steps, pred, tt,
                        [&](bench::JsonLine& x) {
                            x.add("interface_term", term)
                                .add("discs", b0.dem().body_count())
                                .add("zones", b0.soil().zone_count())
                                .add("omega_C2", wc2)
                                .add("omega_D2", wd2)
                                .add("omega_I2", worst.interface_omega2)
                                .add("dt_continuum", worst.continuum)
                                .add("dt_discrete", worst.discrete)
                                .add("quick", plan.quick);
                        });
        }
    }
}

// ------------------------------------------------------------------ locking

constexpr double lame_a = 1, lame_b = 2, lame_p = 100e3, lame_E = 10e6;

template <class Discretization>
std::pair<double, std::size_t> lame_ratio(double nu, std::size_t nr, std::size_t nt) {
    const auto rs = fdm::graded_axis(lame_a, lame_b, nr);
    fdm::Mesh m = fdm::structured_grid(nr, nt, [&](std::size_t i, std::size_t j) {
        const double t = 0.5 * std::numbers::pi * static_cast<double>(j) / static_cast<double>(nt);
        return Vec2(rs[i] * std::cos(t), rs[i] * std::sin(t));
    });
    fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::LocalDamping, Discretization> d(std::move(m),
                                                                                    {.E = lame_E, .nu = nu}, 2000.0);
    d.fix("bottom", fdm::Fix::y);  // the symmetry planes: y = 0 and x = 0
    d.fix("top", fdm::Fix::x);
    d.add_pressure("left", lame_p);
    d.enable_mass_scaling();
    const fdm::SolveResult r = d.solve(1e-8, 400000);
    if (!r.converged)
        throw instability_error(fmt::format("bench_stability: the Lame ring (nu = {}, {}) did not converge in {} steps "
                                            "(ratio {:.3g})",
                                            nu, Discretization::name, r.steps, r.ratio));
    const double exact = (1 + nu) * lame_p * lame_a * lame_a / (lame_E * (lame_b * lame_b - lame_a * lame_a)) *
                         ((1 - 2 * nu) * lame_a + lame_b * lame_b / lame_a);
    return {d.node_displacement(0).x() / exact, r.steps};
}

void locking(const Plan& plan) {
    const std::size_t nr = 8, nt = 6;
    const std::vector<double> nus = plan.quick ? std::vector<double>{0.3, 0.45, 0.49, 0.499, 0.4999}
                                               : std::vector<double>{0.3, 0.4, 0.45, 0.48, 0.49, 0.495, 0.499, 0.4999};
    for (const double nu : nus) {
        for (const bool mixed : {true, false}) {
            const bench::Timer t;
            const auto [ratio, steps] = mixed ? lame_ratio<fdm::Mixed>(nu, nr, nt) : lame_ratio<fdm::ConstantStrain>(nu, nr, nt);
            const bench::Record rec{.bench = bench_name,
                                    .case_name = fmt::format("locking_{}_nu{}", mixed ? "mixed" : "plain", nu),
                                    .family = fmt::format("locking_{}", mixed ? "mixed" : "plain"),
                                    .n = static_cast<std::int64_t>(nr * nt),
                                    .steps = static_cast<std::int64_t>(steps),
                                    .threads = bench::env_threads(),
                                    .loop_s = t.seconds(),
                                    .wall_s = t.seconds(),
                                    .error = std::abs(ratio - 1)};
            bench::JsonLine j = bench::record(rec);
            j.add("nu", nu)
                .add("discretization", mixed ? "mixed" : "plain")
                .add("u_ratio", ratio)
                .add("zones_r", nr)
                .add("zones_theta", nt)
                .add("quick", plan.quick);
            j.print();
            bench::note("locking, Lame ring {} x {}, nu = {:<7}: {:5s} u_r(a) / closed form = {:.5f} ({} steps)\n", nr,
                        nt, nu, mixed ? "mixed" : "plain", ratio, steps);
        }
    }
}

}  // namespace

int main(int argc, char** argv) try {
    Plan plan;
    for (int a = 1; a < argc; ++a) {
        const std::string arg = argv[a];
        if (arg == "--quick" || arg == "quick") {
            plan = Plan{.quick = true, .dem_steps = 1500, .fdm_steps = 1000, .coupled_steps = 1500, .halvings = 6};
        } else {
            std::fprintf(stderr, "bench_stability: unknown argument '%s' (usage: [--quick])\n", argv[a]);
            return 2;
        }
    }
    dem_piles(plan);
    fdm_layers(plan);
    coupled_blocks(plan);
    locking(plan);
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_stability: %s\n", e.what());
    return 1;
}

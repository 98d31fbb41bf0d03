// Where the methods fail, each failure detected and reported (docs/stability.md; the
// measured points are bench/stability.cpp's). The failures the other files already
// provoke (a DEM row of discs above its critical step, an FDM runaway, the coupled
// window refused, locking at nu = 0.499) are not repeated; these add:
//   [dem][pile_stability]           a pile of clumps: critical_dt() conservative within a
//                                   factor 3 of the measured threshold; above it refused,
//                                   with the check off stopped naming the body;
//   [fdm][incompressible_step]      nearly incompressible clay (nu = 0.45 to 0.499): the
//                                   estimate conservative within a factor 2; above the
//                                   threshold a runaway stopped naming the node;
//   [scene][failure][interface_term] light surface nodes: the coupled window without its
//                                   interface term is unsafe (the run at it stops), the
//                                   window with it holds; the coupler refuses the former;
//   [fdm][locking_trend]            the Lame ring from nu = 0.3 to 0.4999: the plain
//                                   discretization's error grows toward 1 (locking), the
//                                   mixed one's stays within 3 %.
// It owns its scenes; it touches the library only through its public API.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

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
#include "dfcouple/scenes/scene.hpp"

using namespace dfcouple;

namespace {

constexpr double g = 9.81;

// The largest f in [lo, hi] with stable(f), stable(lo) and !stable(hi) required.
template <class Stable>
double threshold(Stable&& stable, double lo, double hi, int halvings) {
    REQUIRE(stable(lo));
    REQUIRE_FALSE(stable(hi));
    for (int k = 0; k < halvings; ++k) {
        const double mid = 0.5 * (lo + hi);
        (stable(mid) ? lo : hi) = mid;
    }
    return lo;
}

// ------------------------------------------------------------------ a pile of clumps

using Pile = dem::Domain<LinearContact, dem::NoDamping>;

Pile clump_pile(bool check) {
    const double w = 0.1;
    static const dem::Packing packed = dem::pack_by_expansion(
        {.polygon = {Vec2(0, 0), Vec2(w, 0), Vec2(w, 0.05), Vec2(0, 0.05)}, .count = 80, .rmin = 0.003,
         .rmax = 0.0045, .radii = {}, .seed = 3},
        0.25);
    dem::DomainOptions o;
    o.gravity = Vec2(0, -g);
    o.check_stable_step = check;
    Pile d({.kn = 1e6, .ks = 5e5, .mu = 0.5, .damping = 0}, o);
    d.add_wall(Vec2(-0.01, 0), Vec2(w + 0.01, 0));
    d.add_wall(Vec2(0, 0), Vec2(0, 0.2));
    d.add_wall(Vec2(w, 0), Vec2(w, 0.2));
    (void)dem::add_grouped_discs(d, packed.centres, packed.radii, 3, 2650.0);
    d.compute_forces();
    return d;
}

// Stable: no stop and the kinetic energy below `limit` over `steps` steps.
bool pile_stable(const Pile& proto, double dt, int steps, double limit) {
    Pile d = proto;
    try {
        for (int k = 0; k < steps; ++k) {
            d.step(dt);
            if (d.kinetic_energy() > limit) return false;
        }
    } catch (const instability_error&) {
        return false;
    }
    return true;
}

}  // namespace

TEST_CASE("a pile of clumps: critical_dt is conservative, a step above it is refused, a run far above it stops "
          "naming the body",
          "[dem][pile_stability]") {
    const Pile proto = clump_pile(false);
    REQUIRE(proto.body_count() < proto.pebble_count());  // some bodies are clumps
    const double crit = proto.critical_dt();
    // the energy scale: the largest kinetic energy of the pile's settling at half the estimate
    double ref = 0;
    {
        Pile d = proto;
        for (int k = 0; k < 2000; ++k) {
            d.step(0.5 * crit);
            ref = std::max(ref, d.kinetic_energy());
        }
    }
    REQUIRE(ref > 0);
    const double f = threshold([&](double x) { return pile_stable(proto, x * crit, 2000, 1e3 * ref); }, 0.5, 6, 7);
    std::printf("[dem][pile_stability] %zu bodies (%zu pebbles): critical_dt %.4g s, measured threshold %.4g s = %.3f x "
                "the estimate\n",
                proto.body_count(), proto.pebble_count(), crit, f * crit, f);
    CHECK(f >= 1);
    CHECK(f <= 3);

    Pile checked = clump_pile(true);
    const double over = 1.01 * checked.options().safety * checked.critical_dt();
    CHECK_THROWS_AS(checked.step(over), input_error);
    CHECK_THROWS_WITH(checked.step(over), Catch::Contains(fmt::format("dt = {:.6g} s", over)) &&
                                              Catch::Contains("critical_dt") && Catch::Contains("body"));

    Pile off = proto;
    std::string msg;
    int k = 0;
    try {
        for (; k < 100000; ++k) off.step(2 * f * crit);
    } catch (const instability_error& e) {
        msg = e.what();
    }
    std::printf("[dem][pile_stability] at 2 x the measured threshold: stopped after %d steps: %s\n", k, msg.c_str());
    CHECK_THAT(msg, Catch::Contains("body"));
}

namespace {

// ------------------------------------------------------------------ nearly incompressible clay

using Layer = fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::NoDamping>;

Layer layer(double nu) {
    const scenes::LayerSpec spec{.width = 1.0, .depth = 0.5, .zones_x = 20, .zones_y = 10, .gravity = 0};
    Layer d(scenes::layer_mesh(spec), {.E = 10e6, .nu = nu}, 2000.0);
    scenes::support_layer(d, spec);
    d.set_check_stable_step(false);
    std::uint64_t s = 12345;
    const auto next = [&s] {  // deterministic, in [-1, 1)
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        return static_cast<double>(s >> 11) * 0x1.0p-52 - 1;
    };
    for (std::size_t i = 0; i < d.node_count(); ++i) d.set_node_velocity(i, 1e-6 * Vec2(next(), next()));
    return d;
}

bool layer_stable(const Layer& proto, double dt, int steps) {
    Layer d = proto;
    const double e0 = d.kinetic_energy();
    try {
        for (int k = 0; k < steps; ++k) {
            d.step(dt);
            if (d.kinetic_energy() > 1e4 * e0) return false;
        }
    } catch (const instability_error&) {
        return false;
    }
    return true;
}

}  // namespace

TEST_CASE("nearly incompressible clay: the FDM estimate stays conservative within a factor 2; above the threshold "
          "the runaway is stopped naming the node",
          "[fdm][incompressible_step]") {
    for (const double nu : {0.45, 0.49, 0.499}) {
        const Layer proto = layer(nu);
        const double crit = proto.critical_dt();
        const double f = threshold([&](double x) { return layer_stable(proto, x * crit, 1500); }, 0.5, 4, 7);
        std::printf("[fdm][incompressible_step] nu = %.3f: c_p %.4g m/s, critical_dt %.4g s, measured threshold "
                    "%.4g s = %.3f x\n",
                    nu, proto.p_wave_speed(), crit, f * crit, f);
        CHECK(f >= 1);
        CHECK(f <= 2);
        if (nu == 0.499) {
            Layer checked = proto;
            checked.set_check_stable_step(true);
            CHECK_THROWS_WITH(checked.step(1.01 * crit), Catch::Contains("exceeds the critical time step"));
            Layer d = proto;
            std::string msg;
            try {
                for (int k = 0; k < 100000; ++k) d.step(1.2 * f * crit);
            } catch (const instability_error& e) {
                msg = e.what();
            }
            std::printf("[fdm][incompressible_step] nu = 0.499 at 1.2 x the threshold: %s\n", msg.c_str());
            CHECK_THAT(msg, Catch::Contains("node") && Catch::Contains("unstable"));
        }
    }
}

namespace {

// ------------------------------------------------------------------ light interface nodes

using Grains = dem::Domain<LinearContact, dem::LocalDamping>;
using Soil = fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::LocalDamping>;
using Block = scenes::Scene<Grains, Soil>;

// Node lines from a to b in zones of about h, appended to xs.
std::vector<double> lines(double a, double b, double h, std::vector<double> xs = {}) {
    const auto n = static_cast<std::size_t>(std::max(1.0, std::round((b - a) / h)));
    if (xs.empty()) xs.push_back(a);
    for (std::size_t k = 1; k <= n; ++k) xs.push_back(k == n ? b : a + (b - a) * static_cast<double>(k) / n);
    return xs;
}

// A 0.2 m block of 1 cm discs (stiff contacts) on 2.5 mm surface zones of a light soil
// (1000 kg/m^3): the wall stiffness on the light surface nodes, omega_I^2, is some ten
// times omega_C^2 + omega_D^2.
Block light_node_block(bool checks) {
    const double fine = 0.0025, coarse = 0.025;
    std::vector<double> xs = lines(0, 0.2 - 2 * fine, coarse);
    xs = lines(0.2 - 2 * fine, 0.4 + 2 * fine, fine, xs);
    xs = lines(0.4 + 2 * fine, 0.6, coarse, xs);
    std::vector<double> ys = lines(-0.3, -0.02, coarse);
    ys = lines(-0.02, 0, fine, ys);
    Soil soil(fdm::rectangle_grid(xs, ys), {.E = 1e6, .nu = 0.3}, 1000.0);
    scenes::support_layer(soil, {.x0 = 0, .width = 0.6, .depth = 0.3, .gravity = g});
    soil.set_check_stable_step(checks);
    const LinearContact::params law{.kn = 1e8, .ks = 5e7, .mu = 0.5, .damping = 0};
    dem::DomainOptions o;
    o.gravity = Vec2(0, -g);
    o.energy_accounts = false;
    o.check_stable_step = checks;
    Grains grains(law, o, dem::LocalDamping{0.7});
    for (const Vec2& x : scenes::hex_pack(Vec2(0.2, -1e-6), Vec2(0.4, 0.1), 0.01)) grains.add_disc(x, 0.01, 2650.0);
    Block b(std::move(soil), std::move(grains), PlaneSlice{}, ShapeFunctionSplit{},
            {.coupler = {.substeps = 1, .check_stable_step = checks}});
    (void)b.couple("top", law, scenes::ParticleSide::right_of_edges(), {.friction = 0.5});
    return b;
}

struct Run {
    double max_kinetic = 0;
    std::string stop;
    int steps = 0;
};

Run run_block(double dt, int steps, double limit) {
    Block b = light_node_block(false);
    Run r;
    try {
        for (; r.steps < steps; ++r.steps) {
            b.step(dt);
            r.max_kinetic = std::max(r.max_kinetic, b.dem().kinetic_energy() + b.soil().kinetic_energy());
            if (r.max_kinetic > limit) break;
        }
    } catch (const instability_error& e) {
        r.stop = e.what();
    }
    return r;
}

}  // namespace

TEST_CASE("light interface nodes: the coupled window without its interface term is unsafe and the run at it is "
          "stopped; with the term it holds, and the coupler refuses the larger step",
          "[scene][failure][interface_term]") {
    Block b = light_node_block(true);
    const CoupledStableStep st = b.stable_step();
    const double wC2 = std::pow(omega_of_critical_dt(st.continuum), 2), wD2 = std::pow(omega_of_critical_dt(st.discrete), 2);
    const double with_i = st.window, without_i = coupled_stable_step(st.continuum, st.discrete, 0, 1).window;
    REQUIRE(st.interface_omega2 > 5 * (wC2 + wD2));  // the interface term rules
    const Run ref = run_block(0.5 * with_i, 1500, std::numeric_limits<double>::infinity());
    REQUIRE(ref.stop.empty());
    const Run at_window = run_block(with_i, 1500, 1e3 * ref.max_kinetic);
    const Run at_without = run_block(without_i, 1500, std::numeric_limits<double>::infinity());
    std::printf("[scene][failure][interface_term] omega_C^2 %.3e, omega_D^2 %.3e, omega_I^2 %.3e 1/s^2: window %.4g s "
                "(without the interface term %.4g s); at the window max KE %.3g J/m (%.3g at half of it); at the "
                "window without the term: stopped after %d steps: %s\n",
                wC2, wD2, st.interface_omega2, with_i, without_i, at_window.max_kinetic, ref.max_kinetic,
                at_without.steps, at_without.stop.c_str());
    CHECK(at_window.stop.empty());
    CHECK(at_window.max_kinetic <= 1e3 * ref.max_kinetic);
    CHECK_THAT(at_without.stop, Catch::Matches(".*step [0-9]+ \\(t = .*") && Catch::Matches(".*(node|body) [0-9]+ .*"));
    // with the checks on, the step without the interface term is refused before anything moves
    CHECK_THROWS_WITH(b.step(without_i), Catch::Contains("exceeds the stable estimate"));
}

namespace {

// ------------------------------------------------------------------ locking against nu

// u_r(a) of the Lame quarter ring (a = 1, b = 2, p = 100 kPa, 8 x 6 zones, plane strain)
// over the closed form, solved with mass scaling.
template <class Discretization>
double ring_ratio(double nu) {
    const double a = 1, b = 2, p = 100e3, E = 10e6;
    const auto rs = fdm::graded_axis(a, b, 8);
    fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::LocalDamping, Discretization> d(
        fdm::structured_grid(8, 6,
                             [&](std::size_t i, std::size_t j) {
                                 const double t = std::numbers::pi * static_cast<double>(j) / 12;
                                 return Vec2(rs[i] * std::cos(t), rs[i] * std::sin(t));
                             }),
        {.E = E, .nu = nu}, 2000.0);
    d.fix("bottom", fdm::Fix::y);
    d.fix("top", fdm::Fix::x);
    d.add_pressure("left", p);
    d.enable_mass_scaling();
    REQUIRE(d.solve(1e-8, 400000).converged);
    return d.node_displacement(0).x() / ((1 + nu) * p * a * a / (E * (b * b - a * a)) * ((1 - 2 * nu) * a + b * b / a));
}

}  // namespace

TEST_CASE("locking against nu on the Lame ring: the plain discretization's error grows toward 1, the mixed one's "
          "stays within 3 %",
          "[fdm][locking_trend]") {
    double last_plain = 0;
    for (const double nu : {0.3, 0.45, 0.49, 0.499, 0.4999}) {
        const double mixed = ring_ratio<fdm::Mixed>(nu), plain = ring_ratio<fdm::ConstantStrain>(nu);
        const double em = std::abs(mixed - 1), ep = std::abs(plain - 1);
        std::printf("[fdm][locking_trend] nu = %-6g: u_r(a) / closed form  mixed %.5f, plain %.5f\n", nu, mixed, plain);
        CHECK(em <= 0.03);
        CHECK(ep > last_plain);  // locking grows as nu -> 0.5
        CHECK(plain < 1);        // a locked mesh is too stiff
        last_plain = ep;
        if (nu == 0.499) CHECK(ep >= 0.5);
        if (nu == 0.4999) CHECK(ep >= 0.9);
    }
}

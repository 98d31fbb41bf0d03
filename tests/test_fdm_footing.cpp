// Rigid footings on Tresca clay (fdm::RigidFooting, fdm::load_settlement) against the
// closed forms of ../shared/reference/continuum.md: Prandtl's (2 + pi) c_u for a strip
// (smooth and rough), Shield's 5.69 c_u for a smooth circle, and the near-incompressible
// strip (nu = 0.499) where the mixed discretization holds and constant strain locks.
// Also the graded footing grid and the input checks. Every case prints its figures.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/footing.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/fdm/mohr_coulomb.hpp"

using namespace dfcouple;
using fdm::Fix;

namespace {

// The published verification set-up (continuum.md): G = 0.1 GPa, K = 0.2 GPa,
// c = 0.1 MPa, phi = psi = 0, far side 20 m and bottom 10 m from the axis, half width
// 1 m. The density only sets the physical time scale: in steps the run is the same.
constexpr real footing_G = 0.1e9, footing_K = 0.2e9, footing_c = 0.1e6, footing_rho = 2000.0;
const real prandtl = (2 + std::numbers::pi) * footing_c;  // 0.5142 MPa
constexpr real shield_smooth = 5.69 * footing_c;

fdm::MohrCoulomb::params tresca(real nu) {
    // nu given: keep G, take K from nu; nu < 0: the published K and G
    const real G = footing_G;
    const real n = nu < 0 ? (3 * footing_K - 2 * G) / (2 * (3 * footing_K + G)) : nu;
    return {.E = 2 * G * (1 + n), .nu = n, .cohesion = footing_c, .friction = 0, .dilation = 0};
}

struct FootingCase {
    fdm::FootingGridSpec grid;
    fdm::FootingBase base = fdm::FootingBase::smooth;
    real nu = -1;                     // < 0: the published K, G
    real settlement_per_step = 1e-5;  // m per step
    real max_settlement = 0.05;       // m
    std::size_t ramp_steps = 1000;    // the velocity rises over these steps
};

struct FootingRun {
    fdm::LoadSettlement r;
    std::size_t zones = 0;
    double wall_s = 0;
};

template <class Geometry, class Discretization = fdm::Mixed>
FootingRun run_footing(const FootingCase& fc) {
    using Soil = fdm::Domain<fdm::MohrCoulomb, Geometry, fdm::LocalDamping, Discretization>;
    const auto t0 = std::chrono::steady_clock::now();
    Soil soil(fdm::footing_grid(fc.grid), tresca(fc.nu), footing_rho);
    soil.fix("bottom", Fix::xy);
    soil.fix("left", Fix::x);  // symmetry plane (plane strain) or the axis
    soil.fix("right", Fix::x);
    fdm::RigidFooting footing(soil, "footing", fc.grid.footing, fc.base);
    FootingRun out;
    out.r = fdm::load_settlement(footing, {.settlement_per_step = fc.settlement_per_step,
                                           .max_settlement = fc.max_settlement,
                                           .ramp_steps = fc.ramp_steps,
                                           .record_every = 100,
                                           .plateau_window = 0.01,
                                           .plateau_tolerance = 5e-3});
    out.zones = soil.zone_count();
    out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

void print_run(const std::string& what, const FootingRun& run, real reference) {
    const fdm::LoadSettlement& r = run.r;
    fmt::print("{}: {} zones, {} steps, plateau {} at settlement {:.4f} m: q_ult = {:.5g} Pa, reference {:.5g} Pa, "
               "error {:+.2f} % ({:.1f} s)\n",
               what, run.zones, r.steps, r.plateau ? "yes" : "NO", r.plateau_settlement, r.limit_pressure, reference,
               100 * (r.limit_pressure / reference - 1), run.wall_s);
    std::string curve = "  load-settlement (s [mm], q/c):";
    const std::size_t stride = std::max<std::size_t>(1, r.curve.size() / 8);
    for (std::size_t k = 0; k < r.curve.size(); k += stride)
        curve += fmt::format(" ({:.1f}, {:.3f})", 1e3 * r.curve[k].settlement, r.curve[k].pressure / footing_c);
    fmt::print("{}\n", curve);
}

// The coarse grid of the fast cases: 10 zones across the half footing, graded 4:1
// towards the edge, a smaller domain (10 m x 5 m: the Prandtl mechanism of a 1 m half
// width reaches x = 3 m, y = -1.4 m), coarse growth outside.
fdm::FootingGridSpec coarse_grid() {
    return {.footing = 1, .zones_footing = 10, .fine_beyond = 0.2, .fine_depth = 0.3, .width = 10, .depth = 5,
            .growth = 1.3, .edge_ratio = 4};
}
// The coarse grid of the fast axisymmetric case: 12 zones across the radius, graded
// 6:1 towards the edge (the circular footing converges more slowly than the strip).
fdm::FootingGridSpec coarse_axi_grid() {
    fdm::FootingGridSpec s = coarse_grid();
    s.zones_footing = 12;
    s.edge_ratio = 6;
    return s;
}
// The fine grid of the [slow] cases: 20 zones across the half footing (graded 6:1
// towards the edge), the published 20 m x 10 m domain.
fdm::FootingGridSpec fine_grid() {
    return {.footing = 1, .zones_footing = 20, .fine_beyond = 0.2, .fine_depth = 0.3, .width = 20, .depth = 10,
            .growth = 1.15, .edge_ratio = 6};
}

}  // namespace

// ---------------------------------------------------------------------------------
// The graded footing grid
// ---------------------------------------------------------------------------------

TEST_CASE("fdm footing grid: the footing edge on a node line, finest zones there, bounded growth",
          "[fdm][footing][grid]") {
    const fdm::FootingGridSpec s = fine_grid();
    const fdm::Mesh m = fdm::footing_grid(s);
    m.validate();
    const auto& foot = m.node_group("footing");
    REQUIRE(foot.size() == s.zones_footing + 1);
    real xmax = 0;
    for (const std::size_t i : foot) {
        CHECK(m.node(i).y() == 0);
        xmax = std::max(xmax, m.node(i).x());
    }
    CHECK(xmax == s.footing);  // the edge node exactly on x = footing
    CHECK(m.edge_group("footing").size() == s.zones_footing);
    CHECK(m.node_group("surface").size() + foot.size() == m.node_group("top").size());
    // zone widths along the top row: shrink to the edge, then never grow by more than `growth`
    const auto& top = m.node_group("top");
    std::vector<real> xs;
    for (const std::size_t i : top) xs.push_back(m.node(i).x());
    std::sort(xs.begin(), xs.end());
    REQUIRE(xs.front() == 0);
    REQUIRE(xs.back() == s.width);
    const real h_axis = xs[1] - xs[0], h_edge = xs[s.zones_footing] - xs[s.zones_footing - 1];
    CHECK(h_axis / h_edge == Approx(s.edge_ratio).epsilon(1e-12));
    real worst = 0, hmin = 1e300;
    for (std::size_t k = 1; k < xs.size(); ++k) hmin = std::min(hmin, xs[k] - xs[k - 1]);
    for (std::size_t k = s.zones_footing + 1; k + 1 < xs.size(); ++k)
        worst = std::max(worst, (xs[k + 1] - xs[k]) / (xs[k] - xs[k - 1]));
    CHECK(hmin == Approx(h_edge).epsilon(1e-12));
    CHECK(worst <= s.growth * (1 + 1e-9));
    real area = 0;
    for (std::size_t z = 0; z < m.zone_count(); ++z) area += m.zone_area(z);
    CHECK(area == Approx(s.width * s.depth).epsilon(1e-12));
    fmt::print("footing grid: {} zones ({} x {}), zone at the edge {:.4f} m, at the axis {:.4f} m, largest growth "
               "{:.4f}\n",
               m.zone_count(), top.size() - 1, m.node_group("left").size() - 1, h_edge, h_axis, worst);

    const auto g = fdm::graded_axis_from(2.0, 12.0, 0.25, 20);
    CHECK(g.front() == 2.0);
    CHECK(g.back() == 12.0);
    CHECK(g[1] - g[0] == Approx(0.25).epsilon(1e-14));
    const real q = (g[2] - g[1]) / (g[1] - g[0]);
    for (std::size_t k = 2; k + 1 < g.size(); ++k) CHECK((g[k + 1] - g[k]) / (g[k] - g[k - 1]) == Approx(q).epsilon(1e-9));
    CHECK(fdm::graded_axis_from(0.0, 1.0, 0.1, 10)[5] == Approx(0.5).epsilon(1e-12));  // q = 1
}

TEST_CASE("fdm footing: bad input gives an input_error naming the field and value", "[fdm][footing][bad_input]") {
    using Soil = fdm::Domain<fdm::MohrCoulomb>;
    CHECK_THROWS_WITH(fdm::graded_axis_from(0.0, 1.0, 0.2, 10), Catch::Contains("graded_axis_from h0 = 0.2"));
    CHECK_THROWS_WITH(fdm::graded_axis_from(1.0, 1.0, 0.1, 10), Catch::Contains("graded_axis_from x1 = 1"));
    CHECK_THROWS_WITH(fdm::graded_zone_count(1.0, 0.1, 1.0), Catch::Contains("growth = 1"));
    CHECK_THROWS_WITH(fdm::graded_axis_from(0.0, 1.0, 0.5, 1), Catch::Contains("when n = 1"));
    CHECK(fdm::graded_axis_from(0.0, 1.0, 1.0, 1).size() == 2);
    fdm::FootingGridSpec s = coarse_grid();
    s.width = 1.0;
    CHECK_THROWS_WITH(fdm::footing_grid(s), Catch::Contains("footing_grid width = 1"));
    s = coarse_grid();
    s.edge_ratio = 0.5;
    CHECK_THROWS_WITH(fdm::footing_grid(s), Catch::Contains("footing_grid edge_ratio = 0.5"));
    s = coarse_grid();
    s.zones_footing = 0;
    CHECK_THROWS_WITH(fdm::footing_grid(s), Catch::Contains("footing_grid zones_footing = 0"));

    Soil soil(fdm::footing_grid(coarse_grid()), tresca(-1), footing_rho);
    CHECK_THROWS_WITH(fdm::RigidFooting(soil, "footing", 0.0, fdm::FootingBase::smooth),
                      Catch::Contains("fdm::RigidFooting width = 0"));
    CHECK_THROWS_WITH(fdm::RigidFooting(soil, "no_such_group", 1.0, fdm::FootingBase::smooth),
                      Catch::Contains("no_such_group") && Catch::Contains("footing"));
    fdm::RigidFooting f(soil, "footing", 1.0, fdm::FootingBase::rough);
    CHECK_THROWS_WITH(f.set_velocity(std::nan("")), Catch::Contains("fdm::RigidFooting velocity"));
    CHECK_THROWS_WITH(fdm::load_settlement(f, {.settlement_per_step = 0}),
                      Catch::Contains("settlement_per_step = 0"));
    CHECK_THROWS_WITH(fdm::load_settlement(f, {.settlement_per_step = 1e-6, .dt = 1.0}),
                      Catch::Contains("fdm::Domain::step dt = 1"));
    CHECK_THROWS_WITH(fdm::load_settlement(f, {.record_every = 0}), Catch::Contains("record_every = 0"));
    CHECK_THROWS_WITH(fdm::load_settlement(f, {.settlement_per_step = 1e-9, .max_settlement = 1.0}),
                      Catch::Contains("max_steps = 50000000"));
    CHECK_THROWS_WITH(fdm::load_settlement(f, {.max_settlement = 0.01, .plateau_window = 0.01}),
                      Catch::Contains("plateau_window = 0.01"));
    CHECK(soil.step_count() == 0);  // every bad call stopped before a step
}

TEST_CASE("fdm footing: the reported load is the reaction; rough holds the footing nodes sideways",
          "[fdm][footing][reaction]") {
    // an elastic layer under a full-width rigid platen is the oedometer: q = M s / H
    using Soil = fdm::Domain<fdm::Elastic>;
    const auto xs = fdm::graded_axis(0, 1, 4), ys = fdm::graded_axis(-2, 0, 8);
    fdm::Mesh m = fdm::rectangle_grid(xs, ys);
    const fdm::Elastic::params mat{10e6, 0.3};
    Soil soil(std::move(m), mat, 2000.0);
    soil.fix("bottom", Fix::xy);
    soil.fix("left", Fix::x);
    soil.fix("right", Fix::x);
    fdm::RigidFooting platen(soil, "top", 1.0, fdm::FootingBase::smooth);
    const fdm::LoadSettlement r =
        fdm::load_settlement(platen, {.settlement_per_step = 2e-7, .max_settlement = 1e-3, .record_every = 50,
                                      .plateau_window = 2e-4, .stop_at_plateau = false});
    platen.set_velocity(0);
    (void)soil.solve(1e-8, 200000);
    const real M = mat.E * (1 - mat.nu) / ((1 + mat.nu) * (1 - 2 * mat.nu));
    const real s = platen.settlement(), q = platen.pressure();
    fmt::print("footing as an oedometer platen: settlement {:.6g} m, q = {:.6g} Pa, M s / H = {:.6g} Pa, error {:.2e}; "
               "the loading run took {} steps and saw no plateau: {}\n",
               s, q, M * s / 2, q / (M * s / 2) - 1, r.steps, !r.plateau);
    CHECK(q == Approx(M * s / 2).epsilon(1e-6));
    CHECK(s == Approx(r.curve.back().settlement).epsilon(1e-12));
    CHECK(!r.plateau);  // an elastic response has no limit load
    // the load is the reaction the domain reports on the prescribed components
    CHECK(platen.load() == Approx(-soil.reaction("top").y()).epsilon(1e-12));
    // a rough footing holds the horizontal velocity of its nodes at zero, a smooth one does not
    for (const std::size_t i : soil.mesh().node_group("top")) CHECK(soil.is_fixed(i, 1));
    Soil rough_soil(fdm::footing_grid(coarse_grid()), mat, 2000.0);
    fdm::RigidFooting rough(rough_soil, "footing", 1.0, fdm::FootingBase::rough);
    for (const std::size_t i : rough.nodes()) CHECK((rough_soil.is_fixed(i, 0) && rough_soil.is_fixed(i, 1)));
    Soil smooth_soil(fdm::footing_grid(coarse_grid()), mat, 2000.0);
    fdm::RigidFooting smooth(smooth_soil, "footing", 1.0, fdm::FootingBase::smooth);
    for (const std::size_t i : smooth.nodes()) CHECK((!smooth_soil.is_fixed(i, 0) && smooth_soil.is_fixed(i, 1)));
}

// ---------------------------------------------------------------------------------
// Prandtl: a strip footing on weightless Tresca clay, q_ult = (2 + pi) c_u
// ---------------------------------------------------------------------------------

TEST_CASE("fdm Prandtl strip footing, coarse: smooth and rough within 6 % of (2 + pi) c_u",
          "[fdm][footing][prandtl]") {
    for (const fdm::FootingBase base : {fdm::FootingBase::smooth, fdm::FootingBase::rough}) {
        FootingCase fc{.grid = coarse_grid(), .base = base};
        const FootingRun run = run_footing<fdm::PlaneStrain>(fc);
        print_run(fmt::format("Prandtl coarse, {}", fdm::to_string(base)), run, prandtl);
        CHECK(run.r.plateau);
        CHECK(std::abs(run.r.limit_pressure / prandtl - 1) <= 0.06);
    }
}

TEST_CASE("fdm Prandtl strip footing: smooth and rough within 3 % of (2 + pi) c_u (20 zones across the half footing)",
          "[fdm][footing][prandtl][slow]") {
    for (const fdm::FootingBase base : {fdm::FootingBase::smooth, fdm::FootingBase::rough}) {
        FootingCase fc{.grid = fine_grid(), .base = base, .settlement_per_step = 2e-6, .max_settlement = 0.05};
        const FootingRun run = run_footing<fdm::PlaneStrain>(fc);
        print_run(fmt::format("Prandtl fine, {}", fdm::to_string(base)), run, prandtl);
        CHECK(run.r.plateau);
        CHECK(std::abs(run.r.limit_pressure / prandtl - 1) <= 0.03);
    }
}

// ---------------------------------------------------------------------------------
// Shield: a smooth circular footing (axisymmetric) on Tresca clay, 5.69 c_u
// ---------------------------------------------------------------------------------

TEST_CASE("fdm circular footing, axisymmetric, smooth, coarse: within 6 % of Shield's 5.69 c_u",
          "[fdm][footing][shield]") {
    const FootingRun run = run_footing<fdm::Axisymmetric>({.grid = coarse_axi_grid()});
    print_run("Shield coarse, smooth", run, shield_smooth);
    CHECK(run.r.plateau);
    CHECK(std::abs(run.r.limit_pressure / shield_smooth - 1) <= 0.06);
}

TEST_CASE("fdm circular footing, axisymmetric, smooth: within 3 % of Shield's 5.69 c_u (20 zones across the radius)",
          "[fdm][footing][shield][slow]") {
    const FootingRun run = run_footing<fdm::Axisymmetric>({.grid = fine_grid(), .settlement_per_step = 5e-6});
    print_run("Shield fine, smooth", run, shield_smooth);
    CHECK(run.r.plateau);
    CHECK(std::abs(run.r.limit_pressure / shield_smooth - 1) <= 0.03);
}

// ---------------------------------------------------------------------------------
// Near incompressibility: nu = 0.499 (G kept, K = 50 GPa). The mixed discretization
// still reaches Prandtl's load; constant-strain triangles lock and overshoot by far.
// The footing moves 5 to 10 times slower per step than above: the p-wave is 22 times
// faster than the shear wave (12 times more than at nu = 0.29), so a step is that much
// shorter against the shearing that carries the collapse; at 1e-5 m per step the load
// is rate-dominated (25 c_u at 1 cm settlement on the coarse grid).
// ---------------------------------------------------------------------------------

namespace {
void check_locking(const fdm::FootingGridSpec& grid, real sps, real mixed_tol, const char* what) {
    FootingCase fc{.grid = grid, .nu = 0.499, .settlement_per_step = sps, .max_settlement = 0.06, .ramp_steps = 2000};
    const FootingRun mixed = run_footing<fdm::PlaneStrain, fdm::Mixed>(fc);
    print_run(fmt::format("Prandtl nu = 0.499 {}, mixed", what), mixed, prandtl);
    fc.max_settlement = 0.015;  // locked long before: no need to go on
    const FootingRun plain = run_footing<fdm::PlaneStrain, fdm::ConstantStrain>(fc);
    print_run(fmt::format("Prandtl nu = 0.499 {}, constant strain", what), plain, prandtl);
    CHECK(mixed.r.plateau);
    CHECK(std::abs(mixed.r.limit_pressure / prandtl - 1) <= mixed_tol);
    // locked: at a quarter of the mixed run's settlement the load is already far above
    CHECK(plain.r.limit_pressure >= 1.5 * prandtl);
}
}  // namespace

TEST_CASE("fdm Prandtl at nu = 0.499, coarse: mixed within 8 %, constant strain locks (> 1.5 (2 + pi) c_u)",
          "[fdm][footing][incompressible]") {
    fdm::FootingGridSpec g = coarse_grid();
    g.zones_footing = 6;
    g.edge_ratio = 3;
    check_locking(g, 2e-6, 0.08, "coarse");
}

TEST_CASE("fdm Prandtl at nu = 0.499: mixed within 5 % of (2 + pi) c_u, constant strain locks",
          "[fdm][footing][incompressible][slow]") {
    // 10 zones across the half footing (graded 4:1) on the published domain: the finer
    // grid of the other [slow] cases would need a still slower footing (its edge zones
    // are smaller, so a step is shorter against the shear wave)
    fdm::FootingGridSpec g = fine_grid();
    g.zones_footing = 10;
    g.edge_ratio = 4;
    check_locking(g, 1e-6, 0.05, "medium");
}

// ---------------------------------------------------------------------------------
// A grid whose boundary follows given polylines
// ---------------------------------------------------------------------------------

namespace {
real distance_to_polyline(const Vec2& p, const fdm::Polyline& line) {
    real d = 1e300;
    for (std::size_t k = 0; k + 1 < line.size(); ++k) {
        const Vec2 a = line[k], ab = line[k + 1] - a;
        const real t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        d = std::min(d, (p - (a + t * ab)).norm());
    }
    return d;
}
}  // namespace

TEST_CASE("fdm mapped grid: the boundary follows the given polylines, every vertex a node",
          "[fdm][footing][grid]") {
    // soil beside a column: the left side runs up the column wall x = 0.3 (from y = 1 to
    // 2) after a sloping base part; the top is a surface with a kink
    const fdm::Polyline left{{0.0, 0.0}, {0.3, 1.0}, {0.3, 2.0}};
    const fdm::Polyline bottom{{0.0, 0.0}, {3.0, 0.0}};
    const fdm::Polyline right{{3.0, 0.0}, {3.0, 2.4}};
    const fdm::Polyline top{{0.3, 2.0}, {1.5, 2.2}, {3.0, 2.4}};
    const std::size_t nx = 12, ny = 10;
    const fdm::Mesh m = fdm::mapped_grid(bottom, right, top, left, nx, ny);
    m.validate();
    REQUIRE(m.zone_count() == nx * ny);
    real worst = 0;
    const std::pair<const char*, const fdm::Polyline*> sides[] = {
        {"left", &left}, {"right", &right}, {"bottom", &bottom}, {"top", &top}};
    for (const auto& [name, line] : sides) {
        const auto& g = m.node_group(name);
        for (const std::size_t i : g) worst = std::max(worst, distance_to_polyline(m.node(i), *line));
        for (const Vec2& v : *line) {  // every vertex is a node of its side
            const bool found = std::any_of(g.begin(), g.end(), [&](std::size_t i) { return (m.node(i) - v).norm() < 1e-15; });
            CHECK(found);
        }
    }
    CHECK(worst <= 1e-15);
    // the wall: the left edges from y = 1 up lie exactly on x = 0.3, so an interface there is the wall
    std::size_t on_wall = 0;
    for (const fdm::Edge& e : m.edge_group("left"))
        if (m.node(e.a).y() >= 1 && m.node(e.b).y() >= 1) {
            CHECK(m.node(e.a).x() == 0.3);
            CHECK(m.node(e.b).x() == 0.3);
            ++on_wall;
        }
    CHECK(on_wall > 0);
    // the zones tile the polygon the polylines bound (shoelace area)
    fdm::Polyline ring{bottom[0], bottom[1], right[1], top[1], top[0], left[1]};
    real polygon = 0;
    for (std::size_t k = 0; k < ring.size(); ++k) polygon += cross(ring[k], ring[(k + 1) % ring.size()]);
    polygon *= 0.5;
    real area = 0;
    for (std::size_t z = 0; z < m.zone_count(); ++z) area += m.zone_area(z);
    fmt::print("mapped grid {} x {}: boundary nodes off their polyline by at most {:.1e} m, {} edges on the wall, "
               "zone area {:.15g} vs polygon {:.15g}\n",
               nx, ny, worst, on_wall, area, polygon);
    CHECK(area == Approx(polygon).epsilon(1e-13));
    // a uniform stress on it is in equilibrium at the interior nodes (the zones are valid for the domain)
    fdm::Domain<fdm::Elastic> d(m, {10e6, 0.3}, 2000.0);
    d.initialize_stress([](const Vec2&) { return SymTensor{-1e5, -2e5, -1e5, 3e4}; });
    d.step(0.5 * d.critical_dt());
    real interior = 0;
    for (std::size_t j = 1; j < ny; ++j)
        for (std::size_t i = 1; i < nx; ++i) interior = std::max(interior, d.node_force(fdm::grid_node(nx, i, j)).norm());
    CHECK(interior <= 1e-9 * 1e5);

    // bad input
    CHECK_THROWS_WITH(fdm::mapped_grid(bottom, right, top, left, 12, 1), Catch::Contains("mapped_grid left zone count = 1"));
    const fdm::Polyline shifted_right{{3.1, 0.0}, {3.0, 2.4}};
    CHECK_THROWS_WITH(fdm::mapped_grid(bottom, shifted_right, top, left, nx, ny),
                      Catch::Contains("mapped_grid corner (nx, 0)"));
    CHECK_THROWS_WITH(fdm::polyline_points(fdm::Polyline{{0.0, 0.0}}, 3), Catch::Contains("polyline vertex count = 1"));
}

// Several materials in one FDM domain (docs/fdm.md, "Several materials"): a two-layer
// oedometer against q (H1 / M1 + H2 / M2), a patch test across a material boundary,
// the critical step and mass scaling from each zone's own modulus and density, a
// user-initialised constitutive state, save/restore and VTK output with materials,
// and bad input. Every case prints its measured figures.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/fdm/mohr_coulomb.hpp"
#include "dfcouple/fdm/output.hpp"

using namespace dfcouple;
using fdm::Fix;

namespace {

std::filesystem::path scratch(const std::string& name) {
    const auto dir = std::filesystem::temp_directory_path() / "dfcouple_test_fdm_materials";
    std::filesystem::create_directories(dir);
    return dir / name;
}

// y = 0 .. h2 with n2 zones, then h2 .. h2 + h1 with n1 zones (the layer boundary is a
// grid line).
std::vector<real> two_layer_axis(real h2, std::size_t n2, real h1, std::size_t n1) {
    std::vector<real> ys = fdm::graded_axis(0, h2, n2);
    const std::vector<real> top = fdm::graded_axis(h2, h2 + h1, n1);
    ys.insert(ys.end(), top.begin() + 1, top.end());
    return ys;
}

// The critical step by the documented rule, zone by zone: min over zones of
// 0.8 A / (d_max c_p) with each zone's own c_p = sqrt(M / rho) (computed here from the
// mesh, not by the domain).
// only: the zones of that material (all zones by default).
template <class D>
real expected_critical_dt(const D& d, std::size_t only = std::numeric_limits<std::size_t>::max()) {
    real dt = std::numeric_limits<real>::infinity();
    for (std::size_t z = 0; z < d.zone_count(); ++z) {
        if (only != std::numeric_limits<std::size_t>::max() && d.zone_material(z) != only) continue;
        const fdm::Quad& q = d.mesh().zone(z);
        const auto x = [&](int k) { return d.mesh().node(q[k]); };
        const real area = 0.5 * cross(x(2) - x(0), x(3) - x(1));
        const real dmax = std::max((x(2) - x(0)).norm(), (x(3) - x(1)).norm());
        const std::size_t m = d.zone_material(z);
        const real cp = std::sqrt(d.material(m).oedometric() / d.density(m));
        dt = std::min(dt, 0.8 * area / dmax / cp);
    }
    return dt;
}

}  // namespace

// ---------------------------------------------------------------------------------
// Two-layer oedometer: layer 1 (H1, M1) over layer 2 (H2, M2), laterally confined,
// surface pressure q, no gravity. sigma_yy = -q in both layers, so the settlement of
// the top is q (H1 / M1 + H2 / M2) (M the constrained modulus K + 4G/3; in
// axisymmetry with u_r = 0 everywhere the hoop strain is zero too, the same 1D problem).
// ---------------------------------------------------------------------------------

TEMPLATE_TEST_CASE("fdm materials: a two-layer oedometer settles q (H1 / M1 + H2 / M2)", "[fdm][materials][two_layers]",
                   fdm::PlaneStrain, fdm::Axisymmetric) {
    const real W = 1.0, H1 = 0.8, H2 = 1.2, q = 20e3;
    const fdm::Elastic::params soft{4.0e6, 0.4}, stiff{30e6, 0.25};  // layer 1 (top), layer 2 (bottom)
    fdm::Domain<fdm::Elastic, TestType> d(fdm::rectangle_grid(fdm::graded_axis(0, W, 3), two_layer_axis(H2, 9, H1, 6)),
                                         stiff, 2000.0);
    const std::size_t top = d.add_material(soft, 1500.0);
    const std::size_t n1 = d.assign_material([&](const Vec2& c) { return c.y() > H2; }, top);
    d.fix("bottom", Fix::xy);
    d.fix("left", Fix::x);
    d.fix("right", Fix::x);
    d.add_pressure("top", q);
    d.enable_mass_scaling();
    const fdm::SolveResult r = d.solve(1e-12, 200000, 1.0);
    const real expected = q * (H1 / soft.oedometric() + H2 / stiff.oedometric());
    real worst = 0, stress_err = 0, interface_err = 0;
    for (const std::size_t i : d.mesh().node_group("top"))
        worst = std::max(worst, std::abs(-d.node_displacement(i).y() - expected) / expected);
    for (std::size_t i = 0; i < d.node_count(); ++i)
        if (std::abs(d.node_reference_position(i).y() - H2) < 1e-12)  // the layer boundary settles q H2 / M2
            interface_err = std::max(
                interface_err, std::abs(-d.node_displacement(i).y() - q * H2 / stiff.oedometric()) / expected);
    for (std::size_t z = 0; z < d.zone_count(); ++z) stress_err = std::max(stress_err, std::abs(d.zone_stress(z).yy + q) / q);
    std::printf("two-layer oedometer (%s): %zu zones of the top layer, %zu steps to ratio %.1e; settlement %.9e m vs "
                "q (H1/M1 + H2/M2) = %.9e m, relative error %.2e; layer boundary error %.2e; max |sigma_yy + q| / q "
                "%.2e\n",
                TestType::name, n1, r.steps, r.ratio, -d.node_displacement(d.mesh().node_group("top")[0]).y(),
                expected, worst, interface_err, stress_err);
    CHECK(n1 == 3 * 6);
    CHECK(r.converged);
    CHECK(worst <= 1e-6);
    CHECK(interface_err <= 1e-6);
    CHECK(stress_err <= 1e-6);
}

// ---------------------------------------------------------------------------------
// Patch test across the material boundary. Two materials meet on the straight grid
// line y = yc of a distorted mesh (the interface nodes move only along it). With
// nu (1 + nu) / E the same for both, the stress sigma_yy = s, sigma_xy = tau,
// sigma_xx = 0 (sigma_zz = nu s per material) in both is an exact solution: its strains
// eps_xx = -nu (1 + nu) s / E (the same on both sides), eps_yy = (1 - nu^2) s / E and
// gamma = tau / G (each side its own) give the displacement
//   u_x = eps_xx x + gamma (y - yc),  u_y = eps_yy (y - yc),
// continuous across y = yc, linear in each material and so reproduced exactly by the
// linear triangles (none crosses the interface); the traction (tau, s) on the
// interface is the same from both sides, and every zone's stress is uniform, so every
// interior node is in equilibrium. Imposed on the boundary nodes only, the solution
// inside must be it.
// ---------------------------------------------------------------------------------

TEST_CASE("fdm materials: patch test across a material boundary on a distorted mesh",
          "[fdm][materials][interface_patch]") {
    const std::size_t nx = 6, ny = 6, jc = 3;
    const real W = 3.0, H = 2.0;
    fdm::Mesh m = fdm::rectangle_grid(fdm::graded_axis(0, W, nx), fdm::graded_axis(0, H, ny));
    const real yc = m.node(fdm::grid_node(nx, 0, jc)).y();
    std::uint64_t seed = 12345;
    const auto rnd = [&] {  // uniform in [-1, 1]
        seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
        return static_cast<real>(seed >> 11) / static_cast<real>(1ULL << 53) * 2 - 1;
    };
    for (std::size_t j = 1; j < ny; ++j)
        for (std::size_t i = 1; i < nx; ++i) {
            const std::size_t n = fdm::grid_node(nx, i, j);
            const real dx = 0.2 * W / nx * rnd(), dy = 0.2 * H / ny * rnd();
            m.set_node(n, m.node(n) + Vec2(dx, j == jc ? 0.0 : dy));
        }
    std::vector<std::size_t> upper;
    for (std::size_t j = jc; j < ny; ++j)
        for (std::size_t i = 0; i < nx; ++i) upper.push_back(fdm::grid_zone(nx, i, j));
    m.add_zone_group("upper", upper);
    const fdm::Elastic::params lower_mat{10e6, 0.2};
    const real nu1 = 0.35;
    const fdm::Elastic::params upper_mat{lower_mat.E * nu1 * (1 + nu1) / (lower_mat.nu * (1 + lower_mat.nu)), nu1};
    fdm::Domain<> d(std::move(m), lower_mat, 1800.0);
    const std::size_t up = d.add_material(upper_mat, 2100.0);
    CHECK(d.assign_material("upper", up) == upper.size());
    const real s = -50e3, tau = 10e3;
    const auto exact = [&](const Vec2& x, const fdm::Elastic::params& p) {
        const real exx = -p.nu * (1 + p.nu) * s / p.E, eyy = (1 - p.nu * p.nu) * s / p.E, g = tau / p.shear();
        return Vec2(exx * x.x() + g * (x.y() - yc), eyy * (x.y() - yc));
    };
    const auto u_exact = [&](const Vec2& x) { return exact(x, x.y() > yc ? upper_mat : lower_mat); };
    const auto on_boundary = [&](std::size_t n) {
        const std::size_t i = n % (nx + 1), j = n / (nx + 1);
        return i == 0 || j == 0 || i == nx || j == ny;
    };
    // the boundary nodes move to the exact displacement in one (pseudo-time) step, then stay
    d.enable_mass_scaling();
    for (std::size_t i = 0; i < d.node_count(); ++i)
        if (on_boundary(i)) d.prescribe_node_velocity(i, u_exact(d.node_reference_position(i)), Fix::xy);
    d.step(1.0);
    for (std::size_t i = 0; i < d.node_count(); ++i)
        if (on_boundary(i)) d.fix_node(i, Fix::xy);
    const fdm::SolveResult r = d.solve(1e-13, 200000, 1.0);
    real u_err = 0, u_max = 0, s_err = 0;
    for (std::size_t i = 0; i < d.node_count(); ++i) {
        const Vec2 ue = u_exact(d.node_reference_position(i));
        u_max = std::max(u_max, ue.norm());
        u_err = std::max(u_err, (d.node_displacement(i) - ue).norm());
    }
    for (std::size_t z = 0; z < d.zone_count(); ++z) {
        const real nu = d.material(d.zone_material(z)).nu;
        for (int t = 0; t < 4; ++t) {
            const SymTensor& st = d.triangle_stress(z, t);
            s_err = std::max({s_err, std::abs(st.xx), std::abs(st.yy - s), std::abs(st.zz - nu * s),
                              std::abs(st.xy - tau)});
        }
    }
    std::printf("material-boundary patch test (E %.3g / %.4g Pa, nu %.2f / %.2f): %zu steps to ratio %.1e; max |u - "
                "exact| / max |u| %.2e; max triangle stress error / |s| %.2e (s = %.0f Pa, tau = %.0f Pa)\n",
                lower_mat.E, upper_mat.E, lower_mat.nu, upper_mat.nu, r.steps, r.ratio, u_err / u_max,
                s_err / std::abs(s), s, tau);
    CHECK(r.converged);
    CHECK(u_err <= 1e-12 * u_max);
    CHECK(s_err <= 1e-12 * std::abs(s));
}

// ---------------------------------------------------------------------------------
// The critical step and mass scaling from each zone's own modulus and density.
// ---------------------------------------------------------------------------------

TEST_CASE("fdm materials: the critical step uses each zone's own p-wave speed", "[fdm][materials][own_step]") {
    // stiff, heavy coarse zones below; soft, light fine zones above (c_p 3.2 times lower)
    const fdm::Elastic::params stiff{100e6, 0.3}, soft{0.5e6, 0.3};
    const real rho_stiff = 2000, rho_soft = 100;
    const auto xs = fdm::graded_axis(0, 4, 8), ys = two_layer_axis(2.0, 4, 1.0, 6);
    using D = fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::NoDamping>;
    D d(fdm::rectangle_grid(xs, ys), stiff, rho_stiff);
    D stiff_only(fdm::rectangle_grid(xs, ys), stiff, rho_stiff);
    const real dt_one = d.critical_dt();
    d.add_material(soft, rho_soft);
    CHECK(d.critical_dt() == dt_one);  // a material no zone has changes nothing
    d.assign_material([](const Vec2& c) { return c.y() > 2.0; }, 1);
    const real expected = expected_critical_dt(d), stiff_part = expected_critical_dt(d, 0);
    // the stiffest modulus with the lightest density everywhere, the rule this replaces
    const real worst_case = 0.8 * [&] {
        real r = std::numeric_limits<real>::infinity();
        for (std::size_t z = 0; z < d.zone_count(); ++z) r = std::min(r, fdm::zone_area_over_diagonal(d.mesh(), d.mesh().nodes(), z));
        return r;
    }() / std::sqrt(stiff.oedometric() / rho_soft);
    std::printf("per-zone critical step: %.6e s (expected %.6e s by the zone-wise rule; the stiff zones' part alone "
                "%.6e s, the soft zones' %.6e s); the stiff material on the whole mesh %.6e s; stiffest modulus over "
                "lightest density everywhere %.6e s\n",
                d.critical_dt(), expected, stiff_part, expected_critical_dt(d, 1), stiff_only.critical_dt(),
                worst_case);
    CHECK(d.critical_dt() == Approx(expected).epsilon(1e-14));
    CHECK(d.critical_dt() == Approx(stiff_part).epsilon(1e-14));  // the soft, light zones do not lower it
    CHECK(d.critical_dt() > stiff_only.critical_dt());  // the fine zones are the soft ones
    CHECK(d.critical_dt() > 4 * worst_case);
    CHECK(d.p_wave_speed() == Approx(std::sqrt(stiff.oedometric() / rho_stiff)).epsilon(1e-15));
    // the masses: each zone's own density (a node inside the soft part carries rho_soft)
    const D soft_only(fdm::rectangle_grid(xs, ys), soft, rho_soft);
    const std::size_t inner_soft = fdm::grid_node(8, 4, 7), inner_stiff = fdm::grid_node(8, 4, 2);
    CHECK(d.node_mass(inner_soft) == soft_only.node_mass(inner_soft));
    CHECK(d.node_mass(inner_stiff) == stiff_only.node_mass(inner_stiff));
    // measured: undamped, at 0.99 of the estimate from a random start the run stays bounded
    std::uint64_t seed = 7;
    for (std::size_t i = 0; i < d.node_count(); ++i) {
        seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
        const real a = static_cast<real>(seed >> 11) / static_cast<real>(1ULL << 53) - 0.5;
        d.set_node_velocity(i, Vec2(1e-3 * a, -2e-3 * a));
    }
    d.fix("bottom", Fix::xy);
    const real e0 = d.kinetic_energy();
    real e_max = 0;
    for (int k = 0; k < 5000; ++k) {
        d.step(0.99 * d.critical_dt());
        e_max = std::max(e_max, d.kinetic_energy());
    }
    std::printf("per-zone critical step: 5000 undamped steps at 0.99 x critical_dt: max kinetic energy %.3e J of "
                "%.3e J at the start\n",
                e_max, e0);
    CHECK(e_max <= 2 * e0);
}

TEST_CASE("fdm materials: mass scaling uses each zone's own wave modulus", "[fdm][materials][own_step]") {
    const fdm::Elastic::params stiff{100e6, 0.3}, soft{2e6, 0.45};
    const auto xs = fdm::graded_axis(0, 4, 8, 3.0), ys = two_layer_axis(2.0, 4, 1.0, 6);
    fdm::Domain<> d(fdm::rectangle_grid(xs, ys), stiff, 2000);
    fdm::Domain<> stiff_only(fdm::rectangle_grid(xs, ys), stiff, 2000), soft_only(fdm::rectangle_grid(xs, ys), soft, 900);
    d.enable_mass_scaling(0.5);
    d.assign_material([](const Vec2& c) { return c.y() > 2.0; }, d.add_material(soft, 900));  // re-scaled at once
    stiff_only.enable_mass_scaling(0.5);
    soft_only.enable_mass_scaling(0.5);
    std::size_t same_soft = 0, same_stiff = 0, soft_nodes = 0, stiff_nodes = 0;
    for (std::size_t i = 0; i < d.node_count(); ++i) {
        const real y = d.node_reference_position(i).y();
        const bool edge_x = i % 9 == 0 || i % 9 == 8;
        if (y > 2.01 && !edge_x) {
            ++soft_nodes;
            same_soft += d.node_inertial_mass(i) == soft_only.node_inertial_mass(i);
        } else if (y < 1.99 && !edge_x) {
            ++stiff_nodes;
            same_stiff += d.node_inertial_mass(i) == stiff_only.node_inertial_mass(i);
        }
    }
    std::printf("mass scaling with two materials: %zu of %zu nodes inside the soft part and %zu of %zu inside the "
                "stiff part carry that material's scaled mass exactly\n",
                same_soft, soft_nodes, same_stiff, stiff_nodes);
    CHECK(d.critical_dt() == 0.5);
    CHECK(same_soft == soft_nodes);
    CHECK(same_stiff == stiff_nodes);
    CHECK(soft_nodes > 0);
    CHECK(stiff_nodes > 0);
}

// ---------------------------------------------------------------------------------
// A user-initialised constitutive state: a policy whose stiffness factor is state.
// ---------------------------------------------------------------------------------

namespace {
struct ScaledElastic {
    using params = fdm::Elastic::params;
    struct state {
        real factor = 1;  // the zone's stiffness relative to params
    };
    static void validate(const params& p) { fdm::Elastic::validate(p); }
    static void update(const params& p, state& st, SymTensor& s, const SymTensor& de) noexcept {
        const real G = st.factor * p.shear(), l = st.factor * p.bulk() - 2 * G / 3;
        const real v = l * (de.xx + de.yy + de.zz);
        s.xx += v + 2 * G * de.xx;
        s.yy += v + 2 * G * de.yy;
        s.zz += v + 2 * G * de.zz;
        s.xy += 2 * G * de.xy;
    }
    [[nodiscard]] static real wave_modulus(const params& p) noexcept { return p.oedometric(); }
};
}  // namespace

TEST_CASE("fdm materials: a constitutive state initialised by zone and centre", "[fdm][materials][state_init]") {
    const auto xs = fdm::graded_axis(0, 2, 4), ys = fdm::graded_axis(0, 2, 4);
    fdm::Domain<ScaledElastic, fdm::PlaneStrain, fdm::NoDamping> d(fdm::rectangle_grid(xs, ys), {10e6, 0.3}, 2000);
    d.initialize_state([](std::size_t z, const Vec2& c) { return ScaledElastic::state{1 + 0.5 * c.y() + 0.01 * real(z)}; });
    const real e = 1e-4;  // a uniform vertical strain rate imposed on every node
    for (std::size_t i = 0; i < d.node_count(); ++i)
        d.prescribe_node_velocity(i, Vec2(0, -e * d.node_reference_position(i).y()), Fix::xy);
    const real dt = d.critical_dt();
    d.step(dt);
    const fdm::Elastic::params p{10e6, 0.3};
    real worst = 0;
    for (std::size_t z = 0; z < d.zone_count(); ++z) {
        const real f = 1 + 0.5 * d.zone_centroid(z).y() + 0.01 * real(z);
        CHECK(d.triangle_state(z, 2).factor == f);
        worst = std::max(worst, std::abs(d.zone_stress(z).yy - f * p.oedometric() * (-e * dt)) / (p.oedometric() * e * dt));
    }
    std::printf("initialised state: sigma_yy = factor(z, centre) M de_yy in every zone, max error %.2e\n", worst);
    CHECK(worst <= 1e-12);
}

// ---------------------------------------------------------------------------------
// Save/restore and output with materials.
// ---------------------------------------------------------------------------------

TEST_CASE("fdm materials: save and restore keep the materials; the run continues bit-identically",
          "[fdm][materials][material_state]") {
    using MC = fdm::Domain<fdm::MohrCoulomb>;
    const fdm::MohrCoulomb::params weak{.E = 1e7, .nu = 0.3, .cohesion = 0, .friction = 15, .dilation = 5};
    const fdm::MohrCoulomb::params strong{.E = 4e7, .nu = 0.25, .cohesion = 20e3, .friction = 35, .dilation = 0};
    const auto make = [&] {
        fdm::Mesh m = fdm::rectangle_grid(fdm::graded_axis(0, 4, 8, 2.0), fdm::graded_axis(0, 2, 6));
        MC d(std::move(m), weak, 1800);
        d.fix("bottom", Fix::xy);
        d.fix("left", Fix::x);
        d.fix("right", Fix::x);
        d.set_gravity(Vec2(0, -9.81));
        d.add_traction("top", Vec2(5e3, -50e3));  // a sheared surface load
        return d;
    };
    MC a = make();
    a.assign_material([](const Vec2& c) { return c.x() < 1.0; }, a.add_material(strong, 2200));  // a stiff column
    a.initialize_state([](std::size_t, const Vec2& c) { return fdm::MohrCoulomb::state{.flags = 0, .plastic_shear = 1e-3 * c.y()}; });
    for (int k = 0; k < 300; ++k) a.step(a.critical_dt());
    const auto file = scratch("materials_state.bin");
    a.save(file);
    for (int k = 0; k < 200; ++k) a.step(a.critical_dt());
    MC b = make();  // one material: the materials and their zones come from the file
    b.restore(file);
    bool same_materials = b.material_count() == 2 && b.density(1) == 2200 && b.material(1).cohesion == strong.cohesion;
    for (std::size_t z = 0; z < a.zone_count(); ++z) same_materials = same_materials && a.zone_material(z) == b.zone_material(z);
    CHECK(b.critical_dt() == a.critical_dt());
    for (int k = 0; k < 200; ++k) b.step(b.critical_dt());
    bool same = a.unbalanced_force_ratio() == b.unbalanced_force_ratio() && a.step_count() == b.step_count();
    std::size_t yielded = 0;
    for (std::size_t i = 0; i < a.node_count(); ++i)
        same = same && a.node_position(i) == b.node_position(i) && a.node_velocity(i) == b.node_velocity(i);
    for (std::size_t z = 0; z < a.zone_count(); ++z)
        for (int t = 0; t < 4; ++t) {
            const SymTensor &s = a.triangle_stress(z, t), &r = b.triangle_stress(z, t);
            same = same && s.xx == r.xx && s.yy == r.yy && s.zz == r.zz && s.xy == r.xy &&
                   a.triangle_state(z, t).plastic_shear == b.triangle_state(z, t).plastic_shear;
            yielded += a.triangle_state(z, t).elastic() ? 0 : 1;
        }
    std::size_t column = 0;
    for (std::size_t z = 0; z < a.zone_count(); ++z) column += a.zone_material(z) == 1 ? 1 : 0;
    std::printf("save/restore with 2 materials (%zu zones of the column): 300 steps, save, 200 more vs restore + 200: "
                "%s; materials %s; %zu triangles yielding\n",
                column, same ? "bit-identical" : "DIFFERENT", same_materials ? "restored" : "DIFFERENT", yielded);
    CHECK(same_materials);
    CHECK(same);
    // output: the material index per zone
    const auto vtu = scratch("materials.vtu");
    fdm::zone_vtu(a).write(vtu);
    std::ifstream in(vtu);
    std::stringstream text;
    text << in.rdbuf();
    CHECK_THAT(text.str(), Catch::Contains("Name=\"material\""));
}

// ---------------------------------------------------------------------------------
// Bad input.
// ---------------------------------------------------------------------------------

TEST_CASE("fdm materials: bad input gives an input_error naming the field", "[fdm][materials][bad_materials]") {
    fdm::Mesh m = fdm::rectangle_grid(fdm::graded_axis(0, 2, 4), fdm::graded_axis(0, 1, 2));
    m.add_zone_group("none", {});
    CHECK_THROWS_WITH(m.add_zone_group("far", {8}), Catch::Contains("fdm zone group \"far\" zone = 8"));
    const fdm::Elastic::params clay{4e6, 0.4};
    fdm::Domain<> d(std::move(m), clay, 1500);
    CHECK_THROWS_WITH(d.add_material(clay, -1.0), Catch::Contains("fdm material 1 density = -1"));
    CHECK_THROWS_WITH(d.add_material(clay, 0.0), Catch::Contains("fdm material 1 density = 0"));
    CHECK_THROWS_WITH(d.add_material({-4e6, 0.3}, 1500), Catch::Contains("fdm::Elastic E = -4"));
    CHECK(d.material_count() == 1);
    CHECK_THROWS_WITH(d.assign_material([](const Vec2&) { return true; }, 1),
                      Catch::Contains("fdm material index = 1") && Catch::Contains("must be < 1"));
    const std::size_t soft = d.add_material({1e6, 0.3}, 1200);
    CHECK_THROWS_WITH(d.assign_material([](const Vec2& c) { return c.y() > 5.0; }, soft),
                      Catch::Contains("fdm::Domain::assign_material predicate") && Catch::Contains("no zone"));
    CHECK_THROWS_WITH(d.assign_material("none", soft), Catch::Contains("zone group \"none\" = empty"));
    CHECK_THROWS_WITH(d.assign_material("nowhere", soft), Catch::Contains("fdm zone group = \"nowhere\""));
    CHECK_THROWS_WITH(d.set_zone_material(8, soft), Catch::Contains("fdm zone = 8"));
    CHECK_THROWS_WITH(d.set_zone_material(0, 7), Catch::Contains("fdm material index = 7"));
    for (std::size_t z = 0; z < d.zone_count(); ++z) CHECK(d.zone_material(z) == 0);  // nothing half-assigned
    d.set_zone_material(0, soft);
    d.step(d.critical_dt());
    CHECK_THROWS_AS(d.set_zone_material(1, soft), state_error);
    std::printf("bad materials input: every case refused with an error naming its field\n");
}

// The FDM reference domain (fdm::Domain): patch tests, closed-form verification
// (../shared/reference/continuum.md), bad input, loads, output, checkpoints. The
// stability of the explicit step is in test_fdm_stability.cpp.
// Every case prints its measured figures.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <numbers>
#include <string>
#include <vector>

#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/fdm/mohr_coulomb.hpp"
#include "dfcouple/fdm/output.hpp"

#include "fdm_fixtures.hpp"
#include "fixtures.hpp"

using namespace dfcouple;
using fdm::Fix;
using test::clay, test::clay_rho, test::distorted_grid, test::Lcg;

namespace {

bool on_boundary(std::size_t nx, std::size_t ny, std::size_t n) {
    const std::size_t i = n % (nx + 1), j = n / (nx + 1);
    return i == 0 || j == 0 || i == nx || j == ny;
}

SymTensor elastic_stress(const fdm::Elastic::params& p, const SymTensor& e) {
    SymTensor s;
    fdm::Elastic::state st;
    fdm::Elastic::update(p, st, s, e);
    return s;
}

real max_diff(const SymTensor& a, const SymTensor& b) {
    return std::max({std::abs(a.xx - b.xx), std::abs(a.yy - b.yy), std::abs(a.zz - b.zz), std::abs(a.xy - b.xy)});
}

real norm(const SymTensor& a) { return std::max({std::abs(a.xx), std::abs(a.yy), std::abs(a.zz), std::abs(a.xy)}); }

}  // namespace

static_assert(ContinuumDomain<fdm::Domain<>>);
static_assert(ContinuumDomain<fdm::Domain<fdm::Elastic, fdm::Axisymmetric, fdm::NoDamping>>);
static_assert(ConstitutiveModel<fdm::Elastic>);

// ---------------------------------------------------------------------------------
// Patch tests: a linear velocity field imposed on every node of a distorted mesh
// gives one uniform stress in every sub-zone triangle and zero force at every
// interior node, to round-off.
// ---------------------------------------------------------------------------------

TEMPLATE_TEST_CASE("fdm patch test: a linear field on a distorted mesh, plane strain", "[fdm][patch]", fdm::Mixed,
                   fdm::ConstantStrain) {
    const std::size_t nx = 7, ny = 5;
    fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::NoDamping, TestType> d(
        distorted_grid(nx, ny, -1.0, 3.0, 2.0, 0.2, 7), clay, clay_rho);
    const real lxx = 1e-3, lxy = -2e-3, lyx = 0.5e-3, lyy = -1.5e-3;
    const Vec2 c(0.3e-3, -0.7e-3);
    for (std::size_t i = 0; i < d.node_count(); ++i) {
        const Vec2 x = d.node_reference_position(i);
        d.prescribe_node_velocity(i, Vec2(lxx * x.x() + lxy * x.y(), lyx * x.x() + lyy * x.y()) + c, Fix::xy);
    }
    const real dt = d.critical_dt();
    d.step(dt);
    const SymTensor expected = elastic_stress(clay, {lxx * dt, lyy * dt, 0, 0.5 * (lxy + lyx) * dt});
    real stress_err = 0, force_err = 0;
    for (std::size_t z = 0; z < d.zone_count(); ++z)
        for (int t = 0; t < 4; ++t) stress_err = std::max(stress_err, max_diff(d.triangle_stress(z, t), expected));
    for (std::size_t i = 0; i < d.node_count(); ++i)
        if (!on_boundary(nx, ny, i)) force_err = std::max(force_err, d.node_force(i).norm() / d.node_applied_force(i));
    std::printf("patch (plane strain, %s): max stress error %.2e of %.3e Pa, max interior |F| / applied %.2e\n",
                TestType::name, stress_err, norm(expected), force_err);
    CHECK(stress_err <= 1e-12 * norm(expected));
    CHECK(force_err <= 1e-12);
}

TEMPLATE_TEST_CASE("fdm patch test: u_r = a r, u_z = b z + c on a distorted mesh, axisymmetric", "[fdm][patch]",
                   fdm::Mixed, fdm::ConstantStrain) {
    const std::size_t nx = 6, ny = 6;
    fdm::Domain<fdm::Elastic, fdm::Axisymmetric, fdm::NoDamping, TestType> d(
        distorted_grid(nx, ny, 0.0, 2.0, 3.0, 0.2, 11), clay, clay_rho);
    const real a = 1e-3, b = -2.5e-3, c = 0.4e-3;
    for (std::size_t i = 0; i < d.node_count(); ++i) {
        const Vec2 x = d.node_reference_position(i);
        d.prescribe_node_velocity(i, Vec2(a * x.x(), b * x.y() + c), Fix::xy);
    }
    for (const std::size_t i : d.mesh().node_group("left")) CHECK(d.is_fixed(i, 0));  // the axis: u_r = 0
    const real dt = d.critical_dt();
    d.step(dt);
    const SymTensor expected = elastic_stress(clay, {a * dt, b * dt, a * dt, 0});
    real stress_err = 0, force_err = 0;
    for (std::size_t z = 0; z < d.zone_count(); ++z)
        for (int t = 0; t < 4; ++t) stress_err = std::max(stress_err, max_diff(d.triangle_stress(z, t), expected));
    for (std::size_t i = 0; i < d.node_count(); ++i)
        if (!on_boundary(nx, ny, i)) force_err = std::max(force_err, d.node_force(i).norm() / d.node_applied_force(i));
    std::printf("patch (axisymmetric, %s): max stress error %.2e of %.3e Pa, max interior |F| / applied %.2e\n",
                TestType::name, stress_err, norm(expected), force_err);
    CHECK(stress_err <= 1e-12 * norm(expected));
    CHECK(force_err <= 1e-12);
}

// ---------------------------------------------------------------------------------
// Elastic layer: oedometric settlement, gravity with lateral rollers, K0 at rest.
// ---------------------------------------------------------------------------------

namespace {
// The largest difference between the vector-lane zone kernel and the scalar one, over
// `rounds` calls on one distorted zone with the same velocities and stresses, relative
// to the largest magnitude of each output (corner forces, stresses); the two must agree
// (bit for bit where the compiler contracts no multiply-add: the same operations per
// lane). A zone that stays elastic and one that yields every round (Mohr-Coulomb, c = 0).
template <class C, class Disc, bool Large>
std::array<real, 3> lanes_against_scalar(const typename C::params& p, real s0, real vscale, int rounds) {
    using K = fdm::ZoneKernel<C, fdm::PlaneStrain, Disc>;
    const auto mat = fdm::prepared_material<C>::get(p);
    const std::array<std::uint32_t, 4> q{0, 1, 2, 3};
    real X[4]{0.1, 1.3, 1.1, -0.2}, Y[4]{-0.05, 0.2, 1.4, 0.9};  // convex, no two sides parallel
    const real VX[4]{0.3 * vscale, -0.7 * vscale, 0.11 * vscale, 0.5 * vscale};
    const real VY[4]{-0.9 * vscale, 0.4 * vscale, 0.8 * vscale, -0.25 * vscale};
    std::array<SymTensor, 4> sl, ss;
    for (int t = 0; t < 4; ++t) sl[t] = ss[t] = SymTensor{s0 * (1 + 0.1 * t), s0 * (2 - 0.2 * t), 1.5 * s0, 0.07 * s0 * t};
    std::array<typename C::state, 4> stl{}, sts{};
    real cfl[8], cfs[8];
    std::array<real, 3> worst{0, 0, 0};
    for (int r = 0; r < rounds; ++r) {
        const bool okl = K::template zone_lanes<Large>(mat, q, X, Y, VX, VY, sl.data(), stl.data(), cfl, 1e-3);
        const bool oks = K::template zone_scalar<Large>(mat, q, X, Y, VX, VY, ss.data(), sts.data(), cfs, 1e-3);
        CHECK(okl == oks);
        real fmax = 0, smax = 0, df = 0, ds = 0;
        for (int k = 0; k < 8; ++k) {
            fmax = std::max(fmax, std::abs(cfs[k]));
            df = std::max(df, std::abs(cfl[k] - cfs[k]));
        }
        for (int t = 0; t < 4; ++t)
            for (const auto m : {&SymTensor::xx, &SymTensor::yy, &SymTensor::zz, &SymTensor::xy}) {
                smax = std::max(smax, std::abs(ss[t].*m));
                ds = std::max(ds, std::abs(sl[t].*m - ss[t].*m));
            }
        worst[0] = std::max(worst[0], df / fmax);
        worst[1] = std::max(worst[1], ds / smax);
    }
    if constexpr (hooks::has_yield_flag<C>)
        for (int t = 0; t < 4; ++t) worst[2] += stl[t].elastic() ? 0 : 1;  // yielded in the last round
    return worst;
}
}  // namespace

TEST_CASE("fdm zone kernel: the vector lanes give the scalar kernel's forces and stresses", "[fdm][patch]") {
    const fdm::Elastic::params el{1e8, 0.3};
    const fdm::MohrCoulomb::params mc{.E = 1e8, .nu = 0.3, .cohesion = 0, .friction = 10};
    std::vector<std::pair<const char*, std::array<real, 3>>> cases{
        {"elastic, mixed", lanes_against_scalar<fdm::Elastic, fdm::Mixed, false>(el, -1e5, 1, 4)},
        {"elastic, mixed, large strain", lanes_against_scalar<fdm::Elastic, fdm::Mixed, true>(el, -1e5, 1, 4)},
        {"elastic, constant strain", lanes_against_scalar<fdm::Elastic, fdm::ConstantStrain, false>(el, -1e5, 1, 4)},
        {"mohr-coulomb, mixed", lanes_against_scalar<fdm::MohrCoulomb, fdm::Mixed, false>(mc, -1e5, 1, 4)},
        {"mohr-coulomb, mixed, large strain", lanes_against_scalar<fdm::MohrCoulomb, fdm::Mixed, true>(mc, -1e5, 1, 4)},
        {"mohr-coulomb, elastic zone", lanes_against_scalar<fdm::MohrCoulomb, fdm::Mixed, false>(
                                           {.E = 1e8, .nu = 0.3, .cohesion = 1e9, .friction = 30}, -1e5, 1e-3, 4)},
    };
    for (const auto& [name, d] : cases) {
        std::printf("zone kernel lanes vs scalar, %s: corner forces %.2e, stresses %.2e (relative)\n", name, d[0], d[1]);
        CHECK(d[0] <= 1e-13);
        CHECK(d[1] <= 1e-13);
    }
    CHECK(cases[3].second[2] == 4);  // the yielding zone yielded in every triangle (the lane return)
    CHECK(cases[4].second[2] == 4);
    CHECK(cases[5].second[2] == 0);  // and the elastic one in none
}

TEST_CASE("fdm Mohr-Coulomb: the lane update is update() per triangle, flags and plastic shear included",
          "[fdm][patch]") {
    // trials of every kind: elastic, onto S13 in line, out of line (edges, tension),
    // one lane of a kind at a time and mixed in one zone
    const fdm::MohrCoulomb::params mp{.E = 1e8, .nu = 0.3, .cohesion = 5e3, .friction = 25, .dilation = 5,
                                      .tension = 2e3};
    const auto c = fdm::MohrCoulomb::prepare(mp);
    std::uint64_t seed = 12345;
    const auto uniform = [&seed] {  // in [-1, 1)
        seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
        return static_cast<real>(seed >> 11) / static_cast<real>(1ULL << 52) - 1;
    };
    int differ = 0, yielded = 0, out_of_line_kinds = 0;
    for (int z = 0; z < 2000; ++z) {
        SymTensor s[4], de[4];
        fdm::MohrCoulomb::state sl[4], ss[4];
        for (int k = 0; k < 4; ++k) {
            s[k] = {-1e5 + 8e4 * uniform(), -1e5 + 8e4 * uniform(), -1e5 + 8e4 * uniform(), 3e4 * uniform()};
            de[k] = {2e-4 * uniform(), 2e-4 * uniform(), 0, 2e-4 * uniform()};
            sl[k].flags = ss[k].flags = static_cast<std::uint8_t>(z % 16);  // the old flags are cleared
            sl[k].plastic_shear = ss[k].plastic_shear = 1e-3 * (k + 1);
        }
        using V4 = fdm::lanes::V4;
        V4 xx, yy, zz, xy, dxx, dyy, dzz, dxy;
        fdm::lanes::load(s, xx, yy, zz, xy);
        fdm::lanes::load(de, dxx, dyy, dzz, dxy);
        fdm::MohrCoulomb::update_lanes(c, sl, xx, yy, zz, xy, dxx, dyy, dzz, dxy);
        SymTensor out[4];
        fdm::lanes::store(out, xx, yy, zz, xy);
        for (int k = 0; k < 4; ++k) {
            SymTensor r = s[k];
            fdm::MohrCoulomb::update(c, ss[k], r, de[k]);
            differ += (r.xx != out[k].xx || r.yy != out[k].yy || r.zz != out[k].zz || r.xy != out[k].xy ||
                       sl[k].flags != ss[k].flags || sl[k].plastic_shear != ss[k].plastic_shear)
                          ? 1
                          : 0;
            yielded += ss[k].elastic() ? 0 : 1;
            out_of_line_kinds |= ss[k].tension() ? 1 : 0;
        }
    }
    std::printf("Mohr-Coulomb lanes vs update(): %d of 8000 triangles differ; %d yielded, tension returns: %s\n",
                differ, yielded, out_of_line_kinds ? "yes" : "no");
    CHECK(differ == 0);
    CHECK(yielded > 1000);  // the returns are exercised, not only the elastic test
    CHECK(yielded < 7000);
    CHECK(out_of_line_kinds == 1);
}

TEST_CASE("fdm oedometric layer: a full-width load q settles q H / M", "[fdm][static]") {
    const real W = 1.0, H = 2.0, q = 10e3;
    const auto xs = fdm::graded_axis(0, W, 3), ys = fdm::graded_axis(0, H, 12, 0.5);
    fdm::Domain<> d(fdm::rectangle_grid(xs, ys), clay, clay_rho);
    d.fix("bottom", Fix::xy);
    d.fix("left", Fix::x);
    d.fix("right", Fix::x);
    d.add_pressure("top", q);
    const fdm::SolveResult r = d.solve(1e-8, 100000);
    const real expected = q * H / clay.oedometric();
    real worst = 0;
    for (const std::size_t i : d.mesh().node_group("top"))
        worst = std::max(worst, std::abs(-d.node_displacement(i).y() - expected) / expected);
    std::printf("oedometer: %zu steps to ratio %.2e; settlement %.6e m vs q H / M = %.6e m, error %.2e\n", r.steps,
                r.ratio, -d.node_displacement(d.mesh().node_group("top")[1]).y(), expected, worst);
    CHECK(r.converged);
    CHECK(worst <= 1e-3);
    const Vec2 base = d.reaction("bottom");
    std::printf("oedometer: base reaction %.6e N/m vs q W = %.6e N/m\n", base.y(), q * W);
    CHECK(base.y() == Approx(q * W).epsilon(1e-6));
}

TEST_CASE("fdm gravity on an elastic layer with lateral rollers: sigma_yy = -gamma z, sigma_xx = nu/(1-nu) sigma_yy",
          "[fdm][static]") {
    const real W = 1.0, H = 4.0, g = 9.81, gamma = clay_rho * g;
    const auto xs = fdm::graded_axis(0, W, 2), ys = fdm::graded_axis(0, H, 16, 0.5);
    fdm::Domain<> d(fdm::rectangle_grid(xs, ys), clay, clay_rho);
    d.fix("bottom", Fix::xy);
    d.fix("left", Fix::x);
    d.fix("right", Fix::x);
    d.set_gravity(Vec2(0, -g));
    const fdm::SolveResult r = d.solve(1e-8, 100000);
    const real k = clay.nu / (1 - clay.nu);
    real err_yy = 0, err_xx = 0;
    for (std::size_t z = 0; z < d.zone_count(); ++z) {
        const real depth = H - d.zone_centroid(z).y();
        const SymTensor s = d.zone_stress(z);
        err_yy = std::max(err_yy, std::abs(s.yy + gamma * depth) / (gamma * H));
        err_xx = std::max(err_xx, std::abs(s.xx + k * gamma * depth) / (k * gamma * H));
    }
    std::printf("gravity layer: %zu steps to ratio %.2e; max error of sigma_yy %.2e, of sigma_xx %.2e (of the base value)\n",
                r.steps, r.ratio, err_yy, err_xx);
    CHECK(r.converged);
    CHECK(err_yy <= 1e-4);
    CHECK(err_xx <= 1e-4);
    CHECK(d.reaction("bottom").y() == Approx(gamma * W * H).epsilon(1e-6));
}

TEST_CASE("fdm an initial K0 stress field under gravity stays in equilibrium", "[fdm][static]") {
    const real W = 2.0, H = 4.0, g = 9.81, gamma = clay_rho * g, k0 = 0.55;
    const auto xs = fdm::graded_axis(0, W, 4), ys = fdm::graded_axis(0, H, 16, 0.5);
    fdm::Domain<> d(fdm::rectangle_grid(xs, ys), clay, clay_rho);
    d.fix("bottom", Fix::xy);
    d.fix("left", Fix::x);
    d.fix("right", Fix::x);
    d.set_gravity(Vec2(0, -g));
    d.initialize_stress(fdm::geostatic_stress(gamma, H, k0));
    const SymTensor s0 = d.zone_stress(0);
    d.step(d.critical_dt());
    const real first_ratio = d.unbalanced_force_ratio();
    for (int s = 0; s < 2000; ++s) d.step(d.critical_dt());
    real umax = 0;
    for (std::size_t i = 0; i < d.node_count(); ++i) umax = std::max(umax, d.node_displacement(i).norm());
    const real scale = gamma * H * H / clay.oedometric();
    const SymTensor s1 = d.zone_stress(0);
    std::printf("K0 field: ratio after one step %.2e; max |u| after 2000 steps %.2e m (gamma H^2 / M = %.2e m); "
                "base stress change %.2e Pa of %.3e Pa\n",
                first_ratio, umax, scale, max_diff(s0, s1), norm(s0));
    CHECK(first_ratio <= 1e-12);
    CHECK(umax <= 1e-12 * scale);
    CHECK(max_diff(s0, s1) <= 1e-10 * norm(s0));
}

// ---------------------------------------------------------------------------------
// Lame thick cylinder under internal pressure: a = 1, b = 2, 20 zones across the wall.
// ---------------------------------------------------------------------------------

namespace {
constexpr real lame_a = 1, lame_b = 2, lame_p = 100e3;
constexpr test::LameCylinder lame{lame_a, lame_b, lame_p};
real lame_u(real r) {
    const real E = clay.E, nu = clay.nu;
    return (1 + nu) * lame_p * lame_a * lame_a / (E * (lame_b * lame_b - lame_a * lame_a)) * ((1 - 2 * nu) * r + lame_b * lame_b / r);
}
}  // namespace

TEST_CASE("fdm Lame thick cylinder, plane strain (quarter ring)", "[fdm][lame]") {
    const std::size_t nr = 20, nt = 24;
    const auto rs = fdm::graded_axis(lame_a, lame_b, nr);
    fdm::Mesh m = fdm::structured_grid(nr, nt, [&](std::size_t i, std::size_t j) {
        const real t = 0.5 * std::numbers::pi * static_cast<real>(j) / static_cast<real>(nt);
        return Vec2(rs[i] * std::cos(t), rs[i] * std::sin(t));
    });
    fdm::Domain<> d(std::move(m), clay, clay_rho);
    d.fix("bottom", Fix::y);  // theta = 0
    d.fix("top", Fix::x);     // theta = 90 degrees
    d.add_pressure("left", lame_p);  // r = a
    const fdm::SolveResult r = d.solve(1e-6, 200000, 1.0);
    const auto [err_r, err_t] = test::lame_stress_errors(d, lame);
    real err_u = 0;
    for (std::size_t i = 0; i < d.node_count(); ++i) {
        const Vec2 x = d.node_reference_position(i);
        const real ur = d.node_displacement(i).dot(x.normalized());
        err_u = std::max(err_u, std::abs(ur - lame_u(x.norm())) / lame_u(lame_a));
    }
    std::printf("Lame, plane strain, %zu x %zu zones: %zu steps to ratio %.2e; max error sigma_r %.3f %% of p, "
                "sigma_theta %.3f %%, u_r %.3f %% of u(a)\n",
                nr, nt, r.steps, r.ratio, 100 * err_r, 100 * err_t, 100 * err_u);
    CHECK(r.converged);
    CHECK(err_r <= 5e-3);
    CHECK(err_t <= 5e-3);
    CHECK(err_u <= 5e-3);
}

TEST_CASE("fdm Lame thick cylinder, axisymmetric (plane strain along the axis)", "[fdm][lame]") {
    const std::size_t nr = 20;
    const auto rs = fdm::graded_axis(lame_a, lame_b, nr), zs = fdm::graded_axis(0, 0.05, 1);
    fdm::Domain<fdm::Elastic, fdm::Axisymmetric> d(fdm::rectangle_grid(rs, zs), clay, clay_rho);
    d.fix("bottom", Fix::y);
    d.fix("top", Fix::y);
    d.add_pressure("left", lame_p);
    const fdm::SolveResult r = d.solve(1e-8, 200000);
    real err_r = 0, err_t = 0, err_z = 0, err_u = 0;
    const real sz = 2 * clay.nu * lame_p * lame_a * lame_a / (lame_b * lame_b - lame_a * lame_a);
    for (std::size_t z = 0; z < d.zone_count(); ++z) {
        const real rc = d.zone_centroid(z).x();
        const SymTensor s = d.zone_stress(z);
        err_r = std::max(err_r, std::abs(s.xx - lame.sigma_r(rc)) / lame_p);
        err_t = std::max(err_t, std::abs(s.zz - lame.sigma_t(rc)) / lame.sigma_t(rc));
        err_z = std::max(err_z, std::abs(s.yy - sz) / sz);
    }
    for (std::size_t i = 0; i < d.node_count(); ++i) {
        const Vec2 x = d.node_reference_position(i);
        err_u = std::max(err_u, std::abs(d.node_displacement(i).x() - lame_u(x.x())) / lame_u(lame_a));
    }
    std::printf("Lame, axisymmetric, %zu zones across: %zu steps to ratio %.2e; max error sigma_r %.3f %% of p, "
                "sigma_theta %.3f %%, sigma_z %.3f %%, u_r %.3f %% of u(a)\n",
                nr, r.steps, r.ratio, 100 * err_r, 100 * err_t, 100 * err_z, 100 * err_u);
    CHECK(r.converged);
    CHECK(err_r <= 5e-3);
    CHECK(err_t <= 5e-3);
    CHECK(err_u <= 5e-3);
}

namespace {
// u_r at the inner face of the quarter ring (nr x nt zones), over Lame's value.
template <class Discretization>
real lame_inner_displacement_ratio(real nu, std::size_t nr, std::size_t nt, std::size_t& steps) {
    const auto rs = fdm::graded_axis(lame_a, lame_b, nr);
    fdm::Mesh m = fdm::structured_grid(nr, nt, [&](std::size_t i, std::size_t j) {
        const real t = 0.5 * std::numbers::pi * static_cast<real>(j) / static_cast<real>(nt);
        return Vec2(rs[i] * std::cos(t), rs[i] * std::sin(t));
    });
    const fdm::Elastic::params mat{clay.E, nu};
    fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::LocalDamping, Discretization> d(std::move(m), mat, clay_rho);
    d.fix("bottom", Fix::y);
    d.fix("top", Fix::x);
    d.add_pressure("left", lame_p);
    const fdm::SolveResult r = d.solve(1e-6, 1000000, 1.0);
    REQUIRE(r.converged);
    steps = r.steps;
    const real ua = (1 + nu) * lame_p * lame_a * lame_a / (mat.E * (lame_b * lame_b - lame_a * lame_a)) *
                    ((1 - 2 * nu) * lame_a + lame_b * lame_b / lame_a);
    return d.node_displacement(0).x() / ua;
}
}  // namespace

TEST_CASE("fdm near incompressibility (nu = 0.499) the mixed discretization does not lock, constant strain does",
          "[fdm][locking]") {
    std::size_t sm = 0, sc = 0;
    const real mixed = lame_inner_displacement_ratio<fdm::Mixed>(0.499, 8, 6, sm);
    const real plain = lame_inner_displacement_ratio<fdm::ConstantStrain>(0.499, 8, 6, sc);
    std::printf("locking, Lame ring 8 x 6 zones, nu = 0.499: u_r(a) / Lame = %.4f mixed (%zu steps), %.4f constant "
                "strain (%zu steps)\n",
                mixed, sm, plain, sc);
    CHECK(std::abs(mixed - 1) <= 0.03);
    CHECK(plain <= 0.6);  // locked: less than 60 % of the true displacement
}

// ---------------------------------------------------------------------------------
// 1D wave in a laterally constrained column: a step stress at the top.
// ---------------------------------------------------------------------------------

TEST_CASE("fdm 1D elastic wave: arrival at L / c_p and particle velocity sigma0 / (rho c_p)", "[fdm][wave]") {
    const real L = 10, sigma0 = 10e3;
    const std::size_t n = 200;  // zones along the column of length 2 L
    const real h = 2 * L / static_cast<real>(n);
    const auto xs = fdm::graded_axis(0, h, 1), ys = fdm::graded_axis(0, 2 * L, n);
    fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::NoDamping> d(fdm::rectangle_grid(xs, ys), clay, clay_rho);
    d.fix("left", Fix::x);
    d.fix("right", Fix::x);
    d.fix("bottom", Fix::xy);
    d.add_pressure("top", sigma0);
    const real cp = d.p_wave_speed(), dt = 0.5 * h / cp;  // Courant number 0.5
    REQUIRE(cp == Approx(std::sqrt(clay.oedometric() / clay_rho)));
    const std::size_t probe = fdm::grid_node(1, 0, n / 2);  // depth L
    const real v0 = sigma0 / (clay_rho * cp), t_arrival = L / cp;
    real t_half = -1, sum = 0;
    std::size_t count = 0;
    for (std::size_t s = 1; d.time() < 2.9 * L / cp; ++s) {
        d.step(dt);
        const real t = (static_cast<real>(s) - 0.5) * dt;  // the half-step velocity's time
        const real v = -d.node_velocity(probe).y();
        if (t_half < 0 && v >= 0.5 * v0) t_half = t;
        if (t >= 1.5 * t_arrival) {
            sum += v;
            ++count;
        }
    }
    const real plateau = sum / static_cast<real>(count);
    std::printf("1D wave (Courant 0.5, %zu zones): arrival %.5f s vs L / c_p = %.5f s (zone transit %.5f s); "
                "plateau velocity %.6f m/s vs sigma0 / (rho c_p) = %.6f m/s, error %.3f %%\n",
                n, t_half, t_arrival, h / cp, plateau, v0, 100 * std::abs(plateau / v0 - 1));
    CHECK(std::abs(t_half - t_arrival) <= h / cp);
    CHECK(std::abs(plateau / v0 - 1) <= 0.02);
}

// ---------------------------------------------------------------------------------
// Bad input: the error names the field and the value.
// ---------------------------------------------------------------------------------

TEST_CASE("fdm bad input gives an input_error naming the field and value", "[fdm][input]") {
    const auto u2 = fdm::graded_axis(0, 1, 2);
    SECTION("nu = 0.5, nu <= -1, E <= 0") {
        CHECK_THROWS_AS(fdm::Domain<>(fdm::rectangle_grid(u2, u2), {4e6, 0.5}, clay_rho), input_error);
        CHECK_THROWS_WITH(fdm::Domain<>(fdm::rectangle_grid(u2, u2), {4e6, 0.5}, clay_rho),
                          Catch::Contains("fdm::Elastic nu = 0.5") && Catch::Contains("must be < 0.5"));
        CHECK_THROWS_WITH(fdm::Elastic::validate({4e6, 0.7}), Catch::Contains("nu = 0.7"));
        CHECK_THROWS_WITH(fdm::Elastic::validate({4e6, -1.0}), Catch::Contains("nu = -1"));
        CHECK_THROWS_WITH(fdm::Elastic::validate({0.0, 0.3}), Catch::Contains("fdm::Elastic E = 0"));
        CHECK_THROWS_WITH(fdm::Elastic::validate({-4e6, 0.3}), Catch::Contains("fdm::Elastic E = -4"));
        CHECK_THROWS_WITH(fdm::Domain<>(fdm::rectangle_grid(u2, u2), clay, -1.0), Catch::Contains("density = -1"));
        CHECK_THROWS_WITH(fdm::Domain<>(fdm::rectangle_grid(u2, u2), clay, clay_rho, fdm::LocalDamping{1.0}),
                          Catch::Contains("alpha = 1"));
    }
    SECTION("an inverted, a degenerate, a non-convex zone") {
        fdm::Mesh m;
        for (const Vec2& x : {Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1), Vec2(2, 0), Vec2(0.4, 0.4)}) m.add_node(x);
        m.add_zone({0, 1, 2, 3});
        CHECK_THROWS_WITH(m.add_zone({0, 3, 2, 1}),
                          Catch::Contains("fdm zone 1 nodes = (0, 3, 2, 1)") && Catch::Contains("inverted"));
        CHECK_THROWS_WITH(m.add_zone({0, 1, 4, 2}), Catch::Contains("fdm zone 1 nodes = (0, 1, 4, 2)") &&
                                                        Catch::Contains("degenerate"));
        CHECK_THROWS_WITH(m.add_zone({0, 1, 5, 3}), Catch::Contains("fdm zone 1") && Catch::Contains("not convex"));
        CHECK_THROWS_WITH(m.add_zone({0, 1, 1, 3}), Catch::Contains("appears twice"));
        CHECK(m.zone_count() == 1);
        // a node moved after the zones were made: the domain checks the mesh again
        fdm::Mesh g = fdm::rectangle_grid(u2, u2);
        g.set_node(fdm::grid_node(2, 1, 1), Vec2(0.2, 0.2));
        CHECK_THROWS_WITH(fdm::Domain<>(g, clay, clay_rho), Catch::Contains("fdm zone 0 nodes = (0, 1, 4, 3)"));
    }
    SECTION("a missing group name") {
        fdm::Domain<> d(fdm::rectangle_grid(u2, u2), clay, clay_rho);
        CHECK_THROWS_AS(d.fix("tpo", Fix::xy), input_error);
        CHECK_THROWS_WITH(d.fix("tpo", Fix::xy), Catch::Contains("fdm node group = \"tpo\": no such group") &&
                                                     Catch::Contains("bottom, left, right, top"));
        CHECK_THROWS_WITH(d.add_pressure("base", 1.0), Catch::Contains("fdm edge group = \"base\": no such group"));
        CHECK_THROWS_WITH(d.reaction("nowhere"), Catch::Contains("\"nowhere\""));
    }
    SECTION("an edge group that is no zone edge, a load on an inner edge, a node off the axis side") {
        fdm::Mesh g = fdm::rectangle_grid(u2, u2);
        g.add_edge_group("diagonal", {{0, 4}});
        CHECK_THROWS_WITH(fdm::Domain<>(g, clay, clay_rho),
                          Catch::Contains("fdm edge group \"diagonal\" edge = (0, 4)") && Catch::Contains("not an edge"));
        fdm::Mesh h = fdm::rectangle_grid(u2, u2);
        h.add_edge_group("inner", {{1, 4}});
        fdm::Domain<> d(h, clay, clay_rho);
        CHECK_THROWS_WITH(d.add_pressure("inner", 1.0), Catch::Contains("edge = (1, 4)") &&
                                                            Catch::Contains("not a boundary edge"));
        const auto xs = fdm::graded_axis(-1, 1, 2);
        CHECK_THROWS_WITH((fdm::Domain<fdm::Elastic, fdm::Axisymmetric>(fdm::rectangle_grid(xs, u2), clay, clay_rho)),
                          Catch::Contains("fdm node 0 x (the radius, axisymmetric) = -1"));
    }
}

// ---------------------------------------------------------------------------------
// Loads and conditions through other doors: coupling forces, prescribed velocity,
// a user's constitutive policy, VTK output.
// ---------------------------------------------------------------------------------

TEST_CASE("fdm coupling forces load the nodes like the equivalent pressure", "[fdm][loads]") {
    const real W = 0.5, H = 2.0, q = 10e3;
    const auto xs = fdm::graded_axis(0, W, 1), ys = fdm::graded_axis(0, H, 8);
    fdm::Domain<> d(fdm::rectangle_grid(xs, ys), clay, clay_rho);
    d.fix("bottom", Fix::xy);
    d.fix("left", Fix::x);
    d.fix("right", Fix::x);
    for (const std::size_t i : d.mesh().node_group("top")) d.set_coupling_force(i, Vec2(0, -q * W / 2));
    const fdm::SolveResult r = d.solve(1e-9, 100000);
    const real s = -d.node_displacement(d.mesh().node_group("top")[0]).y(), expected = q * H / clay.oedometric();
    std::printf("coupling forces as a load: %zu steps; settlement %.6e m vs q H / M = %.6e m (error %.2e)\n", r.steps, s,
                expected, std::abs(s / expected - 1));
    CHECK(r.converged);
    CHECK(s == Approx(expected).epsilon(1e-6));
    CHECK(d.node_mass(0) == Approx(clay_rho * W * (H / 8) / 4));
}

TEST_CASE("fdm edge loads: a traction equals the pressure it stands for; per radian they carry r", "[fdm][loads]") {
    const auto xs = fdm::graded_axis(0, 2, 4), ys = fdm::graded_axis(0, 1, 2);
    fdm::Domain<> p(fdm::rectangle_grid(xs, ys), clay, clay_rho), t(fdm::rectangle_grid(xs, ys), clay, clay_rho);
    p.add_pressure("top", 3e3);
    p.add_pressure("right", 1e3);
    t.add_traction("top", Vec2(0, -3e3));
    t.add_traction("right", Vec2(-1e3, 0));
    p.step(p.critical_dt());
    t.step(t.critical_dt());
    Vec2 total = Vec2::Zero();
    for (std::size_t i = 0; i < p.node_count(); ++i) {
        CHECK((p.node_force(i) - t.node_force(i)).norm() <= 1e-12 * 3e3);
        total += p.node_force(i);
    }
    CHECK(total.x() == Approx(-1e3 * 1.0));
    CHECK(total.y() == Approx(-3e3 * 2.0));
    // axisymmetric: the load on the top disc of radius 2 is q pi r^2, i.e. q r^2 / 2 per radian
    fdm::Domain<fdm::Elastic, fdm::Axisymmetric> a(fdm::rectangle_grid(xs, ys), clay, clay_rho);
    a.add_pressure("top", 3e3);
    a.step(a.critical_dt());
    real fy = 0;
    for (std::size_t i = 0; i < a.node_count(); ++i) fy += a.node_force(i).y();
    CHECK(fy == Approx(-3e3 * 2.0 * 2.0 / 2));
}

TEST_CASE("fdm prescribed velocity: a platen pushed by s reports the oedometric reaction", "[fdm][loads]") {
    const real W = 1.0, H = 2.0, v = 1e-3;
    const auto xs = fdm::graded_axis(0, W, 2), ys = fdm::graded_axis(0, H, 8);
    fdm::Domain<> d(fdm::rectangle_grid(xs, ys), clay, clay_rho);
    d.fix("bottom", Fix::xy);
    d.fix("left", Fix::x);
    d.fix("right", Fix::x);
    d.prescribe_velocity("top", Vec2(0, -v), Fix::y);
    const real dt = 0.9 * d.critical_dt();
    const int n = 200;
    for (int k = 0; k < n; ++k) d.step(dt);
    d.fix("top", Fix::y);  // hold the platen
    const fdm::SolveResult r = d.solve(1e-9, 100000);
    const real s = v * n * dt, expected = clay.oedometric() * s / H * W;
    const Vec2 reaction = d.reaction("top");
    std::printf("prescribed velocity: platen moved %.6e m (expected %.6e m); reaction %.6e N/m vs M s / H W = %.6e N/m\n",
                -d.node_displacement(d.mesh().node_group("top")[1]).y(), s, -reaction.y(), expected);
    CHECK(r.converged);
    CHECK(-d.node_displacement(d.mesh().node_group("top")[1]).y() == Approx(s).epsilon(1e-12));
    CHECK(-reaction.y() == Approx(expected).epsilon(1e-6));
    CHECK(d.reaction("bottom").y() == Approx(-reaction.y()).epsilon(1e-6));
    d.release("top", Fix::y);
    for (const std::size_t i : d.mesh().node_group("top")) CHECK_FALSE(d.is_fixed(i, 1));
    CHECK(d.is_fixed(d.mesh().node_group("top")[0], 0));  // the roller stays
}

namespace {
// A constitutive policy written outside the library: bulk and shear moduli, and a
// per-triangle count of updates as its state.
struct BulkShear {
    struct params {
        real K = 0, G = 0;
    };
    struct state {
        long updates = 0;
    };
    static void validate(const params& p) {
        require_positive("BulkShear K", p.K);
        require_positive("BulkShear G", p.G);
    }
    static void update(const params& p, state& st, SymTensor& s, const SymTensor& de) noexcept {
        const real ev = de.xx + de.yy + de.zz, l = p.K * ev - 2 * p.G * ev / 3;
        s.xx += l + 2 * p.G * de.xx;
        s.yy += l + 2 * p.G * de.yy;
        s.zz += l + 2 * p.G * de.zz;
        s.xy += 2 * p.G * de.xy;
        ++st.updates;
    }
    static real wave_modulus(const params& p) noexcept { return p.K + 4 * p.G / 3; }
};
static_assert(ConstitutiveModel<BulkShear>);
}  // namespace

TEST_CASE("fdm a user's constitutive policy runs in the domain", "[fdm][loads]") {
    const BulkShear::params p{clay.E / (3 * (1 - 2 * clay.nu)), clay.E / (2 * (1 + clay.nu))};
    const real W = 1.0, H = 1.0, q = 5e3;
    const auto xs = fdm::graded_axis(0, W, 2), ys = fdm::graded_axis(0, H, 4);
    fdm::Domain<BulkShear, fdm::Axisymmetric> d(fdm::rectangle_grid(xs, ys), p, clay_rho);
    d.fix("bottom", Fix::xy);
    d.fix("right", Fix::x);  // the left side is the axis
    d.add_pressure("top", q);
    const fdm::SolveResult r = d.solve(1e-9, 100000);
    const real s = -d.node_displacement(d.mesh().node_group("top")[1]).y(), expected = q * H / (p.K + 4 * p.G / 3);
    std::printf("user policy, axisymmetric oedometer: %zu steps; settlement %.6e m vs %.6e m\n", r.steps, s, expected);
    CHECK(r.converged);
    CHECK(s == Approx(expected).epsilon(1e-6));
    CHECK(d.triangle_state(0, 3).updates == static_cast<long>(r.steps));
    CHECK(d.reaction("bottom").y() == Approx(q * W * W / 2).epsilon(1e-6));  // per radian: q a^2 / 2
    CHECK_THROWS_WITH((fdm::Domain<BulkShear>(fdm::rectangle_grid(xs, ys), {0.0, 1.0}, clay_rho)),
                      Catch::Contains("BulkShear K = 0"));
}

TEST_CASE("fdm VTK output of zones and nodes", "[fdm][output]") {
    const auto xs = fdm::graded_axis(0, 1, 3), ys = fdm::graded_axis(0, 1, 2);
    fdm::Domain<> d(fdm::rectangle_grid(xs, ys), clay, clay_rho);
    d.fix("bottom", Fix::xy);
    d.add_pressure("top", 1e3);
    for (int k = 0; k < 10; ++k) d.step(d.critical_dt());
    const std::filesystem::path file = test::out_dir("fdm") / "fdm_zones.vtu";
    fdm::zone_vtu(d).write(file);
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    CHECK_THAT(text.str(), Catch::Contains("NumberOfPoints=\"12\" NumberOfCells=\"6\"") &&
                               Catch::Contains("Name=\"stress\"") && Catch::Contains("Name=\"max_shear_stress\"") &&
                               Catch::Contains("Name=\"displacement\""));
    CHECK(fdm::max_shear_stress({-3, -1, -2, 0}) == Approx(1.0));
}

TEST_CASE("fdm a copy of the domain is a checkpoint: the restored run continues bit-identically", "[fdm][loads]") {
    fdm::Domain<> d(distorted_grid(3, 4, 0, 1, 2, 0.15, 21), clay, clay_rho);
    d.fix("bottom", Fix::xy);
    d.set_gravity(Vec2(0, -9.81));
    d.add_pressure("top", 2e3);
    for (int k = 0; k < 50; ++k) d.step(d.critical_dt());
    const fdm::Domain<> saved = d;  // checkpoint
    for (int k = 0; k < 50; ++k) d.step(d.critical_dt());
    fdm::Domain<> restored = saved;
    for (int k = 0; k < 50; ++k) restored.step(restored.critical_dt());
    bool same = restored.unbalanced_force_ratio() == d.unbalanced_force_ratio();
    for (std::size_t i = 0; i < d.node_count(); ++i)
        same = same && restored.node_position(i) == d.node_position(i) && restored.node_velocity(i) == d.node_velocity(i);
    for (std::size_t z = 0; z < d.zone_count(); ++z)
        for (int t = 0; t < 4; ++t) same = same && max_diff(restored.triangle_stress(z, t), d.triangle_stress(z, t)) == 0;
    CHECK(same);
}

// ---------------------------------------------------------------------------------
// Uniform circular load q of radius a on a deep, wide axisymmetric domain (half-space):
// sigma_z below the centre at z = a is 0.6464 q; the centre settlement tends to
// 2 q a (1 - nu^2) / E as the domain grows.
// ---------------------------------------------------------------------------------

namespace {
struct CircularLoadResult {
    real sigma_z_at_a = 0, settlement_ratio = 0;
    std::size_t zones = 0, steps = 0;
};

// Domain of radius and depth R (a = 1): n1 uniform zones over [0, a] in r and in z, then
// n2 zones graded out to R, fixed base, rollers on the far side.
CircularLoadResult circular_load(real R, std::size_t n1, std::size_t n2) {
    const real a = 1, q = 10e3;
    const real growth = (R - a) / (a / static_cast<real>(n1)) / static_cast<real>(n2) * 2;
    std::vector<real> rs = fdm::graded_axis(0, a, n1);
    const std::vector<real> outer = fdm::graded_axis(a, R, n2, growth);
    rs.insert(rs.end(), outer.begin() + 1, outer.end());
    std::vector<real> zs(rs.rbegin(), rs.rend());
    for (real& z : zs) z = -z;
    fdm::Mesh m = fdm::rectangle_grid(rs, zs);
    const std::size_t nx = rs.size() - 1, ny = zs.size() - 1;
    std::vector<fdm::Edge> load;
    for (std::size_t i = 0; i < n1; ++i) load.push_back({fdm::grid_node(nx, i + 1, ny), fdm::grid_node(nx, i, ny)});
    m.add_edge_group("load", std::move(load));
    fdm::Domain<fdm::Elastic, fdm::Axisymmetric> d(std::move(m), clay, clay_rho);
    d.fix("bottom", Fix::xy);
    d.fix("right", Fix::x);
    d.add_pressure("load", q);
    const fdm::SolveResult r = d.solve(1e-6, 2000000, 1.0);
    REQUIRE(r.converged);
    // sigma_z on the axis column at z = -a: linear between the two zones around it
    const std::size_t above = fdm::grid_zone(nx, 0, ny - n1), below = fdm::grid_zone(nx, 0, ny - n1 - 1);
    const real ya = d.zone_centroid(above).y(), yb = d.zone_centroid(below).y();
    const real sa = d.zone_stress(above).yy, sb = d.zone_stress(below).yy;
    CircularLoadResult out;
    out.sigma_z_at_a = -(sa + (sb - sa) * (-a - ya) / (yb - ya)) / q;
    out.settlement_ratio = -d.node_displacement(fdm::grid_node(nx, 0, ny)).y() / (2 * q * a * (1 - clay.nu * clay.nu) / clay.E);
    out.zones = d.zone_count();
    out.steps = r.steps;
    return out;
}
}  // namespace

TEST_CASE("fdm circular load on an axisymmetric half-space: sigma_z at z = a below the centre", "[fdm][circular]") {
    const CircularLoadResult c = circular_load(10, 8, 10);
    std::printf("circular load, R = 10 a, %zu zones: %zu steps; sigma_z(z = a) = %.4f q vs 0.6464 q (error %.2f %%); "
                "settlement %.4f of the half-space value (a rigid base at 10 a)\n",
                c.zones, c.steps, c.sigma_z_at_a, 100 * std::abs(c.sigma_z_at_a / 0.6464 - 1), c.settlement_ratio);
    CHECK(c.sigma_z_at_a == Approx(0.6464).epsilon(0.02));
}

TEST_CASE("fdm circular load: the centre settlement converges to the half-space value with domain size",
          "[fdm][circular][slow]") {
    real previous = 0;
    for (const real R : {10.0, 20.0, 40.0}) {
        const CircularLoadResult c = circular_load(R, 10, static_cast<std::size_t>(10 + R / 2));
        std::printf("circular load, R = %.0f a, %zu zones: %zu steps; sigma_z(z = a) = %.4f q (error %.2f %%); "
                    "centre settlement / (2 q a (1 - nu^2) / E) = %.4f\n",
                    R, c.zones, c.steps, c.sigma_z_at_a, 100 * std::abs(c.sigma_z_at_a / 0.6464 - 1), c.settlement_ratio);
        CHECK(c.sigma_z_at_a == Approx(0.6464).epsilon(0.02));
        CHECK(c.settlement_ratio > previous);
        previous = c.settlement_ratio;
    }
    CHECK(previous == Approx(1.0).epsilon(0.03));
}

// Runtime features of the FDM domain (docs/fdm-runtime.md): mass scaling for static
// solutions, OpenMP threads (identical results for every thread count), large strain
// (Jaumann rotation, inverted zones), save/restore, .pvd series and CSV histories.
// Every case prints its measured figures.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/fdm/mohr_coulomb.hpp"
#include "dfcouple/fdm/output.hpp"
#include "dfcouple/io/history.hpp"

#include "fixtures.hpp"

using namespace dfcouple;
using fdm::Fix;

namespace {

constexpr fdm::Elastic::params clay{4.0e6, 0.4};
constexpr real clay_rho = 1529.0;

std::filesystem::path scratch(const std::string& name) { return test::out_dir("fdm_runtime") / name; }

// The oedometric layer of tests/test_fdm.cpp, graded more strongly (the top zones 1/20
// of the bottom ones): W x H, rollers on the sides, fixed base, pressure q on top.
struct Oedometer {
    static constexpr real W = 1.0, H = 2.0, q = 10e3;
    fdm::Domain<> d;
    Oedometer() : d(fdm::rectangle_grid(fdm::graded_axis(0, W, 3), fdm::graded_axis(0, H, 16, 0.05)), clay, clay_rho) {
        d.fix("bottom", Fix::xy);
        d.fix("left", Fix::x);
        d.fix("right", Fix::x);
        d.add_pressure("top", q);
    }
    [[nodiscard]] real worst_error() const {
        const real expected = q * H / clay.oedometric();
        real worst = 0;
        for (const std::size_t i : d.mesh().node_group("top"))
            worst = std::max(worst, std::abs(-d.node_displacement(i).y() - expected) / expected);
        return worst;
    }
};

// Lame: the quarter ring of tests/test_fdm.cpp (20 zones across the wall, 24 around).
constexpr test::LameCylinder lame{1.0, 2.0, 10e3};
// Graded radially (the zones at the outer face 4 times those at the inner face).
fdm::Domain<> lame_ring() {
    const std::size_t nr = 20, nt = 24;
    const auto rs = fdm::graded_axis(lame.a, lame.b, nr, 4.0);
    fdm::Mesh m = fdm::structured_grid(nr, nt, [&](std::size_t i, std::size_t j) {
        const real t = 0.5 * std::numbers::pi * static_cast<real>(j) / static_cast<real>(nt);
        return Vec2(rs[i] * std::cos(t), rs[i] * std::sin(t));
    });
    fdm::Domain<> d(std::move(m), clay, clay_rho);
    d.fix("bottom", Fix::y);
    d.fix("top", Fix::x);
    d.add_pressure("left", lame.p);
    return d;
}

template <class D>
bool same_state(const D& a, const D& b) {
    bool same = a.unbalanced_force_ratio() == b.unbalanced_force_ratio() && a.time() == b.time() &&
                a.step_count() == b.step_count();
    for (std::size_t i = 0; i < a.node_count(); ++i)
        same = same && a.node_position(i) == b.node_position(i) && a.node_velocity(i) == b.node_velocity(i) &&
               a.node_force(i) == b.node_force(i);
    for (std::size_t z = 0; z < a.zone_count(); ++z)
        for (int t = 0; t < 4; ++t) {
            const SymTensor& s = a.triangle_stress(z, t);
            const SymTensor& r = b.triangle_stress(z, t);
            same = same && s.xx == r.xx && s.yy == r.yy && s.zz == r.zz && s.xy == r.xy;
        }
    return same;
}

// In-plane invariants of a stress: mean, radius of Mohr's circle, and zz.
struct Invariants {
    real mean, radius, zz;
};
Invariants invariants(const SymTensor& s) {
    const real h = 0.5 * (s.xx - s.yy);
    return {0.5 * (s.xx + s.yy), std::sqrt(h * h + s.xy * s.xy), s.zz};
}

}  // namespace

// ---------------------------------------------------------------------------------
// Mass scaling
// ---------------------------------------------------------------------------------

TEST_CASE("fdm mass scaling: the oedometric layer settles q H / M in far fewer steps", "[fdm][runtime][mass_scaling]") {
    Oedometer plain, scaled;
    const fdm::SolveResult rp = plain.d.solve(1e-8, 400000);
    scaled.d.enable_mass_scaling();
    CHECK(scaled.d.mass_scaled());
    CHECK(scaled.d.critical_dt() == 1.0);
    const fdm::SolveResult rs = scaled.d.solve(1e-8, 400000, 1.0);
    std::printf("mass scaling, oedometer (16 zones graded 1:20): %zu steps plain (dt = %.3e s), %zu steps scaled "
                "(dt = 1); settlement error %.2e plain, %.2e scaled (tolerance 1e-3)\n",
                rp.steps, 0.9 * plain.d.critical_dt(), rs.steps, plain.worst_error(), scaled.worst_error());
    CHECK(rp.converged);
    CHECK(rs.converged);
    CHECK(plain.worst_error() <= 1e-3);
    CHECK(scaled.worst_error() <= 1e-3);
    CHECK(rs.steps * 3 <= rp.steps);
    // the physical masses and the reaction are untouched
    CHECK(scaled.d.node_mass(0) == plain.d.node_mass(0));
    CHECK(scaled.d.reaction("bottom").y() == Approx(Oedometer::q * Oedometer::W).epsilon(1e-6));
}

TEST_CASE("fdm mass scaling: the Lame thick cylinder within 0.5 % in fewer steps", "[fdm][runtime][mass_scaling]") {
    fdm::Domain<> plain = lame_ring(), scaled = lame_ring();
    const fdm::SolveResult rp = plain.solve(1e-6, 400000, 1.0);
    scaled.enable_mass_scaling();
    const fdm::SolveResult rs = scaled.solve(1e-6, 400000, 1.0);
    const auto [pr, pt] = test::lame_stress_errors(plain, lame);
    const auto [sr, st] = test::lame_stress_errors(scaled, lame);
    std::printf("mass scaling, Lame plane strain 20 x 24 graded 1:4: %zu steps plain, %zu scaled; max error sigma_r %.3f %% / "
                "%.3f %% of p, sigma_theta %.3f %% / %.3f %% (plain / scaled, tolerance 0.5 %%)\n",
                rp.steps, rs.steps, 100 * pr, 100 * sr, 100 * pt, 100 * st);
    CHECK(rp.converged);
    CHECK(rs.converged);
    CHECK(sr <= 5e-3);
    CHECK(st <= 5e-3);
    CHECK(rs.steps < rp.steps);
}

TEST_CASE("fdm mass scaling: a coupled run must keep it off; disabling restores the physical step",
          "[fdm][runtime][mass_scaling]") {
    Oedometer o;
    const real dt = o.d.critical_dt(), m = o.d.node_inertial_mass(5);
    CHECK(m == Approx(o.d.node_mass(5)).epsilon(1e-14));
    o.d.enable_mass_scaling(2.0);
    CHECK(o.d.critical_dt() == 2.0);
    CHECK(o.d.node_inertial_mass(5) > 1e3 * m);
    CHECK_THROWS_AS(o.d.set_coupling_force(5, Vec2(1, 0)), state_error);
    CHECK_THROWS_WITH(o.d.set_coupling_force(5, Vec2(1, 0)), Catch::Contains("mass scaling is on"));
    CHECK_NOTHROW(o.d.set_coupling_force(5, Vec2(0, 0)));
    CHECK_THROWS_AS(o.d.enable_mass_scaling(0.0), input_error);
    o.d.disable_mass_scaling();
    CHECK_FALSE(o.d.mass_scaled());
    CHECK(o.d.critical_dt() == dt);
    o.d.set_coupling_force(5, Vec2(1, 0));
    CHECK_THROWS_AS(o.d.enable_mass_scaling(), state_error);
}

// ---------------------------------------------------------------------------------
// Threads
// ---------------------------------------------------------------------------------

TEST_CASE("fdm threads: 1 and 2 threads give bit-identical results", "[fdm][runtime][threads]") {
    using MC = fdm::Domain<fdm::MohrCoulomb>;
    const fdm::MohrCoulomb::params mc{.E = 1e8, .nu = 0.3, .cohesion = 0, .friction = 10};
    const auto run = [&](int threads) {
#ifdef _OPENMP
        omp_set_num_threads(threads);
#else
        (void)threads;
#endif
        const auto xs = fdm::graded_axis(0, 46, 46);  // 2116 zones: just above parallel_zones
        MC d(fdm::rectangle_grid(xs, xs), mc, 2000);
        d.fix("bottom", Fix::xy);
        d.fix("left", Fix::x);
        d.fix("right", Fix::x);
        d.set_gravity(Vec2(0, -9.81));
        for (int k = 0; k < 100; ++k) d.step(0.9 * d.critical_dt());
        return d;
    };
    const MC one = run(1), two = run(2);
#ifdef _OPENMP
    const int used = two.threads();
    omp_set_num_threads(omp_get_num_procs());
#else
    const int used = 1;
#endif
    std::size_t yielded = 0;
    for (std::size_t z = 0; z < one.zone_count(); ++z)
        for (int t = 0; t < 4; ++t) yielded += one.triangle_state(z, t).elastic() ? 0 : 1;
    std::printf("threads: %zu zones (%.0f %% of the triangles yielded), 100 steps on 1 and on %d threads: %s\n",
                one.zone_count(), 100.0 * static_cast<double>(yielded) / (4.0 * static_cast<double>(one.zone_count())),
                used, same_state(one, two) ? "bit-identical" : "DIFFERENT");
    CHECK(one.zone_count() >= MC::parallel_zones);
    CHECK(same_state(one, two));
}

// ---------------------------------------------------------------------------------
// Large strain
// ---------------------------------------------------------------------------------

TEST_CASE("fdm large strain: a rigid rotation keeps the stress invariants and turns the stress with the body",
          "[fdm][runtime][large_strain]") {
    const auto xs = fdm::graded_axis(-1, 1, 3);
    fdm::Domain<> d(fdm::rectangle_grid(xs, xs), clay, clay_rho);
    d.set_large_strain(true);
    const SymTensor s0{-100e3, -40e3, -60e3, 25e3};
    d.initialize_stress([&](const Vec2&) { return s0; });
    const real omega = 1.0;  // rad/s, counter-clockwise about the origin
    const real dt = 0.5 * d.critical_dt();
    const int steps = static_cast<int>(std::ceil(0.5 * std::numbers::pi / (omega * dt)));  // about 90 degrees
    real worst_inv = 0;
    const Invariants i0 = invariants(s0);
    for (int k = 0; k < steps; ++k) {
        for (std::size_t i = 0; i < d.node_count(); ++i) {
            const Vec2 x = d.node_position(i);
            d.prescribe_node_velocity(i, Vec2(-omega * x.y(), omega * x.x()), Fix::xy);
        }
        d.step(dt);
        for (std::size_t z = 0; z < d.zone_count(); ++z)
            for (int t = 0; t < 4; ++t) {
                const Invariants in = invariants(d.triangle_stress(z, t));
                worst_inv = std::max({worst_inv, std::abs(in.mean - i0.mean) / i0.radius,
                                      std::abs(in.radius - i0.radius) / i0.radius, std::abs(in.zz - i0.zz) / i0.radius});
            }
    }
    // the body's rotation from a node's position (the explicit update also stretches radii
    // by sqrt(1 + (w dt)^2) per step, which is not a strain: the velocity field is rigid)
    const std::size_t corner = fdm::grid_node(3, 3, 3);
    const Vec2 x0 = d.node_reference_position(corner), x1 = d.node_position(corner);
    const real angle = std::atan2(x1.y(), x1.x()) - std::atan2(x0.y(), x0.x());
    const real c = std::cos(angle), s = std::sin(angle);
    const SymTensor expect{c * c * s0.xx - 2 * c * s * s0.xy + s * s * s0.yy,
                           s * s * s0.xx + 2 * c * s * s0.xy + c * c * s0.yy, s0.zz,
                           c * s * (s0.xx - s0.yy) + (c * c - s * s) * s0.xy};
    real worst_rot = 0;
    for (std::size_t z = 0; z < d.zone_count(); ++z)
        for (int t = 0; t < 4; ++t) {
            const SymTensor& st = d.triangle_stress(z, t);
            worst_rot = std::max({worst_rot, std::abs(st.xx - expect.xx), std::abs(st.yy - expect.yy),
                                  std::abs(st.xy - expect.xy), std::abs(st.zz - expect.zz)});
        }
    worst_rot /= i0.radius;
    std::printf("large strain rigid rotation: %d steps, body turned %.6f rad; max invariant drift %.2e, max "
                "|sigma - R sigma0 R^T| %.2e (both of the Mohr radius %.0f Pa)\n",
                steps, angle, worst_inv, worst_rot, i0.radius);
    CHECK(angle == Approx(0.5 * std::numbers::pi).margin(0.01));
    CHECK(worst_inv <= 1e-10);
    CHECK(worst_rot <= 1e-9);

    // the same rotation in small strain leaves the stress where it was (no rotation)
    fdm::Domain<> small(fdm::rectangle_grid(xs, xs), clay, clay_rho);
    small.initialize_stress([&](const Vec2&) { return s0; });
    for (int k = 0; k < 20; ++k) {
        for (std::size_t i = 0; i < small.node_count(); ++i) {
            const Vec2 x = small.node_reference_position(i);
            small.prescribe_node_velocity(i, Vec2(-omega * x.y(), omega * x.x()), Fix::xy);
        }
        small.step(dt);
    }
    CHECK(small.triangle_stress(4, 0).xy == Approx(s0.xy).epsilon(1e-12));
    CHECK_THROWS_AS(small.set_large_strain(true), state_error);
}

TEST_CASE("fdm large strain: a crushed zone stops the run with its index", "[fdm][runtime][large_strain]") {
    const auto xs = fdm::graded_axis(0, 3, 3);
    fdm::Domain<> d(fdm::rectangle_grid(xs, xs), clay, clay_rho);
    d.set_large_strain(true);
    for (std::size_t i = 0; i < d.node_count(); ++i) d.fix_node(i, Fix::xy);
    // corner c of the centre zone 4 pushed towards its corner a: its triangle bcd
    // collapses when c has moved half the way
    const std::size_t c = fdm::grid_node(3, 2, 2);
    d.prescribe_node_velocity(c, Vec2(-1, -1), Fix::xy);
    const real dt = 0.9 * d.critical_dt();
    std::string message;
    std::size_t steps = 0;
    try {
        for (; steps < 100000; ++steps) d.step(dt);
    } catch (const instability_error& e) {
        message = e.what();
    }
    std::printf("crushed zone: stopped after %zu steps (node c moved %.3f m): %s\n", steps,
                (d.node_reference_position(c) - d.node_position(c)).x(), message.c_str());
    CHECK_THAT(message, Catch::Contains("zone 4 "));
    CHECK_THAT(message, Catch::Contains("inverted"));
    CHECK((d.node_reference_position(c) - d.node_position(c)).x() == Approx(0.5).margin(2 * dt));
}

// ---------------------------------------------------------------------------------
// Save / restore, series and histories
// ---------------------------------------------------------------------------------

TEST_CASE("fdm save and restore: a restored run continues bit-identically", "[fdm][runtime][state]") {
    using MC = fdm::Domain<fdm::MohrCoulomb>;
    const fdm::MohrCoulomb::params mc{.E = 1e7, .nu = 0.3, .cohesion = 0, .friction = 15, .dilation = 5};
    const auto make = [&] {
        const auto xs = fdm::graded_axis(0, 4, 8, 2.0), ys = fdm::graded_axis(0, 2, 6);
        MC d(fdm::rectangle_grid(xs, ys), mc, 1800);
        d.fix("bottom", Fix::xy);
        d.fix("left", Fix::x);
        d.fix("right", Fix::x);
        d.set_gravity(Vec2(0, -9.81));
        d.add_pressure("top", 50e3);
        return d;
    };
    for (const bool large : {false, true}) {
        MC a = make();
        a.set_large_strain(large);
        for (int k = 0; k < 300; ++k) a.step(a.critical_dt());
        const auto file = scratch(large ? "state_large.bin" : "state_small.bin");
        a.save(file);
        for (int k = 0; k < 200; ++k) a.step(a.critical_dt());
        MC b = make();  // fresh, small strain, no steps: everything comes from the file
        b.restore(file);
        CHECK(b.large_strain() == large);
        CHECK(b.step_count() == 300);
        for (int k = 0; k < 200; ++k) b.step(b.critical_dt());
        std::size_t plastic = 0;
        for (std::size_t z = 0; z < a.zone_count(); ++z)
            for (int t = 0; t < 4; ++t) plastic += a.triangle_state(z, t).plastic_shear > 0 ? 1 : 0;
        const bool states_same = [&] {
            for (std::size_t z = 0; z < a.zone_count(); ++z)
                for (int t = 0; t < 4; ++t)
                    if (a.triangle_state(z, t).plastic_shear != b.triangle_state(z, t).plastic_shear) return false;
            return true;
        }();
        std::printf("save/restore (%s strain): 300 steps, save (%ju bytes), 200 more vs restore + 200: %s (%zu of %zu "
                    "triangles yielded)\n",
                    large ? "large" : "small", static_cast<std::uintmax_t>(std::filesystem::file_size(file)),
                    same_state(a, b) && states_same ? "bit-identical" : "DIFFERENT", plastic, 4 * a.zone_count());
        CHECK(plastic > 0);
        CHECK(same_state(a, b));
        CHECK(states_same);
    }
    // errors: a missing file, another mesh, another domain type, a truncated file
    MC c = make();
    CHECK_THROWS_AS(c.restore(scratch("no_such_state.bin")), io_error);
    CHECK_THROWS_WITH(c.restore(scratch("no_such_state.bin")), Catch::Contains("no_such_state.bin"));
    const auto xs = fdm::graded_axis(0, 4, 8), ys = fdm::graded_axis(0, 2, 6);
    MC other(fdm::rectangle_grid(xs, ys), mc, 1800);
    CHECK_THROWS_AS(other.restore(scratch("state_small.bin")), state_error);
    fdm::Domain<> elastic(fdm::rectangle_grid(xs, ys), clay, clay_rho);
    CHECK_THROWS_AS(elastic.restore(scratch("state_small.bin")), state_error);
    {
        std::ifstream in(scratch("state_small.bin"), std::ios::binary);
        std::stringstream ss;
        ss << in.rdbuf();
        const std::string bytes = ss.str();
        std::ofstream out(scratch("state_cut.bin"), std::ios::binary);
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
    }
    const real before = c.triangle_stress(0, 0).yy;
    CHECK_THROWS_AS(c.restore(scratch("state_cut.bin")), io_error);
    CHECK(c.triangle_stress(0, 0).yy == before);
    CHECK(c.step_count() == 0);
}

TEST_CASE("fdm output: a .pvd series of zone files and a CSV history", "[fdm][runtime][output]") {
    using MC = fdm::Domain<fdm::MohrCoulomb>;
    const fdm::MohrCoulomb::params mc{.E = 1e7, .nu = 0.3, .cohesion = 1e3, .friction = 20};
    const auto xs = fdm::graded_axis(0, 2, 4), ys = fdm::graded_axis(0, 1, 2);
    MC d(fdm::rectangle_grid(xs, ys), mc, 1800);
    d.fix("bottom", Fix::xy);
    d.add_pressure("top", 40e3);
    const auto dir = scratch("series");
    std::filesystem::remove_all(dir);
    fdm::ZoneSeries series(dir, "soil");
    io::History h(dir / "history.csv", d);
    const std::size_t top = d.mesh().node_group("top")[2];
    h.add("ratio", [&] { return d.unbalanced_force_ratio(); }).add("settlement", [&] { return -d.node_displacement(top).y(); });
    for (int k = 0; k < 30; ++k) {
        d.step(d.critical_dt());
        if (k % 10 == 9) {
            series.write(d);
            h.record_now();
        }
    }
    CHECK_THROWS_AS(h.add("late", [] { return 0.0; }), state_error);
    h.close();
    CHECK(series.size() == 3);
    std::ifstream pvd(series.pvd_path());
    std::stringstream ps;
    ps << pvd.rdbuf();
    CHECK_THAT(ps.str(), Catch::Contains("soil_0002.vtu"));
    CHECK(std::filesystem::exists(dir / "soil_0002.vtu"));
    std::ifstream vtu(dir / "soil_0002.vtu");
    std::stringstream vs;
    vs << vtu.rdbuf();
    CHECK_THAT(vs.str(), Catch::Contains("Name=\"plastic\""));
    CHECK_THAT(vs.str(), Catch::Contains("Name=\"plastic_shear\""));
    std::ifstream csv(dir / "history.csv");
    std::string header, line, last;
    std::getline(csv, header);
    int rows = 0;
    while (std::getline(csv, line)) {
        last = line;
        ++rows;
    }
    std::printf("output: %zu files in %s, history %d rows, header \"%s\", last \"%s\"\n", series.size(),
                series.pvd_path().string().c_str(), rows, header.c_str(), last.c_str());
    CHECK(header == "step,time,ratio,settlement");
    CHECK(rows == 3);
    CHECK(last.rfind("30,", 0) == 0);
}

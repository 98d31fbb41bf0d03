// The stability of the FDM's explicit step (fdm::Domain): critical_dt() against the
// threshold measured by bisection on undamped runs from random nodal velocities, the
// refusal of a step above it, and the stop of a run bypassing the check. Nearly
// incompressible clay is test_stability.cpp's.
#include <catch2/catch.hpp>

#include <cstdio>
#include <string>

#include <fmt/format.h>

#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/grid_generator.hpp"

#include "fdm_fixtures.hpp"

using namespace dfcouple;
using fdm::Fix;
using test::clay, test::clay_rho, test::distorted_grid, test::Lcg;

// ---------------------------------------------------------------------------------
// Stability of the explicit step: the estimate against the measured threshold.
// ---------------------------------------------------------------------------------

namespace {

// true when an undamped run from random nodal velocities stays bounded for `steps`
// steps of dt = factor * critical_dt() (kinetic energy below 1e4 times its start).
template <class Geometry>
bool runs_stable(const fdm::Mesh& m, const fdm::Elastic::params& mat, real factor, int steps) {
    fdm::Domain<fdm::Elastic, Geometry, fdm::NoDamping> d(m, mat, clay_rho);
    d.set_check_stable_step(false);
    d.fix("bottom", Fix::xy);
    Lcg r{5};
    for (std::size_t i = 0; i < d.node_count(); ++i) d.set_node_velocity(i, Vec2(1e-6 * r.next(), 1e-6 * r.next()));
    const real e0 = d.kinetic_energy(), dt = factor * d.critical_dt();
    try {
        for (int s = 0; s < steps; ++s) {
            d.step(dt);
            if (d.kinetic_energy() > 1e4 * e0) return false;
        }
    } catch (const instability_error&) {
        return false;
    }
    return true;
}

// The instability threshold as a multiple of critical_dt(), by bisection.
template <class Geometry>
real measured_threshold(const fdm::Mesh& m, const fdm::Elastic::params& mat, int steps, int iterations) {
    real lo = 0.5, hi = 4;
    REQUIRE(runs_stable<Geometry>(m, mat, lo, steps));
    REQUIRE_FALSE(runs_stable<Geometry>(m, mat, hi, steps));
    for (int k = 0; k < iterations; ++k) {
        const real mid = 0.5 * (lo + hi);
        (runs_stable<Geometry>(m, mat, mid, steps) ? lo : hi) = mid;
    }
    return lo;
}

template <class Geometry>
void check_threshold(const char* name, const fdm::Mesh& m, const fdm::Elastic::params& mat, int steps, int iterations) {
    const real f = measured_threshold<Geometry>(m, mat, steps, iterations);
    fdm::Domain<fdm::Elastic, Geometry, fdm::NoDamping> d(m, mat, clay_rho);
    std::printf("stability (%s, %s, nu = %.3f): critical_dt %.4e s, measured threshold %.4e s = %.3f x the estimate\n",
                name, Geometry::name, mat.nu, d.critical_dt(), f * d.critical_dt(), f);
    CHECK(f >= 1.0);  // conservative
    CHECK(f <= 2.0);  // and within a factor 2
}

}  // namespace

TEST_CASE("fdm stability: critical_dt is conservative and within a factor 2 of the measured threshold", "[fdm][stability]") {
    const auto u4 = fdm::graded_axis(0, 1, 4);
    check_threshold<fdm::PlaneStrain>("square 4 x 4", fdm::rectangle_grid(u4, u4), clay, 600, 8);
    check_threshold<fdm::PlaneStrain>("zones 4:1", fdm::rectangle_grid(fdm::graded_axis(0, 4, 4), u4), clay, 600, 8);
    check_threshold<fdm::Axisymmetric>("graded 1:10", fdm::rectangle_grid(fdm::graded_axis(0, 4, 4, 10), u4), clay,
                                       600, 8);
}

TEST_CASE("fdm stability, long: more meshes, Poisson's ratios and steps", "[fdm][stability][slow]") {
    const auto u8 = fdm::graded_axis(0, 1, 8);
    const fdm::Mesh square = fdm::rectangle_grid(u8, u8);
    const fdm::Mesh graded = fdm::rectangle_grid(fdm::graded_axis(0, 4, 8, 10), u8);
    const fdm::Mesh slender = fdm::rectangle_grid(fdm::graded_axis(0, 10, 8), u8);
    const fdm::Mesh distorted = distorted_grid(8, 8, 0, 1, 1, 0.1, 3);
    for (const real nu : {0.0, 0.4, 0.499}) {
        const fdm::Elastic::params mat{clay.E, nu};
        check_threshold<fdm::PlaneStrain>("square 8 x 8", square, mat, 3000, 12);
        check_threshold<fdm::PlaneStrain>("graded 1:10", graded, mat, 3000, 12);
        check_threshold<fdm::PlaneStrain>("zones 10:1", slender, mat, 3000, 12);
        check_threshold<fdm::PlaneStrain>("distorted 0.1", distorted, mat, 3000, 12);
        check_threshold<fdm::Axisymmetric>("square 8 x 8", square, mat, 3000, 12);
        check_threshold<fdm::Axisymmetric>("graded 1:10", graded, mat, 3000, 12);
    }
}

TEST_CASE("fdm stability: a step above critical_dt is refused; bypassed above the threshold, the run stops",
          "[fdm][stability]") {
    const auto u4 = fdm::graded_axis(0, 1, 4);
    const fdm::Mesh m = fdm::rectangle_grid(u4, u4);
    fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::NoDamping> d(m, clay, clay_rho);
    d.fix("bottom", Fix::xy);
    const real dt = 1.01 * d.critical_dt();
    CHECK_THROWS_AS(d.step(dt), input_error);
    CHECK_THROWS_WITH(d.step(dt), Catch::Contains("step dt = " + fmt::format("{}", dt)) &&
                                      Catch::Contains("exceeds the critical time step"));
    CHECK_THROWS_WITH(d.step(-1.0), Catch::Contains("dt = -1"));

    const real f = measured_threshold<fdm::PlaneStrain>(m, clay, 600, 8);
    d.set_check_stable_step(false);
    Lcg r{9};
    for (std::size_t i = 0; i < d.node_count(); ++i) d.set_node_velocity(i, Vec2(1e-6 * r.next(), 1e-6 * r.next()));
    std::string message;
    int steps = 0;
    try {
        for (; steps < 100000; ++steps) d.step(1.2 * f * d.critical_dt());
    } catch (const instability_error& e) {
        message = e.what();
    }
    std::printf("run at 1.2 x the measured threshold stopped after %d steps: %s\n", steps, message.c_str());
    CHECK_THAT(message, Catch::Contains("node") && Catch::Contains("unstable"));
}

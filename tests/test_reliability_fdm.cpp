// Reliability of fdm::Domain and fdm::Mesh (docs/reliability.md): each case provokes a
// fault and checks the stop (type, message naming the offender) and the state after.
// Tags [fdm][reliability].
#include <catch2/catch.hpp>

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include <fmt/format.h>

#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "fixtures.hpp"

using namespace dfcouple;
using fdm::Fix;
using test::message_of;

namespace {

constexpr fdm::Elastic::params clay{4.0e6, 0.4};
constexpr double clay_rho = 1800;
const double qnan = std::numeric_limits<double>::quiet_NaN();
const double pinf = std::numeric_limits<double>::infinity();

/// A 3 x 4 zone layer on a fixed base with a pressure on top (20 nodes, 12 zones).
fdm::Domain<> layer() {
    const auto xs = fdm::graded_axis(0, 1.0, 3), ys = fdm::graded_axis(0, 2.0, 4);
    fdm::Domain<> d(fdm::rectangle_grid(xs, ys), clay, clay_rho);
    d.fix("bottom", Fix::xy);
    d.fix("left", Fix::x);
    d.fix("right", Fix::x);
    d.add_pressure("top", 10e3);
    return d;
}

template <class D>
std::string state_bytes(const D& d, const std::string& name) {
    const std::filesystem::path p = test::out_dir("reliability") / name;
    d.save(p);
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("fdm: non-finite node velocities, forces and coupling forces are refused where they are set",
          "[fdm][reliability]") {
    fdm::Domain<> d = layer();
    for (int k = 0; k < 5; ++k) d.step(0.5 * d.critical_dt());
    const std::string before = state_bytes(d, "fdm_door_before.state");
    CHECK(message_of<input_error>([&] { d.set_node_velocity(7, Vec2(qnan, 0)); }) ==
          "dfcouple: fdm::Domain::set_node_velocity node 7 velocity = (nan, 0): must be finite");
    CHECK(message_of<input_error>([&] { d.add_node_force(3, Vec2(0, -pinf)); }) ==
          "dfcouple: fdm::Domain::add_node_force node 3 force = (0, -inf): must be finite");
    CHECK(message_of<input_error>([&] { d.set_coupling_force(18, Vec2(pinf, 1)); }) ==
          "dfcouple: fdm::Domain::set_coupling_force node 18 force = (inf, 1): must be finite");
    CHECK(message_of<input_error>([&] { d.prescribe_node_velocity(2, Vec2(0, qnan), Fix::y); }) ==
          "dfcouple: fdm::Domain::prescribe_node_velocity node 2 velocity = (0, nan): must be finite");
    CHECK((state_bytes(d, "fdm_door_after.state") == before));
    d.step(0.5 * d.critical_dt());
    CHECK(d.step_count() == 6);
}

TEST_CASE("fdm: node and zone accessors name an index out of range and the count", "[fdm][reliability]") {
    const fdm::Domain<> d = layer();
    REQUIRE(d.node_count() == 20);
    REQUIRE(d.zone_count() == 12);
    CHECK(message_of<input_error>([&] { (void)d.node_position(20); }) ==
          "dfcouple: fdm::Domain::node_position node = 20: must be < 20 (the count)");
    CHECK(message_of<input_error>([&] { (void)d.node_velocity(99); }) ==
          "dfcouple: fdm::Domain::node_velocity node = 99: must be < 20 (the count)");
    CHECK_THROWS_WITH(d.node_displacement(20), Catch::Contains("node_displacement node = 20"));
    CHECK_THROWS_WITH(d.node_reference_position(20), Catch::Contains("node_reference_position node = 20"));
    CHECK_THROWS_WITH(d.node_mass(20), Catch::Contains("node_mass node = 20"));
    CHECK_THROWS_WITH(d.node_inertial_mass(20), Catch::Contains("node_inertial_mass node = 20"));
    CHECK_THROWS_WITH(d.node_force(20), Catch::Contains("node_force node = 20"));
    CHECK_THROWS_WITH(d.node_applied_force(20), Catch::Contains("node_applied_force node = 20"));
    CHECK_THROWS_WITH(d.is_fixed(20, 0), Catch::Contains("is_fixed node = 20"));
    CHECK_THROWS_WITH(d.is_fixed(0, 2), Catch::Contains("is_fixed component = 2"));
    CHECK(message_of<input_error>([&] { (void)d.zone_stress(12); }) ==
          "dfcouple: fdm::Mesh::zone index = 12: must be < 12 (the count)");
    CHECK_THROWS_WITH(d.zone_centroid(12), Catch::Contains("fdm::Mesh::zone index = 12"));
    CHECK_THROWS_WITH(d.triangle_stress(12, 0), Catch::Contains("triangle_stress zone = 12: must be < 12"));
    CHECK_THROWS_WITH(d.triangle_state(0, 4), Catch::Contains("triangle_state triangle of zone 0 = 4"));
    CHECK_THROWS_WITH(d.zone_material(12), Catch::Contains("zone_material zone = 12"));
    CHECK(message_of<input_error>([&] { (void)d.mesh().node(20); }) ==
          "dfcouple: fdm::Mesh::node index = 20: must be < 20 (the count)");
    // in range: as before
    CHECK(d.node_position(19) == d.mesh().node(19));
}

TEST_CASE("fdm: a step refused by the stable-step check leaves the domain exactly as it was", "[fdm][reliability]") {
    fdm::Domain<> d = layer();
    for (int k = 0; k < 20; ++k) d.step(0.5 * d.critical_dt());
    const fdm::Domain<> copy = d;
    const std::string before = state_bytes(d, "fdm_stable_before.state");
    const std::string msg = message_of<input_error>([&] { d.step(1.5 * d.critical_dt()); });
    CHECK_THAT(msg, Catch::StartsWith("dfcouple: fdm::Domain::step dt = ") &&
                        Catch::Contains("exceeds the critical time step"));
    CHECK((state_bytes(d, "fdm_stable_after.state") == before));
    fdm::Domain<> twin = copy;
    for (int k = 0; k < 20; ++k) {
        d.step(0.5 * d.critical_dt());
        twin.step(0.5 * twin.critical_dt());
    }
    CHECK((state_bytes(d, "fdm_stable_d.state") == state_bytes(twin, "fdm_stable_twin.state")));
}

TEST_CASE("fdm: a runaway step is stopped naming the node; in place it is applied and counted",
          "[fdm][reliability]") {
    fdm::Domain<> d = layer();
    REQUIRE(!d.atomic_steps());
    d.set_check_stable_step(false);
    const double dt = 3 * d.critical_dt();
    std::size_t before = 0;
    std::string msg;
    try {
        for (int k = 0; k < 100000; ++k) {
            before = d.step_count();
            d.step(dt);
        }
    } catch (const instability_error& e) {
        msg = e.what();
    }
    CHECK_THAT(msg, Catch::StartsWith(fmt::format("dfcouple: fdm step {} ", before + 1)) &&
                        Catch::EndsWith("the run is unstable (reduce dt); the step was applied"));
    CHECK(d.step_count() == before + 1);
}

TEST_CASE("fdm: with atomic steps a runaway step is stopped naming the node and leaves the domain as it was",
          "[fdm][reliability]") {
    fdm::Domain<> d = layer();
    d.set_atomic_steps(true);
    d.set_check_stable_step(false);
    const double dt = 3 * d.critical_dt();  // well above the true limit (about 1.3 critical_dt() here)
    fdm::Domain<> copy = d;
    std::string msg;
    try {
        for (int k = 0; k < 100000; ++k) {
            copy = d;
            d.step(dt);
        }
    } catch (const instability_error& e) {
        msg = e.what();
    }
    std::printf("fdm runaway: %s\n", msg.c_str());
    CHECK_THAT(msg, Catch::Contains("has velocity") && Catch::Contains("the runaway limit") &&
                        Catch::Contains("the run is unstable (reduce dt); the step was not applied"));
    CHECK_THAT(msg, Catch::Matches(".*: node [0-9]+ at \\(.*"));
    CHECK_THAT(msg, Catch::StartsWith(fmt::format("dfcouple: fdm step {} ", copy.step_count() + 1)));
    // every byte as before the failing step: velocities, displacements, stresses, states, clock
    CHECK((state_bytes(d, "fdm_runaway_after.state") == state_bytes(copy, "fdm_runaway_copy.state")));
    CHECK(d.step_count() == copy.step_count());
    CHECK(d.unbalanced_force_ratio() == copy.unbalanced_force_ratio());
    // lower dt and go on (the state the fast steps left is a wild one: damped steps at
    // half the estimate calm it down)
    d.set_velocity_limit(1e9);
    for (int k = 0; k < 50; ++k) d.step(0.5 * d.critical_dt());
    CHECK(d.step_count() == copy.step_count() + 50);
}

TEST_CASE("fdm: solve() reports a run that does not settle as not converged, with its last ratio",
          "[fdm][reliability]") {
    {
        // a bypassed stable-step check: at 1.2 x critical_dt this layer is still stable
        // (the estimate is conservative) and does settle; at 1.5 x it runs away, and
        // solve() stops with the runaway, never with a result
        fdm::Domain<> d = layer();
        d.set_check_stable_step(false);
        const fdm::SolveResult r = d.solve(1e-10, 3000, 1.2);
        std::printf("fdm solve at 1.2 x critical_dt: %zu steps, ratio %.3e, converged %d, kinetic energy %.3e J/m\n",
                    r.steps, r.ratio, int(r.converged), d.kinetic_energy());
        CHECK(r.converged);
        CHECK(r.ratio == d.unbalanced_force_ratio());
        CHECK(r.ratio <= 1e-10);
        fdm::Domain<> fast = layer();
        fast.set_check_stable_step(false);
        const std::string msg = message_of<instability_error>([&] { (void)fast.solve(1e-10, 3000, 1.5); });
        std::printf("fdm solve at 1.5 x critical_dt: %s\n", msg.c_str());
        CHECK_THAT(msg, Catch::Contains("the runaway limit") && Catch::Contains("the run is unstable"));
        CHECK(fast.step_count() < 3000);
    }
    {
        // undamped: it rings for ever
        const auto xs = fdm::graded_axis(0, 1.0, 3), ys = fdm::graded_axis(0, 2.0, 4);
        fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::NoDamping> d(fdm::rectangle_grid(xs, ys), clay, clay_rho);
        d.fix("bottom", Fix::xy);
        d.add_pressure("top", 10e3);
        const fdm::SolveResult r = d.solve(1e-6, 2000);
        std::printf("fdm solve undamped: %zu steps, ratio %.3e, converged %d, kinetic energy %.3e J/m\n", r.steps,
                    r.ratio, int(r.converged), d.kinetic_energy());
        CHECK(!r.converged);
        CHECK(r.ratio > 1e-6);
        CHECK(d.kinetic_energy() > 0);
    }
    fdm::Domain<> d = layer();
    CHECK(message_of<input_error>([&] { (void)d.solve(1e-6, 0); }) ==
          "dfcouple: fdm::Domain::solve max_steps = 0: must be >= 1");
    CHECK_THROWS_WITH(d.solve(1e-6, 10, 1.2), Catch::Contains("fdm::Domain::solve safety = 1.2") &&
                                                   Catch::Contains("set_check_stable_step(false)"));
    CHECK(d.step_count() == 0);
    const fdm::SolveResult ok = d.solve(1e-6, 100000);
    CHECK(ok.converged);
    CHECK(ok.ratio <= 1e-6);
}

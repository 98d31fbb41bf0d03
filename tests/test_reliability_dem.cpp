// Reliability of dem::Domain (docs/reliability.md): each case provokes a fault and
// checks the stop (type, message naming the offender) and the state after it.
// Tags [dem][reliability].
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "dfcouple/dem/domain.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/scenes/block_on_layer.hpp"
#include "dfcouple/scenes/scene.hpp"
#include "fixtures.hpp"

using namespace dfcouple;
using dem::Domain;
using dem::DomainOptions;
using test::message_of;

namespace {

constexpr double R = 0.01, rho = 2600;
const double qnan = std::numeric_limits<double>::quiet_NaN();
const double pinf = std::numeric_limits<double>::infinity();

/// The bytes of d's state file: positions, velocities, contacts with their history, wall
/// loads, energy books, time and counters, all of it.
template <class D>
std::string state_bytes(const D& d, const std::string& name) {
    const std::filesystem::path p = test::out_dir("reliability") / name;
    d.save(p);
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// A settling pile: a box with a jittered lattice under gravity, contacts with shear history.
Domain<> pile() {
    Domain<> d(LinearContact::params{1e6, 5e5, 0.5, 0.1}, DomainOptions{.gravity = Vec2(0, -9.81)});
    test::add_box(d, 12 * R, 20 * R);
    test::add_lattice(d, 6, 6, R, rho, 7);
    d.set_velocity(3, Vec2(0.05, 0));
    d.compute_forces();
    const double dt = 0.2 * d.critical_dt();
    for (int k = 0; k < 3000; ++k) d.step(dt);
    return d;
}

/// Where two state files first differ (npos: they are the same bytes).
std::size_t first_difference(const std::string& a, const std::string& b) {
    if (a == b) return std::string::npos;
    std::size_t k = 0;
    while (k < a.size() && k < b.size() && a[k] == b[k]) ++k;
    return k;
}

}  // namespace

TEST_CASE("non-finite velocities, spins and wall end velocities are refused where they are set", "[dem][reliability]") {
    Domain<> d(LinearContact::params{1e5, 1e5, 0.5, 0});
    d.add_disc(Vec2(0, 0), R, rho);
    d.add_disc(Vec2(4 * R, 0), R, rho, Vec2(1, 0));
    d.add_wall(Vec2(-1, -R), Vec2(1, -R));
    const std::string before = state_bytes(d, "door_before.state");

    CHECK(message_of<input_error>([&] { d.set_velocity(1, Vec2(qnan, 0)); }) ==
          "dfcouple: dem::Domain::set_velocity body 1 velocity = (nan, 0): must be finite");
    CHECK(message_of<input_error>([&] { d.set_spin(0, -pinf); }) ==
          "dfcouple: dem::Domain::set_spin body 0 spin = -inf: must be finite");
    CHECK(message_of<input_error>([&] { d.add_disc(Vec2(1, 1), R, rho, Vec2(0, pinf)); }) ==
          "dfcouple: dem::Domain::add_disc body 2 velocity = (0, inf): must be finite");
    CHECK(message_of<input_error>([&] { d.add_disc(Vec2(1, 1), R, rho, Vec2::Zero(), qnan); }) ==
          "dfcouple: dem::Domain::add_disc body 2 spin = nan: must be finite");
    WallKinematics k{Vec2(-1, -R), Vec2(1, -R), Vec2::Zero(), Vec2(0, qnan)};
    CHECK(message_of<input_error>([&] { d.set_wall(0, k); }) ==
          "dfcouple: dem::Domain::set_wall wall 0 end b velocity = (0, nan): must be finite");
    k.vb = Vec2::Zero();
    k.va = Vec2(pinf, 0);
    CHECK(message_of<input_error>([&] { d.set_wall(0, k); }) ==
          "dfcouple: dem::Domain::set_wall wall 0 end a velocity = (inf, 0): must be finite");
    // nothing was applied: the same state, and the run goes on
    CHECK(d.body_count() == 2);
    CHECK(first_difference(state_bytes(d, "door_after.state"), before) == std::string::npos);
    d.step(1e-5);
    CHECK(d.step_count() == 1);
}

TEST_CASE("a safety factor above 1 is refused while the stable-step check is on", "[dem][reliability]") {
    const LinearContact::params lp{1e5, 1e5, 0.5, 0};
    CHECK(message_of<input_error>([&] { Domain<> d(lp, DomainOptions{.safety = 1.2}); }) ==
          "dfcouple: DomainOptions.safety = 1.2: must be <= 1 while the stable-step check is on (a step above "
          "critical_dt() is unstable); set DomainOptions.check_stable_step = false for a stability study");
    Domain<> study(lp, DomainOptions{.safety = 1.2, .check_stable_step = false});  // a stability study
    CHECK_THROWS_WITH(study.set_check_stable_step(true), Catch::Contains("DomainOptions.safety = 1.2"));
    CHECK(!study.check_stable_step());
    Domain<> fine(lp, DomainOptions{.safety = 1.0});
    CHECK(fine.check_stable_step());
}

TEST_CASE("accessors taking a body, pebble or wall index check it", "[dem][reliability]") {
    Domain<> d(LinearContact::params{1e5, 1e5, 0.5, 0});
    d.add_disc(Vec2(0, 0), R, rho);
    d.add_wall(Vec2(-1, -R), Vec2(1, -R));
    CHECK_THROWS_AS(d.position(1), std::out_of_range);
    CHECK_THROWS_AS(d.velocity(5), std::out_of_range);
    CHECK_THROWS_AS(d.wall(1), std::out_of_range);
    CHECK(message_of<input_error>([&] { (void)d.pebble_body(3); }) ==
          "dfcouple: dem::Domain pebble = 3: must be < 1 (the count)");
    CHECK(message_of<input_error>([&] { d.set_velocity(1, Vec2::Zero()); }) ==
          "dfcouple: dem::Domain set_velocity body = 1: must be < 1 (the count)");
    CHECK(message_of<input_error>([&] { d.set_wall(2, WallKinematics{}); }) ==
          "dfcouple: dem::Domain wall = 2: must be < 1 (the count)");
}

TEST_CASE("a step refused by the stable-step check leaves the domain exactly as it was", "[dem][reliability]") {
    Domain<> d = pile();
    REQUIRE(d.contact_count() > 10);
    const Domain<> copy = d;
    const std::string before = state_bytes(copy, "stable_before.state");
    const double crit = d.critical_dt();
    const std::string msg = message_of<input_error>([&] { d.step(3 * crit); });
    std::printf("[dem][reliability] stable-step refusal: %s\n", msg.c_str());
    CHECK_THAT(msg, Catch::Contains("dem::Domain step dt = ") && Catch::Contains("exceeds the stable limit") &&
                        Catch::Contains("limits it"));
    CHECK(state_bytes(d, "stable_after.state") == before);  // every byte: bodies, contacts, springs, clock
    CHECK(d.step_count() == copy.step_count());
    CHECK(d.time() == copy.time());
    // integrate() alone refuses the same way
    CHECK_THROWS_AS(d.integrate(3 * crit), input_error);
    CHECK(first_difference(state_bytes(d, "stable_after2.state"), before) == std::string::npos);
    // lower dt and go on: the same run as one that never tried the large step
    Domain<> twin = copy;
    for (int k = 0; k < 20; ++k) {
        d.step(0.2 * crit);
        twin.step(0.2 * crit);
    }
    CHECK(first_difference(state_bytes(d, "stable_d.state"), state_bytes(twin, "stable_twin.state")) == std::string::npos);
}

TEST_CASE("a step whose update fails (a body moves too far) moves no body", "[dem][reliability]") {
    Domain<> d = pile();
    const double dt = 0.2 * d.critical_dt();
    d.set_velocity(30, Vec2(0, 3 * R / dt));  // three radii in one step
    Domain<> copy = d;
    const std::string msg = message_of<instability_error>([&] { d.step(dt); });
    std::printf("[dem][reliability] moved too far: %s\n", msg.c_str());
    CHECK_THAT(msg, Catch::Contains("body 30 moved") && Catch::Contains("more than its radius") &&
                        Catch::Contains("the step was not applied"));
    CHECK(d.step_count() == copy.step_count());
    CHECK(d.time() == copy.time());
    for (std::size_t b = 0; b < d.body_count(); ++b) {
        CHECK(d.position(b) == copy.position(b));
        CHECK(d.velocity(b) == copy.velocity(b));
        CHECK(d.spin(b) == copy.spin(b));
        CHECK(d.angle(b) == copy.angle(b));
    }
    // what remains of the step is its force pass (the forces at these positions): the
    // state is the copy's after the same pass
    copy.compute_forces();
    CHECK(first_difference(state_bytes(d, "moved_after.state"), state_bytes(copy, "moved_copy.state")) == std::string::npos);
    // slow the body down and go on
    d.set_velocity(30, Vec2::Zero());
    copy.set_velocity(30, Vec2::Zero());
    for (int k = 0; k < 10; ++k) {
        d.step(dt);
        copy.step(dt);
    }
    CHECK(d.step_count() == copy.step_count());
    CHECK(first_difference(state_bytes(d, "moved_d.state"), state_bytes(copy, "moved_twin.state")) == std::string::npos);
}

TEST_CASE("the common body update holds no second set of arrays, and one that needs it gives it back",
          "[dem][reliability]") {
    // discs, no damping, one step per pass: the update is tested first and then written in
    // place; two integrations without a pass store displacements and go through copies
    Domain<> d = pile();
    const double dt = 0.2 * d.critical_dt();
    const std::size_t n = d.body_count(), builds = d.neighbour_builds();
    const std::size_t held = d.memory_bytes();
    d.step(dt);
    CHECK(d.memory_bytes() == held);
    // a refused update (a body sent three radii) keeps nothing either
    Domain<> copy = d;
    d.set_velocity(30, Vec2(0, 3 * R / dt));
    copy.set_velocity(30, Vec2(0, 3 * R / dt));
    CHECK_THROWS_AS(d.step(dt), instability_error);
    CHECK(d.memory_bytes() == held);
    copy.compute_forces();
    CHECK(first_difference(state_bytes(d, "held_after.state"), state_bytes(copy, "held_copy.state")) == std::string::npos);
    d.set_velocity(30, Vec2::Zero());
    d.step(dt);
    d.integrate(dt);
    d.integrate(dt);  // the second without a pass: displacements stored, the update on copies
    // the copies: positions, velocities, spins, angles, kicks and the displacements (16 + 16 + 8 + 8 + 12 + 24)
    CHECK(d.memory_bytes() >= held + n * 84);
    d.step(dt);  // the common case again: the copies are released
    REQUIRE(d.neighbour_builds() == builds);  // the pair list as it was (no rebuild in these steps)
    CHECK(d.memory_bytes() == held);
}

TEST_CASE("a refused update leaves the damping books as they were", "[dem][reliability]") {
    dem::Domain<LinearContact, dem::LocalDamping> d(LinearContact::params{1e6, 5e5, 0.5, 0},
                                                    DomainOptions{.gravity = Vec2(0, -9.81)}, dem::LocalDamping{0.7});
    d.add_wall(Vec2(-1, 0), Vec2(1, 0));
    for (int k = 0; k < 6; ++k) d.add_disc(Vec2(3 * R * k, R * 0.99), R, rho, Vec2(0.1, 0));
    d.compute_forces();
    const double dt = 0.2 * d.critical_dt();
    for (int k = 0; k < 50; ++k) d.step(dt);
    REQUIRE(d.energy_accounts().local_damping > 0);
    d.set_velocity(4, Vec2(5 * R / dt, 0));
    auto copy = d;
    CHECK_THROWS_WITH(d.step(dt), Catch::Contains("body 4 moved"));
    copy.compute_forces();
    CHECK(d.energy_accounts().local_damping == copy.energy_accounts().local_damping);
    CHECK(first_difference(state_bytes(d, "damped_after.state"), state_bytes(copy, "damped_copy.state")) ==
          std::string::npos);
}

TEST_CASE("a step that turns the state non-finite moves no body", "[dem][reliability]") {
    // finite input whose update overflows: gravity 1e308 m/s^2 over a 10 s step
    Domain<> d(LinearContact::params{1e5, 1e5, 0.5, 0},
               DomainOptions{.gravity = Vec2(0, -1e308), .check_stable_step = false});
    for (int k = 0; k < 5; ++k) d.add_disc(Vec2(10 * R * k, 0), R, rho);
    d.step(1e-160);
    const Domain<> copy = d;
    const std::string msg = message_of<instability_error>([&] { d.step(10); });
    std::printf("[dem][reliability] non-finite: %s\n", msg.c_str());
    CHECK_THAT(msg, Catch::Contains("body 0 has a non-finite state at step 1") &&
                        Catch::Contains("the step was not applied"));
    for (std::size_t b = 0; b < d.body_count(); ++b) {
        CHECK(d.position(b) == copy.position(b));
        CHECK(d.velocity(b) == copy.velocity(b));
    }
    CHECK(d.step_count() == 1);
    CHECK(d.time() == copy.time());
    d.step(1e-160);  // a step that fits goes on
    CHECK(d.step_count() == 2);
}

TEST_CASE("a pebble through a wall is stopped at the pass after the move, naming pebble, body and wall",
          "[dem][reliability]") {
    Domain<> d(LinearContact::params{1.0, 0, 0, 0});  // far too soft to stop the disc
    d.add_wall(Vec2(-1, 0), Vec2(1, 0));
    d.add_disc(Vec2(0, R + 1e-4), R, rho, Vec2(0, -1));
    const double dt = 0.05 * R;
    std::string msg;
    std::size_t steps = 0;
    Vec2 x = Vec2::Zero();
    try {
        for (int k = 0; k < 100; ++k) {
            steps = d.step_count();
            x = d.position(0);
            d.step(dt);
        }
    } catch (const instability_error& e) {
        msg = e.what();
    }
    std::printf("[dem][reliability] tunnelling: %s\n", msg.c_str());
    CHECK_THAT(msg, Catch::Contains("pebble 0 of body 0 went through wall 0 (tunnelling)"));
    // the failing step moved nothing and counted nothing: the body is where the step
    // before left it (below the wall: that step's move is what the pass found)
    CHECK(d.step_count() == steps);
    CHECK(d.position(0) == x);
    CHECK(d.position(0).y() < 0);
}

TEST_CASE("run_to_equilibrium reports a coupled run that has not settled as not converged, with its last ratios",
          "[dem][reliability]") {
    // discs dropped on a small elastic layer, every stable-step check off, steps of 1.2 x
    // the coupled stable window: the run is stopped by max_steps before it settles
    using Grains = dem::Domain<LinearContact, dem::LocalDamping>;
    using Soil = fdm::Domain<fdm::Elastic>;
    Soil soil = scenes::make_layer<Soil>({.width = 0.4, .depth = 0.2, .zones_x = 8, .zones_y = 4},
                                         {.E = 10e6, .nu = 0.3}, 2000.0);
    Grains grains(LinearContact::params{1e6, 5e5, 0.5, 0}, DomainOptions{.gravity = Vec2(0, -9.81), .safety = 1.2,
                                                                         .check_stable_step = false},
                  dem::LocalDamping{0.7});
    for (const Vec2& x : scenes::hex_pack({0.1, 0.012}, {0.3, 0.06}, 0.01)) grains.add_disc(x, 0.01, 2650);
    scenes::Scene<Grains, Soil> s(std::move(soil), std::move(grains), PlaneSlice{}, ShapeFunctionSplit{},
                                  {.coupler = {.substeps = 1, .check_stable_step = false}});
    (void)s.couple("top", LinearContact::params{1e6, 5e5, 0.5, 0}, scenes::ParticleSide::right_of_edges(),
                   {.friction = 0.5});
    s.soil().set_check_stable_step(false);
    const double dt = 1.2 * s.stable_step().window;
    const scenes::EquilibriumResult r = s.run_to_equilibrium({.ratio = 1e-6, .max_steps = 60, .check_every = 7, .dt = dt});
    std::printf("[dem][reliability] run_to_equilibrium at 1.2 x the window: %zu steps, DEM ratio %.3e, FDM ratio %.3e, "
                "converged %d, DEM kinetic energy %.3e J/m\n",
                r.steps, r.dem_ratio, r.fdm_ratio, int(r.converged), s.dem().kinetic_energy());
    CHECK(!r.converged);
    CHECK(r.steps == 60);
    // the ratios are those of the last step, not of the last check
    CHECK(r.dem_ratio == s.dem().unbalanced_force_ratio());
    CHECK(r.fdm_ratio == s.soil().unbalanced_force_ratio());
    CHECK((r.dem_ratio > 1e-6 || r.fdm_ratio > 1e-6));
}

TEST_CASE("coincident discs and a disc centred on a wall get a defined contact, not none", "[dem][reliability]") {
    using D = dem::Domain<LinearContact>;
    const LinearContact::params law{1e5, 5e4, 0.5, 0};
    {  // two discs at one point: the normal is +x from the first, the overlap the sum of the radii
        D d(law);
        d.add_disc(Vec2(0, 0), 0.01, 2600);
        d.add_disc(Vec2(0, 0), 0.01, 2600);
        d.compute_forces();
        CHECK(d.contact_count() == 1);
        CHECK(d.force(1).x() == Approx(law.kn * 0.02).epsilon(1e-12));  // pushed along +x
        CHECK(d.force(0).x() == Approx(-law.kn * 0.02).epsilon(1e-12));
        CHECK(d.force(0).y() == 0);
        CHECK((d.force(0) + d.force(1)).norm() == 0);
        d.step(0.5 * d.critical_dt());
        CHECK(d.position(1).x() > d.position(0).x());  // they part along x
    }
    {  // a disc centred on the wall a -> b = +x: the normal is perp(b - a) = +y, the disc pushed to -y
        D d(law);
        d.add_wall(Vec2(-1, 0), Vec2(1, 0));
        d.add_disc(Vec2(0.3, 0), 0.01, 2600);
        d.compute_forces();
        CHECK(d.wall_contact_count() == 1);
        CHECK(d.force(0).y() == Approx(-law.kn * 0.01).epsilon(1e-12));
        CHECK(d.force(0).x() == Approx(0).margin(1e-12));
    }
}

namespace {

/// Two bodies of `shape` (a disc when empty) head-on along x, each moving 0.9 R per step
/// at dt = 0.01 s, under a contact far too soft to stop them (the step is stable by the
/// estimate), not yet in contact.
Domain<> head_on(const dem::ClumpTemplate& shape = {}) {
    Domain<> d(LinearContact::params{1.0, 0.5, 0.5, 0});
    const double v = 0.9 * R / 0.01;
    if (shape.pebbles.empty()) {
        d.add_disc(Vec2(-1.25 * R, 0), R, rho, Vec2(v, 0));
        d.add_disc(Vec2(1.25 * R, 0), R, rho, Vec2(-v, 0));
    } else {
        d.add_clump(shape, Vec2(-1.25 * R, 0), 0, rho, Vec2(v, 0));
        d.add_clump(shape, Vec2(1.25 * R, 0), 0, rho, Vec2(-v, 0));
    }
    return d;
}

}  // namespace

TEST_CASE("two discs that pass through each other in one step are stopped, naming both", "[dem][reliability]") {
    Domain<> d = head_on();
    const double dt = 0.01;
    d.step(dt);  // 2.5 R -> 0.7 R apart: touching, not yet through
    REQUIRE((d.position(1) - d.position(0)).x() == Approx(0.7 * R).epsilon(1e-9));
    REQUIRE(dt <= d.options().safety * d.critical_dt());  // stable by the estimate: it cannot tell
    d.step(dt);  // 0.7 R -> -1.1 R: the move through, which the next pass finds
    REQUIRE(d.position(0).x() > d.position(1).x());
    const Domain<> copy = d;
    const std::string msg = message_of<instability_error>([&] { d.step(dt); });
    std::printf("[dem][reliability] discs through each other: %s\n", msg.c_str());
    // the one pass in contact (overlap 1.3 R, k = 1 N/m) slowed each by F dt / m =
    // 1.3e-4 / 0.8168 = 1.59e-4 m/s: 0.899841 m/s, and they ended 0.7 R - 2 v dt apart
    const double m = rho * std::numbers::pi * R * R, v = 0.9 - 1.3 * R * 1.0 * dt / m;
    CHECK(d.velocity(0).x() == Approx(v).epsilon(1e-12));
    CHECK(d.position(0).x() - d.position(1).x() == Approx(2 * v * dt - 0.7 * R).epsilon(1e-9));
    CHECK(msg ==
          "dfcouple: dem::Domain pebble 0 of body 0 and pebble 1 of body 1 passed through each other at step 2 "
          "(t = 0.02 s, dt = 0.01 s, speeds 0.899841 and 0.899841 m/s, radii 0.01 and 0.01 m, centres now 0.0109968 "
          "m apart): the contact is too soft for the impact or the step too large");
    // the failing step moved nothing and counted nothing; a second try finds them again
    CHECK(d.step_count() == copy.step_count());
    CHECK(d.time() == copy.time());
    for (std::size_t b = 0; b < 2; ++b) {
        CHECK(d.position(b) == copy.position(b));
        CHECK(d.velocity(b) == copy.velocity(b));
    }
    CHECK(message_of<instability_error>([&] { d.step(0.5 * dt); }) == msg);
    // a contact firm enough stops them: the same approach, no crossing, they part
    Domain<> firm(LinearContact::params{1e5, 5e4, 0.5, 0});
    firm.add_disc(Vec2(-1.25 * R, 0), R, rho, Vec2(0.9, 0));
    firm.add_disc(Vec2(1.25 * R, 0), R, rho, Vec2(-0.9, 0));
    firm.compute_forces();
    const double h = 0.2 * firm.critical_dt();
    for (int k = 0; k < 2000; ++k) firm.step(h);
    CHECK(firm.position(0).x() < firm.position(1).x() - 2 * R);
    CHECK(firm.velocity(0).x() < 0);
}

TEST_CASE("two clumps whose pebbles pass through each other are stopped the same way", "[dem][reliability]") {
    const dem::ClumpTemplate pair{{{Vec2(0, -0.5 * R), 0.5 * R}, {Vec2(0, 0.5 * R), 0.5 * R}}};
    Domain<> d = head_on(pair);
    std::string msg;
    std::size_t steps = 0;
    try {
        for (int k = 0; k < 10; ++k) {
            steps = d.step_count();
            d.step(0.01);
        }
    } catch (const instability_error& e) {
        msg = e.what();
    }
    std::printf("[dem][reliability] clumps through each other: %s\n", msg.c_str());
    // pebble 0 (body 0, below) and pebble 2 (body 1, below) cross first in the pair list;
    // they touched at the pass before (0.7 R apart) and are apart now (1.1 R > 2 x 0.5 R)
    CHECK_THAT(msg, Catch::StartsWith("dfcouple: dem::Domain pebble 0 of body 0 and pebble 2 of body 1 passed "
                                      "through each other at step 2 "));
    CHECK(steps == 2);
    CHECK(d.step_count() == 2);
}

TEST_CASE("settling piles of discs and of clumps never trip the through-each-other check", "[dem][reliability]") {
    // the disc pile: 3000 steps in pile(), 3000 more here, contacts with shear history
    Domain<> d = pile();
    const double dt = 0.2 * d.critical_dt();
    const double ke0 = d.kinetic_energy();
    REQUIRE_NOTHROW([&] {
        for (int k = 0; k < 3000; ++k) d.step(dt);
    }());
    std::printf("[dem][reliability] disc pile: %zu contacts, kinetic energy %.3g -> %.3g J\n", d.contact_count(), ke0,
                d.kinetic_energy());
    CHECK(d.contact_count() >= 40);
    CHECK(d.kinetic_energy() < ke0);
    // a pile of three-pebble clumps dropped into a box, settled
    Domain<> c(LinearContact::params{1e6, 5e5, 0.5, 0.1}, DomainOptions{.gravity = Vec2(0, -9.81)});
    test::add_box(c, 12 * R, 30 * R);
    const dem::ClumpTemplate tri{{{Vec2(-0.6 * R, 0), 0.6 * R}, {Vec2(0.6 * R, 0), 0.6 * R}, {Vec2(0, 0.9 * R), 0.6 * R}}};
    for (int j = 0; j < 6; ++j)
        for (int i = 0; i < 4; ++i) c.add_clump(tri, Vec2((3 * i + 1.5) * R, (3 * j + 1.6) * R), 0.3 * (i + j), rho);
    c.compute_forces();
    const double h = 0.2 * c.critical_dt();
    REQUIRE_NOTHROW([&] {
        for (int k = 0; k < 6000; ++k) c.step(h);
    }());
    std::printf("[dem][reliability] clump pile: %zu contacts, %zu wall contacts, kinetic energy %.3g J\n",
                c.contact_count(), c.wall_contact_count(), c.kinetic_energy());
    CHECK(c.contact_count() >= 30);
    CHECK(c.kinetic_energy() < 1e-3 * rho * 12 * R * 30 * R * 9.81 * R);  // at rest against its weight's scale
}

TEST_CASE("a pebble far off does not break the neighbour search; a span beyond a double is named",
          "[dem][reliability]") {
    // Two discs touching with overlap 0.02 R, and a third 1e242 m away: the cell grid
    // counts its cells in doubles before it casts (a restored state or a run-away body
    // can hold such a position), so the pair's force is the one without the far disc.
    const LinearContact::params law{1e6, 5e5, 0.5, 0};
    const auto pair_force = [&](bool far) {
        Domain<> d(law);
        d.add_disc(Vec2(0, 0), R, rho);
        d.add_disc(Vec2(1.98 * R, 0), R, rho);
        if (far) d.add_disc(Vec2(1e242, -3e241), R, rho);
        d.compute_forces();
        return d.force(1);
    };
    const Vec2 alone = pair_force(false), with_far = pair_force(true);
    CHECK(alone.x() == Approx(law.kn * 0.02 * R).epsilon(1e-12));
    CHECK(with_far == alone);

    Domain<> d(law);
    d.add_disc(Vec2(-1e308, 0), R, rho);
    d.add_disc(Vec2(1e308, 0), R, rho);
    const std::string msg = message_of<instability_error>([&] { d.compute_forces(); });
    CHECK_THAT(msg, Catch::Contains("neighbour search: the pebbles span (inf, 0) m") &&
                        Catch::Contains("beyond the range of a double"));
}

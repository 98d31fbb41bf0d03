// Reliability of the coupled step (couple/coupler.hpp, docs/reliability.md): a refused
// Coupler::step changes nothing. Each case provokes a refusal in one part of the window
// (the discrete substeps, after k of n of them, the continuum step) or before it, checks
// that the state file of the coupler and both domains is byte-identical to the one
// before, and that the next step at a smaller dt goes on as a run that never tried.
// Tags [couple][reliability].
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "dfcouple/couple/coupler.hpp"
#include "dfcouple/couple/interface.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "fixtures.hpp"

using namespace dfcouple;
using test::message_of;

namespace {

/// Four discs (r = 5 cm) resting on, and one falling onto, an elastic block of 5 x 2
/// zones (1 m x 0.4 m, base fixed), each top edge an interface element with its wall;
/// 4 substeps a window. Built in place: the coupler holds references to the parts.
struct Cell {
    using Dem = dem::Domain<>;
    using Fdm = fdm::Domain<>;
    using Cpl = Coupler<Dem, Fdm, EdgeWallInterface<>>;
    static constexpr double r = 0.05;
    Dem dem{LinearContact::params{2e6, 1e6, 0.5, 0.1}, dem::DomainOptions{.gravity = Vec2(0, -9.81)}};
    Fdm fdm{fdm::rectangle_grid(fdm::graded_axis(0, 1, 5), fdm::graded_axis(0, 0.4, 2)),
            fdm::Elastic::params{2e7, 0.3}, 1900};
    EdgeWallInterface<> iface;
    std::unique_ptr<Cpl> cpl;

    Cell() {
        fdm.fix("bottom", fdm::Fix::xy);
        fdm.set_gravity(Vec2(0, -9.81));
        const std::vector<std::size_t>& top = fdm.mesh().node_group("top");
        for (std::size_t k = 0; k + 1 < top.size(); ++k) {
            dem.add_wall(fdm.node_position(top[k]), fdm.node_position(top[k + 1]));
            iface.add(top[k], top[k + 1], k);
        }
        for (int i = 0; i < 4; ++i) dem.add_disc(Vec2(0.1 + 0.23 * i, 0.4 + 0.998 * r), r, 2600);
        dem.add_disc(Vec2(0.55, 0.4 + 3.2 * r), r, 2600, Vec2(0, -0.3));
        cpl = std::make_unique<Cpl>(dem, fdm, iface, CouplerOptions{4});
        dem.compute_forces();
    }
    /// The window used: half the coupled estimate.
    [[nodiscard]] double dt() const { return 0.5 * cpl->stable_step().window; }
    /// The bytes of the coupler's state file (its clock and last exchange, then both domains).
    [[nodiscard]] std::string bytes(const std::string& name) const {
        const std::filesystem::path p = test::out_dir("reliability_couple") / name;
        cpl->save(p);
        std::ifstream in(p, std::ios::binary);
        return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    }
    void run(int steps, double h) {
        for (int k = 0; k < steps; ++k) cpl->step(h);
    }
};

/// Where two state files first differ (npos: they are the same bytes); compared so, a
/// failure prints an offset, not the files.
std::size_t first_difference(const std::string& a, const std::string& b) {
    if (a == b) return std::string::npos;
    std::size_t k = 0;
    while (k < a.size() && k < b.size() && a[k] == b[k]) ++k;
    return k;
}

/// The state after a refusal: the same bytes, the same interface statistics.
void check_unchanged(const Cell& c, const std::string& before, const SplitStats& stats, const std::string& tag) {
    CHECK(first_difference(c.bytes(tag + "_after.state"), before) == std::string::npos);
    CHECK(c.iface.stats() == stats);
}

/// c (refused once) and a twin that never tried, both stepped `steps` times at h:
/// byte-identical.
void check_goes_on_as_twin(Cell& c, Cell& twin, int steps, double h, const std::string& tag) {
    REQUIRE_NOTHROW(c.run(steps, h));
    twin.run(steps, h);
    CHECK(first_difference(c.bytes(tag + "_on.state"), twin.bytes(tag + "_twin.state")) == std::string::npos);
    CHECK(c.cpl->step_count() == twin.cpl->step_count());
}

}  // namespace

TEST_CASE("a coupled step refused in its discrete part changes nothing", "[couple][reliability]") {
    Cell c, twin;
    const double dt = c.dt();
    c.run(200, dt);
    twin.run(200, dt);
    REQUIRE(c.dem.wall_contact_count() >= 3);  // contacts with shear history
    const double h = dt / 4;
    // disc 4 flies up three radii a substep: the first integration refuses, after the
    // window's kinematics and first force pass
    c.dem.set_velocity(4, Vec2(0, 3 * Cell::r / h));
    twin.dem.set_velocity(4, Vec2(0, 3 * Cell::r / h));
    const std::string before = c.bytes("dem_before.state");
    const SplitStats stats = c.iface.stats();
    const std::string msg = message_of<instability_error>([&] { c.cpl->step(dt); });
    std::printf("[couple][reliability] discrete part: %s\n", msg.c_str());
    CHECK_THAT(msg, Catch::Contains("body 4 moved") && Catch::Contains("more than its radius"));
    check_unchanged(c, before, stats, "dem");
    // a window of a quarter: 0.75 r a substep, which the integrator takes
    check_goes_on_as_twin(c, twin, 20, dt / 4, "dem");
}

TEST_CASE("a coupled step refused after k of n discrete substeps changes nothing", "[couple][reliability]") {
    Cell c, twin;
    const double dt = c.dt();
    c.run(200, dt);
    twin.run(200, dt);
    const double h = dt / 4;
    // at the force pass of substep 2, disc 4 is sent up three radii a substep: substeps
    // 0 and 1 have moved every disc, substep 2's integration refuses
    int seen = -1;
    bool armed = true;
    c.cpl->set_exchange_observer([&](const Cell::Dem&, const Cell::Fdm&, const EdgeWallInterface<>&, int s) {
        seen = s;
        if (armed && s == 2) {
            armed = false;
            c.dem.set_velocity(4, Vec2(0, 3 * Cell::r / h));
        }
    });
    const std::string before = c.bytes("sub_before.state");
    const SplitStats stats = c.iface.stats();
    const std::string msg = message_of<instability_error>([&] { c.cpl->step(dt); });
    std::printf("[couple][reliability] after 2 of 4 substeps: %s\n", msg.c_str());
    CHECK(seen == 2);
    CHECK_THAT(msg, Catch::Contains("body 4 moved") && Catch::Contains("at step 802"));  // 200 x 4 + 2 substeps
    check_unchanged(c, before, stats, "sub");
    // the observer is spent: the window at half dt goes on as the twin's
    check_goes_on_as_twin(c, twin, 20, dt / 2, "sub");
    CHECK(seen == 3);
}

TEST_CASE("a coupled step refused in its continuum part changes nothing", "[couple][reliability]") {
    // a fresh cell: the block starts unstressed, so its first step gives a free node off
    // the interface g dt exactly, the interface nodes somewhat more (the discs' loads).
    // A runaway limit of 0.75 x the largest speed of that first step (taken on a probe)
    // refuses it after the four discrete substeps have moved the discs; half the step
    // gives half the speeds, and is taken
    Cell probe, c, twin;
    const double dt = c.dt(), g = 9.81;
    probe.cpl->step(dt);
    double vmax = 0;
    for (std::size_t n = 0; n < probe.fdm.node_count(); ++n) vmax = std::max(vmax, probe.fdm.node_velocity(n).norm());
    REQUIRE(vmax >= g * dt);
    c.fdm.set_velocity_limit(0.75 * vmax);
    twin.fdm.set_velocity_limit(0.75 * vmax);
    const std::string before = c.bytes("fdm_before.state");
    const SplitStats stats = c.iface.stats();
    const std::string msg = message_of<instability_error>([&] { c.cpl->step(dt); });
    std::printf("[couple][reliability] continuum part: %s\n", msg.c_str());
    CHECK_THAT(msg, Catch::Contains("fdm step 1 ") && Catch::Contains("above the runaway limit") &&
                        Catch::Contains("the step was not applied"));
    check_unchanged(c, before, stats, "fdm");
    CHECK(c.fdm.atomic_steps());  // the coupler's: a refused continuum step is not applied
    check_goes_on_as_twin(c, twin, 1, dt / 2, "fdm");
    // the free node at (0.4, 0.2), unloaded by stress yet: g dt / 2
    std::size_t mid = c.fdm.node_count();
    for (std::size_t n = 0; n < c.fdm.node_count(); ++n)
        if ((c.fdm.node_reference_position(n) - Vec2(0.4, 0.2)).norm() < 1e-9) mid = n;
    REQUIRE(mid < c.fdm.node_count());
    CHECK(c.fdm.node_velocity(mid).y() == Approx(-g * dt / 2).epsilon(1e-12));
    CHECK(c.fdm.node_velocity(mid).x() == 0);
}

TEST_CASE("two discs through each other inside a window: the window is undone", "[couple][reliability]") {
    // two discs high above the block head-on at 0.9 r a substep: the pass of substep 2
    // finds them crossed by substep 1's move, which the refusal takes back with the rest
    Cell c;
    const double dt = c.dt(), h = dt / 4, v = 0.9 * Cell::r / h;
    c.dem.add_disc(Vec2(0.5 - 1.25 * Cell::r, 1.5), Cell::r, 2600, Vec2(v, 0));
    c.dem.add_disc(Vec2(0.5 + 1.25 * Cell::r, 1.5), Cell::r, 2600, Vec2(-v, 0));
    const std::string before = c.bytes("cross_before.state");
    const Vec2 x5 = c.dem.position(5), x6 = c.dem.position(6);
    const std::string msg = message_of<instability_error>([&] { c.cpl->step(dt); });
    std::printf("[couple][reliability] discs through each other: %s\n", msg.c_str());
    CHECK_THAT(msg, Catch::Contains("pebble 5 of body 5 and pebble 6 of body 6 passed through each other at step 2"));
    CHECK(first_difference(c.bytes("cross_after.state"), before) == std::string::npos);
    CHECK(c.dem.position(5) == x5);  // before the crossing, not after it
    CHECK(c.dem.position(6) == x6);
}

TEST_CASE("the domains' own stable-step checks refuse a coupled step before either moves", "[couple][reliability]") {
    Cell c;
    const double dt = c.dt();
    c.run(50, dt);
    const std::string before = c.bytes("checks_before.state");
    // the coupler's check off: the continuum's check refuses dt above its critical step
    Cell::Cpl loose(c.dem, c.fdm, c.iface, CouplerOptions{.substeps = 4, .check_stable_step = false});
    const double over = 1.5 * c.fdm.critical_dt();
    const std::string fdm_msg = message_of<input_error>([&] { loose.step(over); });
    std::printf("[couple][reliability] continuum check: %s\n", fdm_msg.c_str());
    CHECK_THAT(fdm_msg, Catch::StartsWith("dfcouple: Coupler::step dt = ") &&
                            Catch::Contains("exceeds the continuum's critical time step") &&
                            Catch::Contains("neither domain was moved"));
    // the discrete substep above safety x critical_dt (continuum check off too)
    c.fdm.set_check_stable_step(false);
    const double big = 4 * 1.2 * c.dem.options().safety * c.dem.critical_dt();
    const std::string dem_msg = message_of<input_error>([&] { loose.step(big); });
    std::printf("[couple][reliability] discrete check: %s\n", dem_msg.c_str());
    CHECK_THAT(dem_msg, Catch::Contains("exceeds the discrete domain's stable limit safety x critical_dt") &&
                            Catch::Contains("/ 4 substeps"));
    c.fdm.set_check_stable_step(true);
    CHECK(first_difference(c.bytes("checks_after.state"), before) == std::string::npos);
    // a refused dt is an input_error in the coupler and in each domain
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (const double bad : {0.0, -dt, nan, std::numeric_limits<double>::infinity()}) {
        CHECK_THROWS_AS(c.cpl->step(bad), input_error);
        CHECK_THROWS_AS(c.dem.step(bad), input_error);
        CHECK_THROWS_AS(c.dem.integrate(bad), input_error);
        CHECK_THROWS_AS(c.fdm.step(bad), input_error);
    }
    CHECK_THROWS_AS(c.dem.step(3 * c.dem.critical_dt()), input_error);
    CHECK_THROWS_AS(c.fdm.step(1.5 * c.fdm.critical_dt()), input_error);
    CHECK(first_difference(c.bytes("checks_after2.state"), before) == std::string::npos);
}

TEST_CASE("with the undo turned off a refused coupled step leaves its partial window", "[couple][reliability]") {
    Cell c;
    c.cpl->set_undo_refused_steps(false);
    REQUIRE(!c.cpl->undo_refused_steps());
    REQUIRE(Cell::Cpl::atomic);  // the types could: the choice is the caller's
    const double dt = c.dt();
    c.run(200, dt);
    c.dem.set_velocity(4, Vec2(0, 3 * Cell::r / (dt / 4)));
    const std::string before = c.bytes("off_before.state");
    CHECK_THROWS_AS(c.cpl->step(dt), instability_error);
    // the window's kinematics and first force pass stay; the coupler's clock does not move
    CHECK(first_difference(c.bytes("off_after.state"), before) != std::string::npos);
    CHECK(c.cpl->step_count() == 200);
    CHECK(!c.fdm.atomic_steps());  // left as the caller set it
}

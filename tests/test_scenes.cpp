// The scene builders (include/dfcouple/scenes/): the edge-wall builder on a 4 x 3
// elastic grid: walls on the nodes, one contact at a shared vertex, the load balance
// of a coupled step, and the refusal of edge groups that are not a simple chain on the
// particle side.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "dfcouple/couple/coupler.hpp"
#include "dfcouple/couple/interface.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/scenes/block_on_layer.hpp"
#include "dfcouple/scenes/edge_walls.hpp"
#include "dfcouple/scenes/scene.hpp"
#include "dfcouple/testing/balance.hpp"

#include "fixtures.hpp"

using namespace dfcouple;

namespace {

constexpr std::size_t nx = 4, ny = 3;
constexpr double h = 0.1;  // zone size (m)
constexpr double R = 0.02, rho = 2650, g = 9.81;
const LinearContact::params wall_law{2e5, 1e5, 0.5, 0};

using Soil = fdm::Domain<fdm::Elastic>;
using Dem = dem::Domain<LinearContact>;

std::size_t top(std::size_t i) { return fdm::grid_node(nx, i, ny); }

// The 4 x 3 grid of h-squares with an extra edge group "g" (when given).
Soil soil_with(const std::vector<fdm::Edge>& extra = {}) {
    std::vector<double> xs, ys;
    for (std::size_t i = 0; i <= nx; ++i) xs.push_back(h * static_cast<double>(i));
    for (std::size_t j = 0; j <= ny; ++j) ys.push_back(h * static_cast<double>(j));
    fdm::Mesh m = fdm::rectangle_grid(xs, ys);
    if (!extra.empty()) m.add_edge_group("g", extra);
    Soil s(std::move(m), {.E = 1e7, .nu = 0.3}, 2000.0);
    s.fix("bottom", fdm::Fix::xy);
    return s;
}

Dem dem_domain() {
    dem::DomainOptions o;
    o.gravity = Vec2(0, -g);
    return Dem(LinearContact::params{1e5, 5e4, 0.5, 0}, o);
}

// Builds the walls of group `group` and returns the error message ("" when it built).
std::string refusal(const std::vector<fdm::Edge>& edges, const scenes::ParticleSide& side) {
    const Soil soil = soil_with(edges);
    Dem dem = dem_domain();
    EdgeWallInterface<> iface;
    (void)scenes::build_edge_walls(soil, dem, iface, "g", wall_law, side);
    return "";
}

std::vector<fdm::Edge> top_edges() {
    std::vector<fdm::Edge> e;
    for (std::size_t i = 0; i < nx; ++i) e.push_back({top(i + 1), top(i)});
    return e;
}

}  // namespace

TEST_CASE("edge walls on the top of a 4 x 3 elastic grid: walls on the nodes, one contact per shared vertex, the "
          "loads balanced across a coupled step",
          "[scene][builder]") {
    Soil soil = soil_with();
    Dem dem = dem_domain();
    EdgeWallInterface<> iface;
    const auto side = scenes::ParticleSide::containing(Vec2(0.2, 0.5));
    const scenes::EdgeWalls built =
        scenes::build_edge_walls(soil, dem, iface, "top", wall_law, side, {.friction = 0.3});

    // one wall per edge, on its nodes; the interface pairs them
    REQUIRE(built.walls.size() == nx);
    REQUIRE(dem.wall_count() == nx);
    REQUIRE(iface.elements().size() == nx);
    CHECK(dem.wall_contact_params().mu == 0.3);
    CHECK(dem.wall_contact_params().kn == wall_law.kn);
    for (std::size_t k = 0; k < nx; ++k) {
        const fdm::Edge& e = built.edges[k];
        const WallKinematics& w = dem.wall(built.walls[k]);
        const double L = (soil.node_position(e.b) - soil.node_position(e.a)).norm();
        CHECK((w.a - soil.node_position(e.a)).norm() <= 1e-15 * L);
        CHECK((w.b - soil.node_position(e.b)).norm() <= 1e-15 * L);
        const InterfaceElement& el = iface.elements()[built.elements[k]];
        CHECK(el.node_a == e.a);
        CHECK(el.node_b == e.b);
        CHECK(el.wall == built.walls[k]);
    }
    // the chain: from the left corner to the right one, consecutive walls share a vertex
    CHECK_FALSE(built.closed);
    REQUIRE(built.chain == std::vector<std::size_t>{0, 1, 2, 3});
    REQUIRE(built.nodes == std::vector<std::size_t>{top(0), top(1), top(2), top(3), top(4)});
    for (std::size_t c = 0; c + 1 < built.chain.size(); ++c) {
        const WallKinematics& w0 = dem.wall(built.walls[built.chain[c]]);
        const WallKinematics& w1 = dem.wall(built.walls[built.chain[c + 1]]);
        const Vec2 shared = soil.node_position(built.nodes[c + 1]);
        CHECK((w0.a == shared || w0.b == shared));
        CHECK((w1.a == shared || w1.b == shared));
    }

    // a disc pressed by delta onto the shared vertex of walls 1 and 2 (node top(2)): one contact
    const double delta = 1e-4;
    const Vec2 vertex = soil.node_position(top(2));
    dem.add_disc(vertex + Vec2(0, R - delta), R, rho);
    dem.compute_forces();
    CHECK(dem.wall_contact_count() == 1);
    Vec2 on_walls = Vec2::Zero();
    std::size_t contacts = 0;
    for (std::size_t w = 0; w < dem.wall_count(); ++w)
        for (const WallContact& c : dem.wall_contacts(w)) {
            on_walls += c.force;
            ++contacts;
        }
    CHECK(contacts == 1);
    CHECK(std::abs(on_walls.norm() - wall_law.kn * delta) <= 1e-12 * wall_law.kn * delta);
    CHECK(std::abs(on_walls.x()) <= 1e-12 * on_walls.norm());

    // both sides of the interface before the step: the whole load on the vertex node
    const testing::InterfaceLoads before = testing::interface_loads(iface, dem, soil);
    CHECK(testing::force_residual(before.applied, before.nodal) <= 1e-12);
    CHECK(testing::moment_residual(before.applied, before.nodal, Vec2(0.05, 0.1)) <= 1e-12);
    for (const testing::PointLoad& p : before.nodal)
        if (p.point != vertex) CHECK(p.force.norm() == 0);

    // one coupled step: the nodal coupling forces sum to the wall contact forces
    Coupler cpl(dem, soil, iface);
    const double dt = 0.5 * dem.options().safety * cpl.stable_step().window;
    cpl.step(dt);
    const ExchangeRecord& rec = cpl.last_exchange();
    Vec2 wall_sum = Vec2::Zero();
    double scale = 0;
    for (std::size_t w = 0; w < dem.wall_count(); ++w)
        for (const WallContact& c : dem.wall_contacts(w)) {
            wall_sum += c.force;
            scale += c.force.norm();
        }
    REQUIRE(scale > 0);
    const double impulse_err = (rec.continuum_impulse - wall_sum * dt).norm() / (scale * dt);
    const double substep_err = (rec.substep_impulse - wall_sum * dt).norm() / (scale * dt);
    const testing::InterfaceLoads after = testing::interface_loads(iface, dem, soil);
    const double residual = testing::force_residual(after.applied, after.nodal);
    std::printf("[scene][builder] 4 walls on the top of a 4 x 3 grid: one contact at the shared vertex, |F| = %.6g N; "
                "coupled step dt = %.3g s: |sum F_nodes dt - sum F_walls dt| / (sum |F| dt) = %.2e (substeps %.2e), "
                "force residual %.2e\n",
                on_walls.norm(), dt, impulse_err, substep_err, residual);
    CHECK(impulse_err <= 1e-12);
    CHECK(substep_err <= 1e-12);
    CHECK(residual <= 1e-12);
}

TEST_CASE("edge walls: an edge group that is not a simple chain on the particle side is refused, naming the edge",
          "[scene][builder]") {
    const auto above = scenes::ParticleSide::containing(Vec2(0.2, 0.5));

    SECTION("a branch") {
        std::vector<fdm::Edge> e = top_edges();
        e.push_back({top(2), fdm::grid_node(nx, 2, ny - 1)});  // edge 4 leaves the chain at node top(2) = 17
        REQUIRE_THROWS_AS(refusal(e, above), input_error);
        REQUIRE_THROWS_WITH(refusal(e, above), Catch::Contains("edge 4 = (nodes 17, 12)") &&
                                                   Catch::Contains("branch at node 17"));
    }
    SECTION("a gap") {
        std::vector<fdm::Edge> e = top_edges();
        e.erase(e.begin() + 2);  // the third listed edge is now (19, 18), apart from (16, 15), (17, 16)
        REQUIRE_THROWS_WITH(refusal(e, above), Catch::Contains("edge 2 = (nodes 19, 18)") && Catch::Contains("gap"));
    }
    SECTION("an edge given again, reversed") {
        std::vector<fdm::Edge> e = top_edges();
        e.push_back({top(1), top(2)});
        REQUIRE_THROWS_WITH(refusal(e, above), Catch::Contains("edge 4 = (nodes 16, 17)") &&
                                                   Catch::Contains("repeats edge 1 (nodes 17, 16)"));
    }
    SECTION("an edge given twice") {
        std::vector<fdm::Edge> e = top_edges();
        e.insert(e.begin() + 1, e[0]);
        REQUIRE_THROWS_WITH(refusal(e, above), Catch::Contains("edge 1 = (nodes 16, 15)") &&
                                                   Catch::Contains("repeats edge 0"));
    }
    SECTION("the particles on the continuum's side") {
        const auto inside = scenes::ParticleSide::containing(Vec2(0.2, 0.15));
        REQUIRE_THROWS_WITH(refusal(top_edges(), inside), Catch::Contains("edge 0 = (nodes 16, 15)") &&
                                                              Catch::Contains("into the continuum") &&
                                                              Catch::Contains("zone 8"));
        // the edges run counter-clockwise around their zones: the particles are on the right
        REQUIRE_THROWS_WITH(refusal(top_edges(), scenes::ParticleSide::left_of_edges()),
                            Catch::Contains("edge 0 = (nodes 16, 15)") && Catch::Contains("into the continuum"));
        CHECK(refusal(top_edges(), scenes::ParticleSide::right_of_edges()).empty());
        // the bottom edges with the particles above the grid: the first wrong one named
        std::vector<fdm::Edge> bottom;
        for (std::size_t i = 0; i < nx; ++i) bottom.push_back({fdm::grid_node(nx, i, 0), fdm::grid_node(nx, i + 1, 0)});
        REQUIRE_THROWS_WITH(refusal(bottom, above), Catch::Contains("edge 0 = (nodes 0, 1)") &&
                                                        Catch::Contains("into the continuum"));
    }
    SECTION("an edge inside the mesh") {
        const std::vector<fdm::Edge> e{{fdm::grid_node(nx, 1, 1), fdm::grid_node(nx, 2, 1)}};
        REQUIRE_THROWS_WITH(refusal(e, scenes::ParticleSide::containing(Vec2(0.15, 0.15))),
                            Catch::Contains("edge 0 = (nodes 6, 7)") && Catch::Contains("not a boundary edge"));
    }
    SECTION("nothing is built when a check fails") {
        std::vector<fdm::Edge> e = top_edges();
        e.push_back({top(1), top(2)});
        const Soil soil = soil_with(e);
        Dem dem = dem_domain();
        EdgeWallInterface<> iface;
        REQUIRE_THROWS_AS(scenes::build_edge_walls(soil, dem, iface, "g", wall_law, above), input_error);
        CHECK(dem.wall_count() == 0);
        CHECK(iface.elements().empty());
    }
}

TEST_CASE("scenes::Scene: couples, builds its coupler at the first step, refuses late couplings and mass scaling",
          "[scene][builder]") {
    using S = scenes::Scene<Dem, Soil>;
    S scene(soil_with(), dem_domain());
    CHECK_FALSE(scene.coupler_built());
    REQUIRE_THROWS_WITH(scene.step(1e-6), Catch::Contains("no edge group is coupled"));
    const scenes::EdgeWalls& built =
        scene.couple("top", wall_law, scenes::ParticleSide::right_of_edges(), {.friction = 0.0});
    REQUIRE(built.walls.size() == nx);
    CHECK(scene.dem().wall_contact_params().mu == 0.0);
    // a disc resting 0.1 mm deep on the middle of wall 1: the default step is safety x the window
    const Vec2 mid = 0.5 * (scene.soil().node_position(top(1)) + scene.soil().node_position(top(2)));
    scene.dem().add_disc(mid + Vec2(0, R - 1e-4), R, rho);
    const double window = scene.stable_step().window;
    CHECK(scene.default_dt() == scene.options().safety * window);
    S moved = std::move(scene);  // the domains live on the heap: the coupler's references survive a move
    moved.step();
    CHECK(moved.step_count() == 1);
    CHECK(moved.time() == moved.options().safety * window);
    CHECK(moved.coupler().last_exchange().continuum_impulse.y() < 0);  // the disc pushes the soil down
    // the balances at every exchange of 20 more steps (the disc stays on the wall)
    testing::BalanceMonitor balance;
    moved.coupler().set_exchange_observer(std::ref(balance));
    for (int k = 0; k < 20; ++k) moved.step();
    CHECK(balance.exchanges == 20);
    CHECK(balance.loaded == 20);
    CHECK(balance.force <= 1e-12);
    CHECK(balance.moment <= 1e-12);
    CHECK(balance.power <= 1e-12);
    // with own_law the group's walls get a wall law of their own; law 0 (other walls) keeps its friction
    {
        Soil soil2 = soil_with();
        Dem dem2 = dem_domain();
        EdgeWallInterface<> iface2;
        scenes::EdgeWallOptions own;
        own.friction = 0.9;
        own.own_law = true;
        const scenes::EdgeWalls b2 =
            scenes::build_edge_walls(soil2, dem2, iface2, "top", wall_law, scenes::ParticleSide::right_of_edges(), own);
        CHECK(b2.law == 1);
        CHECK(dem2.wall_law_count() == 2);
        CHECK(dem2.wall_contact_params(1).mu == 0.9);
        CHECK(dem2.wall_contact_params(0).mu == dem_domain().wall_contact_params(0).mu);
        for (const std::size_t w : b2.walls) CHECK(dem2.wall_law(w) == 1);
    }
    REQUIRE_THROWS_AS(moved.couple("bottom", wall_law, scenes::ParticleSide::right_of_edges()), state_error);
    REQUIRE_THROWS_AS(moved.soil().enable_mass_scaling(), state_error);  // the soil carries coupling forces now
    S scaled(soil_with(), dem_domain());
    (void)scaled.couple("top", wall_law, scenes::ParticleSide::right_of_edges());
    scaled.dem().add_disc(mid + Vec2(0, R - 1e-4), R, rho);
    scaled.soil().enable_mass_scaling();
    REQUIRE_THROWS_WITH(scaled.step(), Catch::Contains("mass scaled"));
    REQUIRE_THROWS_WITH(S(soil_with(), dem_domain(), PlaneSlice{}, ShapeFunctionSplit{}, {.safety = 1.5}),
                        Catch::Contains("SceneOptions.safety"));
}

TEST_CASE("block on a layer: the hexagonal packing and the oedometric closed forms", "[scene][builder]") {
    // rows at y = 0.1 + 0.1 sqrt(3) k (k = 0..4) in a unit box, 5 and 4 discs of radius 0.1 alternately
    const std::vector<Vec2> x = scenes::hex_pack(Vec2(0, 0), Vec2(1, 1), 0.1);
    REQUIRE(x.size() == 23);
    double closest = 1e9;
    for (std::size_t i = 0; i < x.size(); ++i) {
        CHECK((x[i].x() >= 0.1 - 1e-15 && x[i].x() <= 0.9 + 1e-15 && x[i].y() >= 0.1 - 1e-15 && x[i].y() <= 0.9));
        for (std::size_t j = i + 1; j < x.size(); ++j) closest = std::min(closest, (x[i] - x[j]).norm());
    }
    CHECK(std::abs(closest - 0.2) <= 1e-12);
    REQUIRE_THROWS_WITH(scenes::hex_pack(Vec2(0, 0), Vec2(0.1, 1), 0.1), Catch::Contains("hex_pack box width"));
    // M for E = 10 MPa, nu = 0.3: 13.4615 MPa; settlement of 1 m under 10 kPa + 2000 kg/m^3 x 9.81
    const double M = scenes::oedometric_modulus(10e6, 0.3);
    CHECK(std::abs(M - 10e6 * 0.7 / (1.3 * 0.4)) <= 1e-9 * M);
    CHECK(std::abs(scenes::oedometric_settlement(10e3, 1, M, 2000, 9.81) - (10e3 + 9810) / M) <= 1e-15);
    REQUIRE_THROWS_WITH(scenes::oedometric_modulus(10e6, 0.5), Catch::Contains("oedometric_modulus nu"));
    REQUIRE_THROWS_WITH(scenes::layer_mesh({.depth = -1}), Catch::Contains("LayerSpec.depth"));
}

TEST_CASE("an interface wall off its edge is refused before either domain moves, naming the wall and the edge",
          "[scene][builder]") {
    Soil soil = soil_with();
    Dem dem = dem_domain();
    const Vec2 a = soil.node_position(top(1)), b = soil.node_position(top(0));
    const std::size_t on = dem.add_wall(a, b);
    const std::size_t off = dem.add_wall(soil.node_position(top(2)) + Vec2(0, 0.02), a + Vec2(0, 0.02));  // 2 cm up
    dem.add_disc(Vec2(0.05, h * ny + R), R, rho);
    EdgeWallInterface<> iface;
    iface.add(top(1), top(0), on);
    iface.add(top(2), top(1), off);
    const Vec2 disc = dem.position(0);
    try {
        Coupler<Dem, Soil, EdgeWallInterface<>> c(dem, soil, iface);
        FAIL("a wall 2 cm off its edge was accepted");
    } catch (const input_error& e) {
        const std::string m = e.what();
        CHECK_THAT(m, Catch::Contains("interface element 1 wall 1") && Catch::Contains("lies 0.02 m off its edge") &&
                          Catch::Contains(fmt::format("node {}", top(2))));
    }
    CHECK(dem.position(0) == disc);
    // within the tolerance (1 % of the edge) it is accepted
    dem.set_wall(off, {soil.node_position(top(2)) + Vec2(0, 0.0005), a, Vec2::Zero(), Vec2::Zero()});
    CHECK_NOTHROW(Coupler<Dem, Soil, EdgeWallInterface<>>(dem, soil, iface));
}

TEST_CASE("an interface element on an inner edge or on two nodes no zone joins is refused, naming the element",
          "[scene][builder]") {
    Soil soil = soil_with();
    // 4 x 3 zones: nodes grid_node(nx, i, j); the row j = ny - 1 is inside the mesh
    const std::size_t a = fdm::grid_node(nx, 1, ny - 1), b = fdm::grid_node(nx, 2, ny - 1);
    CHECK(soil.edge_zone_count(top(1), top(2)) == 1);
    CHECK(soil.edge_zone_count(top(2), top(1)) == 1);
    CHECK(soil.edge_zone_count(a, b) == 2);
    CHECK(soil.edge_zone_count(top(0), top(2)) == 0);
    REQUIRE_THROWS_WITH((void)soil.edge_zone_count(top(0), soil.node_count()),
                        Catch::Contains("edge_zone_count node b"));
    const auto refused = [&](std::size_t n0, std::size_t n1, const std::string& why) {
        Dem dem = dem_domain();
        EdgeWallInterface<> iface;
        iface.add(top(1), top(0), dem.add_wall(soil.node_position(top(1)), soil.node_position(top(0))));
        iface.add(n0, n1, dem.add_wall(soil.node_position(n0), soil.node_position(n1)));
        try {
            Coupler<Dem, Soil, EdgeWallInterface<>> c(dem, soil, iface);
            FAIL("an interface element on (" << n0 << ", " << n1 << ") was accepted");
        } catch (const input_error& e) {
            const std::string m = e.what();
            CHECK_THAT(m, Catch::Contains(fmt::format("interface element 1 edge = ({}, {})", n0, n1)) &&
                              Catch::Contains(why));
        }
    };
    refused(a, b, "is not a boundary edge (an edge of 2 zones)");
    refused(top(2), top(0), "is not an edge of any zone");
    // the same wall on the boundary edge next to it is accepted
    Dem dem = dem_domain();
    EdgeWallInterface<> iface;
    iface.add(top(2), top(1), dem.add_wall(soil.node_position(top(2)), soil.node_position(top(1))));
    CHECK_NOTHROW(Coupler<Dem, Soil, EdgeWallInterface<>>(dem, soil, iface));
}

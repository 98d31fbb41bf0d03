// The stone column cell (scenes/stone_column.hpp), coarse: a short cell (100 mm of clay,
// 10 mm zones, about 300 discs grouped into clumps of 2-3 pebbles) installed for a few hundred steps and loaded for a few
// hundred more. Checks: force, moment and power balance of the interface at every
// exchange (1e-12); a checkpoint restored into a fresh cell continues bit-identically
// (every position, velocity, force and stress the same bits); a restart file of
// another cell or geometry is refused naming the field; the probes agree with the
// platen (the section just below the platen carries the platen's load) and with the
// graded mesh's definition. Bonded grains (spec.grains): the same coarse cell with every
// pebble its own disc and the groups' touching pairs bonded loads with the same balances
// and no broken bond, a restart file of another grain kind is refused naming the field;
// breakable bonds of a tiny strength break and are counted; bad grain specs are refused.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <vector>

#include "dfcouple/fdm/geometry.hpp"
#include "dfcouple/scenes/stone_column.hpp"
#include "dfcouple/scenes/stone_column_probes.hpp"
#include "dfcouple/testing/balance.hpp"
#include "fixtures.hpp"

using namespace dfcouple;

namespace {

using Cell = scenes::StoneColumn<fdm::Axisymmetric>;

scenes::StoneColumnSpec coarse() {
    scenes::StoneColumnSpec s;
    s.height = 0.1;
    s.cell_diameter = 0.2;
    s.zone_size = 0.01;
    s.fine_depth = 0.05;
    s.porosity = 0.22;  // far from jamming: every compiler's relaxation reaches it
    s.rate = 0.05;  // a few hundred steps move the platen a fraction of a millimetre
    return s;
}

// Bitwise equal states: every body's position, angle, velocity, spin and force, every
// node's displacement and velocity, every zone's stress, the clocks and the platen.
// (The state files themselves may differ in the padding bytes of raw-stored structs.)
bool same_state(const Cell& a, const Cell& b) {
    const auto& da = a.scene().dem();
    const auto& db = b.scene().dem();
    const auto& sa = a.scene().soil();
    const auto& sb = b.scene().soil();
    if (da.body_count() != db.body_count() || sa.node_count() != sb.node_count()) return false;
    bool same = a.scene().time() == b.scene().time() && a.scene().step_count() == b.scene().step_count() &&
                a.platen_level() == b.platen_level() && a.dt() == b.dt() &&
                da.contact_count() == db.contact_count();
    for (std::size_t i = 0; i < da.body_count(); ++i)
        same = same && da.position(i) == db.position(i) && da.angle(i) == db.angle(i) &&
               da.velocity(i) == db.velocity(i) && da.spin(i) == db.spin(i) && da.force(i) == db.force(i);
    for (std::size_t i = 0; i < sa.node_count(); ++i)
        same = same && sa.node_displacement(i) == sb.node_displacement(i) && sa.node_velocity(i) == sb.node_velocity(i);
    for (std::size_t z = 0; z < sa.zone_count(); ++z) {
        const SymTensor x = sa.zone_stress(z), y = sb.zone_stress(z);
        same = same && x.xx == y.xx && x.yy == y.yy && x.zz == y.zz && x.xy == y.xy;
    }
    return same;
}

}  // namespace

TEST_CASE("stone column: coarse run, balances at every exchange and a bit-identical restart",
          "[scene][stone_column]") {
    const auto dir = test::out_dir("stone_column");
    Cell cell(coarse());
    testing::BalanceMonitor balance;
    cell.scene().coupler().set_exchange_observer(std::ref(balance));
    const scenes::EquilibriumResult r = cell.install(1e-3, 300);
    CHECK(r.steps <= 300);
    CHECK(cell.scene().dem().pebble_count() > 200);
    // most pebbles are in clumps of 2-3 (a loose packing leaves some discs single)
    CHECK(10 * cell.scene().dem().body_count() < 7 * cell.scene().dem().pebble_count());
    for (int i = 0; i < 150; ++i) cell.advance();
    cell.save(dir / "at150.state");
    const real s150 = cell.settlement();
    for (int i = 0; i < 150; ++i) cell.advance();
    CHECK(balance.exchanges >= 600);
    CHECK(balance.force <= 1e-12);
    CHECK(balance.moment <= 1e-12);
    CHECK(balance.power <= 1e-12);
    CHECK(cell.settlement() == Approx(300 * cell.dt() * coarse().rate).epsilon(0.2));
    CHECK(cell.column_stress() > 0);

    Cell again(coarse());
    again.restore(dir / "at150.state");
    CHECK(again.settlement() == s150);  // restored, not installed anew
    CHECK(again.scene().step_count() == cell.install_steps() + 150);
    for (int i = 0; i < 150; ++i) again.advance();
    CHECK(same_state(cell, again));
    CHECK(again.column_stress() == cell.column_stress());
    CHECK(again.platen_level() == cell.platen_level());

    SECTION("a file of another cell is refused, naming the field, and changes nothing") {
        scenes::StoneColumnSpec other = coarse();
        other.column_diameter = 0.05;
        Cell wrong(other);
        CHECK_THROWS_WITH(wrong.restore(dir / "at150.state"),
                          Catch::Contains("StoneColumnSpec.column_diameter") && Catch::Contains("0.04"));
        CHECK(wrong.scene().dem().body_count() == 0);
        scenes::StoneColumn<fdm::PlaneStrain> plane(coarse());
        CHECK_THROWS_AS(plane.restore(dir / "at150.state"), io_error);
        CHECK_THROWS_WITH(plane.restore(dir / "at150.state"), Catch::Contains("axisymmetric"));
    }
}

TEST_CASE("stone column: probes", "[scene][stone_column]") {
    Cell cell(coarse());
    (void)cell.install(1e-3, 300);
    for (int i = 0; i < 300; ++i) cell.advance();
    const scenes::ColumnProbe p = scenes::probe(cell);
    CHECK(p.stress == cell.column_stress());
    CHECK(p.settlement == cell.settlement());
    CHECK(p.contacts == cell.scene().dem().contact_count());
    CHECK(p.above_platen == 0);
    CHECK(p.max_overlap >= p.mean_overlap);
    // the edge profile: every node of the column edge once, top first, depths 0 .. H
    const auto e = scenes::edge_profile(cell);
    REQUIRE(e.size() == cell.edge_nodes().size());
    CHECK(e.front().depth == Approx(0).margin(1e-12));
    CHECK(e.back().depth == Approx(coarse().height).epsilon(1e-12));
    // the zones: 10 mm at the edge and down to 50 mm, coarser beyond
    const auto& soil = cell.scene().soil();
    CHECK(soil.zone_count() < static_cast<std::size_t>(std::lround(0.08 / 0.01 * 0.1 / 0.01)));
    // the particle stress of a band under the platen is of the platen's order
    const real top = scenes::column_stress_at(cell, 0.01, 0.01);
    CHECK(top > 0.2 * cell.column_stress());
    CHECK(top < 5 * cell.column_stress());
    CHECK_THROWS_AS(scenes::column_stress_at(cell, -0.01, 0.01), input_error);
    CHECK_THROWS_AS(scenes::column_stress_at(cell, 0.01, 0), input_error);
}

TEST_CASE("stone column: bad specs are refused before anything is built", "[scene][stone_column]") {
    scenes::StoneColumnSpec s = coarse();
    s.column_diameter = 0.2;
    CHECK_THROWS_WITH(Cell(s), Catch::Contains("StoneColumnSpec.column_diameter"));
    s = coarse();
    s.rate = -1;
    CHECK_THROWS_WITH(Cell(s), Catch::Contains("StoneColumnSpec.rate"));
    s = coarse();
    s.radial_growth = 0.9;
    CHECK_THROWS_WITH(Cell(s), Catch::Contains("StoneColumnSpec.radial_growth"));
    s = coarse();
    s.fine_depth = 1;
    CHECK_THROWS_WITH(Cell(s), Catch::Contains("StoneColumnSpec.fine_depth"));
}

TEST_CASE("stone column: the membrane boundary balances the clay's geostatic stress; the wall holds", "[scene][stone_column]") {
    // plane strain: the outer nodes' x-force is the boundary pressure against the zones'
    // sigma_xx = K0 gamma z (no hoop term), which the membrane's depth-wise pressure
    // balances exactly on a rectangular mesh (edge midpoints at the zones' centroid depths)
    scenes::StoneColumnSpec s = coarse();
    s.outer_boundary = scenes::OuterBoundary::membrane;
    scenes::StoneColumn<fdm::PlaneStrain> cell(s);
    auto& soil = cell.scene().soil();
    soil.step(0.5 * soil.critical_dt());
    const auto& outer = soil.mesh().node_group("right");
    const real p_max = s.k0 * s.clay_unit_weight * s.height;
    real worst = 0;
    for (std::size_t i : outer) {
        const real y = soil.node_position(i).y();
        if (y > -1e-9 || y < -s.height + 1e-9) continue;  // the corners also carry the base and the free top
        worst = std::max(worst, std::abs(soil.node_force(i).x()));
        CHECK(!soil.is_fixed(i, 0));
    }
    CHECK(worst <= 1e-9 * p_max * s.zone_size);
    // a pressure above the geostatic one pushes the outer nodes inward
    s.outer_pressure = 10e3;
    scenes::StoneColumn<fdm::PlaneStrain> pushed(s);
    auto& soil2 = pushed.scene().soil();
    soil2.step(0.5 * soil2.critical_dt());
    for (std::size_t i : soil2.mesh().node_group("right"))
        if (soil2.node_position(i).y() < -1e-9 && soil2.node_position(i).y() > -s.height + 1e-9)
            CHECK(soil2.node_force(i).x() < 0);
    // the rigid wall: the outer nodes stay at x = b
    Cell wall(coarse());
    (void)wall.install(1e-3, 100);
    for (int k = 0; k < 100; ++k) wall.advance();
    for (std::size_t i : wall.scene().soil().mesh().node_group("right"))
        CHECK(wall.scene().soil().node_displacement(i).x() == 0);
    s.outer_pressure = -1;
    CHECK_THROWS_WITH(Cell(s), Catch::Contains("StoneColumnSpec.outer_pressure"));
}

TEST_CASE("stone column: bonded grains load with balances at every exchange and no broken bond",
          "[scene][stone_column][bonded]") {
    const auto dir = test::out_dir("stone_column_bonded");
    scenes::StoneColumnSpec spec = coarse();
    spec.grains = scenes::GrainKind::bonded;
    Cell cell(spec);
    testing::BalanceMonitor balance;
    cell.scene().coupler().set_exchange_observer(std::ref(balance));
    (void)cell.install(1e-3, 300);
    const auto& d = cell.scene().dem();
    // every pebble its own body; the groups' touching pairs bonded: at least one bond per
    // pair group (the clump test: most pebbles are in groups of 2-3)
    CHECK(d.pebble_count() > 200);
    CHECK(d.body_count() == d.pebble_count());
    const std::size_t bonds = d.bond_count();
    CHECK(10 * bonds > 3 * d.pebble_count());
    CHECK(bonds < d.pebble_count());  // at most 3 per triple, 1 per pair: below the pebble count
    for (int i = 0; i < 150; ++i) cell.advance();
    cell.save(dir / "bonded150.state");
    for (int i = 0; i < 150; ++i) cell.advance();
    CHECK(balance.exchanges >= 600);
    CHECK(balance.force <= 1e-12);
    CHECK(balance.moment <= 1e-12);
    CHECK(balance.power <= 1e-12);
    // the platen reaches the column (its top pebble may still settle: with clang's packing
    // it had not touched after 300 steps)
    for (int i = 0; i < 2000 && !(cell.column_stress() > 0); ++i) cell.advance();
    CHECK(cell.column_stress() > 0);
    CHECK(balance.force <= 1e-12);
    CHECK(d.bond_count() == bonds);
    CHECK(d.broken_bond_count() == 0);
    // the bonds carry the grains' internal forces far below the unbreakable strength
    real fmax = 0;
    for (const dem::BondInfo& b : d.bonds()) fmax = std::max({fmax, std::abs(b.normal_force), std::abs(b.shear_force)});
    CHECK(fmax > 0);
    CHECK(fmax < 1e-2 * Cell::unbreakable_bond_strength);

    // a restart file of bonded grains is refused by a clump cell, naming the field
    Cell clumps(coarse());
    CHECK_THROWS_WITH(clumps.restore(dir / "bonded150.state"),
                      Catch::Contains("StoneColumnSpec.grains") && Catch::Contains("clumps") &&
                          Catch::Contains("bonded"));
    CHECK(clumps.scene().dem().body_count() == 0);
}

TEST_CASE("stone column: breakable bonds below the grains' forces break and are counted",
          "[scene][stone_column][bonded]") {
    // 0.05 N: below the weight-driven forces of the settling column (a pebble weighs
    // 6e-3 N per slice; at the cell's 100 mm depth the column's own weight, about
    // 2 kPa, gives 0.2 N on a contact of d t = 2.75 mm x 40 mm), so bonds break
    scenes::StoneColumnSpec spec = coarse();
    spec.grains = scenes::GrainKind::breakable;
    spec.bond_strength = 0.05;
    Cell cell(spec);
    (void)cell.install(1e-3, 300);
    for (int i = 0; i < 100; ++i) cell.advance();
    const auto& d = cell.scene().dem();
    CHECK(d.broken_bond_count() > 0);
    CHECK(d.bond_count() > 0);
    CHECK(d.broken_bond_count() == d.broken_bonds_tension() + d.broken_bonds_shear());
    // every intact bond is within its strength
    for (const dem::BondInfo& b : d.bonds()) {
        CHECK(-b.normal_force <= spec.bond_strength);
        CHECK(std::abs(b.shear_force) <= spec.bond_strength);
    }
    // the breakable cell's spec is the bonded one's but for the strength: a restart is refused naming it
    const auto dir = test::out_dir("stone_column_bonded");
    cell.save(dir / "breakable.state");
    scenes::StoneColumnSpec other = spec;
    other.bond_strength = 0.1;
    Cell wrong(other);
    CHECK_THROWS_WITH(wrong.restore(dir / "breakable.state"), Catch::Contains("StoneColumnSpec.bond_strength"));
}

TEST_CASE("stone column: bad grain specs are refused naming the field", "[scene][stone_column][bonded]") {
    scenes::StoneColumnSpec s = coarse();
    s.grains = scenes::GrainKind::breakable;
    CHECK_THROWS_WITH(Cell(s), Catch::Contains("StoneColumnSpec.bond_strength = 0"));
    s.bond_strength = std::numeric_limits<real>::infinity();
    CHECK_THROWS_WITH(Cell(s), Catch::Contains("StoneColumnSpec.bond_strength = inf"));
    s = coarse();
    s.bond_strength = 10;  // clumps do not use it: not silently ignored
    CHECK_THROWS_WITH(Cell(s), Catch::Contains("StoneColumnSpec.bond_strength = 10") && Catch::Contains("clumps"));
    s = coarse();
    s.grains = scenes::GrainKind::bonded;
    s.pebbles_per_grain = 1;
    CHECK_THROWS_WITH(Cell(s), Catch::Contains("StoneColumnSpec.pebbles_per_grain = 1"));
    s.pebbles_per_grain = 3;
    s.grains = static_cast<scenes::GrainKind>(7);
    CHECK_THROWS_WITH(Cell(s), Catch::Contains("StoneColumnSpec.grains = 7"));
}

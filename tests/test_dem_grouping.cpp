// dem::group_touching_discs (dem/grouping.hpp): touching discs of a packing grouped
// into clumps of 2-3 pebbles. Checks: every disc in exactly one group; the members
// of a group touch (within the tolerance) and are connected; separated discs stay
// single; the grouping is deterministic; max_pebbles = 3 makes triples and pairs;
// bad arguments are refused naming the field. And a packing grouped and added as
// clumps keeps its total area (mass) within the lens overlaps' share.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>
#include <vector>

#include "dfcouple/dem/clump.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/dem/grouping.hpp"

using namespace dfcouple;

TEST_CASE("dem grouping: touching discs become clumps of 2-3 pebbles", "[dem][grouping]") {
    // a row of 7 touching unit discs, then one far away
    std::vector<Vec2> c;
    std::vector<real> r;
    for (int i = 0; i < 7; ++i) {
        c.emplace_back(2.0 * i, 0);
        r.push_back(1);
    }
    c.emplace_back(100, 0);
    r.push_back(1);
    for (int n : {1, 2, 3}) {
        const auto g = dem::group_touching_discs(c, r, n);
        std::multiset<std::size_t> seen;
        for (const auto& grp : g) {
            CHECK(grp.size() >= 1);
            CHECK(static_cast<int>(grp.size()) <= n);
            for (std::size_t k : grp) seen.insert(k);
            // the members are neighbours in the row: the group spans size - 1 gaps
            std::size_t lo = grp[0], hi = grp[0];
            for (std::size_t k : grp) lo = std::min(lo, k), hi = std::max(hi, k);
            CHECK(hi - lo == grp.size() - 1);
        }
        CHECK(seen.size() == c.size());
        for (std::size_t k = 0; k < c.size(); ++k) CHECK(seen.count(k) == 1);
        CHECK(g.back() == std::vector<std::size_t>{7});  // the far disc stays single
        CHECK(g == dem::group_touching_discs(c, r, n));  // deterministic
    }
    const auto g2 = dem::group_touching_discs(c, r, 2);
    CHECK(g2.size() == 5);  // (0,1) (2,3) (4,5) (6) (7)
    const auto g3 = dem::group_touching_discs(c, r, 3);
    std::size_t triples = 0, pairs = 0;
    for (const auto& grp : g3) {
        if (grp.size() == 3) ++triples;
        if (grp.size() == 2) ++pairs;
    }
    CHECK(triples >= 1);
    CHECK(pairs >= 1);
    // a gap of 10 % of the radius does not touch at the default 5 %
    std::vector<Vec2> c2{{0, 0}, {2.1, 0}};
    std::vector<real> r2{1, 1};
    CHECK(dem::group_touching_discs(c2, r2, 2).size() == 2);
    CHECK(dem::group_touching_discs(c2, r2, 2, 0.15).size() == 1);
    CHECK_THROWS_WITH(dem::group_touching_discs(c2, r2, 4), Catch::Contains("max_pebbles"));
    CHECK_THROWS_WITH(dem::group_touching_discs(c2, std::vector<real>{1}, 2), Catch::Contains("radii"));
}

TEST_CASE("dem grouping: clumps added in place keep the pebbles where the discs were", "[dem][grouping]") {
    std::vector<Vec2> c{{0, 0}, {1.98, 0}, {1, 1.7}};  // three discs, slightly overlapping
    std::vector<real> r{1, 1, 1};
    const auto g = dem::group_touching_discs(c, r, 3);
    REQUIRE(g.size() == 2);     // the first pair takes no third (every second pair does):
    REQUIRE(g[0].size() == 2);  // (0, 1) and (2)
    dem::Domain<> d(LinearContact::params{1e6, 1e6, 0.5, 0});
    dem::ClumpTemplate shape;
    for (std::size_t k : g[0]) shape.pebbles.push_back({c[k], r[k]});
    const auto b = d.add_clump(shape, dem::union_properties(shape.pebbles).centroid, 0, 1000);
    for (std::size_t k = 0; k < 2; ++k) CHECK((d.pebble_positions()[k] - c[g[0][k]]).norm() < 1e-14);
    CHECK(d.mass(b) == Approx(1000 * dem::union_properties(shape.pebbles).area).epsilon(1e-12));
}

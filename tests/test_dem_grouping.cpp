// dem::group_touching_discs (dem/grouping.hpp): touching discs of a packing grouped
// into clumps of 2-3 pebbles. Checks: every disc in exactly one group; the members
// of a group touch (within the tolerance) and are connected; separated discs stay
// single; the grouping is deterministic; max_pebbles = 3 makes triples and pairs;
// bad arguments are refused naming the field. And a packing grouped and added as
// clumps keeps its total area (mass) within the lens overlaps' share. Bonded groups
// (add_bonded_groups): a triple of bonded discs resting on a frictionless wall takes
// the statics of a pin-jointed triangle (the bonds' deformations F / k_n), where the
// same discs unbonded fall apart; a bonded pair pulled apart breaks in tension exactly
// when its strength is below the analytic peak force and holds above it; a group loaded
// by gravity beyond its strength loses bonds.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <set>
#include <vector>

#include "dfcouple/dem/bond_list.hpp"
#include "dfcouple/dem/clump.hpp"
#include "dfcouple/dem/damping.hpp"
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

namespace {

constexpr real r0 = 1e-3, rho0 = 2650, kn0 = 1e6, g0 = 9.81;

// a pair lying on the wall far to the left (discs 0, 1), then a triangle (2, 3 the base,
// 4 the apex) on the wall, every pair of a group touching: group_touching_discs makes
// the pair and (its second pair takes a third) the triple
struct Triangle {
    std::vector<Vec2> c{{-20 * r0, r0}, {-18 * r0, r0}, {-r0, r0}, {r0, r0}, {0, r0 + std::sqrt(3.0) * r0}};
    std::vector<real> r = std::vector<real>(5, r0);
};

using Damped = dem::Domain<LinearContact, dem::LocalDamping>;

Damped on_wall() {
    dem::DomainOptions o;
    o.gravity = Vec2(0, -g0);
    Damped d(LinearContact::params{kn0, kn0 / 2, 0, 0}, o);  // frictionless: only bonds hold the triangle
    d.add_wall(Vec2(-30 * r0, 0), Vec2(10 * r0, 0));
    return d;
}

real dist(const Damped& d, std::size_t i, std::size_t j) {
    return (d.pebble_positions()[j] - d.pebble_positions()[i]).norm();
}

void settle(Damped& d, int steps) {
    d.compute_forces();  // the stiffness sums of the first step
    // a quarter of the window: contacts with the wall form in the step's own pass
    for (int k = 0; k < steps; ++k) d.step(0.25 * d.critical_dt());
}

}  // namespace

TEST_CASE("dem grouping: a bonded triple on a frictionless wall holds as a pin-jointed triangle", "[dem][grouping][bonded]") {
    const Triangle t;
    const dem::BondParams strong{.normal_strength = 1e3, .shear_strength = 1e3, .kn = 0, .ks = 0};
    Damped d = on_wall();
    const dem::BondedGroups added = dem::add_bonded_groups(d, t.c, t.r, 3, rho0, strong);
    CHECK(added.bodies == 5);
    CHECK(added.groups == 2);
    CHECK(added.bonds == 4);  // the pair's one, the triangle's three
    REQUIRE(d.body_count() == 5);
    REQUIRE(d.bond_count() == 4);
    settle(d, 20000);
    CHECK(d.unbalanced_force_ratio() < 1e-6);
    CHECK(d.bond_count() == 4);
    CHECK(d.broken_bond_count() == 0);
    // statics (the wall pushes only vertically): the apex's weight w loads each of its two
    // bonds in compression w / (2 cos 30) = w / sqrt 3, whose horizontal parts put the
    // base bond in tension w / (2 sqrt 3); each bond's length changes by its force / k_n
    // (the bond's normal stiffness is the law's, k_n, in tension and in compression)
    const real w = rho0 * std::numbers::pi * r0 * r0 * g0;  // thickness 1
    const real apex = -w / (std::sqrt(3.0) * kn0), base = w / (2 * std::sqrt(3.0) * kn0);
    CHECK(dist(d, 2, 4) - 2 * r0 == Approx(apex).epsilon(1e-3));
    CHECK(dist(d, 3, 4) - 2 * r0 == Approx(apex).epsilon(1e-3));
    CHECK(dist(d, 2, 3) - 2 * r0 == Approx(base).epsilon(1e-3));
    CHECK(std::abs(dist(d, 0, 1) - 2 * r0) < 1e-3 * w / kn0);  // the lying pair carries nothing
    // the bond's normal force as the domain reports it: the same statics
    for (const dem::BondInfo& b : d.bonds()) {
        if (b.pebble1 == 2 && b.pebble2 == 3) CHECK(b.normal_force == Approx(-w / (2 * std::sqrt(3.0))).epsilon(1e-3));
        if (b.pebble2 == 4) CHECK(b.normal_force == Approx(w / std::sqrt(3.0)).epsilon(1e-3));
    }

    // the same discs unbonded: the frictionless base spreads and the apex falls far
    // beyond the bonded deformation
    Damped loose = on_wall();
    for (std::size_t k = 0; k < t.c.size(); ++k) loose.add_disc(t.c[k], t.r[k], rho0);
    settle(loose, 20000);
    CHECK(dist(loose, 2, 3) - 2 * r0 > 100 * base);

    CHECK_THROWS_WITH(dem::add_bonded_groups(d, t.c, t.r, 3, rho0, dem::BondParams{.normal_strength = 0, .shear_strength = 1}),
                      Catch::Contains("normal_strength"));
}

TEST_CASE("dem grouping: a bonded pair pulled apart breaks in tension at its strength", "[dem][grouping][bonded]") {
    // two equal discs leaving each other at +-v along their line of centres, no gravity, no
    // damping: the bond stretches until the relative kinetic energy (m/2)(2v)^2 / 2 is
    // k_n delta^2 / 2, so the peak tension is F = k_n delta = v sqrt(2 k_n m)
    const std::vector<Vec2> c{{0, 0}, {2 * r0, 0}};
    const std::vector<real> r{r0, r0};
    const real m = rho0 * std::numbers::pi * r0 * r0, v = 0.01;
    const real F = v * std::sqrt(2 * kn0 * m);
    const auto pull = [&](real strength, real& peak) {
        auto d = std::make_unique<dem::Domain<>>(LinearContact::params{kn0, kn0 / 2, 0.5, 0});
        const dem::BondParams p{.normal_strength = strength, .shear_strength = strength, .kn = 0, .ks = 0};
        REQUIRE(dem::add_bonded_groups(*d, c, r, 2, rho0, p).bonds == 1);
        d->set_velocity(0, Vec2(-v, 0));
        d->set_velocity(1, Vec2(v, 0));
        d->compute_forces();
        const real dt = 0.02 * d->critical_dt();  // fine: the peak is sampled within 0.1 %
        peak = 0;
        for (int k = 0; k < 400; ++k) {  // about one period 2 pi sqrt(m / (2 k_n)) and more
            d->step(dt);
            for (const dem::BondInfo& b : d->bonds()) peak = std::max(peak, -b.normal_force);
        }
        return d;
    };
    real peak = 0;
    const auto held = pull(1.01 * F, peak);
    CHECK(held->bond_count() == 1);
    CHECK(held->broken_bond_count() == 0);
    CHECK(peak == Approx(F).epsilon(2e-3));
    const auto broke = pull(0.99 * F, peak);
    CHECK(broke->bond_count() == 0);
    CHECK(broke->broken_bonds_tension() == 1);
    CHECK(broke->broken_bonds_shear() == 0);
    CHECK(peak < 0.99 * F);  // the bond broke before the peak: it reported no more than its strength
    // broken, the discs fly apart with the kinetic energy the bond did not store: a
    // relative speed 2v sqrt(1 - (F_break / F)^2), F_break = 0.99 F (within the sampling
    // of the break's step: the speed is 50 x as sensitive to F_break)
    const real u = broke->velocity(1).x() - broke->velocity(0).x();
    CHECK(u == Approx(2 * v * std::sqrt(1 - 0.99 * 0.99)).epsilon(0.05));
}

TEST_CASE("dem grouping: a bonded triangle loaded beyond its strength loses bonds", "[dem][grouping][bonded]") {
    // the base bond's static tension is w / (2 sqrt 3) (the test above); at a strength of a
    // fifth of it the triangle cannot stand: bonds break and the count drops, the lying
    // pair (no load) keeps its bond
    const Triangle t;
    const real w = rho0 * std::numbers::pi * r0 * r0 * g0;
    const real strength = 0.2 * w / (2 * std::sqrt(3.0));
    Damped d = on_wall();
    (void)dem::add_bonded_groups(d, t.c, t.r, 3, rho0, {.normal_strength = strength, .shear_strength = strength});
    REQUIRE(d.bond_count() == 4);
    settle(d, 20000);
    CHECK(d.broken_bond_count() >= 1);
    CHECK(d.bond_count() == 4 - d.broken_bond_count());
    CHECK(d.broken_bonds_tension() >= 1);
    bool pair_bonded = false;
    for (const dem::BondInfo& b : d.bonds()) pair_bonded = pair_bonded || (b.pebble1 == 0 && b.pebble2 == 1);
    CHECK(pair_bonded);
    CHECK(dist(d, 2, 3) - 2 * r0 > 100 * w / kn0);  // the base spread: the apex came down
}

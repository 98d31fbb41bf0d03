// "Model no more than a scene needs": the full set of policies switched on but unused
// gives the minimal set's numbers (tags [scene][minimal_set]; bench/minimal_set.cpp times
// both, docs/stability.md reports it). A small full-width block of discs on an elastic
// layer (side walls, gravity on both sides, no initial stress), 300 coupled steps of the
// scene's default step:
//   minimal      LinearContact, no DEM damping, no energy books, no contact timing
//                correction; fdm::Elastic clay, no FDM damping;
//   full_unused  dem::LocalDamping{0}, fdm::LocalDamping{0}, energy books on, timing
//                correction on (the law has no dashpot), a bond pass that makes no bond,
//                fdm::MohrCoulomb with c = 1e12 Pa (never reached).
// The two must be bit-identical: the extra code paths add exact zeros or take the
// elastic branch. A build that contracts a * b + c into one fused instruction (__FMA__,
// e.g. -march=native) may round the variants' different instantiations differently:
// there the gate is 1e-9 of the scale. Damping on (used) must differ: the comparison sees
// a change.
// It owns its scenes; it touches the library only through its public API.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "dfcouple/dem/damping.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/mohr_coulomb.hpp"
#include "dfcouple/scenes/block_on_layer.hpp"
#include "dfcouple/scenes/block_parts.hpp"
#include "dfcouple/scenes/scene.hpp"

using namespace dfcouple;

namespace {

constexpr double g = 9.81, r = 0.005;
const scenes::LayerSpec layer{.width = 0.2, .depth = 0.1, .zones_x = 8, .zones_y = 4, .gravity = g};
const LinearContact::params law{.kn = 1e6, .ks = 5e5, .mu = 0.5, .damping = 0};

struct State {
    std::vector<Vec2> x;
    std::vector<SymTensor> s;
    double settlement = 0;
    std::size_t bonds = 0;
};

struct Options {
    bool books = false, timing = false, bond_pass = false;
};

template <class Grains, class Soil>
State run(const typename Soil::params& clay, typename Grains::damping_params dd, typename Soil::damping_type fd,
          const Options& o, int steps) {
    dem::DomainOptions opt;
    opt.gravity = Vec2(0, -g);
    opt.energy_accounts = o.books;
    opt.correct_contact_timing = o.timing;
    Grains grains(law, opt, dd);
    scenes::add_side_walls(grains, layer, 0.1);
    for (const Vec2& x : scenes::hex_pack(Vec2(0, 0), Vec2(layer.width, 0.05), r)) grains.add_disc(x, r, 2650.0);
    Soil soil(scenes::layer_mesh(layer), clay, 2000.0, fd);
    scenes::support_layer(soil, layer);
    scenes::Scene<Grains, Soil> scene(std::move(soil), std::move(grains));
    const scenes::EdgeWalls& top = scene.couple("top", law, scenes::ParticleSide::right_of_edges(), {.friction = 0.0});
    if (o.bond_pass)
        (void)scene.dem().bond_touching({.normal_strength = 1e6, .shear_strength = 1e6}, 1e-9 * r,
                                        [](std::size_t, std::size_t) { return false; });
    for (int k = 0; k < steps; ++k) scene.step();
    State st;
    for (std::size_t b = 0; b < scene.dem().body_count(); ++b) st.x.push_back(scene.dem().position(b));
    for (std::size_t z = 0; z < scene.soil().zone_count(); ++z) st.s.push_back(scene.soil().zone_stress(z));
    st.settlement = scenes::surface_settlement(scene.soil(), top.nodes);
    st.bonds = scene.dem().bond_count();
    return st;
}

struct Diff {
    double x = 0, s = 0, settlement = 0;  // relative: to r, to max |sigma|, to the settlement
};

Diff diff(const State& a, const State& b) {
    Diff d;
    REQUIRE(a.x.size() == b.x.size());
    REQUIRE(a.s.size() == b.s.size());
    for (std::size_t i = 0; i < a.x.size(); ++i) d.x = std::max(d.x, (a.x[i] - b.x[i]).norm() / r);
    double smax = 0;
    for (std::size_t z = 0; z < a.s.size(); ++z) {
        const SymTensor &p = a.s[z], &q = b.s[z];
        smax = std::max({smax, std::abs(p.xx), std::abs(p.yy), std::abs(p.xy)});
        d.s = std::max({d.s, std::abs(p.xx - q.xx), std::abs(p.yy - q.yy), std::abs(p.zz - q.zz), std::abs(p.xy - q.xy)});
    }
    d.s /= smax;
    d.settlement = std::abs(a.settlement - b.settlement) / std::abs(a.settlement);
    return d;
}

using MinGrains = dem::Domain<LinearContact, dem::NoDamping>;
using MinSoil = fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::NoDamping>;
using FullGrains = dem::Domain<LinearContact, dem::LocalDamping>;
using FullSoil = fdm::Domain<fdm::MohrCoulomb, fdm::PlaneStrain, fdm::LocalDamping>;

#ifdef __FMA__
constexpr double gate = 1e-9;  // fused multiply-adds may round the instantiations differently
#else
constexpr double gate = 0;     // the same operations: the same bits
#endif

}  // namespace

TEST_CASE("the full policy set switched on but unused gives the minimal set's positions, settlement and stresses",
          "[scene][minimal_set]") {
    constexpr int steps = 300;
    const fdm::Elastic::params el{.E = 10e6, .nu = 0.3};
    const fdm::MohrCoulomb::params strong{.E = 10e6, .nu = 0.3, .cohesion = 1e12, .friction = 30, .dilation = 0};
    const State minimal = run<MinGrains, MinSoil>(el, {}, {}, {}, steps);
    const State full = run<FullGrains, FullSoil>(strong, dem::LocalDamping{0}, fdm::LocalDamping{0},
                                                 {.books = true, .timing = true, .bond_pass = true}, steps);
    const State damped = run<FullGrains, MinSoil>(el, dem::LocalDamping{0.7}, {}, {}, steps);
    const Diff d = diff(full, minimal), dd = diff(damped, minimal);
    std::printf("[scene][minimal_set] %zu discs, %zu zones, %d steps: settlement %.6e m; full set unused vs minimal: "
                "positions %.3g r, settlement %.3g, stress %.3g (gate %.0e); DEM damping 0.7 vs minimal: positions "
                "%.3g r, settlement %.3g, stress %.3g\n",
                minimal.x.size(), minimal.s.size(), steps, minimal.settlement, d.x, d.settlement, d.s, gate, dd.x,
                dd.settlement, dd.s);
    // the scene moved: the layer settled and the block came down on it
    CHECK(minimal.settlement > 1e-6);
    CHECK(full.bonds == 0);
    CHECK(d.x <= gate);
    CHECK(d.settlement <= gate);
    CHECK(d.s <= gate);
    // a feature that is used changes the numbers, and the comparison sees it
    CHECK(dd.x > 1e-6);
    CHECK(dd.s > 1e-6);
}

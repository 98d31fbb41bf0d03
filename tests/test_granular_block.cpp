// The granular block on an elastic layer (scenes/granular_block.hpp): a bonded hexagonal
// packing of discs, width B <= W/4, coupled to the top of a plane-strain elastic layer
// on a rigid base with smooth rollers on its sides, gravity on both sides, local
// damping on both to equilibrium. At equilibrium the measured contact pressure (each
// top edge's wall-contact resultant over its length) is applied as a traction to an
// FDM-only twin (same mesh, material, supports, gravity), and the two surface
// settlement profiles are compared: max |s_coupled - s_twin| / max s_coupled <= 2 %.
// Also: the load the layer received equals the block's weight (0.1 %), no bond broke,
// force and moment balance at every exchange (1e-12), and a second twin loaded with the
// received nodal coupling forces themselves reproduces the coupled profile to the
// solver's tolerance (the coupling hides no load). Two placements: centred, and
// off-centre near the left roller. And the coupler's phase account (the bench's timer)
// leaves a run bit-identical.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <span>
#include <vector>

#include "dfcouple/couple/coupler.hpp"
#include "dfcouple/couple/interface.hpp"
#include "dfcouple/dem/damping.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/scenes/block_on_layer.hpp"
#include "dfcouple/scenes/granular_block.hpp"
#include "dfcouple/scenes/scene.hpp"
#include "dfcouple/testing/balance.hpp"

using namespace dfcouple;

namespace {

using Grains = dem::Domain<LinearContact, dem::LocalDamping>;
using Soil = fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::LocalDamping>;
using BlockScene = scenes::Scene<Grains, Soil>;

constexpr double g = 9.81;
constexpr double E = 10e6, nu = 0.3, rho_soil = 2000;
const scenes::LayerSpec layer{.x0 = 0, .width = 2, .depth = 1, .zones_x = 40, .zones_y = 20, .gravity = g};
// discs: r = 1 cm, kn = 5e7 N/m (the block's modulus ~ kn / sqrt(3) ~ 3E), no dashpot
const LinearContact::params grain_law{.kn = 5e7, .ks = 2.5e7, .mu = 0.5, .damping = 0};
const LinearContact::params wall_law{.kn = 5e7, .ks = 2.5e7, .mu = 0.5, .damping = 0};
constexpr double equilibrium_ratio = 1e-5;  // both domains' unbalanced-force ratios

Grains grains() {
    dem::DomainOptions o;
    o.gravity = Vec2(0, -g);
    o.energy_accounts = false;
    return Grains(grain_law, o, dem::LocalDamping{0.7});
}

// Surface settlement (m, > 0 down) at the top nodes, left to right.
std::vector<double> settlement(const Soil& s) {
    std::vector<double> out;
    for (std::size_t i = 0; i <= layer.zones_x; ++i) out.push_back(-s.node_displacement(fdm::grid_node(layer.zones_x, i, layer.zones_y)).y());
    return out;
}

// max |a - b| / max |a|
double profile_error(const std::vector<double>& a, const std::vector<double>& b) {
    double d = 0, m = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        d = std::max(d, std::abs(a[i] - b[i]));
        m = std::max(m, std::abs(a[i]));
    }
    return d / m;
}

std::vector<double> minus(const std::vector<double>& a, const std::vector<double>& b) {
    std::vector<double> out(a.size());
    for (std::size_t i = 0; i < a.size(); ++i) out[i] = a[i] - b[i];
    return out;
}

Soil twin_soil() {
    Soil s(scenes::layer_mesh_with_top_edges(layer), {.E = E, .nu = nu}, rho_soil);
    scenes::support_layer(s, layer);
    return s;
}

// The twin at rest under its loads (tighter than the coupled run's ratio).
void settle(Soil& s) {
    const fdm::SolveResult r = s.solve(1e-8, 400000);
    REQUIRE(r.converged);
}

struct Outcome {
    double twin_error = 0;        // max |s - s_traction| / max s
    double twin_error_block = 0;  // the same on the block's part (s - s_own_weight)
    double nodal_error = 0;       // max |s - s_nodal| / max s
    double load_error = 0;        // |F_received,y + W| / W
};

Outcome run_block(double x0, const char* label) {
    BlockScene scene(scenes::make_layer<Soil>(layer, {.E = E, .nu = nu}, rho_soil), grains());
    const scenes::GranularBlockSpec spec{.x0 = x0, .width = 0.4, .height = 0.12, .base = 0, .radius = 0.01,
                                         .density = 2650,
                                         .bond = {.normal_strength = 2e4, .shear_strength = 2e4}};
    const scenes::GranularBlock blk = scenes::add_granular_block(scene.dem(), spec);
    REQUIRE(blk.discs > 100);
    REQUIRE(blk.rows == 6);
    REQUIRE(blk.bonds > 2 * blk.discs);  // interior discs have 6 neighbours, so ~3 bonds per disc
    REQUIRE(blk.x_max - blk.x_min <= layer.width / 4);
    (void)scene.couple("top", wall_law, scenes::ParticleSide::right_of_edges());
    testing::BalanceMonitor balance;
    scene.coupler().set_exchange_observer(std::ref(balance));
    // one force pass before the first default_dt(): without it the DEM's stable-step
    // estimate is that of free discs (one contact each), not of the bonded packing's six
    scene.dem().compute_forces();

    const scenes::EquilibriumResult eq =
        scene.run_to_equilibrium({.ratio = equilibrium_ratio, .max_steps = 300000, .check_every = 50});
    REQUIRE(eq.converged);
    const Grains& dem = scene.dem();
    CHECK(dem.broken_bond_count() == 0);
    double bond_tension = 0, bond_shear = 0;
    for (const dem::BondInfo& b : dem.bonds()) {
        bond_tension = std::max(bond_tension, -b.normal_force);
        bond_shear = std::max(bond_shear, std::abs(b.shear_force));
    }

    // the load the layer received, against the block's weight
    const double weight = blk.mass * g;
    const ExchangeRecord& rec = scene.coupler().last_exchange();
    const Vec2 received = rec.continuum_impulse / rec.dt;
    Outcome out;
    out.load_error = std::abs(received.y() + weight) / weight;

    // the measured contact pressure, edge by edge (the group's order is "top"'s)
    const scenes::EdgeWalls& top = scene.couplings().at(0);
    const std::vector<scenes::EdgeLoad> loads = scenes::edge_loads(dem, scene.soil(), scene.interface(), top);
    Vec2 load_sum = Vec2::Zero();
    double p_max = 0, p_mean = 0;
    std::size_t loaded = 0;
    for (const scenes::EdgeLoad& l : loads) {
        load_sum += l.force;
        if (l.contacts == 0) continue;
        ++loaded;
        p_max = std::max(p_max, -l.traction.y());
    }
    p_mean = weight / (blk.x_max - blk.x_min);

    // twin 1: the measured contact pressure as a traction on each loaded edge
    Soil twin = twin_soil();
    for (std::size_t k = 0; k < loads.size(); ++k)
        if (loads[k].contacts > 0) twin.add_traction(scenes::top_edge_group(k), loads[k].traction);
    settle(twin);
    // twin 2: the nodal coupling forces the layer received (the interface's split of the contacts)
    Soil nodal = twin_soil();
    {
        std::vector<Vec2> f(scene.soil().node_count(), Vec2::Zero());
        auto iface = scene.interface();  // a copy: its statistics stay as they were
        (void)iface.accumulate_loads(dem, scene.soil(), std::span<Vec2>(f), 1.0);
        for (std::size_t i = 0; i < f.size(); ++i)
            if (f[i].squaredNorm() > 0) nodal.add_node_force(i, f[i]);
    }
    settle(nodal);
    // the layer under its own weight alone: the block's share of the settlement
    Soil bare = twin_soil();
    settle(bare);

    const std::vector<double> s = settlement(scene.soil()), s_twin = settlement(twin), s_nodal = settlement(nodal),
                              s_bare = settlement(bare);
    out.twin_error = profile_error(s, s_twin);
    out.twin_error_block = profile_error(minus(s, s_bare), minus(s_twin, s_bare));
    out.nodal_error = profile_error(s, s_nodal);
    const double s_max = *std::max_element(s.begin(), s.end());
    const std::vector<double> sb = minus(s, s_bare);
    const double sb_max = *std::max_element(sb.begin(), sb.end());

    std::printf("[scene][granular] %s block x in [%.3f, %.3f] m: %zu discs, %zu rows, %zu bonds (max tension %.3g N, "
                "shear %.3g N, 0 broken: %zu); equilibrium in %zu steps (DEM ratio %.2e, FDM %.2e); weight %.6g N/m, "
                "received %.6g N/m (error %.2e, edge sum %.6g), %zu loaded edges, mean pressure %.4g Pa, max edge "
                "pressure %.4g Pa; max settlement %.4e m (block's share %.4e m); traction twin: max|ds|/max s = %.3e "
                "(block's share %.3e); nodal-force twin: %.3e; balance: force %.2e, moment %.2e, power %.2e over %zu "
                "exchanges\n",
                label, blk.x_min, blk.x_max, blk.discs, blk.rows, blk.bonds, bond_tension, bond_shear,
                dem.broken_bond_count(), eq.steps, eq.dem_ratio, eq.fdm_ratio, weight, -received.y(),
                out.load_error, -load_sum.y(), loaded, p_mean, p_max, s_max, sb_max, out.twin_error,
                out.twin_error_block, out.nodal_error, balance.force, balance.moment, balance.power,
                balance.exchanges);

    CHECK(balance.loaded > 0);
    CHECK(balance.force <= 1e-12);
    CHECK(balance.moment <= 1e-12);
    // the walls' resultants are the load the nodes received
    CHECK(std::abs(load_sum.y() - received.y()) <= 1e-12 * weight);
    CHECK(std::abs(received.x()) <= 1e-3 * weight);
    return out;
}

// The gate is on the settlement itself (the layer's own weight included, as both
// runs carry it): max |ds| / max s <= 2 %. The block's share alone (s minus the bare
// layer's s) is checked too, against a wider bound: there the difference is 3.2 % of
// its maximum, all of it at the two corner edges of the block, where the contact
// pressure peaks at the outer disc (r from the corner node). A uniform traction per edge
// keeps each edge's resultant but moves its centre to the edge's middle, so the corner
// node gets less than the shape-function split of the contacts gives it and the next
// node more. It is the piecewise-uniform representation of a row of point loads 2r
// apart, not a mesh error: 80 x 40 zones give 3.1 % (40 x 20: 3.2 %). Loaded with the
// received nodal forces instead, the twin reproduces the profile to 4e-5.
constexpr double block_share_bound = 0.04;

}  // namespace

TEST_CASE("granular block on an elastic layer: the settlement profile against an FDM-only run under the block's "
          "measured contact pressure",
          "[scene][granular]") {
    SECTION("centred") {
        const Outcome o = run_block(0.8, "centred");
        CHECK(o.load_error <= 1e-3);
        CHECK(o.twin_error <= 0.02);
        CHECK(o.twin_error_block <= block_share_bound);
        CHECK(o.nodal_error <= 1e-3);
    }
    SECTION("off-centre, near the left roller") {
        const Outcome o = run_block(0.2, "off-centre");
        CHECK(o.load_error <= 1e-3);
        CHECK(o.twin_error <= 0.02);
        CHECK(o.twin_error_block <= block_share_bound);
        CHECK(o.nodal_error <= 1e-3);
    }
}

TEST_CASE("granular block: the coupler's phase account counts its steps and leaves the run bit-identical",
          "[scene][granular]") {
    // two short runs of the centred block, one with the account attached for the middle
    // 100 of 300 steps: the same state to the bit, and the account holds those 100 steps
    const auto build = [] {
        BlockScene scene(scenes::make_layer<Soil>(layer, {.E = E, .nu = nu}, rho_soil), grains());
        (void)scenes::add_granular_block(scene.dem(), {.x0 = 0.8, .width = 0.4, .height = 0.06, .radius = 0.01});
        (void)scene.couple("top", wall_law, scenes::ParticleSide::right_of_edges());
        scene.dem().compute_forces();
        return scene;
    };
    BlockScene plain = build(), timed = build();
    const double dt = plain.default_dt();
    REQUIRE(dt == timed.default_dt());
    CouplerPhaseTimes phases;
    for (int k = 0; k < 300; ++k) {
        if (k == 100) timed.coupler().set_phase_times(&phases);
        if (k == 200) timed.coupler().set_phase_times(nullptr);
        plain.step(dt);
        timed.step(dt);
    }
    std::size_t differ = 0;
    for (std::size_t b = 0; b < plain.dem().body_count(); ++b)
        differ += plain.dem().position(b) != timed.dem().position(b) || plain.dem().velocity(b) != timed.dem().velocity(b);
    for (std::size_t i = 0; i < plain.soil().node_count(); ++i)
        differ += plain.soil().node_displacement(i) != timed.soil().node_displacement(i);
    std::printf("[scene][granular] phase account over 100 of 300 coupled steps: %zu steps timed, %zu bodies or nodes "
                "differ from the untimed run\n",
                phases.steps, differ);
    CHECK(differ == 0);
    CHECK(phases.steps == 100);
    // every phase was entered (the laps add elapsed time, never a rate: no timing is judged)
    CHECK(phases.stable_step > 0);
    CHECK(phases.interface() > 0);
    CHECK(phases.discrete > 0);
    CHECK(phases.continuum > 0);
    CHECK(timed.dem().wall_contact_count() > 0);  // the block is on the layer: the interface carried loads
}

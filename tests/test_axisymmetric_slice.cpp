// Axisymmetric coupling of a DEM slice (couple/slice.hpp, AxisymmetricSlice): the DEM is
// a diametral slice of thickness t through the axis of an axisymmetric continuum, its
// particles at x >= 0 against a smooth axis wall, and a contact force F at radius r
// reaches the continuum as F r / t per radian. Two scenes on an axisymmetric elastic
// layer of radius R (docs/scenes.md, "Axisymmetric slices"):
//  - the full-width oedometer: discs filling 0 <= x <= R between smooth walls at x = 0
//    and x = R; the layer's surface settlement against q H / M with q = P / (pi R^2),
//    P = 2 pi sum F r / t the total load the slice stands for;
//  - the rigid circular block: a clump slice of radius a = R / 5 against the FDM-only
//    rigid circular footing (fdm::RigidFooting, smooth) on the same mesh scaled to the
//    same total load.
// Both check the force and moment balance of the interface at every exchange.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <functional>
#include <numbers>
#include <utility>
#include <vector>

#include "dfcouple/couple/slice.hpp"
#include "dfcouple/couple/split.hpp"
#include "dfcouple/couple/stable_step.hpp"
#include "dfcouple/dem/clump.hpp"
#include "dfcouple/dem/damping.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/footing.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/scenes/block_on_layer.hpp"
#include "dfcouple/scenes/edge_walls.hpp"
#include "dfcouple/scenes/scene.hpp"
#include "dfcouple/testing/balance.hpp"

using namespace dfcouple;

namespace {

using Soil = fdm::Domain<fdm::Elastic, fdm::Axisymmetric>;
using Grains = dem::Domain<LinearContact, dem::LocalDamping>;
using AxiScene = scenes::Scene<Grains, Soil, ShapeFunctionSplit, AxisymmetricSlice>;

// The layer: radius R, depth H, E = 10 MPa, nu = 0.3, 2000 kg/m^3 under g.
constexpr real R = 1, H = 1, E = 10e6, nu = 0.3, rho_soil = 2000, g = 9.81;
const scenes::LayerSpec layer_spec{.x0 = 0, .width = R, .depth = H, .zones_x = 20, .zones_y = 20, .gravity = g};

// The layer on `mesh` (the groups of fdm::rectangle_grid), supported (scenes::support_layer)
// and brought to equilibrium under its own weight: the state both scenes load.
Soil settled_layer(fdm::Mesh mesh) {
    Soil soil(std::move(mesh), {.E = E, .nu = nu}, rho_soil);
    scenes::support_layer(soil, layer_spec);
    const fdm::SolveResult r = soil.solve(1e-7, 200000);
    REQUIRE(r.converged);
    return soil;
}

// The coupled stable window with the interface stiffness taken per radian, as the
// continuum feels it: a wall's contact stiffness k (N/m of the slice) times the slice
// factor r / t at the edge's outer end. Stepping at a fraction of the smaller of this and
// the coupler's own window (which adds k unscaled) keeps the run inside both.
struct Windows {
    real coupler = 0;  ///< the coupler's window (s)
    real scaled = 0;   ///< with the per-radian interface stiffness (s)
};
Windows coupled_windows(AxiScene& scene) {
    const CoupledStableStep s = scene.stable_step();
    const Soil& soil = scene.soil();
    const AxisymmetricSlice& slice = scene.interface().slice();
    std::vector<real> k(soil.node_count(), 0);
    for (const InterfaceElement& e : scene.interface().elements()) {
        const real f = std::max(slice.factor(soil.node_position(e.node_a)), slice.factor(soil.node_position(e.node_b)));
        const real kw = f * scene.dem().wall_stiffness(e.wall);
        k[e.node_a] += kw;
        k[e.node_b] += kw;
    }
    real w2 = 0;
    for (const std::size_t n : scene.interface().nodes()) w2 = std::max(w2, k[n] / soil.node_mass(n));
    return {s.window, coupled_stable_step(s.continuum, s.discrete, w2, 1).window};
}

struct Equilibrium {
    std::size_t steps = 0;
    real dem_ratio = 0, fdm_ratio = 0;
    bool converged = false;
    real window_ratio = 1e300;  ///< smallest scaled / coupler window seen
};

// Steps at half the smaller window until both unbalanced-force ratios are <= ratio
// (checked every 10 steps).
Equilibrium equilibrate(AxiScene& scene, real ratio, std::size_t max_steps) {
    Equilibrium r;
    // a force pass first: the DEM's step estimate needs the stiffness sums of the
    // contacts the particles start with (without a pass it assumes one contact a body)
    scene.dem().compute_forces();
    while (r.steps < max_steps) {
        const Windows w = coupled_windows(scene);
        r.window_ratio = std::min(r.window_ratio, w.scaled / w.coupler);
        scene.step(0.5 * std::min(w.coupler, w.scaled));
        ++r.steps;
        if (r.steps % 10 == 0) {
            r.dem_ratio = scene.dem().unbalanced_force_ratio();
            r.fdm_ratio = scene.soil().unbalanced_force_ratio();
            if (r.dem_ratio <= ratio && r.fdm_ratio <= ratio) {
                r.converged = true;
                break;
            }
        }
    }
    return r;
}

// The vertical load the particles put on the interface walls of `walls`: its sum over
// the slice (N) and the sum of F r / t (N per radian).
struct SliceLoad {
    real force = 0;      ///< sum of F_y (N, downwards positive)
    real per_radian = 0; ///< sum of F_y r / t (N/rad)
};
SliceLoad slice_load(const AxiScene& scene, const std::vector<std::size_t>& walls) {
    SliceLoad l;
    for (const std::size_t w : walls)
        for (const WallContact& c : scene.dem().wall_contacts(w)) {
            l.force += -c.force.y();
            l.per_radian += -c.force.y() * scene.interface().slice().factor(c.point);
        }
    return l;
}

// The surface nodes (group "top") sorted by radius.
std::vector<std::size_t> surface_nodes(const Soil& soil) {
    std::vector<std::size_t> n = soil.mesh().node_group("top");
    std::sort(n.begin(), n.end(), [&](std::size_t i, std::size_t j) {
        return soil.node_reference_position(i).x() < soil.node_reference_position(j).x();
    });
    return n;
}

}  // namespace

TEST_CASE("axisymmetric slice: discs filling the radius between smooth axis and outer walls settle the layer as the "
          "oedometric closed form",
          "[scene][axisymmetric]") {
    Soil soil = settled_layer(scenes::layer_mesh(layer_spec));
    const real M = scenes::oedometric_modulus(E, nu);
    const std::vector<std::size_t> top = surface_nodes(soil);
    // the area of each surface node per radian, int N_i r dr over its edges: the weights of
    // the area mean (and the consistent nodal loads of a uniform pressure)
    std::vector<real> area(top.size(), 0);
    for (std::size_t k = 0; k + 1 < top.size(); ++k) {
        const real r0 = soil.node_reference_position(top[k]).x(), r1 = soil.node_reference_position(top[k + 1]).x();
        area[k] += (r1 - r0) * (2 * r0 + r1) / 6;
        area[k + 1] += (r1 - r0) * (r0 + 2 * r1) / 6;
    }
    const auto area_mean = [&](const auto& value) {
        real s = 0, a = 0;
        for (std::size_t k = 0; k < top.size(); ++k) {
            s += area[k] * value(top[k]);
            a += area[k];
        }
        return s / a;
    };
    std::vector<real> uy0(soil.node_count());
    for (std::size_t i = 0; i < soil.node_count(); ++i) uy0[i] = soil.node_displacement(i).y();
    const real s_self = area_mean([&](std::size_t i) { return -uy0[i]; });
    const real s_self_closed = rho_soil * g * H * H / (2 * M);

    // the slice: discs of radius rd, t = 2 rd (one disc thick), contact stiffness per unit
    // slice thickness 1e8 N/m/m; a hexagonal packing of 0.5 m from the settled surface
    constexpr real rd = 0.025, t = 2 * rd, rho_disc = 2650, kn = 1e8 * t;
    dem::DomainOptions o;
    o.thickness = t;
    o.gravity = Vec2(0, -g);
    Grains grains(LinearContact::params{kn, kn / 2, 0.5, 0}, o);
    const real ys = soil.node_position(top[0]).y();
    for (const Vec2& x : scenes::hex_pack(Vec2(0, ys), Vec2(R, ys + 0.5), rd)) (void)grains.add_disc(x, rd, rho_disc);
    real weight = 0;
    for (std::size_t b = 0; b < grains.body_count(); ++b) weight += grains.mass(b) * g;
    // the smooth axis wall and the smooth outer wall (the DEM's one wall law: the interface's)
    (void)grains.add_wall(Vec2(0, ys + 0.6), Vec2(0, ys - 0.1));
    (void)grains.add_wall(Vec2(R, ys - 0.1), Vec2(R, ys + 0.6));

    AxiScene scene(std::move(soil), std::move(grains), AxisymmetricSlice{t});
    const scenes::EdgeWalls& built = scene.couple("top", LinearContact::params{kn, kn / 2, 0, 0},
                                                  scenes::ParticleSide::right_of_edges(), {.friction = 0.0});
    const std::vector<std::size_t> surface_walls = built.walls;
    testing::BalanceMonitor balance;
    scene.coupler().set_exchange_observer(std::ref(balance));
    const Equilibrium eq = equilibrate(scene, 1e-5, 200000);

    const SliceLoad load = slice_load(scene, surface_walls);
    const real P = 2 * std::numbers::pi * load.per_radian;       // the total load (N)
    const real q = P / (std::numbers::pi * R * R);               // the pressure it stands for
    const real sigma = load.force / (t * R);                     // the slice's mean vertical stress
    const Soil& s = scene.soil();
    const real s_load = area_mean([&](std::size_t i) { return -(s.node_displacement(i).y() - uy0[i]); });
    const real s_total = area_mean([&](std::size_t i) { return -s.node_displacement(i).y(); });
    real lo = 1e300, hi = -1e300;
    for (const std::size_t i : top) {
        lo = std::min(lo, -(s.node_displacement(i).y() - uy0[i]));
        hi = std::max(hi, -(s.node_displacement(i).y() - uy0[i]));
    }
    const real s_closed = q * H / M;
    const real s_total_closed = scenes::oedometric_settlement(q, H, M, rho_soil, g);
    std::printf("[scene][axisymmetric] oedometer: %zu discs (t = %.3g m), %zu steps (DEM ratio %.2e, FDM %.2e; "
                "scaled / coupler window >= %.3f): sum F = %.6g N (weight %.6g N), sigma = sum F / (t R) = %.6g Pa, "
                "q = 2 pi sum F r / t / (pi R^2) = %.6g Pa (q / sigma - 1 = %+.2e); settlement by the load %.6e m vs "
                "q H / M = %.6e m (%+.3f %%; spread over the surface %.2f %%), total %.6e m vs %.6e m (%+.3f %%), "
                "self weight %.6e m vs %.6e m (%+.3f %%); balance: force %.2e, moment %.2e over %zu exchanges\n",
                scene.dem().body_count(), t, eq.steps, eq.dem_ratio, eq.fdm_ratio, eq.window_ratio, load.force, weight,
                sigma, q, q / sigma - 1, s_load, s_closed, 100 * (s_load / s_closed - 1), 100 * (hi - lo) / s_load,
                s_total, s_total_closed, 100 * (s_total / s_total_closed - 1), s_self, s_self_closed,
                100 * (s_self / s_self_closed - 1), balance.force, balance.moment, balance.exchanges);
    REQUIRE(eq.converged);
    CHECK(std::abs(load.force / weight - 1) <= 1e-3);  // the smooth side walls carry no weight
    CHECK(std::abs(s_load / s_closed - 1) <= 5e-3);
    CHECK(std::abs(s_total / s_total_closed - 1) <= 5e-3);
    CHECK(balance.loaded > 0);
    CHECK(balance.force <= 1e-12);
    CHECK(balance.moment <= 1e-12);
}

namespace {

// The rigid circular block of radius a on the layer of radius R = 5 a, both runs on the
// same mesh: 20 equal zones across the block (fdm::footing_grid, fine down to a / 2).
struct BlockRun {
    std::size_t pebbles = 0, steps = 0, contacts = 0;
    real t = 0, weight = 0, force = 0, load = 0, pressure = 0;
    real settlement = 0;        ///< the layer's: mean over the surface nodes under the block (m)
    real spread = 0;            ///< (max - min) of those nodes' settlements / settlement
    real twin_stiffness = 0;    ///< the FDM footing's total load / settlement (N/m)
    real twin_settlement = 0;   ///< the FDM footing's settlement under the coupled total load (m)
    real rotation = 0;          ///< the clump's turn (rad)
    real guide = 0;             ///< the largest horizontal guide-wall force / weight
    real max_overlap = 0;       ///< the largest pebble-surface overlap / settlement
    real dem_ratio = 0, fdm_ratio = 0, window_ratio = 0;
    bool converged = false;
    testing::BalanceMonitor balance;
};

BlockRun run_block(bool guided) {
    constexpr real a = R / 5;
    const fdm::FootingGridSpec grid{.footing = a, .zones_footing = 20, .fine_beyond = 0.25, .fine_depth = 0.5,
                                    .width = R, .depth = H, .growth = 1.15, .edge_ratio = 1};
    Soil soil = settled_layer(fdm::footing_grid(grid));
    const std::vector<std::size_t> under = soil.mesh().node_group("footing");
    std::vector<real> uy0(soil.node_count());
    for (std::size_t i = 0; i < soil.node_count(); ++i) uy0[i] = soil.node_displacement(i).y();
    BlockRun out;

    // the FDM-only twin: the smooth rigid footing pushed down from the settled state, then
    // held, at equilibrium: its total load over its settlement (linear elasticity: the
    // self-weight state is superposed, the line goes through the origin)
    {
        Soil twin = soil;
        fdm::RigidFooting footing(twin, "footing", a, fdm::FootingBase::smooth);
        const real dt = 0.9 * twin.critical_dt();
        constexpr std::size_t drive = 2000;
        footing.set_velocity(-5e-4 / (static_cast<real>(drive) * dt));
        for (std::size_t k = 0; k < drive; ++k) twin.step(dt);
        footing.set_velocity(0);
        const fdm::SolveResult r = twin.solve(1e-7, 200000);
        REQUIRE(r.converged);
        out.twin_stiffness = footing.load() / footing.settlement();
    }

    // the block: a clump slice of 40 pebbles of radius rp along its base from the axis to
    // x = a (2 per zone edge), under 4 x 4 discs of radius a / 8 that give it its mass;
    // t = 2 rp, the pebble-surface stiffness 1e9 N/m per metre of slice
    constexpr std::size_t n_base = 40;
    constexpr real rp = a / (2 * n_base), t = 2 * rp, rb = a / 8, rho_block = 7850, kn = 1e9 * t;
    dem::ClumpTemplate block;
    for (std::size_t i = 0; i < n_base; ++i) block.pebbles.push_back({Vec2(rp * static_cast<real>(2 * i + 1), rp), rp});
    for (std::size_t j = 0; j < 4; ++j)
        for (std::size_t k = 0; k < 4; ++k)
            block.pebbles.push_back(
                {Vec2(rb * static_cast<real>(2 * j + 1), 2 * rp + rb * static_cast<real>(2 * k + 1)), rb});
    const real height = 2 * rp + 8 * rb;
    dem::DomainOptions o;
    o.thickness = t;
    o.gravity = Vec2(0, -g);
    Grains grains(LinearContact::params{kn, kn / 2, 0, 0}, o);
    const real ys = soil.node_position(under[0]).y();
    const dem::AreaProperties ap = dem::union_properties(block.pebbles);
    const std::size_t body = grains.add_clump(block, Vec2(0, ys) + ap.centroid, 0, rho_block);
    out.pebbles = grains.pebble_count();
    out.t = t;
    out.weight = grains.mass(body) * g;
    // the smooth axis wall, and (guided) a smooth guide wall along the block's rim x = a
    (void)grains.add_wall(Vec2(0, ys + height + 0.05), Vec2(0, ys - 0.05));
    std::vector<std::size_t> side_walls{0};
    if (guided) side_walls.push_back(grains.add_wall(Vec2(a, ys - 0.05), Vec2(a, ys + height + 0.05)));

    AxiScene scene(std::move(soil), std::move(grains), AxisymmetricSlice{t});
    const scenes::EdgeWalls& built = scene.couple("top", LinearContact::params{kn, kn / 2, 0, 0},
                                                  scenes::ParticleSide::right_of_edges(), {.friction = 0.0});
    const std::vector<std::size_t> surface_walls = built.walls;
    scene.coupler().set_exchange_observer(std::ref(out.balance));
    const Equilibrium eq = equilibrate(scene, 1e-5, 400000);
    out.steps = eq.steps;
    out.converged = eq.converged;
    out.dem_ratio = eq.dem_ratio;
    out.fdm_ratio = eq.fdm_ratio;
    out.window_ratio = eq.window_ratio;

    const SliceLoad load = slice_load(scene, surface_walls);
    out.force = load.force;
    out.load = 2 * std::numbers::pi * load.per_radian;
    out.pressure = out.load / (std::numbers::pi * a * a);
    const Soil& s = scene.soil();
    real sum = 0, lo = 1e300, hi = -1e300;
    for (const std::size_t i : under) {
        const real si = -(s.node_displacement(i).y() - uy0[i]);
        sum += si;
        lo = std::min(lo, si);
        hi = std::max(hi, si);
    }
    out.settlement = sum / static_cast<real>(under.size());
    out.spread = (hi - lo) / out.settlement;
    out.twin_settlement = out.load / out.twin_stiffness;
    out.rotation = scene.dem().angle(body);
    for (const std::size_t w : side_walls)
        for (const WallContact& c : scene.dem().wall_contacts(w))
            out.guide = std::max(out.guide, std::abs(c.force.x()) / out.weight);
    for (const std::size_t w : surface_walls)
        for (const WallContact& c : scene.dem().wall_contacts(w)) {
            ++out.contacts;
            out.max_overlap = std::max(out.max_overlap, c.force.norm() / kn / out.settlement);
        }
    return out;
}

}  // namespace

TEST_CASE("axisymmetric slice: a rigid circular block (a clump slice of radius a = R / 5, guided) settles the layer "
          "as the FDM rigid circular footing of the same total load 2 pi sum F r / t",
          "[scene][axisymmetric]") {
    const BlockRun b = run_block(true);
    std::printf("[scene][axisymmetric] rigid block: clump of %zu pebbles (t = %.3g m), %zu steps (DEM ratio %.2e, FDM "
                "%.2e; scaled / coupler window >= %.3f); %zu base contacts, sum F = %.6g N (weight %.6g N), total load "
                "2 pi sum F r / t = %.6g N (mean pressure %.6g Pa); layer settlement under the block %.6e m (spread "
                "%.2e, largest overlap %.2e of it), FDM footing of the same load %.6e m (%.5g N/m): %+.3f %%; clump "
                "turn %.2e rad, guide force <= %.2e of the weight; balance: force %.2e, moment %.2e over %zu exchanges\n",
                b.pebbles, b.t, b.steps, b.dem_ratio, b.fdm_ratio, b.window_ratio, b.contacts, b.force, b.weight, b.load,
                b.pressure, b.settlement, b.spread, b.max_overlap, b.twin_settlement, b.twin_stiffness,
                100 * (b.settlement / b.twin_settlement - 1), b.rotation, b.guide, b.balance.force, b.balance.moment,
                b.balance.exchanges);
    REQUIRE(b.converged);
    CHECK(std::abs(b.force / b.weight - 1) <= 1e-3);
    CHECK(std::abs(b.settlement / b.twin_settlement - 1) <= 0.02);
    CHECK(b.balance.loaded > 0);
    CHECK(b.balance.force <= 1e-12);
    CHECK(b.balance.moment <= 1e-12);
}

// The block on an elastic layer in plane strain (scenes::Scene, scenes/block_on_layer.hpp,
// scenes/block_parts.hpp): an elastic layer on a rigid base with smooth rollers on its
// sides, gravity on both domains, local damping to equilibrium.
//  - a full-width granular block between frictionless side walls: the surface settlement
//    against the oedometric closed form, the load the layer receives against the block's
//    weight, the interface balances at every exchange (shape-function split), and with
//    the Omega split its power defect against the expression of docs/coupling.md;
//  - a narrow rigid block (one clump, B = W/5), smooth and rough: its settlement and the
//    centres of its contact pressure against an FDM-only fdm::RigidFooting on the same
//    mesh carrying the same load.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <span>
#include <utility>
#include <vector>

#include "dfcouple/couple/shape.hpp"
#include "dfcouple/couple/split.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/footing.hpp"
#include "dfcouple/scenes/block_on_layer.hpp"
#include "dfcouple/scenes/block_parts.hpp"
#include "dfcouple/scenes/scene.hpp"
#include "dfcouple/testing/balance.hpp"

#include "fixtures.hpp"

using namespace dfcouple;

namespace {

using Grains = dem::Domain<LinearContact, dem::LocalDamping>;
using Soil = fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::LocalDamping>;
template <class Split>
using BlockScene = scenes::Scene<Grains, Soil, Split, PlaneSlice>;

constexpr double g = 9.81, rho_soil = 2000, rho_grain = 2650;
const fdm::Elastic::params clay{.E = 10e6, .nu = 0.3};

Grains grains_with(const LinearContact::params& law) {
    dem::DomainOptions o;
    o.gravity = Vec2(0, -g);
    o.energy_accounts = false;
    return Grains(law, o, dem::LocalDamping{0.7});
}

// --- the full-width block ---------------------------------------------------------
// W x H = 1 x 0.5 m in 20 x 10 zones (h = 0.05 m); 545 discs of r = 10 mm in 11
// hexagonal rows between side walls at x = 0 and 1; kn = 1e6 N/m (discs and walls).
const scenes::LayerSpec full_layer{.width = 1.0, .depth = 0.5, .zones_x = 20, .zones_y = 10};
constexpr double full_r = 0.01;
const LinearContact::params full_law{.kn = 1e6, .ks = 5e5, .mu = 0.5, .damping = 0};

template <class Split>
BlockScene<Split> full_width_scene(double friction) {
    Grains grains = grains_with(full_law);
    scenes::add_side_walls(grains, full_layer, 0.3);
    for (const Vec2& x :
         scenes::hex_pack(Vec2(0, 0), Vec2(full_layer.width, 10 * std::sqrt(3.0) * full_r + 2 * full_r), full_r))
        grains.add_disc(x, full_r, rho_grain);
    BlockScene<Split> scene(scenes::make_layer<Soil>(full_layer, clay, rho_soil), std::move(grains));
    (void)scene.couple("top", full_law, scenes::ParticleSide::right_of_edges(), {.friction = friction});
    return scene;
}

double weight_of(const Grains& d) {
    double w = 0;
    for (std::size_t b = 0; b < d.body_count(); ++b) w += d.mass(b) * g;
    return w;
}

struct FullWidthResult {
    double settlement = 0, expected = 0, received = 0, weight = 0;
    scenes::EquilibriumResult eq;
};

template <class Split>
FullWidthResult settle_full_width(BlockScene<Split>& scene) {
    FullWidthResult r;
    r.weight = weight_of(scene.dem());
    r.eq = scene.run_to_equilibrium({.ratio = 1e-5, .max_steps = 100000});
    const double M = scenes::oedometric_modulus(clay.E, clay.nu);
    r.expected = scenes::oedometric_settlement(r.weight / full_layer.width, full_layer.depth, M, rho_soil, g);
    r.settlement = scenes::surface_settlement(scene.soil(), scene.couplings().front().nodes);
    for (const Vec2& f : scenes::coupling_loads(scene.interface(), scene.dem(), scene.soil())) r.received -= f.y();
    return r;
}

// The Omega split's power defect, measured at every exchange against the expression of
// docs/coupling.md: per element, P_Omega - P = (xi* F_par - sum xi_k F_k,par)(dv . e),
// with P_Omega the power of its nodal forces at the node velocities, P that of the
// contact forces at the wall points, xi* = sum xi_k F_k,perp / F_perp. Only elements in
// Eq. 23's regular case (Omega in [0, 1]) take the expression; the others are counted.
struct OmegaPowerMonitor {
    double defect = 0;       // worst |sum (P_Omega - P)| / sum |F| |v| over the exchanges
    double mismatch = 0;     // worst |sum (P_Omega - P) - sum expression| / sum |F| |v|
    double largest = 0;      // worst |sum (P_Omega - P)| (W/m)
    std::size_t exchanges = 0, regular = 0, other = 0;

    template <class D, class C, class I>
    void operator()(const D& d, const C& c, const I& iface, int /*substep*/) {
        ++exchanges;
        double diff = 0, expr = 0, scale = 0;
        for (const InterfaceElement& e : iface.elements()) {
            const std::span<const WallContact> contacts = d.wall_contacts(e.wall);
            if (contacts.empty()) continue;
            const Vec2 a = c.node_position(e.node_a), b = c.node_position(e.node_b);
            const Vec2 va = c.node_velocity(e.node_a), vb = c.node_velocity(e.node_b);
            const SplitResult s = iface.split()(a, b, contacts, iface.slice());
            if (s.kind != SplitCase::regular) {
                ++other;
                continue;
            }
            ++regular;
            const Vec2 t = (b - a).normalized();
            Vec2 F = Vec2::Zero();
            double p = 0, xf_perp = 0, xf_par = 0;
            for (const WallContact& w : contacts) {
                const Vec2 f = iface.slice().factor(w.point) * w.force;
                const double xi = edge_projection(a, b, w.point);
                const Vec2 v = edge_velocity(va, vb, xi);
                p += f.dot(v);
                scale += f.norm() * v.norm();
                F += f;
                xf_perp += xi * cross(t, f);
                xf_par += xi * f.dot(t);
            }
            const double xi_star = xf_perp / cross(t, F);
            const double p_omega = s.fa.dot(va) + s.fb.dot(vb);
            scale += s.fa.norm() * va.norm() + s.fb.norm() * vb.norm();
            diff += p_omega - p;
            expr += (xi_star * F.dot(t) - xf_par) * (vb - va).dot(t);
        }
        largest = std::max(largest, std::abs(diff));
        if (scale > 0) {
            defect = std::max(defect, std::abs(diff) / scale);
            mismatch = std::max(mismatch, std::abs(diff - expr) / scale);
        }
    }
};

// --- the narrow rigid block -------------------------------------------------------
// W x H = 2 x 1 m; B = 0.4 m = W/5 centred at x = 1 on zones of h = 0.02 m (20 under
// the block, fine to 0.1 m beyond its edges and 0.2 m down, graded by <= 1.3 outside);
// one clump of 81 base pebbles (r = 4 mm, pitch 5 mm = h/4), q = 20 kPa; wall kn = 2e7
// N/m per pebble (a Winkler modulus kn / pitch = 4e9 Pa/m against E / h = 5e8 Pa/m).
const scenes::LayerSpec narrow_layer{.width = 2.0, .depth = 1.0};
const scenes::BlockMeshSpec narrow_mesh{
    .centre = 1.0, .block = 0.4, .h = 0.02, .fine_beyond = 0.1, .fine_depth = 0.2, .growth = 1.3};
const scenes::RigidBlockSpec narrow_block{.width = 0.4, .pebbles = 81, .radius = 0.004};
constexpr double narrow_q = 20e3;

Soil narrow_soil(double gravity) {
    scenes::LayerSpec spec = narrow_layer;
    spec.gravity = gravity;
    Soil soil(scenes::block_layer_mesh(spec, narrow_mesh), clay, rho_soil);
    scenes::support_layer(soil, spec);
    return soil;
}

BlockScene<ShapeFunctionSplit> narrow_scene(fdm::FootingBase base) {
    const LinearContact::params law{
        .kn = 2e7, .ks = 1e7, .mu = base == fdm::FootingBase::rough ? 10.0 : 0.0, .damping = 0};
    const dem::ClumpTemplate shape = scenes::rigid_block(narrow_block);
    Grains grains = grains_with(law);
    grains.add_clump(shape, scenes::clump_position(shape, Vec2(narrow_mesh.centre, 0)), 0,
                     scenes::block_density(shape, narrow_q * narrow_mesh.block, g));
    BlockScene<ShapeFunctionSplit> scene(narrow_soil(g), std::move(grains));
    (void)scene.couple("top", law, scenes::ParticleSide::right_of_edges(), {.friction = law.mu});
    return scene;
}

// The FDM alone (mass scaled: a static answer): the self-weight state, and the rigid
// footing on the nodes under the block driven 1 mm down and held to equilibrium.
std::vector<double> self_weight_state() {
    Soil soil = narrow_soil(g);
    soil.enable_mass_scaling();
    const fdm::SolveResult r = soil.solve(1e-7, 200000);
    REQUIRE(r.converged);
    return scenes::vertical_displacements(soil);
}

struct FootingReference {
    double load = 0, settlement = 0;
    scenes::PressureCentres centres;
};

FootingReference rigid_footing(fdm::FootingBase base) {
    Soil soil = narrow_soil(0);
    soil.enable_mass_scaling();
    fdm::RigidFooting footing(soil, "footing", narrow_mesh.block, base);
    footing.set_velocity(-1e-6);
    for (int k = 0; k < 1000; ++k) soil.step(1.0);
    footing.set_velocity(0);
    const fdm::SolveResult r = soil.solve(1e-7, 400000);
    REQUIRE(r.converged);
    std::vector<double> x, f;
    for (const std::size_t n : footing.nodes()) {
        x.push_back(soil.node_reference_position(n).x());
        f.push_back(soil.node_force(n).y());
    }
    return {footing.load(), footing.settlement(),
            scenes::pressure_centres(x, f, narrow_mesh.centre, 1e-9 * narrow_mesh.block)};
}

void narrow_block_case(fdm::FootingBase base) {
    const double B = narrow_mesh.block, xc = narrow_mesh.centre;
    static const std::vector<double> u_g = self_weight_state();  // the same for both cases
    const FootingReference ref = rigid_footing(base);

    BlockScene<ShapeFunctionSplit> scene = narrow_scene(base);
    testing::BalanceMonitor balance;
    scene.coupler().set_exchange_observer(std::ref(balance));
    const scenes::EquilibriumResult eq = scene.run_to_equilibrium({.ratio = 1e-6, .max_steps = 100000});
    REQUIRE(eq.converged);

    const std::vector<std::size_t>& under = scene.soil().mesh().node_group("footing");
    const double settlement = scenes::mean_settlement(scene.soil(), under, u_g);
    const std::vector<Vec2> nodal = scenes::coupling_loads(scene.interface(), scene.dem(), scene.soil());
    std::vector<double> x, f;
    for (const std::size_t n : scene.interface().nodes()) {
        x.push_back(scene.soil().node_reference_position(n).x());
        f.push_back(-nodal[n].y());
    }
    const scenes::PressureCentres c = scenes::pressure_centres(x, f, xc, 1e-9 * B);
    const double weight = weight_of(scene.dem());
    const double reference = ref.settlement * c.load / ref.load;  // the footing scaled to the block's load
    // the interface carries no slip: the largest shear-to-normal ratio of the wall contacts
    double shear_ratio = 0, spread = 0, s_min = 1e9, s_max = -1e9;
    for (std::size_t w = 0; w < scene.dem().wall_count(); ++w) {
        const Vec2 t = (scene.dem().wall(w).b - scene.dem().wall(w).a).normalized();
        for (const WallContact& k : scene.dem().wall_contacts(w)) {
            const double fn = std::abs(cross(t, k.force));
            if (fn > 0) shear_ratio = std::max(shear_ratio, std::abs(k.force.dot(t)) / fn);
        }
    }
    for (const std::size_t n : under) {
        const double s = -(scene.soil().node_displacement(n).y() - u_g[n]);
        s_min = std::min(s_min, s);
        s_max = std::max(s_max, s);
    }
    spread = (s_max - s_min) / settlement;

    std::printf(
        "[scene][block] narrow rigid block, %s: B = %.2f m, q = %.0f Pa, %zu steps (ratios DEM %.2e, FDM "
        "%.2e); load %.6g N/m vs weight %.6g (%.2e); settlement %.6e m vs RigidFooting %.6e m (%.2e), spread "
        "under the block %.2e; half centres |x - x_c| / B %.5f, %.5f vs %.5f, %.5f (diff %.2e, %.2e B); net "
        "centre (x - x_c) / B %.2e vs %.2e; max |Fs| / Fn %.3f (mu %.0f); balance over %zu exchanges (%zu "
        "loaded): force %.2e, moment %.2e, power %.2e\n",
        fdm::to_string(base), B, narrow_q, eq.steps, eq.dem_ratio, eq.fdm_ratio, c.load, weight,
        test::rel(c.load, weight), settlement, reference, test::rel(settlement, reference), spread, c.left / B,
        c.right / B, ref.centres.left / B, ref.centres.right / B, std::abs(c.left - ref.centres.left) / B,
        std::abs(c.right - ref.centres.right) / B, (c.net - xc) / B, (ref.centres.net - xc) / B, shear_ratio,
        scene.dem().wall_contact_params().mu, balance.exchanges, balance.loaded, balance.force, balance.moment,
        balance.power);
    CHECK(test::rel(c.load, weight) <= 1e-3);
    CHECK(test::rel(settlement, reference) <= 2e-2);
    CHECK(std::abs(c.left - ref.centres.left) <= 1e-2 * B);
    CHECK(std::abs(c.right - ref.centres.right) <= 1e-2 * B);
    CHECK(std::abs(c.net - ref.centres.net) <= 1e-2 * B);
    // a rigid footing's pressure peaks at its edges: each half's centre beyond B/4
    CHECK(ref.centres.left > 0.3 * B);
    if (base == fdm::FootingBase::rough) CHECK(shear_ratio < 0.5 * scene.dem().wall_contact_params().mu);
    CHECK(balance.exchanges == eq.steps);
    // the block and the layer fall together under gravity until the layer's stress slows
    // it: the first few exchanges carry no contact
    CHECK(balance.loaded >= eq.steps - eq.steps / 100);
    CHECK(balance.force <= 1e-12);
    CHECK(balance.moment <= 1e-12);
    CHECK(balance.power <= 1e-12);
}

}  // namespace

TEST_CASE("block on a layer: a full-width granular block settles the layer by q H / M plus its own weight's "
          "rho g H^2 / (2 M), the layer carries the block's weight, force, moment and power balanced at every exchange",
          "[scene][block]") {
    BlockScene<ShapeFunctionSplit> scene = full_width_scene<ShapeFunctionSplit>(0.0);
    testing::BalanceMonitor balance;
    scene.coupler().set_exchange_observer(std::ref(balance));
    const FullWidthResult r = settle_full_width(scene);
    std::printf("[scene][block] full-width block, shape-function split: %zu discs, q = %.6g Pa, %zu steps (ratios "
                "DEM %.2e, FDM %.2e); settlement %.6e m vs (q H + rho g H^2 / 2) / M = %.6e m (%.2e); load on the "
                "layer %.6g N/m vs weight %.6g (%.2e); balance over %zu exchanges (%zu loaded): force %.2e, moment "
                "%.2e, power %.2e\n",
                scene.dem().body_count(), r.weight / full_layer.width, r.eq.steps, r.eq.dem_ratio, r.eq.fdm_ratio,
                r.settlement, r.expected, test::rel(r.settlement, r.expected), r.received, r.weight,
                test::rel(r.received, r.weight), balance.exchanges, balance.loaded, balance.force, balance.moment,
                balance.power);
    REQUIRE(r.eq.converged);
    CHECK(test::rel(r.settlement, r.expected) <= 5e-3);
    CHECK(test::rel(r.received, r.weight) <= 1e-3);
    CHECK(balance.exchanges == r.eq.steps);
    CHECK(balance.loaded + 3 >= r.eq.steps);  // every exchange carries the block once it has landed (a step or two)
    CHECK(balance.force <= 1e-12);
    CHECK(balance.moment <= 1e-12);
    CHECK(balance.power <= 1e-12);
}

TEST_CASE("block on a layer: the full-width block through the Omega split keeps force and moment at every "
          "exchange; its power defect is measured against docs/coupling.md's expression",
          "[scene][block]") {
    BlockScene<OmegaSplit> scene = full_width_scene<OmegaSplit>(0.0);
    testing::BalanceMonitor balance;
    OmegaPowerMonitor power;
    scene.coupler().set_exchange_observer([&](const Grains& d, const Soil& c, const auto& i, int s) {
        balance(d, c, i, s);
        power(d, c, i, s);
    });
    const FullWidthResult r = settle_full_width(scene);
    std::printf("[scene][block] full-width block, Omega split: %zu steps; settlement %.6e m vs %.6e m (%.2e); load "
                "%.6g N/m vs weight %.6g (%.2e); balance over %zu exchanges: force %.2e, moment %.2e, power residual "
                "%.2e; power defect P_Omega - P: worst %.2e W/m, %.2e of sum |F||v|; against (xi* F_par - sum xi_k "
                "F_k,par)(dv . e): mismatch %.2e of sum |F||v| (%zu regular element splits, %zu other)\n",
                r.eq.steps, r.settlement, r.expected, test::rel(r.settlement, r.expected), r.received, r.weight,
                test::rel(r.received, r.weight), balance.exchanges, balance.force, balance.moment, balance.power,
                power.largest, power.defect, power.mismatch, power.regular, power.other);
    REQUIRE(r.eq.converged);
    CHECK(test::rel(r.settlement, r.expected) <= 5e-3);
    CHECK(test::rel(r.received, r.weight) <= 1e-3);
    CHECK(balance.exchanges == r.eq.steps);
    CHECK(balance.force <= 1e-12);
    CHECK(balance.moment <= 1e-12);
    CHECK(power.exchanges == r.eq.steps);
    CHECK(power.regular > 0);
    CHECK(power.mismatch <= 1e-12);
}

TEST_CASE("block on a layer: with a frictional interface the Omega split's power defect, now carried by the shear "
          "forces, still equals docs/coupling.md's expression",
          "[scene][block]") {
    // mu = 0.5 on the interface and so on the side walls (one wall law): the walls then
    // carry part of the weight, so only the balances are checked, over the settling
    // transient (1500 steps), where the contacts shear and the edges stretch
    BlockScene<OmegaSplit> scene = full_width_scene<OmegaSplit>(0.5);
    testing::BalanceMonitor balance;
    OmegaPowerMonitor power;
    scene.coupler().set_exchange_observer([&](const Grains& d, const Soil& c, const auto& i, int s) {
        balance(d, c, i, s);
        power(d, c, i, s);
    });
    const std::size_t steps = 1500;
    for (std::size_t k = 0; k < steps; ++k) scene.step();
    std::printf("[scene][block] full-width block, Omega split, interface mu = 0.5: %zu steps; balance: force %.2e, "
                "moment %.2e, power residual %.2e; power defect P_Omega - P: worst %.2e W/m, %.2e of sum |F||v|; "
                "mismatch against the expression %.2e (%zu regular element splits, %zu other)\n",
                steps, balance.force, balance.moment, balance.power, power.largest, power.defect, power.mismatch,
                power.regular, power.other);
    CHECK(balance.exchanges == steps);
    CHECK(balance.force <= 1e-12);
    CHECK(balance.moment <= 1e-12);
    CHECK(power.regular > 0);
    CHECK(power.defect > 1e-9);  // a real defect, far above round-off
    CHECK(power.mismatch <= 1e-12);
}

TEST_CASE("block on a layer: a narrow smooth rigid block settles and loads the layer like an FDM rigid footing "
          "carrying the same load",
          "[scene][block][narrow]") {
    narrow_block_case(fdm::FootingBase::smooth);
}

TEST_CASE("block on a layer: a narrow rough rigid block (no slip) settles and loads the layer like a rough FDM "
          "rigid footing carrying the same load",
          "[scene][block][narrow]") {
    narrow_block_case(fdm::FootingBase::rough);
}

TEST_CASE("block parts: the layer meshed under a narrow block, the rigid block clump resting on a point, the pressure "
          "centres, and their refusals",
          "[scene][block]") {
    // the mesh: fine zones of h over the block and 0.1 m beyond, the footing's 21 nodes on [0.8, 1.2]
    const fdm::Mesh m = scenes::block_layer_mesh(narrow_layer, narrow_mesh);
    const std::vector<std::size_t>& foot = m.node_group("footing");
    REQUIRE(foot.size() == 21);
    for (std::size_t k = 0; k < foot.size(); ++k) {
        CHECK(std::abs(m.node(foot[k]).x() - (0.8 + 0.02 * static_cast<double>(k))) <= 1e-12);
        CHECK(m.node(foot[k]).y() == 0);
    }
    double xmin = 1e9, xmax = -1e9, ymin = 1e9, hmin = 1e9, hmax_fine = 0;
    for (const Vec2& x : m.nodes()) {
        xmin = std::min(xmin, x.x());
        xmax = std::max(xmax, x.x());
        ymin = std::min(ymin, x.y());
    }
    for (const fdm::Quad& q : m.zones()) {
        const double w = m.node(q[1]).x() - m.node(q[0]).x();
        hmin = std::min(hmin, w);
        if (m.node(q[0]).x() >= 0.7 - 1e-12 && m.node(q[1]).x() <= 1.3 + 1e-12) hmax_fine = std::max(hmax_fine, w);
    }
    CHECK(xmin == 0);
    CHECK(xmax == 2);
    CHECK(ymin == -1);
    CHECK(std::abs(hmin - 0.02) <= 1e-12);
    CHECK(std::abs(hmax_fine - 0.02) <= 1e-12);

    // the clump: 81 pebbles from -B/2 to B/2, resting on (1, 0) with zero overlap; its weight as asked
    const dem::ClumpTemplate shape = scenes::rigid_block(narrow_block);
    REQUIRE(shape.pebbles.size() == 81);
    Grains grains = grains_with(LinearContact::params{1e6, 5e5, 0, 0});
    const double rho = scenes::block_density(shape, 8000, g);
    grains.add_clump(shape, scenes::clump_position(shape, Vec2(1, 0)), 0, rho);
    CHECK(test::rel(grains.mass(0) * g, 8000) <= 1e-14);
    double lowest = 1e9, left = 1e9, right = -1e9;
    for (std::size_t p = 0; p < grains.pebble_count(); ++p) {
        lowest = std::min(lowest, grains.pebble_positions()[p].y() - grains.pebble_radii()[p]);
        left = std::min(left, grains.pebble_positions()[p].x());
        right = std::max(right, grains.pebble_positions()[p].x());
    }
    CHECK(std::abs(lowest) <= 1e-15);
    CHECK(std::abs(left - 0.8) <= 1e-15);
    CHECK(std::abs(right - 1.2) <= 1e-15);

    // the centres: a uniform pressure's half centres are at B/4 (trapezoidal nodal loads)
    std::vector<double> x, f;
    for (int k = 0; k <= 20; ++k) {
        x.push_back(0.8 + 0.02 * k);
        f.push_back(k == 0 || k == 20 ? 0.5 : 1.0);
    }
    const scenes::PressureCentres u = scenes::pressure_centres(x, f, 1.0, 1e-9);
    CHECK(std::abs(u.left - 0.1) <= 1e-12);
    CHECK(std::abs(u.right - 0.1) <= 1e-12);
    CHECK(std::abs(u.net - 1.0) <= 1e-12);
    CHECK(std::abs(u.load - 20) <= 1e-12);

    REQUIRE_THROWS_WITH(scenes::block_layer_mesh(narrow_layer, {.centre = 1, .block = 0.41, .h = 0.02}),
                        Catch::Contains("BlockMeshSpec.block") && Catch::Contains("whole number of zones"));
    REQUIRE_THROWS_WITH(scenes::block_layer_mesh(narrow_layer, {.centre = 0.3, .block = 0.4, .h = 0.02}),
                        Catch::Contains("BlockMeshSpec.centre"));
    REQUIRE_THROWS_WITH(scenes::block_layer_mesh(narrow_layer, {.fine_depth = 0.99}),
                        Catch::Contains("BlockMeshSpec.fine_depth"));
    REQUIRE_THROWS_WITH(scenes::rigid_block({.width = 0.4, .pebbles = 81, .radius = 0.002}),
                        Catch::Contains("RigidBlockSpec.radius") && Catch::Contains("0.002"));
    REQUIRE_THROWS_WITH(scenes::rigid_block({.pebbles = 1}), Catch::Contains("RigidBlockSpec.pebbles"));
    REQUIRE_THROWS_WITH(scenes::add_side_walls(grains, full_layer, 0.0), Catch::Contains("add_side_walls height"));
    REQUIRE_THROWS_WITH(scenes::pressure_centres(x, std::vector<double>(3, 1.0), 1.0, 1e-9),
                        Catch::Contains("pressure_centres loads size"));
    REQUIRE_THROWS_WITH(scenes::block_density(shape, -1, g), Catch::Contains("block_density weight"));
}

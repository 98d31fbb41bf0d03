// The block on an elastic layer in plane strain: how to write a coupled scene with
// scenes::Scene. An elastic layer (E, nu, depth H, width W) on a rigid base with smooth
// rollers on its sides, under gravity, carries a DEM block; both domains are damped
// locally to equilibrium, and the layer's response is checked against a reference:
//   1. a full-width block (hexagonally packed discs between frictionless side walls):
//      the surface settlement against the oedometric q H / M + rho g H^2 / (2 M), and
//      the load the layer receives against the block's weight;
//   2. a narrow rigid block (one clump, B = W/5), smooth and rough: the settlement under
//      it and where its contact pressure acts, against an FDM-only fdm::RigidFooting
//      carrying the same load on the same mesh.
// It prints every check (measured, reference, error, pass/fail) and exits non-zero when
// one fails. It writes no files.
//
//   dfcouple_block_on_layer
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <utility>
#include <vector>

#include "dfcouple/dfcouple.hpp"
#include "dfcouple/fdm/footing.hpp"
#include "dfcouple/scenes/block_on_layer.hpp"
#include "dfcouple/scenes/block_parts.hpp"
#include "dfcouple/scenes/scene.hpp"

using namespace dfcouple;

namespace {

// 1. The policies, by type. Both domains damp locally (PFC's 0.7, FLAC's 0.8): a static
//    answer is wanted, and local damping does not change the equilibrium it reaches.
using Grains = dem::Domain<LinearContact, dem::LocalDamping>;
using Soil = fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::LocalDamping>;
using Scene = scenes::Scene<Grains, Soil, ShapeFunctionSplit, PlaneSlice>;

constexpr double g = 9.81;
const fdm::Elastic::params clay{.E = 10e6, .nu = 0.3};  // M = 13.46 MPa
constexpr double rho_soil = 2000, rho_grain = 2650;

int failures = 0;

void check(const char* what, double measured, double reference, double error, double gate, const char* unit) {
    const bool ok = error <= gate;
    failures += ok ? 0 : 1;
    std::printf("  %-44s %12.6g %-4s ref %12.6g   error %.3e (gate %.1e)  %s\n", what, measured, unit, reference, error,
                gate, ok ? "pass" : "FAIL");
}

Grains grains_with(const LinearContact::params& law) {
    dem::DomainOptions o;
    o.gravity = Vec2(0, -g);
    o.energy_accounts = false;  // no energy books: a static run does not read them
    return Grains(law, o, dem::LocalDamping{0.7});
}

// 2. The full-width block: the layer W x H of 20 x 10 zones, 11 rows of 10 mm discs
//    between two frictionless side walls. A uniform load on an oedometric layer: its
//    settlement does not depend on how the block's weight is spread (the trapezoidal
//    mean of the surface, by reciprocity), so the granular block must give q H / M
//    plus the layer's own weight term. The contacts' kn = 1e6 N/m keeps the discs' own
//    stable step above the coupled one: the first steps are taken before the contacts
//    form, when the coupled window does not yet see their stiffness.
void full_width_block() {
    const scenes::LayerSpec layer{.width = 1.0, .depth = 0.5, .zones_x = 20, .zones_y = 10};
    const double r = 0.01, M = scenes::oedometric_modulus(clay.E, clay.nu);
    const LinearContact::params law{.kn = 1e6, .ks = 5e5, .mu = 0.5, .damping = 0};
    Grains grains = grains_with(law);
    // the side walls before the scene is built: the DEM has one wall law, set by couple()
    // below for all walls, so they are frictionless like the interface
    scenes::add_side_walls(grains, layer, 0.3);
    for (const Vec2& x : scenes::hex_pack(Vec2(0, 0), Vec2(layer.width, 10 * std::sqrt(3.0) * r + 2 * r), r))
        grains.add_disc(x, r, rho_grain);
    double weight = 0;
    for (std::size_t b = 0; b < grains.body_count(); ++b) weight += grains.mass(b) * g;

    Scene scene(scenes::make_layer<Soil>(layer, clay, rho_soil), std::move(grains));
    // 3. Couple the surface: one wall per top edge, particles above (right of the edges).
    const scenes::EdgeWalls& top =
        scene.couple("top", law, scenes::ParticleSide::right_of_edges(), {.friction = 0.0});
    // 4. To equilibrium: both unbalanced-force ratios below 1e-5, at the default step
    //    (half the coupled stable window, re-evaluated every step).
    const scenes::EquilibriumResult eq = scene.run_to_equilibrium({.ratio = 1e-5, .max_steps = 200000});

    const double q = weight / layer.width;
    const double expected = scenes::oedometric_settlement(q, layer.depth, M, rho_soil, g);
    const double s = scenes::surface_settlement(scene.soil(), top.nodes);
    double received = 0;
    for (const Vec2& f : scenes::coupling_loads(scene.interface(), scene.dem(), scene.soil())) received -= f.y();
    std::printf("full-width block: %zu discs, q = %.4g Pa, %zu steps (ratios DEM %.2e, FDM %.2e)\n",
                scene.dem().body_count(), q, eq.steps, eq.dem_ratio, eq.fdm_ratio);
    check("settlement (q H + rho g H^2 / 2) / M", s, expected, std::abs(s / expected - 1), 5e-3, "m");
    check("load on the layer vs the block's weight", received, weight, std::abs(received / weight - 1), 1e-3, "N/m");
    if (!eq.converged) ++failures;
}

// 5. The narrow rigid block: one clump of width B = W/5 on a layer meshed finely under
//    it (zones h = B/20; 81 base pebbles at the pitch h/4). Its reference is the FDM
//    alone: an fdm::RigidFooting on the same mesh and nodes, smooth or rough like the
//    interface. The footing is displacement-driven and the layer linear, so its answer
//    is scaled to the block's load; both settlements exclude the layer's own weight
//    (the coupled run's minus the self-weight state, the footing's run has no gravity).
struct NarrowResult {
    double load = 0, weight = 0;               // N/m: on the layer, the block's weight
    double settlement = 0, reference = 0;      // m, under the block
    scenes::PressureCentres coupled, footing;  // where the pressure acts
    double block = 0, centre = 0;              // B, x_c
    double max_shear_ratio = 0;                // max |F_s| / |F_n| of the wall contacts
    scenes::EquilibriumResult eq;
};

const scenes::LayerSpec narrow_layer{.width = 2.0, .depth = 1.0};
const scenes::BlockMeshSpec narrow_mesh{
    .centre = 1.0, .block = 0.4, .h = 0.02, .fine_beyond = 0.1, .fine_depth = 0.2, .growth = 1.3};

// The FDM alone on the block's mesh: fdm::Domain::solve with mass scaling (a static
// answer; the coupled run needs the physical masses, this one does not).
Soil narrow_soil(double gravity) {
    scenes::LayerSpec spec = narrow_layer;
    spec.gravity = gravity;
    Soil soil(scenes::block_layer_mesh(spec, narrow_mesh), clay, rho_soil);
    scenes::support_layer(soil, spec);
    return soil;
}

NarrowResult narrow_block(fdm::FootingBase base, const std::vector<double>& u_g) {
    const bool rough = base == fdm::FootingBase::rough;
    const double B = narrow_mesh.block, xc = narrow_mesh.centre, q = 20e3;  // 20 kPa under the block
    const scenes::RigidBlockSpec block{.width = B, .pebbles = 81, .radius = 0.004};
    const dem::ClumpTemplate shape = scenes::rigid_block(block);
    NarrowResult r;
    r.block = B;
    r.centre = xc;
    r.weight = q * B;

    // the coupled scene: the clump resting on the surface, its base pebbles touching it
    const LinearContact::params law{.kn = 2e7, .ks = 1e7, .mu = rough ? 10.0 : 0.0, .damping = 0};
    Grains grains = grains_with(law);
    grains.add_clump(shape, scenes::clump_position(shape, Vec2(xc, 0)), 0, scenes::block_density(shape, r.weight, g));
    Scene scene(narrow_soil(g), std::move(grains));
    (void)scene.couple("top", law, scenes::ParticleSide::right_of_edges(), {.friction = law.mu});
    // a tighter ratio than the full block's: one body, so the DEM's ratio is the clump's
    // unbalanced force over the mean pebble contact force (1/81 of its weight)
    r.eq = scene.run_to_equilibrium({.ratio = 1e-6, .max_steps = 400000});

    const std::vector<std::size_t>& under = scene.soil().mesh().node_group("footing");
    r.settlement = scenes::mean_settlement(scene.soil(), under, u_g);
    const std::vector<Vec2> f = scenes::coupling_loads(scene.interface(), scene.dem(), scene.soil());
    std::vector<double> xs, fy;
    for (const std::size_t n : scene.interface().nodes()) {
        xs.push_back(scene.soil().node_reference_position(n).x());
        fy.push_back(-f[n].y());
    }
    r.coupled = scenes::pressure_centres(xs, fy, xc, 1e-9 * B);
    r.load = r.coupled.load;
    // rough means no slip: every wall contact well inside its Coulomb limit mu |F_n|
    for (std::size_t w = 0; w < scene.dem().wall_count(); ++w) {
        const Vec2 t = (scene.dem().wall(w).b - scene.dem().wall(w).a).normalized();
        for (const WallContact& c : scene.dem().wall_contacts(w))
            r.max_shear_ratio = std::max(r.max_shear_ratio, std::abs(c.force.dot(t)) / std::abs(cross(t, c.force)));
    }

    // the reference: a rigid footing on the same nodes, driven 1 mm down, then held
    Soil ref = narrow_soil(0);
    ref.enable_mass_scaling();
    fdm::RigidFooting footing(ref, "footing", B, base);
    footing.set_velocity(-1e-6);  // m per (mass-scaled) step
    for (int k = 0; k < 1000; ++k) ref.step(1.0);
    footing.set_velocity(0);
    (void)ref.solve(1e-7, 400000);
    xs.clear();
    fy.clear();
    for (const std::size_t n : footing.nodes()) {
        xs.push_back(ref.node_reference_position(n).x());
        fy.push_back(ref.node_force(n).y());
    }
    r.footing = scenes::pressure_centres(xs, fy, xc, 1e-9 * B);
    r.reference = footing.settlement() * r.load / footing.load();
    return r;
}

// The layer's vertical displacements under its own weight alone: the state both
// narrow-block settlements are measured from.
std::vector<double> self_weight_state() {
    Soil soil = narrow_soil(g);
    soil.enable_mass_scaling();
    (void)soil.solve(1e-7, 200000);
    return scenes::vertical_displacements(soil);
}

void narrow_checks(fdm::FootingBase base, const std::vector<double>& u_g) {
    const bool rough = base == fdm::FootingBase::rough;
    const NarrowResult r = narrow_block(base, u_g);
    std::printf(
        "narrow rigid block, %s: load %.6g N/m (weight %.6g), %zu steps (ratios DEM %.2e, FDM %.2e), max "
        "|Fs|/Fn %.3g\n",
        fdm::to_string(base), r.load, r.weight, r.eq.steps, r.eq.dem_ratio, r.eq.fdm_ratio, r.max_shear_ratio);
    if (rough)
        check("max |F_s| / |F_n| of the wall contacts vs mu", r.max_shear_ratio, 10.0, r.max_shear_ratio / 10.0, 0.5,
              "");
    check("load on the layer vs the block's weight", r.load, r.weight, std::abs(r.load / r.weight - 1), 1e-3, "N/m");
    check("settlement under the block vs RigidFooting", r.settlement, r.reference,
          std::abs(r.settlement / r.reference - 1), 2e-2, "m");
    check("left half's pressure centre |x - x_c| / B", r.coupled.left / r.block, r.footing.left / r.block,
          std::abs(r.coupled.left - r.footing.left) / r.block, 1e-2, "");
    check("right half's pressure centre |x - x_c| / B", r.coupled.right / r.block, r.footing.right / r.block,
          std::abs(r.coupled.right - r.footing.right) / r.block, 1e-2, "");
    check("net pressure centre (x - x_c) / B", (r.coupled.net - r.centre) / r.block,
          (r.footing.net - r.centre) / r.block, std::abs(r.coupled.net - r.footing.net) / r.block, 1e-2, "");
    if (!r.eq.converged) ++failures;
}

}  // namespace

int main() try {
    std::printf("dfcouple block on an elastic layer (plane strain, E = %.3g Pa, nu = %.2f)\n", clay.E, clay.nu);
    full_width_block();
    const std::vector<double> u_g = self_weight_state();
    narrow_checks(fdm::FootingBase::smooth, u_g);
    narrow_checks(fdm::FootingBase::rough, u_g);
    std::printf("%s\n", failures == 0 ? "all checks pass" : "SOME CHECKS FAIL");
    return failures == 0 ? 0 : 1;
} catch (const std::exception& e) {
    std::fprintf(stderr, "dfcouple_block_on_layer: %s\n", e.what());
    return 2;
}

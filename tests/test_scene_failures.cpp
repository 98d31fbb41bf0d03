// Where the coupled block-on-layer model fails, each provoked and each a clear stop
// (tags [scene][failure]; docs/scenes.md, "Where the coupled model fails"):
//   - the coupled stable step against the threshold measured by bisection on a block of
//     discs over small, light surface zones (the interface term omega_I rules), and the
//     stop above it: the coupler's refusal, or with its check off an instability_error
//     naming the step and the body or node;
//   - a disc shot through an interface wall in one step: the tunnelling stop names the
//     pebble, its body and the wall;
//   - the energy of an undamped, frictionless coupled packing over 1e5 steps, and the
//     impulse handed to the continuum against the one the walls received;
//   - subcycling (n = 1, 2, 4 at one DEM step): the same equilibrium, and its cost.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "dfcouple/couple/coupler.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/scenes/block_on_layer.hpp"
#include "dfcouple/scenes/edge_walls.hpp"
#include "dfcouple/scenes/scene.hpp"

using namespace dfcouple;

namespace {

constexpr double g = 9.81;
constexpr double R = 0.01, rho_s = 2650;  // disc radius (m), grain density (kg/m^3)

// Coordinates from a to b in zones of about h (at least one).
std::vector<double> axis(double a, double b, double h, std::vector<double> xs = {}) {
    const auto n = static_cast<std::size_t>(std::max(1.0, std::round((b - a) / h)));
    if (xs.empty()) xs.push_back(a);
    for (std::size_t k = 1; k <= n; ++k) xs.push_back(k == n ? b : a + (b - a) * static_cast<double>(k) / n);
    return xs;
}

// The block scene: a layer [0, W] x [-H, 0] (rollers on the sides, fixed base, gravity,
// zero initial stress), zones of `fine` m under the block (x within 2 fine zones of the
// block, the top `fine_depth`) and of about `coarse` m elsewhere; a block of discs
// (hex_pack, radius R) block_width x block_height, its bottom row sunk 1 micron into the
// surface, under the DEM's gravity load_factor x g (a surcharge on the block).
struct BlockSpec {
    double W = 0.6, H = 0.3;
    double fine = 0.005, coarse = 0.025, fine_depth = 0.02;
    double block_width = 0.2, block_height = 0.1;
    double E = 1e6, nu = 0.3, rho = 2000;
    double load_factor = 1;
    LinearContact::params grains{1e8, 5e7, 0.5, 0};
    LinearContact::params wall{1e8, 5e7, 0.5, 0};
};

template <class Soil>
Soil block_layer(const BlockSpec& s) {
    const double x0 = 0.5 * (s.W - s.block_width), x1 = x0 + s.block_width;
    std::vector<double> xs = axis(0, x0 - 2 * s.fine, s.coarse);
    xs = axis(x0 - 2 * s.fine, x1 + 2 * s.fine, s.fine, xs);
    xs = axis(x1 + 2 * s.fine, s.W, s.coarse, xs);
    std::vector<double> ys = axis(-s.H, -s.fine_depth, s.coarse);
    ys = axis(-s.fine_depth, 0, s.fine, ys);
    Soil soil(fdm::rectangle_grid(xs, ys), {.E = s.E, .nu = s.nu}, s.rho);
    scenes::support_layer(soil, scenes::LayerSpec{.x0 = 0, .width = s.W, .depth = s.H, .gravity = g});
    return soil;
}

template <class Grains>
Grains block_discs(const BlockSpec& s, double sink = 1e-6) {
    dem::DomainOptions o;
    o.gravity = Vec2(0, -g * s.load_factor);
    Grains d(s.grains, o);
    const double x0 = 0.5 * (s.W - s.block_width);
    for (const Vec2& x : scenes::hex_pack(Vec2(x0, -sink), Vec2(x0 + s.block_width, s.block_height), R))
        d.add_disc(x, R, rho_s);
    return d;
}

// The elastic strain energy of an fdm::Domain<fdm::Elastic> in plane strain from its
// triangle stresses: each overlay weighted 1/2, per triangle (1/2) sigma : C^-1 : sigma
// times its area (the mixed discretization's nodal forces are the gradient of this sum:
// its pressure is uniform over an overlay). With zero initial stress it is the energy of
// the displacement the stresses belong to (J per m).
template <class Soil>
double fdm_strain_energy(const Soil& soil) {
    const auto& m = soil.material();
    double e = 0;
    for (std::size_t z = 0; z < soil.zone_count(); ++z) {
        const fdm::Quad& q = soil.mesh().zone(z);
        for (int t = 0; t < 4; ++t) {
            const auto& tri = Soil::triangles[static_cast<std::size_t>(t)];
            const Vec2 a = soil.node_reference_position(q[tri[0]]), b = soil.node_reference_position(q[tri[1]]),
                       c = soil.node_reference_position(q[tri[2]]);
            const double area = 0.5 * cross(b - a, c - a);
            const SymTensor& s = soil.triangle_stress(z, t);
            const double ss = s.xx * s.xx + s.yy * s.yy + s.zz * s.zz + 2 * s.xy * s.xy;
            const double tr = s.xx + s.yy + s.zz;
            e += 0.5 * area * ((1 + m.nu) * ss - m.nu * tr * tr) / (2 * m.E);
        }
    }
    return e;
}

// The coupled energy at the time level of each force pass (one substep), as the
// coupler's exchange observer: DEM kinetic energy at the pass, contact strain energy
// (pebble pairs and walls) and gravity potential at the pass; the FDM's positions at the
// pass are x_n, its stresses after the step belong to them. Two kinetic energies: with
// the DEM's velocities at the pass and the FDM's mean (v_{n-1/2} + v_{n+1/2}) / 2 (an
// O((omega dt)^2) wiggle), and as 1/2 v_{n-1/2} . M v_{n+1/2} in both (n = 1 only).
template <class Scene>
struct EnergyMeter {
    using Dem = typename Scene::dem_type;
    using Soil = typename Scene::soil_type;
    using Iface = typename Scene::interface_type;
    double dt = 0;
    Vec2 gravity = Vec2(0, -g);          ///< the FDM's
    double dem_kinetic = 0, dem_strain = 0, dem_gravity = 0;
    std::vector<Vec2> v_before, dem_v_before;
    std::vector<double> dem_w_before;

    void operator()(const Dem& d, const Soil& c, const Iface&, int) {
        dem_kinetic = d.kinetic_energy_at_pass(dt);
        dem_strain = d.strain_energy();
        dem_gravity = d.gravity_potential_energy();
        v_before.resize(c.node_count());
        for (std::size_t i = 0; i < c.node_count(); ++i) v_before[i] = c.node_velocity(i);
        dem_v_before.resize(d.body_count());
        dem_w_before.resize(d.body_count());
        for (std::size_t b = 0; b < d.body_count(); ++b) {
            dem_v_before[b] = d.velocity(b);
            dem_w_before[b] = d.spin(b);
        }
    }
    struct Parts {
        double dem_kinetic, dem_strain, dem_gravity, fdm_kinetic, fdm_strain, fdm_gravity;
        double dem_kinetic_product = 0, fdm_kinetic_product = 0;
        [[nodiscard]] double total() const {
            return dem_kinetic + dem_strain + dem_gravity + fdm_kinetic + fdm_strain + fdm_gravity;
        }
        /// With the kinetic energies as 1/2 v_{n-1/2} . M v_{n+1/2}: the energy the leapfrog keeps
        /// exactly for linear forces (a contact's onset and release are what is not linear).
        [[nodiscard]] double total_product() const {
            return dem_kinetic_product + dem_strain + dem_gravity + fdm_kinetic_product + fdm_strain + fdm_gravity;
        }
        [[nodiscard]] double kinetic_strain() const { return dem_kinetic + dem_strain + fdm_kinetic + fdm_strain; }
    };
    /// After the coupled step whose pass the observer saw.
    [[nodiscard]] Parts after_step(const Soil& c) const { return after_step(c, nullptr); }
    [[nodiscard]] Parts after_step(const Soil& c, const Dem* d) const {
        Parts p{dem_kinetic, dem_strain, dem_gravity, 0, fdm_strain_energy(c), 0};
        if (d)
            for (std::size_t b = 0; b < d->body_count(); ++b)
                p.dem_kinetic_product += 0.5 * d->mass(b) * d->velocity(b).dot(dem_v_before[b]) +
                                         0.5 * d->inertia(b) * d->spin(b) * dem_w_before[b];
        for (std::size_t i = 0; i < c.node_count(); ++i) {
            const Vec2 v = c.node_velocity(i);
            p.fdm_kinetic += 0.5 * c.node_mass(i) * (0.5 * (v + v_before[i])).squaredNorm();
            p.fdm_kinetic_product += 0.5 * c.node_mass(i) * v.dot(v_before[i]);
            const Vec2 x = c.node_position(i) - dt * v;  // x_n = x_{n+1} - dt v_{n+1/2}
            p.fdm_gravity -= c.node_mass(i) * gravity.dot(x);
        }
        return p;
    }
};

}  // namespace

using Grains = dem::Domain<LinearContact, dem::LocalDamping>;
using Soil = fdm::Domain<fdm::Elastic>;
using BlockScene = scenes::Scene<Grains, Soil>;

namespace {

// The threshold scene: the block of 48 discs on small (5 mm), light surface zones; every
// step check off (the coupler's, the DEM's and the FDM's), so that only the runaway
// detectors stop a run.
BlockScene threshold_scene(const BlockSpec& spec, bool checks) {
    BlockScene s(block_layer<Soil>(spec), block_discs<Grains>(spec), PlaneSlice{}, ShapeFunctionSplit{},
                 {.coupler = {.substeps = 1, .check_stable_step = checks}});
    (void)s.couple("top", spec.wall, scenes::ParticleSide::right_of_edges(), {.friction = 0.5});
    s.dem().set_check_stable_step(checks);
    s.soil().set_check_stable_step(checks);
    return s;
}

struct Trial {
    bool unstable = false;
    std::size_t steps = 0;    ///< steps taken (to the stop, when one came)
    double energy_rise = 0;   ///< largest E - E_0 over the run (J per m)
    std::string stop;         ///< the instability_error's message
};

// N steps of dt from the placed block. Unstable: a domain's runaway detector stops the
// run (instability_error), or the total energy (read every 10th step) rises above its
// start by rise_tol (with local damping in both domains a stable run only loses energy:
// the runs below the threshold measured a rise of 0). N = 4000: a linear mode 1 % above
// its limit (omega dt = 2.02) grows its amplitude by about 1.3 per step, so N resolves
// the threshold well within the bisection's 1 %; what grows slower is the chatter of
// contacts that open at the amplitude of their static overlap, which N bounds
// (docs/scenes.md).
Trial trial(const BlockSpec& spec, double dt, std::size_t N, double rise_tol) {
    BlockScene s = threshold_scene(spec, false);
    EnergyMeter<BlockScene> em;
    em.dt = dt;
    s.coupler().set_exchange_observer(std::ref(em));
    Trial t;
    double e0 = 0;
    try {
        for (; t.steps < N; ++t.steps) {
            s.step(dt);
            if (t.steps % 10 != 0) continue;  // the energy every 10th step
            const double e = em.after_step(s.soil()).total();
            if (t.steps == 0) e0 = e;
            t.energy_rise = std::max(t.energy_rise, e - e0);
            if (t.energy_rise > rise_tol) {
                t.unstable = true;
                break;
            }
        }
    } catch (const instability_error& err) {
        t.unstable = true;
        t.stop = err.what();
    }
    return t;
}

}  // namespace

TEST_CASE("the coupled stable step against the measured threshold: interface stiffness on light nodes; above it "
          "the coupler refuses, or the run stops naming the step and the node or body",
          "[scene][failure][stability]") {
    BlockSpec spec;
    spec.load_factor = 10;
    // the estimate over the settling at half of it: its smallest window (contacts come and
    // go); the energy scale: the largest kinetic + strain energy of that run
    BlockScene ref = threshold_scene(spec, false);
    EnergyMeter<BlockScene> em;
    ref.coupler().set_exchange_observer(std::ref(em));
    CoupledStableStep worst;
    em.dt = 1e-7;
    ref.step(em.dt);
    em.dt = 0.5 * ref.stable_step().window;
    double scale = 0;
    for (int k = 0; k < 4000; ++k) {
        ref.step(em.dt);
        if (k % 10 == 0) scale = std::max(scale, em.after_step(ref.soil()).kinetic_strain());
        const CoupledStableStep& st = ref.coupler().last_exchange().stable;
        if (st.window < worst.window) worst = st;
    }
    const double est = worst.window;
    const double wC2 = 4 / (worst.continuum * worst.continuum), wD2 = 4 / (worst.discrete * worst.discrete);
    CHECK(worst.interface_omega2 > wC2 + wD2);  // the interface term rules
    const std::size_t N = 4000;
    const double rise_tol = 1e-4 * scale;
    double lo = est, hi = 2 * est;
    const Trial at_est = trial(spec, est, N, rise_tol);
    const Trial at_2 = trial(spec, 2 * est, N, rise_tol);
    CHECK_FALSE(at_est.unstable);
    CHECK(at_2.unstable);
    for (int it = 0; it < 7; ++it) {
        const double mid = 0.5 * (lo + hi);
        (trial(spec, mid, N, rise_tol).unstable ? hi : lo) = mid;
    }
    std::printf("[scene][failure] stable step: omega_C^2 = %.3e, omega_I^2 = %.3e, omega_D^2 = %.3e 1/s^2; estimate "
                "%.4g s; measured threshold %.4g s (%zu steps, energy rise tolerance %.2e J, bisection to 1%%) = "
                "%.3f x the estimate\n",
                wC2, worst.interface_omega2, wD2, est, hi, N, rise_tol, hi / est);
    CHECK(hi >= est);
    CHECK(hi <= 2 * est);

    // above the threshold with the checks on: the coupler refuses, naming dt and its estimate
    const double above = 1.25 * hi;
    {
        BlockScene s = threshold_scene(spec, true);
        std::string msg;
        std::size_t k = 0;
        try {
            for (; k < 100; ++k) s.step(above);
        } catch (const input_error& err) {  // a refused dt is an input_error (coupler, DEM and FDM alike)
            msg = err.what();
        }
        INFO(msg);
        REQUIRE_FALSE(msg.empty());
        CHECK_THAT(msg, Catch::Contains("exceeds the stable estimate") &&
                            Catch::Contains(fmt::format("dt = {:.6g} s", above)) &&
                            Catch::Contains(fmt::format("estimate {:.6g} s", s.stable_step().window)));
        std::printf("[scene][failure] checks on, dt = %.4g s: refused at step %zu: %s\n", above, k, msg.c_str());
    }
    // with every check off: a runaway detector stops the run, naming the step and the node or body
    {
        BlockScene s = threshold_scene(spec, false);
        std::string msg;
        std::size_t k = 0;
        try {
            for (; k < 20000; ++k) s.step(above);
        } catch (const instability_error& err) {
            msg = err.what();
        }
        INFO(msg);
        REQUIRE_FALSE(msg.empty());
        CHECK_THAT(msg, Catch::Matches(".*step [0-9]+ \\(t = .*") &&
                            Catch::Matches(".*(node|body) [0-9]+ .*"));
        std::printf("[scene][failure] checks off, dt = %.4g s: stopped after %zu coupled steps: %s\n", above, k,
                    msg.c_str());
    }
}

namespace {

// A disc of radius R above the middle of one surface edge of a coarse layer (20 x 10 zones
// of 5 cm), shot straight down at `per_step` radii per coupled step of the default step:
// returns the stop's message ("" when none came in 20 steps), the wall under the disc
// and the interface element of that wall.
struct Shot {
    std::string stop;
    std::size_t wall = 0, element = 0, element_wall = 0, steps = 0;
    double dt = 0, speed = 0;
};

Shot shoot(double per_step) {
    const scenes::LayerSpec layer{.width = 1, .depth = 0.5, .zones_x = 20, .zones_y = 10, .gravity = g};
    Soil soil = scenes::make_layer<Soil>(layer, {.E = 1e6, .nu = 0.3}, 2000.0);
    dem::DomainOptions o;
    o.gravity = Vec2(0, -g);
    const LinearContact::params law{1e5, 5e4, 0.5, 0};
    BlockScene s(std::move(soil), Grains(law, o));
    const scenes::EdgeWalls& built = s.couple("top", law, scenes::ParticleSide::right_of_edges());
    const double x = 0.525;  // the middle of the edge from 0.50 to 0.55
    Shot out;
    for (std::size_t k = 0; k < built.edges.size(); ++k) {
        const double xa = s.soil().node_position(built.edges[k].a).x();
        const double xb = s.soil().node_position(built.edges[k].b).x();
        if (std::min(xa, xb) < x && x < std::max(xa, xb)) {
            out.wall = built.walls[k];
            out.element = built.elements[k];
        }
    }
    out.element_wall = s.interface().elements()[out.element].wall;
    // out of contact by 0.05 R, three steps away
    s.dem().add_disc(Vec2(x, 1.05 * R + 3 * per_step * R), R, rho_s);
    out.dt = s.default_dt();
    out.speed = per_step * R / out.dt;
    s.dem().set_velocity(0, Vec2(0, -out.speed));
    try {
        for (; out.steps < 20; ++out.steps) s.step(out.dt);
    } catch (const instability_error& err) {
        out.stop = err.what();
    }
    return out;
}

}  // namespace

TEST_CASE("a disc that passes an interface wall in one step is stopped, naming the pebble, its body and the wall",
          "[scene][failure][tunnelling]") {
    SECTION("0.9 radius per step: the centre crosses the wall's face between two passes (tunnelling)") {
        const Shot s = shoot(0.9);
        INFO(s.stop);
        REQUIRE_FALSE(s.stop.empty());
        CHECK(s.element_wall == s.wall);
        const std::string named = fmt::format("pebble 0 of body 0 went through wall {} (tunnelling)", s.wall);
        CHECK_THAT(s.stop, Catch::Contains(named) && Catch::Matches(".*at step [0-9]+ \\(t = .*"));
        std::printf("[scene][failure] disc at %.4g m/s (0.9 R per step of %.4g s) onto interface element %zu (wall "
                    "%zu): stopped at coupled step %zu: %s\n",
                    s.speed, s.dt, s.element, s.wall, s.steps, s.stop.c_str());
    }
    SECTION("3 radii per step: the disc would jump the wall; it moved more than its radius") {
        const Shot s = shoot(3);
        INFO(s.stop);
        REQUIRE_FALSE(s.stop.empty());
        CHECK_THAT(s.stop, Catch::Contains("body 0 moved") && Catch::Contains("more than its radius") &&
                               Catch::Matches(".*at step [0-9]+ \\(t = .*"));
        std::printf("[scene][failure] disc at %.4g m/s (3 R per step of %.4g s): stopped at coupled step %zu: %s\n",
                    s.speed, s.dt, s.steps, s.stop.c_str());
    }
}

namespace {

using FreeGrains = dem::Domain<LinearContact, dem::NoDamping>;
using FreeSoil = fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::NoDamping>;
using FreeScene = scenes::Scene<FreeGrains, FreeSoil>;

struct EnergyRun {
    std::size_t discs = 0, zones = 0, steps = 0, relax_steps = 0;
    double dt = 0, e_osc = 0, kinetic_max = 0;
    double held_max = 0;                    ///< largest kinetic + strain energy, both domains (J)
    std::size_t pairs_min = 1000000, pairs_max = 0;  ///< pebble-pair contacts over the run
    double worst = 0, drift = 0;            ///< product form: largest |E - E0| / E_osc; mean last tenth - first
    double worst_mid = 0, drift_mid = 0;    ///< with the kinetic energies at the pass / mid-step
    double worst_held = 0;                  ///< largest |E - E0| / held_max
    double impulse = 0;                     ///< largest |J_continuum - J_substeps| / |J_substeps|
    double seconds = 0;
};

// A hexagonal packing (radius R, between two rigid side walls that do no work) on an
// undamped elastic layer of nx x ny zones of 5 cm, gravity on, mu = 0, no dashpots, no
// damping in either domain. The packing is shifted by R/2 off the mesh nodes (a disc over
// a node switches between one vertex contact and two face contacts of full stiffness as
// the surface bulges or dimples under it: its contact energy jumps, docs/scenes.md).
// It is brought to rest first (kinetic damping: every velocity zeroed at each peak of the
// kinetic energy) at a fixed step, default_dt() of the settled contacts; then every disc
// is given a downward velocity v0, small enough that no contact opens, and the scene
// runs `steps` coupled steps of that step. E_osc = the kick's kinetic energy.
EnergyRun energy_run(std::size_t nx, std::size_t ny, double pack_width, double pack_height, std::size_t steps,
                     double dt_factor = 1) {
    const double h = 0.05, v0 = 2e-3;
    const scenes::LayerSpec layer{.width = h * nx, .depth = h * ny, .zones_x = nx, .zones_y = ny, .gravity = g};
    FreeSoil soil = scenes::make_layer<FreeSoil>(layer, {.E = 1e6, .nu = 0.3}, 2000.0);
    dem::DomainOptions o;
    o.gravity = Vec2(0, -g);
    // the coupler's check guards the coupled step; the DEM's own (0.5 x its critical
    // step on the contacts of the current pass) would refuse default_dt() whenever a
    // contact forms, since the estimate reads the last pass's contacts
    o.safety = 1;
    const LinearContact::params law{1e6, 5e5, 0, 0};
    FreeGrains grains(law, o);
    const double x0 = 0.5 * (layer.width - pack_width) + 0.5 * R, x1 = x0 + pack_width;
    for (const Vec2& x : scenes::hex_pack(Vec2(x0, 0), Vec2(x1, pack_height), R)) grains.add_disc(x, R, rho_s);
    grains.add_wall(Vec2(x0, 0), Vec2(x0, 2 * pack_height));
    grains.add_wall(Vec2(x1, 0), Vec2(x1, 2 * pack_height));
    FreeScene s(std::move(soil), std::move(grains));
    (void)s.couple("top", law, scenes::ParticleSide::right_of_edges());
    FreeGrains& d = s.dem();
    FreeSoil& c = s.soil();
    EnergyRun r;
    r.discs = d.body_count();
    r.zones = c.zone_count();
    r.steps = steps;
    // rest: kinetic damping at half the default step of the touching packing
    d.compute_forces();  // the estimate reads the contacts of the last force pass
    const double dt_relax = 0.5 * s.default_dt();
    const auto kinetic = [&] { return d.kinetic_energy() + c.kinetic_energy(); };
    double ke_prev = 0;
    for (; r.relax_steps < 40000; ++r.relax_steps) {
        s.step(dt_relax);
        const double ke = kinetic();
        if (ke < ke_prev) {
            for (std::size_t b = 0; b < d.body_count(); ++b) {
                d.set_velocity(b, Vec2::Zero());
                d.set_spin(b, 0);
            }
            for (std::size_t i = 0; i < c.node_count(); ++i) c.set_node_velocity(i, Vec2::Zero());
            ke_prev = 0;
            if (d.unbalanced_force_ratio() < 1e-6 && c.unbalanced_force_ratio() < 1e-6) break;
        } else {
            ke_prev = ke;
        }
    }
    for (std::size_t b = 0; b < d.body_count(); ++b) {
        d.set_velocity(b, Vec2(0, -v0));
        d.set_spin(b, 0);
        r.e_osc += 0.5 * d.mass(b) * v0 * v0;
    }
    for (std::size_t i = 0; i < c.node_count(); ++i) c.set_node_velocity(i, Vec2::Zero());

    EnergyMeter<FreeScene> em;
    s.coupler().set_exchange_observer(std::ref(em));
    em.dt = dt_factor * s.default_dt();
    r.dt = em.dt;
    const std::size_t tenth = steps / 10;
    double e0 = 0, e0m = 0, first = 0, last = 0, first_m = 0, last_m = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < steps; ++k) {
        s.step(em.dt);
        const auto p = em.after_step(c, &d);
        const double e = p.total_product(), em_ = p.total();
        if (k == 0) {
            e0 = e;
            e0m = em_;
        }
        r.kinetic_max = std::max(r.kinetic_max, p.dem_kinetic + p.fdm_kinetic);
        r.held_max = std::max(r.held_max, p.kinetic_strain());
        r.pairs_min = std::min(r.pairs_min, d.contact_count());
        r.pairs_max = std::max(r.pairs_max, d.contact_count());
        r.worst = std::max(r.worst, std::abs(e - e0));
        r.worst_mid = std::max(r.worst_mid, std::abs(em_ - e0m));
        if (k < tenth) {
            first += (e - e0) / tenth;
            first_m += (em_ - e0m) / tenth;
        }
        if (k >= steps - tenth) {
            last += (e - e0) / tenth;
            last_m += (em_ - e0m) / tenth;
        }
        const ExchangeRecord& rec = s.coupler().last_exchange();
        if (rec.substep_impulse.norm() > 0)
            r.impulse =
                std::max(r.impulse, (rec.continuum_impulse - rec.substep_impulse).norm() / rec.substep_impulse.norm());
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.worst_held = r.worst / r.held_max;
    r.worst /= r.e_osc;
    r.worst_mid /= r.e_osc;
    r.drift = (last - first) / r.e_osc;
    r.drift_mid = (last_m - first_m) / r.e_osc;
    return r;
}

void report(const char* name, const EnergyRun& r) {
    std::printf("[scene][failure] energy, %s: %zu discs, %zu zones, at rest after %zu steps, kicked (E_osc %.4e J), "
                "%zu steps of %.4g s: |E - E0| <= %.2e of the largest kinetic + strain energy (%.4e J), %.2e of E_osc, "
                "drift %.2e of E_osc (kinetic energies 1/2 v_{n-1/2}.M v_{n+1/2}); %.2e, drift %.2e of E_osc (at the "
                "pass / mid-step velocities); pair contacts %zu..%zu; impulse handed over vs received %.2e; %.2f s\n",
                name, r.discs, r.zones, r.relax_steps, r.e_osc, r.steps, r.dt, r.worst_held, r.held_max, r.worst,
                r.drift, r.worst_mid, r.drift_mid, r.pairs_min, r.pairs_max, r.impulse, r.seconds);
}

}  // namespace

// The gate of 1e-3 is on the energy the system holds (the largest kinetic + strain
// energy: gravity's potential has an arbitrary datum); against E_osc, the kick's energy,
// the packing's unloaded pair contacts (a hexagonal packing without friction has
// horizontal neighbours that carry almost nothing) open and close as it vibrates, and
// each such event costs the leapfrog an energy error that falls steeply with the step:
// at the default step it is a few 1e-3 of E_osc, at half of it below 1e-3.
TEST_CASE("the coupled energy of an undamped frictionless packing resting on an elastic layer over 1e5 steps; the "
          "impulse handed to the continuum equals the walls' impulse",
          "[scene][failure][energy]") {
    const EnergyRun r = energy_run(8, 4, 0.2, 0.07, 100000);
    report("8 x 4 zones, the default step", r);
    CHECK(r.worst_held <= 1e-3);
    CHECK(r.impulse <= 1e-12);
    const EnergyRun half = energy_run(8, 4, 0.2, 0.07, 20000, 0.5);
    report("8 x 4 zones, half the default step", half);
    CHECK(half.worst <= 1e-3);
    CHECK(half.impulse <= 1e-12);
}

TEST_CASE("the coupled energy of an undamped frictionless packing on an elastic layer: a larger scene over 1e5 steps",
          "[scene][failure][energy][slow]") {
    const EnergyRun r = energy_run(16, 8, 0.4, 0.1, 100000);
    report("16 x 8 zones, the default step", r);
    CHECK(r.worst_held <= 1e-3);
    CHECK(r.impulse <= 1e-12);
    const EnergyRun half = energy_run(16, 8, 0.4, 0.1, 100000, 0.5);
    report("16 x 8 zones, half the default step", half);
    CHECK(half.worst <= 1e-3);
    CHECK(half.impulse <= 1e-12);
}

namespace {

struct Settled {
    int substeps = 1;
    double dt = 0, h = 0, window = 0;     ///< continuum step, DEM step, coupled window at the end (s)
    double settlement = 0, load = 0;      ///< surface settlement under the block's centre (m), load received (N/m)
    scenes::EquilibriumResult eq;
    double seconds = 0;
};

// The subcycling scene: a block of 19 discs (two rows, 0.2 m wide) on a layer 0.4 m wide and
// 0.1 m deep of 16 x 4 uniform zones (E = 10 MPa), stiff grains against soft light zones
// (the DEM's term rules the window), local damping in both domains.
BlockSpec subcycling_spec() {
    BlockSpec spec;
    spec.W = 0.4;
    spec.H = 0.1;
    spec.fine = spec.coarse = 0.025;
    spec.fine_depth = 0.025;
    spec.block_height = 0.04;
    spec.E = 1e7;
    spec.grains = {1e7, 5e6, 0.5, 0};
    spec.wall = {1e7, 5e6, 0.5, 0};
    return spec;
}

// mu = 0 everywhere (grains and interface, the block held between two rigid side walls):
// no tangential force, so the static state does not depend on the path that led to it.
BlockScene subcycling_scene(int n, bool friction) {
    BlockSpec spec = subcycling_spec();
    if (!friction) spec.grains.mu = spec.wall.mu = 0;
    Grains d = block_discs<Grains>(spec);
    if (!friction) {
        const double x0 = 0.5 * (spec.W - spec.block_width), x1 = x0 + spec.block_width;
        d.add_wall(Vec2(x0, 0), Vec2(x0, 2 * spec.block_height));
        d.add_wall(Vec2(x1, 0), Vec2(x1, 2 * spec.block_height));
    }
    BlockScene s(block_layer<Soil>(spec), std::move(d), PlaneSlice{}, ShapeFunctionSplit{},
                 {.coupler = {.substeps = n}});
    (void)s.couple("top", spec.wall, scenes::ParticleSide::right_of_edges(), {.friction = spec.wall.mu});
    return s;
}

// Runs the scene with n substeps of the DEM step h (the continuum step n h) until both
// unbalanced-force ratios are <= `ratio`.
Settled settle(int n, double h, bool friction, double ratio, std::size_t max_steps) {
    BlockScene s = subcycling_scene(n, friction);
    const double W = subcycling_spec().W;
    std::size_t centre = 0;
    for (std::size_t i = 0; i < s.soil().node_count(); ++i)
        if ((s.soil().node_reference_position(i) - Vec2(0.5 * W, 0)).norm() < 1e-9) centre = i;
    Settled out;
    out.substeps = n;
    out.h = h;
    out.dt = n * h;
    const auto t0 = std::chrono::steady_clock::now();
    out.eq = s.run_to_equilibrium({.ratio = ratio, .max_steps = max_steps, .check_every = 50, .dt = out.dt});
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.window = s.stable_step().window;
    out.settlement = -s.soil().node_displacement(centre).y();
    out.load = -s.coupler().last_exchange().continuum_impulse.y() / out.dt;
    return out;
}

}  // namespace

TEST_CASE("subcycling the block scene (n = 1, 2, 4 at one DEM step): the same equilibrium, and its cost",
          "[scene][failure][subcycling]") {
    const double ratio = 1e-9;
    for (const bool friction : {false, true}) {
        // the DEM step: half the subcycled window of n = 4, over 4 (so 4 h and 2 h stay
        // inside the windows of n = 4 and n = 2)
        double h = 0;
        {
            BlockScene s = subcycling_scene(4, friction);
            s.dem().compute_forces();
            h = 0.5 * s.stable_step().window / 4;
        }
        std::vector<Settled> runs;
        for (int n : {1, 2, 4}) {
            runs.push_back(settle(n, h, friction, ratio, 100000));
            const Settled& r = runs.back();
            const double ds = std::abs(r.settlement / runs[0].settlement - 1);
            const double dl = std::abs(r.load / runs[0].load - 1);
            std::printf("[scene][failure] subcycling, %s: n = %d, DEM step %.4g s, continuum step %.4g s "
                        "(window %.4g s): %zu coupled steps (%zu DEM steps) to ratios %.1e / %.1e; settlement %.10e m "
                        "(%.1e from n = 1), load %.10e N/m (%.1e); %.3f s\n",
                        friction ? "mu = 0.5" : "mu = 0", n, r.h, r.dt, r.window, r.eq.steps,
                        r.eq.steps * static_cast<std::size_t>(n), r.eq.dem_ratio, r.eq.fdm_ratio, r.settlement, ds,
                        r.load, dl, r.seconds);
            CHECK(r.eq.converged);
            CHECK(r.dt <= r.window);
            CHECK(dl <= 1e-6);
            if (!friction) CHECK(ds <= 1e-6);
        }
        if (friction) {
            // with friction the static state depends on the path: n = 1 at 3/4 of the step
            // lands elsewhere too, by as much as the subcycled runs do
            const Settled r = settle(1, 0.75 * h, friction, ratio, 100000);
            const double ds = std::abs(r.settlement / runs[0].settlement - 1);
            std::printf("[scene][failure] subcycling, mu = 0.5: n = 1 at 3/4 of the DEM step: settlement %.10e m (%.1e "
                        "from the step h), load %.10e N/m\n",
                        r.settlement, ds, r.load);
            CHECK(ds > 1e-4);
        }
    }
}

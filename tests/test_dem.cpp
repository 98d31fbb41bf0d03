// The reference DEM (include/dfcouple/dem/) against closed forms
// (../shared/reference/dem.md): normal and oblique impacts, incline, clump mass
// properties, the one-contact-per-vertex rule, energy and momentum conservation,
// the time-step guard, and the first coupled check with the real DEM.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "dfcouple/couple/coupler.hpp"
#include "dfcouple/couple/interface.hpp"
#include "dfcouple/dem/clump.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/dem/stiffness.hpp"
#include "dfcouple/testing/spring_nodes.hpp"

#include "fixtures.hpp"

using namespace dfcouple;
using dem::Domain;
using dem::DomainOptions;
using dem::LocalDamping;

static_assert(DiscreteDomain<Domain<>>);
static_assert(DiscreteDomain<Domain<LinearContact, LocalDamping>>);

namespace {

constexpr double pi = std::numbers::pi;
constexpr double rho = 2650;  // kg/m^3
constexpr double R = 0.01;    // m
constexpr double g = 9.81;

double disc_mass(double r = R) { return rho * pi * r * r; }
double zeta_of(double e) { return -std::log(e) / std::sqrt(pi * pi + std::log(e) * std::log(e)); }
using test::rel;

struct Impact {
    double e, duration;
};

// Run until the bodies have separated (one step past the first pass without contact);
// the contact duration is the number of force passes with a contact times dt.
template <class D>
Impact run_impact(D& d, double dt, double vn0, auto&& normal_velocity) {
    long in_contact = 0;
    bool touched = false;
    for (long k = 0; k < 1000000; ++k) {
        d.compute_forces();
        const std::size_t nc = d.contact_count() + d.wall_contact_count();
        if (nc > 0) {
            ++in_contact;
            touched = true;
        } else if (touched) {
            d.integrate(dt);  // the pass after the release carries its timing correction
            break;
        }
        d.integrate(dt);
    }
    return {normal_velocity() / vn0, static_cast<double>(in_contact) * dt};
}

}  // namespace

// omega_n dt = 0.005 and 0.01, each over eight impact phases (the initial gap shifted
// by fractions of v dt, so that the contact begins and ends at every position within
// a step). With the domain's contact-timing correction (DomainOptions::
// correct_contact_timing, on by default) the force jump at onset and release (the
// dashpot's c v) is charged for the part of the step the contact really lasted, and
// the restitution error is second order; without it (LAMMPS's scheme) it is first
// order and phase dependent, up to ~0.6 % at e = 0.1 and omega_n dt = 0.01 (reported).
TEST_CASE("normal impact: restitution and contact duration of the linear spring-dashpot", "[dem][impact]") {
    const double kn = 1e5, v = 0.5;
    constexpr int phases = 8;
    for (bool corrected : {true, false})
        for (double wdt : {0.005, 0.01})
            for (double e : {0.9, 0.5, 0.1}) {
                const double zeta = zeta_of(e);
                const LinearContact::params p{kn, kn, 0, zeta};
                DomainOptions o;
                o.correct_contact_timing = corrected;
                double worst_e[2] = {0, 0}, worst_t[2] = {0, 0};
                for (int ph = 0; ph < phases; ++ph) {
                    const double shift = static_cast<double>(ph) / phases;
                    {  // disc-disc
                        Domain<> d(p, o);
                        const double meff = disc_mass() / 2, wn = std::sqrt(kn / meff), dt = wdt / wn;
                        const double gap = 1e-4 + shift * v * dt;
                        d.add_disc(Vec2(-R - gap, 0), R, rho, Vec2(v, 0));
                        d.add_disc(Vec2(R + gap, 0), R, rho, Vec2(-v, 0));
                        const Impact im =
                            run_impact(d, dt, 2 * v, [&] { return d.velocity(1).x() - d.velocity(0).x(); });
                        const double tc = pi / (wn * std::sqrt(1 - zeta * zeta));
                        worst_e[0] = std::max(worst_e[0], rel(im.e, e));
                        worst_t[0] = std::max(worst_t[0], rel(im.duration, tc));
                    }
                    {  // disc-wall
                        Domain<> d(p, o);
                        const double wn = std::sqrt(kn / disc_mass()), dt = wdt / wn;
                        d.add_wall(Vec2(-1, 0), Vec2(1, 0));
                        d.add_disc(Vec2(0.001, R + 1e-4 + shift * v * dt), R, rho, Vec2(0, -v));
                        const Impact im = run_impact(d, dt, v, [&] { return d.velocity(0).y(); });
                        const double tc = pi / (wn * std::sqrt(1 - zeta * zeta));
                        worst_e[1] = std::max(worst_e[1], rel(im.e, e));
                        worst_t[1] = std::max(worst_t[1], rel(im.duration, tc));
                    }
                }
                const char* pairs[2] = {"disc-disc", "disc-wall"};
                for (int k = 0; k < 2; ++k) {
                    std::printf("[dem] %s e = %.2f, omega_n dt = %.3f, timing correction %s: worst over %d phases: "
                                "restitution error %.2e, duration error %.2e%s\n",
                                pairs[k], e, wdt, corrected ? "on" : "off", phases, worst_e[k], worst_t[k],
                                corrected ? "" : " (reported)");
                    if (corrected) {
                        CHECK(worst_e[k] < 0.005);
                        CHECK(worst_t[k] < 0.005);
                    }
                }
            }
}

TEST_CASE("oblique impact with friction in the gross-sliding regime matches the impulse solution", "[dem][impact]") {
    // stiff contacts (peak overlap 0.3 % of r), so that the torque arm is r as in the rigid theory
    const double kn = 1e8, mu = 0.1, v = 0.5;
    for (double e : {1.0, 0.9}) {
        for (double theta_deg : {45.0, 60.0}) {
            const double th = theta_deg * pi / 180;
            REQUIRE(std::tan(th) > 3 * mu * (1 + e));
            Domain<> d(LinearContact::params{kn, kn, mu, e < 1 ? zeta_of(e) : 0});
            d.add_wall(Vec2(-1, 0), Vec2(1, 0));
            const double vn = v * std::cos(th), vt = v * std::sin(th);
            d.add_disc(Vec2(0, R + 1e-4), R, rho, Vec2(vt, -vn));
            const double dt = 0.005 / std::sqrt(kn / disc_mass());
            (void)run_impact(d, dt, vn, [&] { return d.velocity(0).y(); });
            const double vt_exact = vt - mu * (1 + e) * vn;
            const double w_exact = -2 * mu * (1 + e) * vn / R;  // clockwise: rolls toward +x
            const double evt = rel(d.velocity(0).x(), vt_exact), ew = rel(d.spin(0), w_exact);
            std::printf("[dem] oblique e = %.2f theta = %.0f deg: v_t' %.6f vs %.6f (error %.2e), omega' %.5f vs %.5f "
                        "(error %.2e)\n",
                        e, theta_deg, d.velocity(0).x(), vt_exact, evt, d.spin(0), w_exact, ew);
            CHECK(evt < 0.01);
            CHECK(ew < 0.01);
        }
    }
}

TEST_CASE("oblique impact in the sticking regime approaches the rigid limit with stiff shear springs",
          "[dem][impact]") {
    const double kn = 1e6, mu = 0.5, v = 0.5;
    for (double ratio : {1000.0, 0.5})
        for (double theta_deg : {10.0, 20.0}) {
            const double th = theta_deg * pi / 180;
            REQUIRE(std::tan(th) < 3 * mu * 2);  // e = 1: sticking when tan theta < kappa mu (1 + e)
            Domain<> d(LinearContact::params{kn, ratio * kn, mu, 0});
            d.add_wall(Vec2(-1, 0), Vec2(1, 0));
            const double vn = v * std::cos(th), vt = v * std::sin(th);
            d.add_disc(Vec2(0, R + 1e-4), R, rho, Vec2(vt, -vn));
            const double dt = 0.02 / std::sqrt(3 * std::max(ratio, 1.0) * kn / disc_mass());
            (void)run_impact(d, dt, vn, [&] { return d.velocity(0).y(); });
            const double vt_exact = 2.0 / 3.0 * vt, w_exact = -vt_exact / R;
            const double evt = rel(d.velocity(0).x(), vt_exact), ew = rel(d.spin(0), w_exact);
            std::printf("[dem] sticking impact ks/kn = %g, theta = %.0f deg: v_t' %.6f vs %.6f (error %.2e), omega' "
                        "%.4f vs %.4f (error %.2e)%s\n",
                        ratio, theta_deg, d.velocity(0).x(), vt_exact, evt, d.spin(0), w_exact, ew,
                        ratio < 1000 ? " (the seed's ratio: micro-slip, reported)" : "");
            if (ratio >= 1000) {
                CHECK(evt < 0.02);
                CHECK(ew < 0.02);
            }
        }
}

TEST_CASE("disc rolling on an incline accelerates at (2/3) g sin beta", "[dem][incline]") {
    const double kn = 1e5, mu = 0.3, beta = 30 * pi / 180;
    REQUIRE(std::tan(beta) <= 3 * mu);
    DomainOptions o;
    o.gravity = Vec2(0, -g);
    Domain<> d(LinearContact::params{kn, kn, mu, 0.3}, o);
    const Vec2 down(std::cos(beta), -std::sin(beta)), up_n(std::sin(beta), std::cos(beta));
    d.add_wall(Vec2::Zero() - 0.2 * down, 10 * down);
    const double m = disc_mass(), delta = m * g * std::cos(beta) / kn;
    const Vec2 x0 = (R - delta) * up_n;
    d.add_disc(x0, R, rho);
    const double a = test::incline_acceleration(d, down);
    const double a_exact = 2.0 / 3.0 * g * std::sin(beta);
    CHECK((d.position(0) - x0).dot(up_n) < R);  // still on the wall
    std::printf("[dem] rolling disc: a = %.6f m/s^2 vs (2/3) g sin beta = %.6f (error %.2e)\n", a, a_exact,
                rel(a, a_exact));
    CHECK(rel(a, a_exact) < 0.01);
    // rolling without slip: the contact point (at r - overlap from the centre) is at rest
    CHECK(std::abs(d.velocity(0).dot(down) + d.spin(0) * (R - delta)) < 1e-3 * d.velocity(0).norm());
}

TEST_CASE("disc rolling down a chain of short walls keeps its shear spring at every vertex", "[dem][incline][chain]") {
    // the incline of the test above cut into 5 cm walls: the disc crosses about eight
    // shared vertices, where its contact passes from one wall to the next. The shear
    // force goes with it; were it reset, the disc would slip at each vertex.
    const double kn = 1e5, mu = 0.3, beta = 30 * pi / 180, piece = 0.05;
    DomainOptions o;
    o.gravity = Vec2(0, -g);
    Domain<> d(LinearContact::params{kn, kn, mu, 0.3}, o);
    const Vec2 down(std::cos(beta), -std::sin(beta)), up_n(std::sin(beta), std::cos(beta));
    for (int k = 0; k < 40; ++k) d.add_wall((k * piece - 0.2) * down, ((k + 1) * piece - 0.2) * down);
    const double m = disc_mass(), delta = m * g * std::cos(beta) / kn;
    const Vec2 x0 = (R - delta) * up_n;
    d.add_disc(x0, R, rho);
    const double a = test::incline_acceleration(d, down);
    const double a_exact = 2.0 / 3.0 * g * std::sin(beta);
    const double travelled = (d.position(0) - x0).dot(down);
    const double slip = std::abs(d.velocity(0).dot(down) + d.spin(0) * (R - delta)) / d.velocity(0).norm();
    std::printf("[dem] rolling disc over %.0f wall vertices: a = %.6f m/s^2 vs %.6f (error %.2e), slip %.2e of v\n",
                std::floor(travelled / piece), a, a_exact, rel(a, a_exact), slip);
    REQUIRE(travelled > 6 * piece);
    CHECK(rel(a, a_exact) < 0.01);
    CHECK(slip < 1e-3);
}

TEST_CASE("two-pebble clump on an incline: at rest while tan beta <= mu, sliding beyond", "[dem][incline][clump]") {
    const double kn = 1e5, mu = 0.5;
    const auto shape = dem::two_pebble_clump(R, 1.2 * R);
    auto place = [&](auto& d, double beta) {
        const Vec2 down(std::cos(beta), -std::sin(beta)), up_n(std::sin(beta), std::cos(beta));
        d.add_wall(-0.2 * down, 10 * down);
        const double m = rho * dem::union_properties(shape.pebbles).area;
        const double delta = 0.5 * m * g * std::cos(beta) / kn;
        const Vec2 x0 = (R - delta) * up_n;
        d.add_clump(shape, x0, -beta, rho);
        return std::pair{x0, down};
    };
    DomainOptions o;
    o.gravity = Vec2(0, -g);
    SECTION("at rest, tan beta = 0.9 mu") {
        const double beta = std::atan(0.9 * mu);
        Domain<LinearContact, LocalDamping> d(LinearContact::params{kn, kn, mu, 0.3}, o);
        const auto [x0, down] = place(d, beta);
        // a large disc flying far away makes the neighbour lists rebuild every few steps:
        // the sticking contacts keep their shear history across the rebuilds
        d.add_disc(Vec2(-1, 1), 10 * R, rho, Vec2(-3, 0));
        d.compute_forces();
        const double dt = 0.5 * d.options().safety * d.critical_dt();
        for (int k = 0; k < 2000; ++k) d.step(dt);  // start-up: the shear springs load (with some slip)
        const std::size_t builds = d.neighbour_builds();
        const double s1 = (d.position(0) - x0).dot(down);
        for (int k = 0; k < 2000; ++k) d.step(dt);
        const double s2 = (d.position(0) - x0).dot(down);
        std::printf("[dem] clump at rest (tan beta = 0.9 mu): start-up displacement %.3e m, then %.3e m over %.3g s, "
                    "speed %.3e m/s, wall contacts %zu\n",
                    s1, s2 - s1, 2000 * dt, d.velocity(0).norm(), d.wall_contact_count());
        std::printf("[dem] ... with %zu neighbour-list rebuilds in the second half\n", d.neighbour_builds() - builds);
        CHECK(d.wall_contact_count() == 2);
        CHECK(d.neighbour_builds() - builds > 100);
        CHECK(std::abs(s1) < 0.05 * R);
        CHECK(std::abs(s2 - s1) < 1e-9);
        CHECK(d.velocity(0).norm() < 1e-6);
    }
    SECTION("sliding, tan beta = 1.3 mu") {
        const double beta = std::atan(1.3 * mu);
        Domain<> d(LinearContact::params{kn, kn, mu, 0.3}, o);
        const auto [x0, down] = place(d, beta);
        const double a = test::incline_acceleration(d, down);
        const double a_exact = g * (std::sin(beta) - mu * std::cos(beta));
        CHECK(std::abs((d.position(0) - x0).dot(perp(down))) < R);
        std::printf("[dem] sliding clump: a = %.6f m/s^2 vs g (sin beta - mu cos beta) = %.6f (error %.2e)\n", a,
                    a_exact, rel(a, a_exact));
        CHECK(rel(a, a_exact) < 0.01);
    }
}

TEST_CASE("clump mass properties of overlapping discs against the lens formulas", "[dem][clump]") {
    const double r1 = 0.01, r2 = 0.007, dd = 0.012;
    const dem::Pebble p1{Vec2(0.3, -0.2), r1}, p2{Vec2(0.3 + dd, -0.2), r2};
    const dem::AreaProperties lens = dem::two_disc_properties(p1, p2);
    // classical lens area
    const double lens_area = r1 * r1 * std::acos((dd * dd + r1 * r1 - r2 * r2) / (2 * dd * r1)) +
                             r2 * r2 * std::acos((dd * dd + r2 * r2 - r1 * r1) / (2 * dd * r2)) -
                             0.5 * std::sqrt((-dd + r1 + r2) * (dd + r1 - r2) * (dd - r1 + r2) * (dd + r1 + r2));
    const double area = pi * (r1 * r1 + r2 * r2) - lens_area;
    const dem::Pebble both[2] = {p1, p2};
    const dem::AreaProperties arcs = dem::union_properties_by_arcs(both);
    const double e_area = rel(lens.area, area);
    const double e_arcs = std::max({rel(arcs.area, lens.area), rel(arcs.polar, lens.polar),
                                    (arcs.centroid - lens.centroid).norm() / r1});
    std::printf("[dem] two-disc clump: area error %.2e vs the classical lens; arc integration vs lens formulas %.2e\n",
                e_area, e_arcs);
    CHECK(e_area < 1e-10);
    CHECK(e_arcs < 1e-10);
    CHECK(std::abs(lens.centroid.y() + 0.2) < 1e-12);
    CHECK(lens.area < pi * (r1 * r1 + r2 * r2));  // not the sum of the pebbles

    // equal discs: the centroid is the midpoint; the domain's mass and inertia follow
    const auto shape = dem::two_pebble_clump(R, 1.2 * R);
    const dem::AreaProperties eq = dem::union_properties(shape.pebbles);
    CHECK(eq.centroid.norm() < 1e-15);
    DomainOptions o;
    o.thickness = 0.5;
    Domain<> d(LinearContact::params{1e5, 0, 0, 0}, o);
    d.add_clump(shape, Vec2(1, 2), 0.3, rho);
    CHECK(rel(d.mass(0), rho * 0.5 * eq.area) < 1e-14);
    CHECK(rel(d.inertia(0), rho * 0.5 * eq.polar) < 1e-14);
    CHECK((d.pebble_positions()[0] + d.pebble_positions()[1] - 2 * Vec2(1, 2)).norm() < 1e-14);

    // three pebbles in a chain, the outer two apart: union = sum - two lenses (exact)
    const dem::Pebble a{Vec2(0, 0), R}, b{Vec2(1.5 * R, 0), R}, c{Vec2(3.0 * R, 0.2 * R), R};
    const dem::Pebble ab[2] = {a, b}, bc[2] = {b, c}, abc[3] = {a, b, c};
    const dem::AreaProperties uab = dem::two_disc_properties(a, b), ubc = dem::two_disc_properties(b, c);
    const double disc = pi * R * R;
    const double A3 = uab.area + ubc.area - disc;
    const Vec2 S3 = uab.area * uab.centroid + ubc.area * ubc.centroid - disc * b.centre;
    const double J3 = (uab.polar + uab.area * uab.centroid.squaredNorm()) +
                      (ubc.polar + ubc.area * ubc.centroid.squaredNorm()) -
                      (disc * R * R / 2 + disc * b.centre.squaredNorm());
    const Vec2 c3 = S3 / A3;
    const dem::AreaProperties u3 = dem::union_properties(abc);
    const double e3 = std::max({rel(u3.area, A3), (u3.centroid - c3).norm() / R, rel(u3.polar, J3 - A3 * c3.squaredNorm())});
    std::printf("[dem] three-pebble chain: arc integration vs inclusion-exclusion of the lenses %.2e\n", e3);
    CHECK(e3 < 1e-10);
    (void)ab;
    (void)bc;
    // an equilateral three-pebble grain is smaller than three discs and larger than one
    const dem::AreaProperties tri = dem::union_properties(dem::three_pebble_clump(R, 1.2 * R).pebbles);
    CHECK(tri.area < 3 * disc);
    CHECK(tri.area > disc);
}

TEST_CASE("a disc on the shared vertex of two walls gets one contact and carries its weight", "[dem][walls]") {
    const double kn = 1e5;
    DomainOptions o;
    o.gravity = Vec2(0, -g);
    for (double x_off : {0.0, 0.3 * R, -0.2 * R}) {
        Domain<LinearContact, LocalDamping> d(LinearContact::params{kn, kn, 0.5, 0.3}, o);
        d.add_wall(Vec2(-1, 0), Vec2(0, 0));
        d.add_wall(Vec2(0, 0), Vec2(1, 0));
        d.add_disc(Vec2(x_off, R - disc_mass() * g / kn), R, rho);
        d.compute_forces();
        const double dt = 0.5 * d.options().safety * d.critical_dt();
        for (int k = 0; k < 2000; ++k) d.step(dt);
        d.compute_forces();
        Vec2 load = Vec2::Zero();
        std::size_t n = 0;
        for (std::size_t w = 0; w < 2; ++w)
            for (const WallContact& c : d.wall_contacts(w)) {
                load += c.force;
                ++n;
            }
        const double W = disc_mass() * g;
        std::printf("[dem] shared vertex, offset %.2g r: %zu contact(s), load error %.2e of the weight\n", x_off / R, n,
                    (load - Vec2(0, -W)).norm() / W);
        CHECK(n == 1);
        CHECK(d.wall_contact_count() == 1);
        CHECK((load - Vec2(0, -W)).norm() < 1e-6 * W);
    }
    // a disc resting on the apex of a roof (convex vertex) also gets one contact
    Domain<> d(LinearContact::params{kn, kn, 0.5, 0.3}, o);
    d.add_wall(Vec2(-1, -0.5), Vec2(0, 0));
    d.add_wall(Vec2(0, 0), Vec2(1, -0.5));
    d.add_disc(Vec2(0, R - 1e-5), R, rho);
    d.compute_forces();
    CHECK(d.wall_contact_count() == 1);
}

namespace {

// A dense elastic assembly: discs (radii in [0.9, 1] R) on a square lattice of spacing
// 2.02 R in a walled box, random velocities and spins, no gravity.
template <class D>
void fill_box(D& d, int nx, int ny, unsigned seed, double speed, bool walls = true) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1), ur(0.9, 1.0);
    const double s = 2.02 * R;
    if (walls) {
        const Vec2 a(0, 0), b(nx * s, 0), c(nx * s, ny * s), e(0, ny * s);
        d.add_wall(a, b);
        d.add_wall(b, c);
        d.add_wall(c, e);
        d.add_wall(e, a);
    }
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            const Vec2 x((i + 0.5) * s, (j + 0.5) * s);
            d.add_disc(x, ur(rng) * R, rho, speed * Vec2(u(rng), u(rng)), speed / R * u(rng));
        }
}

struct EnergyRun {
    double max_dev = 0, drift = 0, dt = 0, crit = 1e300;
    std::size_t contacts = 0;
};

// Speeds of 0.05 m/s give peak overlaps near 1 % of r. The energy error of the
// leapfrog comes from the contact onsets and ends (the force switches within a step):
// O((omega dt)^2) per collision, a random walk over the run; fac = dt omega_pair / 2.
EnergyRun elastic_energy_run(long steps, double fac, bool check = true) {
    DomainOptions o;
    o.check_stable_step = check;
    Domain<> d(LinearContact::params{1e5, 5e4, 0, 0}, o);
    fill_box(d, 20, 10, 7, 0.05);
    d.compute_forces();
    const double m = disc_mass(0.9 * R);  // the lightest disc; a pair of them has omega^2 = 2 kn / m
    EnergyRun r;
    r.dt = fac * 2 / std::sqrt(2 * 1e5 / m);
    const test::EnergyTrace t = test::energy_trace(d, r.dt, steps, [&] {
        r.contacts = std::max(r.contacts, d.contact_count() + d.wall_contact_count());
        r.crit = std::min(r.crit, d.critical_dt());
    });
    r.max_dev = t.max_dev;
    r.drift = t.drift;
    return r;
}

}  // namespace

TEST_CASE("each wall follows its own contact law: stiffness and friction per wall, kept across save and restore",
          "[dem][walls]") {
    // two discs pressed by delta into two walls; wall 0 uses law 0 (smooth), wall 1 law 1 (4x stiffer, mu 0.5)
    const double delta = 1e-4, kn = 1e5;
    Domain<> d(LinearContact::params{kn, kn, 0.5, 0});
    d.set_wall_contact_params(LinearContact::params{kn, kn, 0, 0});
    const std::size_t rough = d.add_wall_law(LinearContact::params{4 * kn, 4 * kn, 0.5, 0});
    CHECK(rough == 1);
    CHECK(d.wall_law_count() == 2);
    const std::size_t w0 = d.add_wall(Vec2(-1, 0), Vec2(-0.1, 0));
    const std::size_t w1 = d.add_wall(Vec2(0.1, 0), Vec2(1, 0), rough);
    d.add_disc(Vec2(-0.5, R - delta), R, rho);
    d.add_disc(Vec2(0.5, R - delta), R, rho);
    d.compute_forces();
    REQUIRE(d.wall_contacts(w0).size() == 1);
    REQUIRE(d.wall_contacts(w1).size() == 1);
    CHECK(std::abs(-d.wall_contacts(w0)[0].force.y() - kn * delta) <= 1e-12 * kn * delta);
    CHECK(std::abs(-d.wall_contacts(w1)[0].force.y() - 4 * kn * delta) <= 1e-12 * kn * delta);
    // both walls slide by 1e-5 m under their discs: shear ks dx on the rough wall (below mu Fn), none on the smooth
    const Vec2 dx(1e-5, 0);
    for (const std::size_t w : {w0, w1}) d.set_wall(w, {d.wall(w).a + dx, d.wall(w).b + dx, Vec2::Zero(), Vec2::Zero()});
    d.compute_forces();
    const double f0 = d.wall_contacts(w0)[0].force.x(), f1 = d.wall_contacts(w1)[0].force.x();
    std::printf("[dem][walls] per-wall laws: normal %.6g N and %.6g N, shear %.3g N (smooth) and %.6g N (rough)\n",
                -d.wall_contacts(w0)[0].force.y(), -d.wall_contacts(w1)[0].force.y(), f0, f1);
    CHECK(std::abs(f0) <= 1e-12);
    CHECK(std::abs(std::abs(f1) - 4 * kn * dx.x()) <= 1e-9 * 4 * kn * dx.x());
    // the stable step sees the stiffer law: the same bodies on two law-0 walls allow a longer step
    Domain<> soft(d);
    soft.set_wall_law(w1, 0);
    soft.compute_forces();
    CHECK(soft.critical_dt() > d.critical_dt());
    // save and restore keep the laws and each wall's index
    const std::filesystem::path path = test::out_dir("dem_walls") / "wall_laws.state";
    d.save(path);
    Domain<> back(LinearContact::params{kn, kn, 0.5, 0});
    back.restore(path);
    CHECK(back.wall_law_count() == 2);
    CHECK(back.wall_law(w1) == rough);
    CHECK(back.wall_contact_params(rough).kn == 4 * kn);
    CHECK(back.wall_contact_params(0).mu == 0);
    // bad indices are named
    REQUIRE_THROWS_WITH(d.add_wall(Vec2(0, 1), Vec2(1, 1), 2), Catch::Contains("add_wall law"));
    REQUIRE_THROWS_WITH(d.set_wall_law(w0, 7), Catch::Contains("set_wall_law law"));
    REQUIRE_THROWS_WITH(d.set_wall_law(9, 0), Catch::Contains("set_wall_law wall"));
    REQUIRE_THROWS_AS(d.add_wall_law(LinearContact::params{-1, kn, 0.5, 0}), input_error);
}

TEST_CASE("elastic assembly without friction or damping conserves energy", "[dem][energy]") {
    const long steps = 1000;
    const EnergyRun r = elastic_energy_run(steps, 0.03);
    std::printf("[dem] elastic box, 200 discs, %ld steps at dt = %.3g s (%.3f x critical_dt): max |E/E0 - 1| = %.2e, "
                "drift %.2e, up to %zu contacts\n",
                steps, r.dt, r.dt / r.crit, r.max_dev, r.drift, r.contacts);
    CHECK(r.contacts > 15);
    CHECK(r.max_dev < 1e-3);
    // a gas of colliding discs at the default safety factor (x the smallest critical_dt of the run above):
    // reported, not gated (every contact onset within a step costs O((omega dt)^2); the dense assembly of
    // test_dem_verify.cpp is the gated case)
    const EnergyRun q = elastic_energy_run(200, DomainOptions{}.safety * r.crit / r.dt * 0.03, false);
    std::printf("[dem] elastic box at dt = %.3g s (%.2f x critical_dt): max |E/E0 - 1| = %.2e over 200 steps\n", q.dt,
                q.dt / r.crit, q.max_dev);
}

TEST_CASE("elastic assembly conserves energy over 1e5 steps", "[dem][energy][slow]") {
    const long steps = 100000;
    const EnergyRun r = elastic_energy_run(steps, 0.03);
    std::printf("[dem] elastic box, 200 discs, %ld steps at dt = %.3g s: max |E/E0 - 1| = %.2e, drift %.2e\n", steps,
                r.dt, r.max_dev, r.drift);
    CHECK(r.max_dev < 1e-3);
    CHECK(std::abs(r.drift) < 1e-3);
}

TEST_CASE("free collisions of discs and clumps conserve linear and angular momentum to round-off",
          "[dem][momentum]") {
    Domain<> d(LinearContact::params{1e5, 5e4, 0.5, 0.3});
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int j = 0; j < 8; ++j)
        for (int i = 0; i < 8; ++i) {
            const Vec2 x((i - 3.5) * 2.4 * R, (j - 3.5) * 2.4 * R);
            const Vec2 v = -2.0 * x + 0.2 * Vec2(u(rng), u(rng));  // converging: many collisions
            if ((i + j) % 5 == 0)
                d.add_clump(dem::two_pebble_clump(0.6 * R, 0.6 * R), x, u(rng), rho, v, 5 * u(rng));
            else
                d.add_disc(x, R * (0.9 + 0.1 * u(rng)), rho, v, 5 * u(rng));
        }
    d.compute_forces();
    const double dt = 0.5 * d.options().safety * d.critical_dt();
    const Vec2 p0 = d.momentum();
    const double l0 = d.angular_momentum();
    double pscale = 0, lscale = 0;
    for (std::size_t b = 0; b < d.body_count(); ++b) {
        pscale += d.mass(b) * d.velocity(b).norm();
        lscale += std::abs(d.mass(b) * cross(d.position(b), d.velocity(b))) + std::abs(d.inertia(b) * d.spin(b));
    }
    std::size_t peak = 0;
    for (int k = 0; k < 1500; ++k) {
        d.step(dt);
        peak = std::max(peak, d.contact_count());
    }
    const double ep = (d.momentum() - p0).norm() / pscale, el = std::abs(d.angular_momentum() - l0) / lscale;
    std::printf("[dem] free collisions (64 bodies, up to %zu contacts): momentum error %.2e, angular momentum error "
                "%.2e (relative to sum |m v|, sum |L_b|)\n",
                peak, ep, el);
    CHECK(peak > 20);
    CHECK(ep < 1e-13);
    CHECK(el < 1e-13);
}

namespace {
// A row of five discs on a floor between two side walls, slightly pre-compressed,
// under gravity, with small initial velocities.
Domain<> row(bool check) {
    DomainOptions o;
    o.gravity = Vec2(0, -g);
    o.check_stable_step = check;
    Domain<> d(LinearContact::params{1e5, 1e5, 0.5, 0}, o);
    const int n = 5;
    const double pre = 1e-4, width = n * (2 * R - pre);
    d.add_wall(Vec2(-1, 0), Vec2(1, 0));
    d.add_wall(Vec2(0, 0), Vec2(0, 1));
    d.add_wall(Vec2(width + pre, 0), Vec2(width + pre, 1));
    const double delta = disc_mass() * g / 1e5;
    for (int i = 0; i < n; ++i)
        d.add_disc(Vec2(R - pre + i * (2 * R - pre), R - delta), R, rho,
                   1e-3 * Vec2((i * 7) % 3 - 1, (i * 5) % 3 - 1));
    return d;
}
// true when the run at dt goes unstable within `steps` steps
// (a speed of 0.1 m/s is four times what the released pre-compression gives at a stable step)
bool unstable_at(double dt, int steps) {
    Domain<> d = row(false);
    try {
        for (int k = 0; k < steps; ++k) {
            d.step(dt);
            for (std::size_t b = 0; b < d.body_count(); ++b)
                if (d.velocity(b).norm() > 0.1) return true;
        }
    } catch (const instability_error&) {
        return true;
    }
    return false;
}
}  // namespace

TEST_CASE("a step above the stable one is refused; a run beyond the measured limit stops with a message",
          "[dem][stability]") {
    Domain<> d = row(true);
    d.compute_forces();
    const double crit = d.critical_dt();
    REQUIRE(std::isfinite(crit));
    d.integrate(d.options().safety * crit);  // at the limit: accepted
    d.compute_forces();
    const double over = 1.01 * d.options().safety * d.critical_dt();
    REQUIRE_THROWS_AS(d.integrate(over), input_error);
    REQUIRE_THROWS_WITH(d.integrate(over), Catch::Contains("dt = ") && Catch::Contains("critical_dt"));

    // the measured threshold: scan dt upward in steps of 10 % of the estimate, then bisect
    double lo = 1, hi = 1;
    while (hi < 4 && !unstable_at(hi * crit, 1500)) {
        lo = hi;
        hi += 0.1;
    }
    for (int i = 0; i < 4 && lo < hi; ++i) {
        const double mid = 0.5 * (lo + hi);
        (unstable_at(mid * crit, 1500) ? hi : lo) = mid;
    }
    const double f = hi;
    std::printf("[dem] row of 5 discs: critical_dt estimate %.4g s, measured instability at %.4g s (ratio %.2f)\n",
                crit, f * crit, f);
    CHECK(f > 1);   // the estimate is conservative
    CHECK(f <= 2);  // and within a factor 2
    Domain<> u = row(false);
    bool stopped = false;
    try {
        for (int k = 0; k < 100000; ++k) u.step(3 * f * crit);
    } catch (const instability_error& e) {
        stopped = true;
        const std::string msg = e.what();
        std::printf("[dem] at 3x the measured limit: %s\n", msg.c_str());
        CHECK(msg.find("body") != std::string::npos);
    }
    CHECK(stopped);
}

TEST_CASE("the first disc that moves too far or turns non-finite in a step is the one named", "[dem][stability]") {
    // a row of free discs, far apart: the step is refused for the disc the test spoils,
    // on one thread and on the threads of the run
    const auto row = [] {
        Domain<> d(LinearContact::params{1e5, 1e5, 0.5, 0});
        for (int k = 0; k < 3000; ++k) d.add_disc(Vec2(10 * R * k, 0), R, rho);
        d.compute_forces();
        return d;
    };
    const double dt = 1e-4;
    {
        Domain<> d = row();
        d.step(dt);
        d.set_velocity(2345, Vec2(2 * R / dt, 0));  // two radii in one step
        d.set_velocity(2900, Vec2(3 * R / dt, 0));
        CHECK_THROWS_WITH(d.step(dt), Catch::Contains("body 2345 moved") && Catch::Contains("more than its radius"));
    }
    {
        Domain<> d = row();
        d.step(dt);
        // a finite velocity whose sum with the others overflows (a non-finite spin is
        // refused where it is set)
        d.set_velocity(1777, Vec2(1.7e308, 1.7e308));
        CHECK_THROWS_WITH(d.step(dt), Catch::Contains("body 1777 has a non-finite state"));
    }
}

TEST_CASE("the update in place holds every disc to its own radius; its kept bounds follow the bodies",
          "[dem][stability]") {
    // free discs far apart (no contacts, no gravity), radii R and 10 R: the common update
    // first tries a test against the smallest radius and the largest 1/m, kept from the
    // bodies; a large disc faster than that is left to the full test, which passes it
    const double dt = 1e-4;
    Domain<> d(LinearContact::params{1e5, 1e5, 0.5, 0});
    for (int k = 0; k < 3000; ++k) d.add_disc(Vec2(100 * R * k, 0), k % 2 == 0 ? 10 * R : R, rho);
    d.compute_forces();
    d.step(dt);
    d.step(dt);  // the bounds and the extent known
    d.set_velocity(1000, Vec2(3 * R / dt, 0));  // 3 small radii a step, 0.3 of its own
    const double x0 = d.position(1000).x();
    REQUIRE_NOTHROW(d.step(dt));
    CHECK(d.position(1000).x() == Approx(x0 + 3 * R).epsilon(1e-12));
    REQUIRE_NOTHROW(d.step(dt));
    CHECK(d.position(1000).x() == Approx(x0 + 6 * R).epsilon(1e-12));
    CHECK(d.velocity(1000).x() == 3 * R / dt);  // no force: the velocity as set, bit for bit
    // a disc smaller than any before, added after the bounds were taken and sent two of
    // its radii in a step, is refused: the bounds are taken again with the bodies
    d.set_velocity(1000, Vec2::Zero());
    const std::size_t b = d.add_disc(Vec2(-100 * R, 0), 0.1 * R, rho);
    d.step(dt);
    d.step(dt);
    d.set_velocity(b, Vec2(0.2 * R / dt, 0));
    const Vec2 xb = d.position(b);
    CHECK_THROWS_WITH(d.step(dt), Catch::Contains("body 3000 moved") && Catch::Contains("more than its radius"));
    CHECK(d.position(b) == xb);
    // at 0.9 of its radius it moves
    d.set_velocity(b, Vec2(0.09 * R / dt, 0));
    REQUIRE_NOTHROW(d.step(dt));
    CHECK(d.position(b).x() == Approx(xb.x() + 0.09 * R).epsilon(1e-12));
}

TEST_CASE("a disc that goes through a wall is reported as tunnelling", "[dem][stability]") {
    Domain<> d(LinearContact::params{1.0, 0, 0, 0});  // far too soft to stop the disc
    d.add_wall(Vec2(-1, 0), Vec2(1, 0));
    d.add_disc(Vec2(0, R + 1e-4), R, rho, Vec2(0, -1));
    const double dt = 0.05 * R;  // 0.5 mm per step at 1 m/s
    bool stopped = false;
    try {
        for (int k = 0; k < 100; ++k) d.step(dt);
    } catch (const instability_error& e) {
        stopped = true;
        const std::string msg = e.what();
        CHECK(msg.find("tunnelling") != std::string::npos);
        CHECK(msg.find("body 0") != std::string::npos);
        CHECK(msg.find("wall 0") != std::string::npos);
    }
    CHECK(stopped);
}

TEST_CASE("a packing on an interface wall driven by spring nodes settles with the interface load equal to its weight",
          "[dem][coupled]") {
    using dfcouple::testing::SpringNodes;
    DomainOptions o;
    o.gravity = Vec2(0, -g);
    const double kn = 1e5;
    Domain<LinearContact, LocalDamping> dem(LinearContact::params{kn, kn, 0.5, 0.2}, o);
    SpringNodes fdm;
    const double L = 0.1;
    fdm.add_node(Vec2(-L, 0), 5, Vec2(1e6, 1e6));
    fdm.add_node(Vec2(L, 0), 5, Vec2(1e6, 1e6));
    fdm.set_local_damping(0.8);
    dem.add_wall(Vec2(-L, 0), Vec2(L, 0));
    // four two-pebble clumps end to end (they cannot roll), three discs in the hollows between them
    double weight = 0;
    const auto shape = dem::two_pebble_clump(R, 1.2 * R);
    const double pitch = 3.3 * R, hollow = std::sqrt(4 * R * R - 1.05 * 1.05 * R * R);
    // dropped from 0.3 r above the wall, so that the packing has to settle
    const double lift = 0.3 * R;
    for (int i = 0; i < 4; ++i)
        weight += dem.mass(dem.add_clump(shape, Vec2((i - 1.5) * pitch, R + lift), 0, rho)) * g;
    for (int i = 0; i < 3; ++i)
        weight += dem.mass(dem.add_disc(Vec2((i - 1.0) * pitch, R + hollow + lift), R, rho)) * g;
    EdgeWallInterface<> iface;
    iface.add(0, 1, 0);
    Coupler cpl(dem, fdm, iface);
    dem.compute_forces();
    // below the coupled window and the DEM's own guard (safety x critical_dt, which the
    // contacts formed on landing lower)
    const double dt = 0.6 * dem.options().safety * cpl.stable_step().window;
    double err = 1, worst = 0;
    int k = 0;
    for (; k < 40000; ++k) {
        cpl.step(dt);
        const Vec2 load = cpl.last_exchange().continuum_impulse / dt;
        err = (load - Vec2(0, -weight)).norm() / weight;
        worst = std::max(worst, err);
        if (k > 1000 && err < 1e-7) break;
    }
    std::printf("[dem] coupled packing (4 clumps, 3 discs) on a spring-node wall: interface load error %.2e of the weight after "
                "%d coupled steps (dt = %.3g s; largest error on the way %.3g)\n",
                err, k, dt, worst);
    CHECK(worst >= 1);  // free fall first (no load), then the impact
    CHECK(err < 1e-6);
    CHECK(dem.wall_contact_count() == 8);
    CHECK(dem.contact_count() == 6);
    CHECK(dem.position(5).y() > 2.5 * R);  // the discs stay in the hollows
}

TEST_CASE("per-entity stiffnesses combine in series; wall contacts take their own parameters", "[dem][stiffness]") {
    // seed Table 1: balls kn = 0.42e7, ks = 0.21e7 N/m; walls 1e7 N/m
    const dem::SeriesContactParams sp = dem::pfc_series_params({0.42e7, 0.21e7}, {1e7, 1e7}, 0.5);
    CHECK(sp.particle.kn == Approx(0.21e7).epsilon(1e-14));
    CHECK(sp.particle.ks == Approx(0.105e7).epsilon(1e-14));
    CHECK(sp.wall.kn == Approx(0.42e7 * 1e7 / 1.42e7).epsilon(1e-14));
    CHECK(sp.wall.ks == Approx(0.21e7 * 1e7 / 1.21e7).epsilon(1e-14));
    REQUIRE_THROWS_AS(dem::pfc_series_params({-1, 0}, {1e7, 1e7}, 0.5), input_error);

    DomainOptions o;
    o.gravity = Vec2(0, -g);
    Domain<LinearContact, LocalDamping> d(sp.particle, o);
    d.set_wall_contact_params(sp.wall);
    d.add_wall(Vec2(-1, 0), Vec2(1, 0));
    d.add_disc(Vec2(0, R), R, rho);
    d.add_disc(Vec2(0, 3 * R), R, rho);
    d.compute_forces();
    const double dt = 0.5 * d.options().safety * d.critical_dt();
    for (int k = 0; k < 3000; ++k) d.step(dt);
    d.compute_forces();
    const double W = disc_mass() * g;
    const double wall_overlap = R - d.position(0).y(), pair_overlap = 2 * R - (d.position(1).y() - d.position(0).y());
    CHECK(rel(wall_overlap, 2 * W / sp.wall.kn) < 1e-6);
    CHECK(rel(pair_overlap, W / sp.particle.kn) < 1e-6);
    CHECK(d.wall_stiffness(0) == Approx(sp.wall.kn));
}

namespace {
// The contact policy of docs/dem.md ("Writing a contact policy"), compiled here.
struct NormalOnly {  // frictionless linear spring
    struct params {
        double kn = 0;
    };
    struct state {};
    static void validate(const params& p) { dfcouple::require_positive("NormalOnly.kn", p.kn); }
    static double normal_stiffness(const params& p, const dfcouple::ContactKinematics&) noexcept { return p.kn; }
    static double shear_stiffness(const params&, const dfcouple::ContactKinematics&) noexcept { return 0; }
    static dfcouple::ContactForce force(const params& p, state&, const dfcouple::ContactKinematics& k) noexcept {
        dfcouple::ContactForce f;
        f.normal = p.kn * k.overlap;
        f.force = f.normal * k.normal;
        return f;
    }
};
static_assert(ContactModel<NormalOnly>);
static_assert(DiscreteDomain<Domain<NormalOnly>>);
}  // namespace

TEST_CASE("a user's contact policy plugs into the domain", "[dem][policy]") {
    Domain<NormalOnly> d({1e5});
    d.add_disc(Vec2(-R - 1e-4, 0), R, rho, Vec2(0.5, 0));
    d.add_disc(Vec2(R + 1e-4, 0), R, rho, Vec2(-0.5, 0));
    const double dt = 0.005 / std::sqrt(1e5 / (disc_mass() / 2));
    const Impact im = run_impact(d, dt, 1.0, [&] { return d.velocity(1).x() - d.velocity(0).x(); });
    CHECK(std::abs(im.e - 1) < 1e-3);  // elastic
    CHECK(d.strain_energy() == 0);     // the law has no energy(): reported as 0
    REQUIRE_THROWS_AS(Domain<NormalOnly>({-1.0}), input_error);
}

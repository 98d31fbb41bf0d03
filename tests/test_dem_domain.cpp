// dem::Domain's further capabilities (include/dfcouple/dem/): the contact visitor,
// bonds that carry tension, the stress servo, energy accounts and diagnostics, VTK
// output and save/restore, OpenMP thread counts, the neighbour search. Tags
// [dem][visitor|bonds|servo|diagnostics|output|state|threads|sort|neighbours]; the
// energy balances are in test_dem_energy.cpp, the pair passes against each other
// ([dem][paths]) in test_dem_paths.cpp.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/dem/domain.hpp"
#include "dfcouple/dem/output.hpp"
#include "dfcouple/dem/servo.hpp"
#include "dfcouple/dem/viscous_hooke.hpp"
#include "fixtures.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

using namespace dfcouple;
using dem::BondParams;
using dem::ContactInfo;
using dem::ContactKind;
using dem::Domain;
using dem::DomainOptions;
using dem::LocalDamping;

namespace {

constexpr double pi = std::numbers::pi;
using test::add_box;
using test::add_lattice;
using test::out_dir;
using test::rel;

}  // namespace

// ------------------------------------------------------------------------------------
TEST_CASE("contact visitor: sides, point, normal, force and overlap of the last pass", "[dem][visitor]") {
    LinearContact::params lp{1e6, 5e5, 0.5, 0};
    Domain<> d(lp);
    const double r = 0.01;
    d.add_disc(Vec2(0, 0.0099), r, 2600);            // on the wall below (overlap 1e-4)
    d.add_disc(Vec2(0.0199, 0.0099), r, 2600);       // touches disc 0 (overlap 1e-4)
    d.add_disc(Vec2(0.2, 0.5), r, 2600);             // alone
    d.add_wall(Vec2(-1, 0), Vec2(1, 0));
    d.set_velocity(1, Vec2(0, 0.01));
    d.compute_forces();
    d.integrate(1e-6);
    d.compute_forces();  // a shear increment on the pair
    std::size_t npp = 0, npw = 0;
    double worst = 0;
    Vec2 sum_on_body1 = Vec2::Zero();
    d.for_each_contact([&](const ContactInfo& c) {
        CHECK(std::abs(c.normal.norm() - 1) < 1e-14);
        CHECK((c.force - (c.normal_force * c.normal + c.shear_force * perp(c.normal))).norm() < 1e-12);
        CHECK(!c.bonded);
        CHECK(c.overlap > 0);
        if (c.kind == ContactKind::pebble_pebble) {
            ++npp;
            CHECK(c.pebble1 == 0);
            CHECK(c.side2 == 1);
            CHECK(c.body2 == 1);
            const Vec2 n = (d.position(1) - d.position(0)).normalized();
            worst = std::max(worst, (c.normal - n).norm());
            worst = std::max(worst, std::abs(c.overlap - (2 * r - (d.position(1) - d.position(0)).norm())));
            worst = std::max(worst, (c.point - 0.5 * (d.position(0) + d.position(1))).norm());
            CHECK(std::abs(c.normal_force - 1e6 * c.overlap) < 1e-9);
            CHECK(std::abs(c.shear_force) > 0);
            sum_on_body1 += c.force;
        } else {
            ++npw;
            CHECK(c.side2 == 0);
            CHECK(c.body2 == ContactInfo::no_body);
            CHECK(std::abs(c.point.y()) < 1e-15);
            worst = std::max(worst, (c.normal - Vec2(0, -1)).norm());
            // the wall records the same F^[C]
            REQUIRE(d.wall_contacts(0).size() >= 1);
            bool found = false;
            for (const auto& wc : d.wall_contacts(0))
                if ((wc.force - c.force).norm() < 1e-12 * c.force.norm()) found = true;
            CHECK(found);
            if (c.pebble1 == 1) sum_on_body1 -= c.force;
        }
    });
    CHECK(npp == 1);
    CHECK(npw == 2);
    // body 1 receives +F^[C] of the pair and -F^[C] of its wall contact, plus gravity (none)
    const double fr = (sum_on_body1 - d.force(1)).norm() / d.force(1).norm();
    std::printf("[dem][visitor] geometry error %.2e m, body force reassembled from the contacts rel. error %.2e\n",
                worst, fr);
    CHECK(worst < 1e-12);
    CHECK(fr < 1e-12);
}

// ------------------------------------------------------------------------------------
// Bonds. Heavy discs driven kinematically (velocities reset every step) so that the
// imposed relative motion is nearly exact; forces are read off the bodies.
namespace {
struct Driven {
    double R = 0.01, rho = 1e9, dt = 1e-3;
};
}  // namespace

TEST_CASE("bonds carry tension at any gap and break at the tensile strength", "[dem][bonds]") {
    const Driven s;
    const LinearContact::params lp{1e6, 5e5, 0.5, 0};
    const double strength = 40;  // N: reached at a gap of 4e-5 m
    const double v = 1e-5;       // m/s: kn v dt = 1e-2 N per step, 2.5e-4 of the strength
    Domain<> d(lp);
    d.add_disc(Vec2(0, 0), s.R, s.rho);
    d.add_disc(Vec2(2 * s.R - 1e-6, 0), s.R, s.rho);
    const std::size_t nb = d.bond_touching(BondParams{strength, 1e3, 0, 0});
    REQUIRE(nb == 1);
    double peak = 0, gap_at_peak = 0;
    int k = 0;
    for (; k < 20000 && d.bond_count() == 1; ++k) {
        d.set_velocity(0, Vec2::Zero());
        d.set_velocity(1, Vec2(v, 0));
        d.set_spin(0, 0);
        d.set_spin(1, 0);
        d.step(s.dt);
        if (d.bond_count() == 1) {
            const double t = -d.force(1).x();
            if (t > peak) {
                peak = t;
                gap_at_peak = d.bonds()[0].gap;
            }
        }
    }
    REQUIRE(d.bond_count() == 0);
    CHECK(d.broken_bonds_tension() == 1);
    CHECK(d.broken_bonds_shear() == 0);
    // after breaking no force is carried at a gap
    d.step(s.dt);
    CHECK(d.force(1).norm() == 0);
    CHECK(d.contact_count() == 0);
    std::printf("[dem][bonds] tension: peak %.6f N at gap %.3e m vs strength %.1f N (rel. error %.2e), broke at step %d\n",
                peak, gap_at_peak, strength, rel(peak, strength), k);
    CHECK(gap_at_peak > 3.9e-5);
    CHECK(peak <= strength);
    CHECK(rel(peak, strength) < 0.01);
}

TEST_CASE("a bonded pair sheared breaks at the shear strength, then slides as the law", "[dem][bonds]") {
    const Driven s;
    const LinearContact::params lp{1e6, 5e5, 0.5, 0};
    const double strength = 30, delta = 1e-5, vt = 1e-5;
    Domain<> d(lp);
    d.add_disc(Vec2(0, 0), s.R, s.rho);
    d.add_disc(Vec2(2 * s.R - delta, 0), s.R, s.rho);
    d.bond(0, 1, BondParams{1e3, strength, 0, 0});
    REQUIRE(d.bond_count() == 1);
    double peak = 0, last = 0;
    for (int k = 0; k < 12000; ++k) {
        test::shear_step(d, vt, s.dt);
        const Vec2 n = (d.position(1) - d.position(0)).normalized();
        last = std::abs(cross(n, d.force(1)));
        if (d.bond_count() == 1) peak = std::max(peak, last);
    }
    const double coulomb = 0.5 * lp.kn * (2 * s.R - (d.position(1) - d.position(0)).norm());
    std::printf("[dem][bonds] shear: peak %.6f N vs strength %.1f N (rel. error %.2e); after breaking %.5f N vs "
                "mu F_n = %.5f N\n",
                peak, strength, rel(peak, strength), last, coulomb);
    CHECK(d.broken_bonds_shear() == 1);
    CHECK(peak <= strength);
    CHECK(rel(peak, strength) < 0.01);
    CHECK(rel(last, coulomb) < 1e-4);
}

TEST_CASE("a bonded cluster crushed between two walls breaks bonds; a contact formed later is unbonded",
          "[dem][bonds]") {
    const LinearContact::params lp{1e6, 5e5, 0.5, 0.05};
    const double r = 0.01, rho = 2600;
    Domain<LinearContact, LocalDamping> d(lp, {}, {0.7});
    // a hexagonal cluster: a centre disc and six around it, touching
    const Vec2 c0(0, 0.03);
    d.add_disc(c0, r, rho);
    for (int k = 0; k < 6; ++k) d.add_disc(c0 + 2 * r * Vec2(std::cos(k * pi / 3), std::sin(k * pi / 3)), r, rho);
    // a free disc beside the cluster, pushed in later by the side wall
    d.add_disc(Vec2(0.05, 0.03), r, rho);
    d.add_wall(Vec2(-0.1, 0.03 - 2 * r * std::sin(pi / 3) - r), Vec2(0.1, 0.03 - 2 * r * std::sin(pi / 3) - r));  // below
    const double ytop0 = 0.03 + 2 * r * std::sin(pi / 3) + r;
    d.add_wall(Vec2(0.1, ytop0), Vec2(-0.1, ytop0));  // above
    const std::size_t nb0 = d.bond_touching(BondParams{20, 20, 0, 0}, 1e-9,
                                            [](std::size_t a, std::size_t b) { return a < 7 && b < 7; });
    REQUIRE(nb0 == 12);  // 6 spokes + 6 ring
    const double dt = 2e-5, vwall = 0.05;
    std::size_t max_bonds = d.bond_count();
    bool new_contact_checked = false;
    double ytop = ytop0;
    for (int k = 0; k < 6000; ++k) {
        d.compute_forces();
        max_bonds = std::max(max_bonds, d.bond_count());
        d.for_each_contact([&](const ContactInfo& c) {
            if (c.kind == ContactKind::pebble_pebble && (c.body1 == 7 || c.body2 == 7)) {
                CHECK(!c.bonded);
                new_contact_checked = true;
            }
        });
        if (ytop > 0.03 + r) {  // the top wall comes down: crushing
            ytop -= vwall * dt;
            d.set_wall(1, {Vec2(0.1, ytop), Vec2(-0.1, ytop), Vec2(0, -vwall), Vec2(0, -vwall)});
        } else {
            d.set_wall(1, {Vec2(0.1, ytop), Vec2(-0.1, ytop), Vec2::Zero(), Vec2::Zero()});
        }
        d.set_velocity(7, Vec2(-0.2, 0));  // the free disc is driven into the cluster
        d.integrate(dt);
    }
    std::printf("[dem][bonds] cluster crushed: %zu of 12 bonds broken (%zu in tension, %zu in shear), %zu intact; "
                "the free disc made %s unbonded contact\n",
                d.broken_bond_count(), d.broken_bonds_tension(), d.broken_bonds_shear(), d.bond_count(),
                new_contact_checked ? "an" : "NO");
    CHECK(max_bonds == 12);
    CHECK(d.broken_bond_count() > 0);
    CHECK(d.broken_bond_count() + d.bond_count() == 12);
    CHECK(new_contact_checked);
}

// ------------------------------------------------------------------------------------
// A small packing: a jittered 12 x 12 lattice of discs settled under gravity with
// local damping in a box whose top wall is the servo's platen.
namespace {
constexpr int NX = 12, NY = 12, SETTLE_STEPS = 12000;
constexpr double R0 = 0.01, RHO = 2600;
const LinearContact::params packing_law{1e6, 5e5, 0.5, 0.05};

using DampedDomain = Domain<LinearContact, LocalDamping>;

/// The servo scene of [dem][state] and [dem][sort], around n x n lattice discs already
/// in d: a two-pebble clump at `clump`, a box 3 R0 higher than the lattice whose top
/// wall (2) the returned servo drives to 2 kPa. dt: 0.2 x the critical step.
dem::WallServo finish_servo_scene(DampedDomain& d, int n, const Vec2& clump, double& dt) {
    dem::ClumpTemplate two;
    two.pebbles = {{Vec2(-0.004, 0), 0.006}, {Vec2(0.004, 0), 0.006}};
    d.add_clump(two, clump, 0.3, RHO);
    add_box(d, n * 2 * R0, n * 2 * R0 + 6 * R0);
    d.compute_forces();
    dt = 0.2 * d.critical_dt();
    return dem::WallServo({2}, {.target_stress = 2e3, .direction = Vec2(0, -1), .max_speed = 0.05});
}

struct Settled {
    DampedDomain d;
    double dt, ratio_start, ratio_end;
};

Settled settle_packing() {
    DomainOptions o;
    o.gravity = Vec2(0, -9.81);
    DampedDomain d(packing_law, o, {0.7});
    add_lattice(d, NX, NY, R0, RHO, 7);
    add_box(d, NX * 2 * R0, NY * 2 * R0 + 2 * R0);
    d.compute_forces();
    const double dt = 0.25 * d.critical_dt();  // a free disc's estimate; a packed disc's limit is ~0.7 of it
    double ratio_start = -1;
    for (int k = 0; k < SETTLE_STEPS; ++k) {
        if (k > 0) d.compute_forces();
        if (k == 1000) ratio_start = d.unbalanced_force_ratio();
        d.integrate(dt);
    }
    d.compute_forces();
    const double ratio_end = d.unbalanced_force_ratio();
    return {d, dt, ratio_start, ratio_end};
}

/// The settled packing, computed once per run (deterministic), copied by each test.
DampedDomain make_settled_packing(double& dt, double& ratio_start, double& ratio_end) {
    static const Settled s = settle_packing();
    dt = s.dt;
    ratio_start = s.ratio_start;
    ratio_end = s.ratio_end;
    return s.d;
}
}  // namespace

TEST_CASE("the unbalanced-force ratio of a settling packing goes to ~0", "[dem][diagnostics]") {
    double dt = 0, r0 = 0, r1 = 0;
    const DampedDomain d = make_settled_packing(dt, r0, r1);
    const dem::ContactStatistics st = d.contact_statistics();
    // the weight of the packing is carried by the walls (the side walls take a part by friction)
    double weight = 0, bottom = 0;
    for (std::size_t b = 0; b < d.body_count(); ++b) weight += d.mass(b) * 9.81;
    for (std::size_t w = 0; w < d.wall_count(); ++w)
        for (const auto& c : d.wall_contacts(w)) bottom -= c.force.y();
    std::printf("[dem][diagnostics] %zu discs, dt %.3e s: unbalanced-force ratio %.3e while falling (step 1000), "
                "%.3e settled (step %d); contacts %zu, mean force %.3f N, max %.3f N, mean overlap %.3e m, max "
                "%.3e m; wall loads / weight - 1 = %.2e\n",
                d.body_count(), dt, r0, r1, SETTLE_STEPS, st.contacts, st.mean_force, st.max_force, st.mean_overlap, st.max_overlap,
                bottom / weight - 1);
    CHECK(r0 > 1e-2);
    CHECK(r1 < 1e-4);
    CHECK(st.max_force >= st.mean_force);
    CHECK(st.max_overlap >= st.mean_overlap);
    CHECK(st.mean_overlap > 0);
    // mean contact force cross-check with the visitor
    double sum = 0;
    std::size_t n = 0;
    d.for_each_contact([&](const ContactInfo& c) {
        sum += c.force.norm();
        ++n;
    });
    CHECK(n == st.contacts);
    CHECK(std::abs(sum / static_cast<double>(n) - st.mean_force) < 1e-12 * st.mean_force);
    CHECK(std::abs(bottom / weight - 1) < 1e-3);
}

TEST_CASE("a servo-controlled platen reaches its target stress and holds it", "[dem][servo]") {
    double dt = 0, r0 = 0, r1 = 0;
    DampedDomain d = make_settled_packing(dt, r0, r1);
    const double target = 5e3;  // Pa
    // the platen starts a fifth of a radius above the highest disc
    double top = 0;
    for (std::size_t b = 0; b < d.body_count(); ++b) top = std::max(top, d.position(b).y() + d.bodies().radius[b]);
    const double w = NX * 2 * R0;
    d.set_wall(2, {Vec2(w, top + 0.2 * R0), Vec2(0, top + 0.2 * R0), Vec2::Zero(), Vec2::Zero()});
    dem::WallServo servo({2}, {.target_stress = target, .direction = Vec2(0, -1), .max_speed = 0.05});
    // the approach takes 3400-4300 steps, depending on the packing (which the rounding of
    // the settling run decides): 9000 steps leave the last 3000 for the hold
    const int steps = 9000, hold = 3000;
    std::vector<double> sigma(steps);
    for (int k = 0; k < steps; ++k) {
        d.compute_forces();
        sigma[k] = servo.stress(d);
        servo.update(d, dt);
        d.integrate(dt);
    }
    // the step from which the stress stays within 1 % of the target to the end
    int reached = steps;
    while (reached > 0 && std::abs(sigma[reached - 1] / target - 1) < 0.01) --reached;
    double worst_hold = 0;
    for (int k = steps - hold; k < steps; ++k) worst_hold = std::max(worst_hold, std::abs(sigma[k] / target - 1));
    std::printf("[dem][servo] target %.0f Pa: within 1 %% from step %d (%.3f s) to the end (step %d); largest "
                "deviation over the last %d steps %.2e (final %.3f Pa, platen at y = %.5f m, speed %.2e m/s)\n",
                target, reached, reached * dt, steps, hold, worst_hold, sigma.back(), d.wall(2).a.y(), servo.speed());
    CHECK(reached <= steps - hold);
    CHECK(worst_hold < 0.01);
}

// ------------------------------------------------------------------------------------
// VTK output: the [dem][output] case writes particles.vtp, contacts.vtp and expected.txt
// (the values the files must hold, %.17g) into $DFCOUPLE_TEST_OUT/dem_vtk;
// tests/check_dem_vtk.py reads the .vtp files back with VTK's readers and compares.
namespace {
template <class T>
void put_array(std::FILE* f, const char* where, const char* name, int comps, const std::vector<T>& v) {
    std::fprintf(f, "%s %s %d %zu", where, name, comps, v.size() / static_cast<std::size_t>(comps));
    for (const T& x : v) std::fprintf(f, " %.17g", static_cast<double>(x));
    std::fprintf(f, "\n");
}
}  // namespace

TEST_CASE("particles and the contact force network written as VTK PolyData", "[dem][output]") {
    const LinearContact::params lp{1e6, 5e5, 0.5, 0};
    Domain<> d(lp);
    const double r = 0.01;
    d.add_disc(Vec2(0, 0.0099), r, 2600, Vec2(0.1, -0.2), 3);
    d.add_disc(Vec2(0.0199, 0.0099), r, 2600);
    d.add_disc(Vec2(0.0398, 0.0105), r, 2600);  // a gap of 1e-4 to disc 1: bonded below
    dem::ClumpTemplate two;
    two.pebbles = {{Vec2(-0.004, 0), 0.006}, {Vec2(0.004, 0), 0.006}};
    d.add_clump(two, Vec2(0.08, 0.0058), 0.3, 2600, Vec2(0, 0.05), -1);
    d.add_wall(Vec2(-1, 0), Vec2(1, 0));
    d.compute_forces();
    REQUIRE(d.bond(1, 2, BondParams{1e3, 1e3, 0, 0}) == 1);
    d.compute_forces();
    d.integrate(1e-6);
    d.compute_forces();
    const std::filesystem::path dir = out_dir("dem_vtk");
    const dem::VtpCounts pc = dem::write_particles_vtp(d, dir / "particles.vtp");
    const dem::VtpCounts cc = dem::write_contacts_vtp(d, dir / "contacts.vtp");
    CHECK(pc.points == d.pebble_count());
    CHECK(pc.cells == d.pebble_count());
    std::size_t ncontacts = 0, nwall = 0, nbonded = 0;
    d.for_each_contact([&](const ContactInfo& c) {
        ++ncontacts;
        nwall += c.kind == ContactKind::pebble_wall ? 1 : 0;
        nbonded += c.bonded ? 1 : 0;
    });
    CHECK(cc.cells == ncontacts);
    CHECK(cc.points == d.pebble_count() + nwall);
    CHECK(nbonded == 1);
    std::printf("[dem][output] %zu pebbles (%zu bodies), %zu contacts (%zu on the wall, %zu bonded) written to %s\n",
                d.pebble_count(), d.body_count(), ncontacts, nwall, nbonded, dir.string().c_str());

    // what the files must hold, computed here independently of output.hpp
    std::FILE* f = std::fopen((dir / "expected.txt").string().c_str(), "w");
    REQUIRE(f);
    const auto X = d.pebble_positions();
    const auto& B = d.bodies();
    std::vector<double> pts, rad, vel, spin, body;
    for (std::size_t i = 0; i < X.size(); ++i) {
        const std::size_t b = d.pebble_body(i);
        pts.insert(pts.end(), {X[i].x(), X[i].y(), 0.0});
        rad.push_back(d.pebble_radii()[i]);
        const Vec2 v = B.v[b] + cross(B.omega[b], Vec2(X[i] - B.x[b]));
        vel.insert(vel.end(), {v.x(), v.y(), 0.0});
        spin.push_back(B.omega[b]);
        body.push_back(static_cast<double>(b));
    }
    std::fprintf(f, "file particles.vtp %zu %zu\n", X.size(), X.size());
    put_array(f, "points", "xyz", 3, pts);
    put_array(f, "point", "radius", 1, rad);
    put_array(f, "point", "velocity", 3, vel);
    put_array(f, "point", "spin", 1, spin);
    put_array(f, "point", "body", 1, body);
    std::vector<double> cpts = pts, conn, force, fn, fs, kind, bonded;
    d.for_each_contact([&](const ContactInfo& c) {
        std::size_t other = c.side2;
        if (c.kind == ContactKind::pebble_wall) {
            other = cpts.size() / 3;
            cpts.insert(cpts.end(), {c.point.x(), c.point.y(), 0.0});
        }
        conn.insert(conn.end(), {static_cast<double>(c.pebble1), static_cast<double>(other)});
        force.push_back(std::sqrt(c.force.x() * c.force.x() + c.force.y() * c.force.y()));
        fn.push_back(c.normal_force);
        fs.push_back(c.shear_force);
        kind.push_back(c.kind == ContactKind::pebble_wall ? 1 : 0);
        bonded.push_back(c.bonded ? 1 : 0);
    });
    std::fprintf(f, "file contacts.vtp %zu %zu\n", cpts.size() / 3, force.size());
    put_array(f, "points", "xyz", 3, cpts);
    put_array(f, "lines", "connectivity", 2, conn);
    put_array(f, "cell", "force", 1, force);
    put_array(f, "cell", "normal_force", 1, fn);
    put_array(f, "cell", "shear_force", 1, fs);
    put_array(f, "cell", "kind", 1, kind);
    put_array(f, "cell", "bonded", 1, bonded);
    std::fclose(f);
}

// ------------------------------------------------------------------------------------
TEST_CASE("save and restore: a restored run continues bit-identically", "[dem][state]") {
    DomainOptions o;
    o.gravity = Vec2(0, -9.81);
    DampedDomain d(packing_law, o, {0.3});
    add_lattice(d, 8, 8, R0, RHO, 11);
    double dt = 0;
    dem::WallServo servo = finish_servo_scene(d, 8, Vec2(0.08, 0.2), dt);
    auto run = [&](DampedDomain& x, int n) {
        for (int k = 0; k < n; ++k) {
            x.compute_forces();
            servo.update(x, dt);
            x.integrate(dt);
        }
    };
    run(d, 1500);
    d.bond_touching(BondParams{30, 30, 0, 0});  // bonds with history from here on
    run(d, 500);
    const std::size_t bonds_at_save = d.bond_count();
    const std::filesystem::path file = out_dir("dem_state") / "state.bin";
    d.save(file);
    const int M = 1500;
    run(d, M);

    DampedDomain e(LinearContact::params{1, 0, 0, 0});  // anything: restore replaces it all
    e.restore(file);
    CHECK(e.bond_count() == bonds_at_save);
    run(e, M);
    std::size_t differ = 0;
    double worst = 0;
    REQUIRE(e.body_count() == d.body_count());
    for (std::size_t b = 0; b < d.body_count(); ++b) {
        if (!(d.position(b) == e.position(b)) || !(d.velocity(b) == e.velocity(b)) || d.spin(b) != e.spin(b) ||
            d.angle(b) != e.angle(b))
            ++differ;
        worst = std::max({worst, (d.position(b) - e.position(b)).norm(), (d.velocity(b) - e.velocity(b)).norm()});
    }
    std::printf("[dem][state] %zu bodies, %zu bonds at the save (%zu broken by the end), %zu contacts: after %d more "
                "steps %zu bodies differ (largest difference %.3g); time %.17g vs %.17g, steps %zu vs %zu, "
                "neighbour builds %zu vs %zu\n",
                d.body_count(), bonds_at_save, d.broken_bond_count(), d.contact_count(), M, differ, worst, d.time(),
                e.time(), d.step_count(), e.step_count(), d.neighbour_builds(), e.neighbour_builds());
    CHECK(differ == 0);
    CHECK(d.time() == e.time());
    CHECK(d.step_count() == e.step_count());
    CHECK(d.bond_count() == e.bond_count());
    CHECK(d.broken_bond_count() == e.broken_bond_count());
    CHECK(d.energy_accounts().friction == e.energy_accounts().friction);
    CHECK(d.wall(2).a == e.wall(2).a);
    CHECK(d.neighbour_builds() == e.neighbour_builds());

    // a file that does not fit is refused with an io_error naming it
    Domain<> other(packing_law);
    CHECK_THROWS_AS(other.restore(file), io_error);
    CHECK_THROWS_WITH(other.restore(file), Catch::Contains("state.bin") && Catch::Contains("damping"));
    const std::filesystem::path bad = out_dir("dem_state") / "truncated.bin";
    {
        std::ifstream in(file, std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        std::ofstream out(bad, std::ios::binary);
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
    }
    DampedDomain t(packing_law);
    CHECK_THROWS_WITH(t.restore(bad), Catch::Contains("truncated"));
    CHECK(t.body_count() == 0);  // a failed restore leaves the domain as it was
    CHECK_THROWS_AS(t.restore(out_dir("dem_state") / "missing.bin"), io_error);
}

TEST_CASE("bond requests that cannot be honoured are refused", "[dem][bonds]") {
    Domain<> d(LinearContact::params{1e6, 5e5, 0.5, 0});
    dem::ClumpTemplate two;
    two.pebbles = {{Vec2(-0.004, 0), 0.006}, {Vec2(0.004, 0), 0.006}};
    d.add_clump(two, Vec2(0, 0), 0, 2600);      // pebbles 0, 1
    d.add_disc(Vec2(0.0159, 0), 0.006, 2600);  // pebble 2 touches pebble 1
    const BondParams ok{10, 10, 0, 0};
    CHECK_THROWS_WITH(d.bond(0, 1, ok), Catch::Contains("one body"));
    CHECK_THROWS_WITH(d.bond(1, 7, ok), Catch::Contains("pebble j"));
    CHECK_THROWS_WITH(d.bond(1, 2, BondParams{0, 10, 0, 0}), Catch::Contains("normal_strength"));
    CHECK(d.bond(2, 1, ok) == 1);
    CHECK_THROWS_WITH(d.bond(1, 2, ok), Catch::Contains("already bonded"));
    CHECK_THROWS_WITH(d.bond_touching(ok, 1.0), Catch::Contains("skin"));
    CHECK(d.bond_touching(ok) == 0);  // the only touching pair is bonded already
    d.compute_forces();
    CHECK(d.bond_count() == 1);
    CHECK(d.contact_count() == 0);  // the bonded pair is the bond's, not an ordinary contact
    std::size_t seen = 0;
    d.for_each_contact([&](const ContactInfo& c) {
        ++seen;
        CHECK(c.bonded);
        CHECK(c.normal_force > 0);
    });
    CHECK(seen == 1);
}

namespace {

struct ThreadRun {
    std::vector<Vec2> x;
    std::vector<double> omega;
    double friction = 0, damping = 0;
    std::size_t contacts = 0;
};

/// 2 209 discs (above the Domain's parallel threshold of 2 048 bodies and pairs) dropped
/// in a box with gravity, local damping and energy accounts, 300 steps.
/// clumps: every 7th lattice site holds a two-pebble clump instead of a disc, which
/// sends the run through the general pebble pass.
ThreadRun settle_run(bool clumps = false) {
    DomainOptions opt;
    opt.gravity = Vec2(0, -9.81);
    Domain<dem::ViscousHooke, LocalDamping> d(dem::ViscousHooke::params{1e6, 5e5, 2000, 0.5}, opt, {0.3});
    add_box(d, 0.5, 0.6);
    // a lattice compressed a little (spacing 9.8 mm, radii 4.9-5.1 mm): most discs start
    // with several contacts, so the threads' force sums differ in rounding
    std::mt19937_64 gen(7);
    std::uniform_real_distribution<double> u(0.8, 1.0);
    const dem::ClumpTemplate two = dem::two_pebble_clump(0.0032, 0.0034);
    for (int iy = 0; iy < 47; ++iy)
        for (int ix = 0; ix < 47; ++ix) {
            const Vec2 x(0.005 + 0.0098 * ix, 0.005 + 0.0098 * iy);
            const double r = 0.0049 + 0.001 * (u(gen) - 0.8), vy = -0.5 * u(gen);
            if (clumps && (47 * iy + ix) % 7 == 0)
                d.add_clump(two, x, 0.7 * ix, 2650, Vec2(0, vy));
            else
                d.add_disc(x, r, 2650, Vec2(0, vy));
        }
    const double dt = 0.2 * d.critical_dt();
    for (int s = 0; s < 300; ++s) d.step(dt);
    d.compute_forces();
    ThreadRun r;
    for (std::size_t b = 0; b < d.body_count(); ++b) {
        r.x.push_back(d.position(b));
        r.omega.push_back(d.spin(b));
    }
    r.friction = d.energy_accounts().friction;
    r.damping = d.energy_accounts().local_damping;
    r.contacts = d.contact_count();
    return r;
}

}  // namespace

TEST_CASE("1 and 2 OpenMP threads give the same settling run to rounding; a thread count repeats exactly",
          "[dem][threads]") {
    const bool clumps = GENERATE(false, true);
    INFO((clumps ? "discs and clumps (pebble pass)" : "discs only (disc pass)"));
#ifdef _OPENMP
    const int saved = omp_get_max_threads();
    omp_set_num_threads(1);
    const ThreadRun one = settle_run(clumps);
    omp_set_num_threads(2);
    const ThreadRun two = settle_run(clumps);
    const ThreadRun again = settle_run(clumps);
    omp_set_num_threads(saved);
    double dx = 0, dw = 0;
    bool same = true;
    for (std::size_t b = 0; b < one.x.size(); ++b) {
        dx = std::max(dx, (one.x[b] - two.x[b]).norm());
        dw = std::max(dw, std::abs(one.omega[b] - two.omega[b]));
        same = same && two.x[b] == again.x[b] && two.omega[b] == again.omega[b];
    }
    INFO(fmt::format("1 vs 2 threads after 300 steps: max |dx| = {:.3e} m (radius 4.9-5.1 mm), max |d omega| = {:.3e} "
                     "rad/s, friction {:.9e} vs {:.9e} J, damping {:.9e} vs {:.9e} J, contacts {} vs {}",
                     dx, dw, one.friction, two.friction, one.damping, two.damping, one.contacts, two.contacts));
    WARN(fmt::format("1 vs 2 threads{}: max |dx| = {:.3e} m, max |d omega| = {:.3e} rad/s, rel. friction {:.2e}, "
                     "rel. damping {:.2e}, {} contacts",
                     clumps ? " (with clumps)" : "", dx, dw, rel(two.friction, one.friction),
                     rel(two.damping, one.damping), one.contacts));
    CHECK(same);  // deterministic for a given thread count
    CHECK(two.friction == again.friction);
    CHECK(dx < 1e-9);  // the per-thread force sums differ from the serial ones by rounding only
    CHECK(dw < 1e-6);
    CHECK(rel(two.friction, one.friction) < 1e-6);
    CHECK(rel(two.damping, one.damping) < 1e-6);
    CHECK(one.contacts == two.contacts);
    CHECK(one.contacts > 2000);  // a packing in contact, not a free fall
#else
    const ThreadRun a = settle_run(clumps), b = settle_run(clumps);
    CHECK(a.x == b.x);
    WARN("built without OpenMP: only the repeatability of a serial run is checked");
#endif
}

TEST_CASE("sort_bodies renumbers the bodies in bin order; the run goes on with the same physics", "[dem][sort]") {
    // the save/restore scene in shuffled order: discs, a clump, walls, a servo, bonds with history
    DomainOptions o;
    o.gravity = Vec2(0, -9.81);
    DampedDomain d(packing_law, o, {0.3});
    {
        DampedDomain lattice(packing_law);
        add_lattice(lattice, 12, 12, R0, RHO, 5);
        std::vector<std::size_t> order(lattice.body_count());
        for (std::size_t b = 0; b < order.size(); ++b) order[b] = b;
        std::shuffle(order.begin(), order.end(), std::mt19937_64(3));
        for (std::size_t b : order) d.add_disc(lattice.position(b), lattice.bodies().radius[b], RHO);
    }
    double dt = 0;
    dem::WallServo servo = finish_servo_scene(d, 12, Vec2(0.12, 0.27), dt);
    auto run = [&](DampedDomain& x, dem::WallServo& s, int n) {
        for (int k = 0; k < n; ++k) {
            x.compute_forces();
            s.update(x, dt);
            x.integrate(dt);
        }
    };
    run(d, servo, 1200);
    d.bond_touching(BondParams{30, 30, 0, 0});
    run(d, servo, 300);
    // the mean index distance of the touching pairs: large for the shuffled numbering
    auto spread = [](const DampedDomain& x) {
        double s = 0;
        std::size_t n = 0;
        x.for_each_contact([&](const ContactInfo& c) {
            if (c.kind != ContactKind::pebble_pebble) return;
            s += std::abs(double(c.body1) - double(c.body2));
            ++n;
        });
        return s / double(n);
    };
    DampedDomain e = d;
    dem::WallServo servo_e = servo;
    const double before = spread(e);
    const auto map = e.sort_bodies();
    REQUIRE(map.body.size() == d.body_count());
    REQUIRE(map.pebble.size() == d.pebble_count());
    std::vector<bool> seen(map.body.size(), false);
    for (std::size_t b = 0; b < map.body.size(); ++b) {
        REQUIRE(map.body[b] < map.body.size());
        seen[map.body[b]] = true;
    }
    CHECK(std::all_of(seen.begin(), seen.end(), [](bool x) { return x; }));  // a permutation
    for (std::size_t b = 0; b < d.body_count(); ++b) {  // the same bodies, renumbered
        CHECK(e.position(map.body[b]) == d.position(b));
        CHECK(e.mass(map.body[b]) == d.mass(b));
    }
    for (std::size_t p = 0; p < d.pebble_count(); ++p)
        CHECK(e.pebble_body(map.pebble[p]) == map.body[d.pebble_body(p)]);
    // the contacts of a pass on a copy: a pass of e's own would consume the onset of new contacts
    DampedDomain probe = e;
    probe.compute_forces();
    const double after = spread(probe);
    CHECK(after < 0.25 * before);  // neighbours one bin or about one row apart
    // sorting a sorted domain changes nothing
    const auto again = e.sort_bodies();
    bool identity = true;
    for (std::size_t b = 0; b < again.body.size(); ++b) identity = identity && again.body[b] == b;
    for (std::size_t p = 0; p < again.pebble.size(); ++p) identity = identity && again.pebble[p] == p;
    CHECK(identity);
    const int M = 800;
    run(d, servo, M);
    run(e, servo_e, M);
    double dx = 0, dw = 0;
    for (std::size_t b = 0; b < d.body_count(); ++b) {
        dx = std::max(dx, (e.position(map.body[b]) - d.position(b)).norm());
        dw = std::max(dw, std::abs(e.spin(map.body[b]) - d.spin(b)));
    }
    std::printf("[dem][sort] %zu bodies, %zu bonds, %zu contacts: mean index distance of touching pairs %.1f -> %.1f; "
                "after %d more steps max |dx| = %.3e m, max |d omega| = %.3e rad/s, friction %.12e vs %.12e J\n",
                d.body_count(), d.bond_count(), d.contact_count(), before, after, M, dx, dw,
                d.energy_accounts().friction, e.energy_accounts().friction);
    CHECK(dx < 1e-9);  // forces summed in another order: rounding only
    CHECK(dw < 1e-6);
    CHECK(e.contact_count() == d.contact_count());
    CHECK(e.bond_count() == d.bond_count());
    CHECK(e.broken_bond_count() == d.broken_bond_count());
    CHECK(rel(e.energy_accounts().friction, d.energy_accounts().friction) < 1e-6);
    CHECK(e.wall(2).a.y() == Approx(d.wall(2).a.y()).epsilon(1e-9));
}

TEST_CASE("the cell grid finds exactly the pairs and wall candidates within the skin", "[dem][neighbours]") {
    // polydisperse pebbles, some in bodies of two, against every pair by brute force; a
    // second cloud with a few far outliers takes the grid's coarsening for sparse clouds
    for (const bool sparse : {false, true}) {
        std::mt19937_64 gen(sparse ? 5 : 3);
        std::uniform_real_distribution<double> u(0, 1);
        const std::size_t n = 1500;
        std::vector<Vec2> x(n);
        std::vector<double> r(n);
        std::vector<dem::index_t> body(n);
        dem::index_t b = 0;
        for (std::size_t i = 0; i < n; ++i) {
            x[i] = Vec2(0.5 * u(gen), 0.3 * u(gen));
            r[i] = 0.002 + 0.004 * u(gen);
            if (i > 0 && u(gen) < 0.2) {  // a second pebble of the body before, overlapping it
                x[i] = x[i - 1] + Vec2(r[i - 1], 0);
                body[i] = body[i - 1];
            } else {
                body[i] = b++;
            }
        }
        if (sparse)
            for (std::size_t i = 0; i < 5; ++i) x[i] = Vec2(40.0 * u(gen), -30.0 * u(gen));
        dem::WallArrays w;
        w.push(Vec2(0, 0), Vec2(0.5, 0));
        w.push(Vec2(0.5, 0), Vec2(0.5, 0.3));
        w.push(Vec2(0.1, 0.25), Vec2(0.35, 0.05));
        const double skin = 0.001;
        dem::CellGrid grid;
        std::vector<dem::PairCandidate> pairs;
        std::vector<dem::WallCandidate> walls;
        grid.build(x, r, body.data(), w, skin, pairs, walls);
        std::vector<dem::PairCandidate> want;
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t j = i + 1; j < n; ++j) {
                const double reach = r[i] + r[j] + skin;
                if (body[i] != body[j] && (x[j] - x[i]).squaredNorm() < reach * reach)
                    want.push_back({static_cast<dem::index_t>(i), static_cast<dem::index_t>(j)});
            }
        std::vector<dem::WallCandidate> want_walls;
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t k = 0; k < w.size(); ++k) {
                const Vec2 cp = closest_on_segment(w.now[k].a, w.now[k].b, x[i]).point;
                if ((cp - x[i]).norm() < r[i] + skin)
                    want_walls.push_back({static_cast<dem::index_t>(i), static_cast<dem::index_t>(k)});
            }
        INFO("sparse " << sparse << ", grid " << grid.cells_x() << " x " << grid.cells_y());
        CHECK(want.size() > n);  // a dense cloud: the check has pairs to find
        CHECK(want_walls.size() > 20);
        REQUIRE(pairs.size() == want.size());
        std::size_t same = 0;
        for (std::size_t q = 0; q < want.size(); ++q) same += pairs[q].i == want[q].i && pairs[q].j == want[q].j;
        CHECK(same == want.size());
        REQUIRE(walls.size() == want_walls.size());
        same = 0;
        for (std::size_t q = 0; q < want_walls.size(); ++q)
            same += walls[q].pebble == want_walls[q].pebble && walls[q].wall == want_walls[q].wall;
        CHECK(same == want_walls.size());
        if (sparse) CHECK(grid.cell_size() > 2 * 0.006 + skin);  // coarsened
    }
}

// The DEM's further contact laws: Hertz-Mindlin (dem/hertz_mindlin.hpp) and the
// breakable contact bond (dem/bonded_contact.hpp), against closed forms.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "dfcouple/dem/bonded_contact.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/dem/hertz_mindlin.hpp"
#include "fixtures.hpp"

using namespace dfcouple;
using dem::BondedContact;
using dem::BondStatus;
using dem::Domain;
using dem::HertzMindlin;

static_assert(ContactModel<HertzMindlin>);
static_assert(ContactModel<BondedContact<>>);
static_assert(ContactModel<BondedContact<HertzMindlin>>);
static_assert(DiscreteDomain<Domain<HertzMindlin>>);
static_assert(DiscreteDomain<Domain<BondedContact<>>>);

namespace {

constexpr double pi = std::numbers::pi;
using test::rel;

ContactKinematics kin(double overlap, double radius, Vec2 dx = Vec2::Zero()) {
    ContactKinematics k;
    k.overlap = overlap;
    k.normal = Vec2::UnitX();
    k.radius = radius;
    k.displacement = dx;
    k.mass = 1;
    k.dt = 1e-6;
    return k;
}

}  // namespace

TEST_CASE("Hertz-Mindlin: normal force and stiffness against the closed form", "[dem][laws]") {
    const double G = 3e9, nu = 0.25;
    const HertzMindlin::params p{G, nu, 0.5, 0, false};
    HertzMindlin::validate(p);
    const double E = 2 * G * (1 + nu);
    const double Es = E / (2 * (1 - nu * nu)), Gs = G / (2 * (2 - nu));  // identical materials
    CHECK(rel(HertzMindlin::effective_modulus(p), Es) < 1e-14);
    CHECK(rel(HertzMindlin::effective_shear_modulus(p), Gs) < 1e-14);
    HertzMindlin::params pw = p;
    pw.rigid_partner = true;  // rigid wall: E* = E/(1 - nu^2), G* = G/(2 - nu)
    CHECK(rel(HertzMindlin::effective_modulus(pw), E / (1 - nu * nu)) < 1e-14);
    CHECK(rel(HertzMindlin::effective_shear_modulus(pw), G / (2 - nu)) < 1e-14);

    double worst_f = 0, worst_k = 0, worst_fd = 0;
    for (double Rs : {1e-3, 5e-3, 0.02})
        for (double d : {1e-8, 1e-6, 1e-5, 3e-4}) {
            HertzMindlin::state s;
            const ContactKinematics k = kin(d, Rs);
            const ContactForce f = HertzMindlin::force(p, s, k);
            const double fn = 4.0 / 3.0 * Es * std::sqrt(Rs) * std::pow(d, 1.5);
            const double kn = 2 * Es * std::sqrt(Rs * d);
            worst_f = std::max(worst_f, rel(f.normal, fn));
            worst_f = std::max(worst_f, rel(f.force.x(), fn));
            worst_k = std::max(worst_k, rel(HertzMindlin::normal_stiffness(p, k), kn));
            CHECK(rel(HertzMindlin::shear_stiffness(p, k), 8 * Gs * std::sqrt(Rs * d)) < 1e-12);
            // dF/d delta by a central difference
            const double h = 1e-5 * d;
            HertzMindlin::state s1, s2;
            const double fd = (HertzMindlin::force(p, s1, kin(d + h, Rs)).normal -
                               HertzMindlin::force(p, s2, kin(d - h, Rs)).normal) / (2 * h);
            worst_fd = std::max(worst_fd, rel(fd, kn));
        }
    std::printf("[dem][laws] Hertz: normal force error %.2e, stiffness error %.2e, finite-difference dF/dd %.2e\n",
                worst_f, worst_k, worst_fd);
    CHECK(worst_f < 1e-12);
    CHECK(worst_k < 1e-12);
    CHECK(worst_fd < 1e-8);

    {  // the optional normal dashpot: -2 zeta sqrt(k_n m) V.n with the tangent k_n
        HertzMindlin::params pd = p;
        pd.damping = 0.3;
        HertzMindlin::state sd;
        ContactKinematics k = kin(1e-5, 5e-3);
        k.mass = 0.2;
        k.velocity = Vec2(-0.7, 0);  // closing
        const double kn = 2 * Es * std::sqrt(5e-3 * 1e-5);
        const double want = 4.0 / 3.0 * Es * std::sqrt(5e-3) * std::pow(1e-5, 1.5) + 2 * 0.3 * std::sqrt(kn * 0.2) * 0.7;
        CHECK(rel(HertzMindlin::force(pd, sd, k).normal, want) < 1e-12);
    }

    HertzMindlin::state s;  // no overlap: no force, history cleared
    s.shear = 1;
    CHECK(HertzMindlin::force(p, s, kin(-1e-6, 1e-3)).force.norm() == 0);
    CHECK(s.shear == 0);
    CHECK(HertzMindlin::normal_stiffness(p, kin(0, 1e-3)) == 0);

    REQUIRE_THROWS_AS(HertzMindlin::validate({-1, 0.2, 0.5, 0, false}), input_error);
    REQUIRE_THROWS_AS(HertzMindlin::validate({1e9, 0.5, 0.5, 0, false}), input_error);
    REQUIRE_THROWS_AS(HertzMindlin::validate({1e9, 0.2, -0.1, 0, false}), input_error);
    REQUIRE_THROWS_AS(HertzMindlin::validate({1e9, 0.2, 0.5, 1.0, false}), input_error);
}

TEST_CASE("Hertz-Mindlin: incremental shear with k_t = 8 G* sqrt(R* d) and the Coulomb cap", "[dem][laws]") {
    const HertzMindlin::params p{1e9, 0.3, 0.4, 0, false};
    const double Rs = 5e-3, d = 1e-5;
    const double Gs = 1e9 / (2 * (2 - 0.3));
    const double kt = 8 * Gs * std::sqrt(Rs * d);
    HertzMindlin::state s;
    const double dx = 1e-9;
    ContactForce f = HertzMindlin::force(p, s, kin(d, Rs, Vec2(0, dx)));  // t = perp(x) = +y
    CHECK(rel(-f.shear, kt * dx) < 1e-12);
    CHECK_FALSE(f.sliding);
    for (int i = 0; i < 100000 && !f.sliding; ++i) f = HertzMindlin::force(p, s, kin(d, Rs, Vec2(0, dx)));
    CHECK(f.sliding);
    CHECK(rel(std::abs(f.shear), 0.4 * f.normal) < 1e-14);
}

TEST_CASE("Hertz-Mindlin: undamped normal impact of two equal discs in dem::Domain", "[dem][laws]") {
    const double R = 0.01, rho = 2650, G = 1e9, nu = 0.3, v = 0.5;  // each disc at v: relative 2v
    const HertzMindlin::params p{G, nu, 0.3, 0, false};
    Domain<HertzMindlin> d(p);
    d.add_disc(Vec2(-R - 1e-5, 0), R, rho, Vec2(v, 0));
    d.add_disc(Vec2(R + 1e-5, 0), R, rho, Vec2(-v, 0));
    const double m = rho * pi * R * R, ms = m / 2, Rs = R / 2, Es = G / (1 - nu), vr = 2 * v;
    const double scale = std::pow(ms * ms / (Rs * Es * Es * vr), 0.2);
    const double tc = 2.87 * scale;
    // exact constant: 2 (15/16)^{2/5} int_0^1 dx / sqrt(1 - x^{5/2}), the integral
    // sqrt(pi) Gamma(7/5)/Gamma(9/10) = 1.47164: 2.94328 * 0.974524 = 2.86826
    const double integral = std::sqrt(pi) * std::tgamma(1.4) / std::tgamma(0.9);
    const double tc_exact = 2 * integral * std::pow(15.0 / 16.0, 0.4) * scale;
    const double dt = tc / 5000;
    long passes = 0;
    bool touched = false;
    for (long k = 0; k < 1000000; ++k) {
        d.compute_forces();
        if (d.contact_count() > 0) {
            ++passes;
            touched = true;
        } else if (touched) {
            break;
        }
        d.integrate(dt);
    }
    const double duration = static_cast<double>(passes) * dt;
    const double e = (d.velocity(1).x() - d.velocity(0).x()) / vr;  // separating: v1 - v0 = +e vr
    std::printf("[dem][laws] Hertz impact: duration %.6g s vs 2.87(...)^(1/5) = %.6g s (error %.2e; vs the exact "
                "constant %.6g s: %.2e), restitution %.8f (error %.2e)\n",
                duration, tc, rel(duration, tc), tc_exact, rel(duration, tc_exact), e, std::abs(e - 1));
    REQUIRE(touched);
    CHECK(rel(duration, tc) < 0.01);
    CHECK(rel(duration, tc_exact) < 0.01);
    CHECK(std::abs(e - 1) < 1e-3);
    CHECK(std::abs(d.momentum().x()) < 1e-12 * m * v);
}

namespace {
using Bond = BondedContact<>;
const LinearContact::params base{1e6, 5e5, 0.5, 0};
const Bond::params bond{base, 100, 50, 0, 0};  // normal strength 100 N, shear strength 50 N
}  // namespace

TEST_CASE("contact bond: pulled apart, it breaks at its tensile strength", "[dem][laws]") {
    Bond::validate(bond);
    Bond::state s;
    double overlap = 1e-5, peak = 0, at_break = 0;
    const double step = 1e-9;  // opening per evaluation: kn step = 1e-3 N
    bool broke = false;
    for (int i = 0; i < 1000000 && !broke; ++i) {
        const ContactForce f = Bond::force(bond, s, kin(overlap, 0.005));
        if (s.bond == BondStatus::bonded) {
            if (overlap > 0) CHECK(rel(f.normal, base.kn * overlap) < 1e-12);  // compression: the base's spring
            peak = std::max(peak, -f.normal);
        } else {
            broke = true;
            at_break = f.normal;
        }
        overlap -= step;
    }
    std::printf("[dem][laws] bond in tension: peak tensile force %.6f N vs strength 100 N (error %.2e)\n", peak,
                rel(peak, 100));
    REQUIRE(broke);
    CHECK(rel(peak, 100) < 0.01);
    CHECK(at_break == 0);  // broken and open: the base law, no tension
    // after breaking: no tension, and in compression the base law again (fresh shear)
    CHECK(Bond::force(bond, s, kin(-1e-6, 0.005)).force.norm() == 0);
    const ContactForce c = Bond::force(bond, s, kin(2e-6, 0.005));
    CHECK(rel(c.normal, 2.0) < 1e-12);
    CHECK(s.bond == BondStatus::broken);
}

TEST_CASE("contact bond: sheared, it breaks at its shear strength, then slides as the base law", "[dem][laws]") {
    Bond::state s;
    LinearContact::state ls;  // the base law alone, for comparison
    const double overlap = 1e-5;  // F_n = 10 N, Coulomb limit 5 N
    const Vec2 dx(0, 1e-9);       // ks dx = 5e-4 N per evaluation
    double peak = 0;
    bool broke = false;
    bool base_slid = false;
    int i = 0;
    for (; i < 1000000 && !broke; ++i) {
        const ContactForce f = Bond::force(bond, s, kin(overlap, 0.005, dx));
        const ContactForce fl = LinearContact::force(base, ls, kin(overlap, 0.005, dx));
        base_slid = base_slid || fl.sliding;
        if (s.bond == BondStatus::bonded) {
            CHECK_FALSE(f.sliding);
            peak = std::max(peak, std::abs(f.shear));
        } else {
            broke = true;
            CHECK(f.sliding);  // at once capped at mu F_n
            CHECK(rel(std::abs(f.shear), 0.5 * 10) < 1e-12);
        }
    }
    std::printf("[dem][laws] bond in shear: peak shear force %.6f N vs strength 50 N (error %.2e); the base law "
                "slides at %.6g N\n",
                peak, rel(peak, 50), 0.5 * base.kn * overlap);
    REQUIRE(broke);
    CHECK(base_slid);
    CHECK(peak > 5 * 0.5 * base.kn * overlap);  // well beyond Coulomb while bonded
    CHECK(rel(peak, 50) < 0.01);
    // broken: identical to the base law from here on (same shear history after the cap)
    ls.shear = s.base.shear;
    for (int k = 0; k < 100; ++k) {
        const Vec2 d2(0, k % 20 < 10 ? -3e-7 : 3e-7);
        const ContactForce f = Bond::force(bond, s, kin(overlap, 0.005, d2));
        const ContactForce fl = LinearContact::force(base, ls, kin(overlap, 0.005, d2));
        CHECK(f.force.x() == fl.force.x());
        CHECK(f.force.y() == fl.force.y());
        CHECK(f.sliding == fl.sliding);
    }
}

TEST_CASE("contact bond: parameters and a Hertzian base", "[dem][laws]") {
    REQUIRE_THROWS_AS(Bond::validate({base, 0, 50, 0, 0}), input_error);
    REQUIRE_THROWS_AS(Bond::validate({base, 100, -1, 0, 0}), input_error);
    REQUIRE_THROWS_AS(Bond::validate({{-1, 5e5, 0.5, 0}, 100, 50, 0, 0}), input_error);
    using HB = BondedContact<HertzMindlin>;
    const HertzMindlin::params hp{1e9, 0.3, 0.5, 0, false};
    REQUIRE_THROWS_AS(HB::validate({hp, 100, 50, 0, 0}), input_error);  // Hertz has no stiffness at zero overlap
    const HB::params hbp{hp, 100, 50, 1e7, 1e7};
    HB::validate(hbp);
    HB::state s;
    const ContactForce f = HB::force(hbp, s, kin(-1e-6, 0.005));
    CHECK(rel(f.normal, -10.0) < 1e-12);  // tension through k_b
    HertzMindlin::state hs;
    CHECK(rel(HB::force(hbp, s, kin(1e-6, 0.005)).normal, HertzMindlin::force(hp, hs, kin(1e-6, 0.005)).normal) <
          1e-14);
}

TEST_CASE("contact bond in dem::Domain: an overlapping bonded pair sheared apart", "[dem][laws]") {
    // Heavy discs driven kinematically (velocities reset every step) so that the
    // imposed relative motion is nearly exact; the force is read off the bodies.
    const double R = 0.01, rho = 1e9, delta = 1e-5, vt = 1e-5, dt = 1e-3;
    Domain<Bond> d(bond);
    d.add_disc(Vec2(0, 0), R, rho);
    d.add_disc(Vec2(2 * R - delta, 0), R, rho);
    double peak = 0, last = 0;
    for (int k = 0; k < 12000; ++k) {
        test::shear_step(d, vt, dt);
        const Vec2 f = d.bodies().force[1];  // +F^[C] on the second disc
        const Vec2 n = (d.position(1) - d.position(0)).normalized();
        last = std::abs(cross(n, f));
        peak = std::max(peak, last);
    }
    const double coulomb = 0.5 * base.kn * (2 * R - (d.position(1) - d.position(0)).norm());
    std::printf("[dem][laws] bond in dem::Domain, sheared: peak shear %.5f N vs strength 50 N (error %.2e), "
                "after breaking %.5f N vs mu F_n = %.5f N\n",
                peak, rel(peak, 50), last, coulomb);
    CHECK(rel(peak, 50) < 0.01);
    CHECK(rel(last, coulomb) < 0.01);

    // Pulled apart inside the domain: the domain stops evaluating the pair at zero
    // overlap (and resets its state), so no tension is carried. Reported, not gated.
    Domain<Bond> t(bond);
    t.add_disc(Vec2(0, 0), R, rho);
    t.add_disc(Vec2(2 * R - delta, 0), R, rho);
    double tension = 0;
    for (int k = 0; k < 4000; ++k) {
        t.set_velocity(0, Vec2::Zero());
        t.set_velocity(1, Vec2(vt, 0));
        t.step(dt);
        tension = std::max(tension, -t.bodies().force[1].x());
    }
    std::printf("[dem][laws] bond in dem::Domain, pulled apart to a gap of %.2e m: largest tension carried %.3g N "
                "(the domain drops pairs without overlap; the law alone carries up to 100 N)\n",
                t.position(1).x() - t.position(0).x() - 2 * R, tension);
}

// The DEM pair passes against each other (include/dfcouple/dem/force_pass.hpp): the
// disc pass (a disc's frame from the bodies) against the general pebble pass, and the
// vectorized disc pass (ForcePass::lanes, the common case) against the scalar one
// (taken when the energy books are on: they change no force). Only rounding may part
// them. Label dem (dem.paths).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "dfcouple/dem/clump.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/dem/viscous_hooke.hpp"
#include "fixtures.hpp"

using namespace dfcouple;
using dem::Domain;
using dem::DomainOptions;

namespace {

constexpr double R0 = 0.01, RHO = 2600;
using test::rel;

/// Twin domains of one law without the contact-timing correction (which only the scalar
/// pass has): `a` takes the vectorized disc pass, `b` the scalar one (its energy books,
/// which change no force, send it there).
struct Twins {
    static DomainOptions options(bool books) {
        DomainOptions o;
        o.correct_contact_timing = false;
        o.energy_accounts = books;
        return o;
    }
    const dem::ViscousHooke::params law{1e6, 5e5, 2000, 0.3};
    Domain<dem::ViscousHooke> a{law, options(false)}, b{law, options(true)};
};

/// 20 x 20 discs on a jittered square lattice, overlapping their neighbours, with random
/// velocities and spins, added to both twins.
void random_pack(Twins& t, unsigned seed) {
    std::mt19937_64 gen(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int j = 0; j < 20; ++j)
        for (int i = 0; i < 20; ++i) {
            const Vec2 x((2 * i + 1) * R0 + 0.1 * R0 * u(gen), (2 * j + 1) * R0 + 0.1 * R0 * u(gen));
            const double r = R0 * (1.02 + 0.03 * u(gen));
            const Vec2 v(0.05 * u(gen), 0.05 * u(gen));
            const double w = 5 * u(gen);
            t.a.add_disc(x, r, RHO, v, w);
            t.b.add_disc(x, r, RHO, v, w);
        }
}

}  // namespace

TEST_CASE("the disc pass and the pebble pass give the same forces and motion", "[dem][paths]") {
    // discs only take the disc pass (contact frame built from the bodies); one clump far
    // away sends the same discs through the general pebble pass (vector kinematics)
    for (const bool extras : {false, true}) {
        DomainOptions o;
        o.energy_accounts = extras;
        o.correct_contact_timing = extras;
        const dem::ViscousHooke::params law{1e6, 5e5, 2000, 0.3};
        Domain<dem::ViscousHooke> a(law, o), b(law, o);
        std::mt19937_64 gen(17);
        std::uniform_real_distribution<double> u(-1, 1);
        for (int j = 0; j < 20; ++j)
            for (int i = 0; i < 20; ++i) {
                const Vec2 x((2 * i + 1) * R0 + 0.1 * R0 * u(gen), (2 * j + 1) * R0 + 0.1 * R0 * u(gen));
                const double r = R0 * (1.02 + 0.03 * u(gen));  // overlapping neighbours
                const Vec2 v(0.05 * u(gen), 0.05 * u(gen));
                const double w = 5 * u(gen);
                a.add_disc(x, r, RHO, v, w);
                b.add_disc(x, r, RHO, v, w);
            }
        dem::ClumpTemplate two;
        two.pebbles = {{Vec2(-0.004, 0), 0.006}, {Vec2(0.004, 0), 0.006}};
        b.add_clump(two, Vec2(10, 10), 0.3, RHO);
        a.compute_forces();
        const double dt = 0.2 * a.critical_dt();
        double df = 0, dt_ = 0, fscale = 0, dx = 0;
        for (int s = 0; s < 40; ++s) {
            a.step(dt);
            b.step(dt);
        }
        a.compute_forces();
        b.compute_forces();
        for (std::size_t k = 0; k < a.body_count(); ++k) {
            df = std::max(df, (a.force(k) - b.force(k)).norm());
            dt_ = std::max(dt_, std::abs(a.torque(k) - b.torque(k)));
            fscale = std::max(fscale, a.force(k).norm());
            dx = std::max(dx, (a.position(k) - b.position(k)).norm());
        }
        std::printf("[dem][paths] extras %d: %zu contacts, after 40 steps max |dF| = %.3e N of %.3e N, max |dT| = "
                    "%.3e N m, max |dx| = %.3e m, friction %.12e vs %.12e J\n",
                    int(extras), a.contact_count(), df, fscale, dt_, dx, a.energy_accounts().friction,
                    b.energy_accounts().friction);
        CHECK(a.contact_count() == b.contact_count());
        CHECK(a.contact_count() > 500);
        CHECK(df < 1e-9 * fscale);  // the two passes differ by rounding only
        CHECK(dt_ < 1e-9 * fscale * R0);
        CHECK(dx < 1e-14);
        if (extras) CHECK(rel(a.energy_accounts().friction, b.energy_accounts().friction) < 1e-9);
    }
}

TEST_CASE("the vectorized disc pass refreshes the stiffness sums as the scalar one does", "[dem][paths]") {
    // the same discs with and without the energy books: without, every pass (the
    // stiffness-refreshing ones too) takes the vectorized path with the law over arrays;
    // with, the scalar disc pass (the books change no force)
    Twins t;
    Domain<dem::ViscousHooke>& a = t.a;
    Domain<dem::ViscousHooke>& b = t.b;
    random_pack(t, 23);
    a.compute_forces();
    b.compute_forces();
    const double dt = 0.2 * a.critical_dt();
    double df = 0, fscale = 0;
    for (int s = 0; s < 40; ++s) {
        a.step(dt);
        b.step(dt);
        // each pass's critical step: from the sums of the last refreshing pass (every 16th, and
        // after a rebuild), single precision
        REQUIRE(a.neighbour_builds() == b.neighbour_builds());
        CHECK(a.critical_body() == b.critical_body());
        CHECK(rel(a.critical_dt(), b.critical_dt()) < 1e-6);
    }
    for (std::size_t k = 0; k < a.body_count(); ++k) {
        df = std::max(df, (a.force(k) - b.force(k)).norm());
        fscale = std::max(fscale, a.force(k).norm());
    }
    std::printf("[dem][paths] stiffness sums: %zu contacts, critical_dt %.9e vs %.9e s, max |dF| = %.3e N of %.3e N\n",
                a.contact_count(), a.critical_dt(), b.critical_dt(), df, fscale);
    CHECK(a.contact_count() > 500);
    CHECK(df < 1e-9 * fscale);
}

TEST_CASE("the vectorized and the scalar disc pass agree on pairs placed just touching", "[dem][paths]") {
    // Pairs far from each other, each at a centre distance within a few units in the last
    // place of the sum of its radii, in every direction, moving apart: whether a pair
    // touches and the sign of its overlap rest on the last bits. Both passes take the
    // distance as the same correctly rounded square root, so a pair the sift finds
    // touching (|d|^2 < reach^2) has an overlap >= 0 in both, and both apply its dashpot
    // (m_eff gamma V.n, some 30 N here) or neither does. (bench/minimal_set compares the
    // two passes on a block packed just touching over a thousand steps.)
    Twins t;
    Domain<dem::ViscousHooke>& a = t.a;
    Domain<dem::ViscousHooke>& b = t.b;
    std::mt19937_64 gen(5);
    std::uniform_real_distribution<double> u(0, 1);
    constexpr int pairs = 400;
    for (int p = 0; p < pairs; ++p) {
        const Vec2 c(10 * R0 * (p % 20), 10 * R0 * (p / 20));
        const double ri = R0 * (0.5 + u(gen)), rj = R0 * (0.5 + u(gen)), phi = 2 * std::numbers::pi * u(gen);
        const Vec2 n(std::cos(phi), std::sin(phi));
        // the reach, then a few representable distances on either side of it
        double dist = ri + rj;
        for (int k = int(p % 7) - 3; k != 0; k += k > 0 ? -1 : 1)
            dist = std::nextafter(dist, k > 0 ? 1.0 : 0.0);
        for (auto* d : {&a, &b}) {
            d->add_disc(c, ri, RHO, -0.01 * n);
            d->add_disc(c + dist * n, rj, RHO, 0.01 * n);
        }
    }
    a.compute_forces();
    b.compute_forces();
    double df = 0, fmax = 0;
    for (std::size_t k = 0; k < a.body_count(); ++k) {
        df = std::max(df, (a.force(k) - b.force(k)).norm());
        fmax = std::max(fmax, b.force(k).norm());
    }
    std::printf("[dem][paths] just touching: %zu of %d pairs touch (%zu in the scalar pass), largest force %.3e N, "
                "max |dF| between the passes %.3e N\n",
                a.contact_count(), pairs, b.contact_count(), fmax, df);
    CHECK(a.contact_count() == b.contact_count());
    CHECK(b.contact_count() > pairs / 4);  // some touch, some do not
    CHECK(b.contact_count() < pairs);
    CHECK(fmax > 1e-3);                     // the dashpots act
    CHECK(df < 1e-9 * fmax);                // rounding only
}

TEST_CASE("the vectorized disc pass leaves bonded pairs to the bond pass and clears parted pairs as the scalar one",
          "[dem][paths]") {
    // Bonded neighbours among touching and parting pairs: the sift (eight candidates at a
    // time where the build targets AVX-512) must skip the bonded ones, take the touching
    // ones and clear the records of those that stopped touching, in whole groups of eight
    // and in the rest of a block alike. The scalar pass (books on) is the reference.
    Twins t;
    Domain<dem::ViscousHooke>& a = t.a;
    Domain<dem::ViscousHooke>& b = t.b;
    random_pack(t, 41);
    const dem::BondParams strong{1e4, 1e4, 0, 0};
    std::size_t bonds = 0;
    for (std::size_t k = 0; k + 1 < a.body_count(); k += 3)
        if ((a.position(k + 1) - a.position(k)).norm() < 2.2 * R0 && k % 20 != 19) {
            a.bond(k, k + 1, strong);
            bonds = b.bond(k, k + 1, strong);
        }
    a.compute_forces();
    b.compute_forces();
    const double dt = 0.2 * a.critical_dt();
    std::size_t lo = a.contact_count(), hi = lo;
    for (int s = 0; s < 60; ++s) {
        a.step(dt);
        b.step(dt);
        REQUIRE(a.contact_count() == b.contact_count());
        lo = std::min(lo, a.contact_count());
        hi = std::max(hi, a.contact_count());
    }
    double df = 0, dtq = 0, fscale = 0;
    for (std::size_t k = 0; k < a.body_count(); ++k) {
        df = std::max(df, (a.force(k) - b.force(k)).norm());
        dtq = std::max(dtq, std::abs(a.torque(k) - b.torque(k)));
        fscale = std::max(fscale, a.force(k).norm());
    }
    std::printf("[dem][paths] bonds: %zu bonds (%zu intact), contacts %zu to %zu over 60 steps, max |dF| = %.3e N "
                "of %.3e N, max |dT| = %.3e N m\n",
                bonds, a.bond_count(), lo, hi, df, fscale, dtq);
    CHECK(bonds > 30);
    CHECK(a.bond_count() == b.bond_count());
    CHECK(a.bond_count() == bonds);  // strong: none breaks
    CHECK(hi > lo);                  // pairs part and meet: releases are cleared
    CHECK(a.contact_count() > 500);
    CHECK(df < 1e-9 * fscale);
    CHECK(dtq < 1e-9 * fscale * R0);
}

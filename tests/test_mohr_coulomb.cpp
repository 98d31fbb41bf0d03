// fdm::MohrCoulomb at the element level (no mesh): MohrCoulomb::update driven
// directly by strain increments in many small steps, against closed forms.
// Tension positive; s1 <= s2 <= s3 the principal stresses. Every case prints its
// measured figures.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>

#include "dfcouple/fdm/elastic.hpp"
#include "dfcouple/fdm/mohr_coulomb.hpp"

using namespace dfcouple;
using fdm::MohrCoulomb;

static_assert(ConstitutiveModel<MohrCoulomb>);

namespace {

constexpr real deg = std::numbers::pi / 180;

MohrCoulomb::params soil(real c, real phi, real psi) {
    MohrCoulomb::params p;
    p.E = 10e6;
    p.nu = 0.3;
    p.cohesion = c;
    p.friction = phi;
    p.dilation = psi;
    return p;
}

// Sorted principal stresses of a SymTensor (in-plane pair and zz).
std::array<real, 3> principal(const SymTensor& s) {
    const real cen = (s.xx + s.yy) / 2, rad = std::hypot((s.xx - s.yy) / 2, s.xy);
    std::array<real, 3> v{cen - rad, cen + rad, s.zz};
    std::sort(v.begin(), v.end());
    return v;
}

SymTensor iso(real p) { return {-p, -p, -p, 0}; }

// One update with lateral control: de.yy = axial, de.xx (and de.zz when `zz_too`)
// chosen by secant iteration so that sigma_xx stays at -p; returns de.xx.
real lateral_step(const MohrCoulomb::params& prm, MohrCoulomb::state& st, SymTensor& s, real axial, real p,
                  bool zz_too) {
    auto trial = [&](real e, MohrCoulomb::state& st2, SymTensor& s2) {
        st2 = st;
        s2 = s;
        MohrCoulomb::update(prm, st2, s2, SymTensor{e, axial, zz_too ? e : 0, 0});
        return s2.xx + p;
    };
    MohrCoulomb::state st2;
    SymTensor s2;
    real e0 = 0, g0 = trial(e0, st2, s2);
    real e1 = -prm.nu * axial, g1 = trial(e1, st2, s2);
    for (int it = 0; it < 40 && std::abs(g1) > 1e-11 * p && g1 != g0; ++it) {
        const real e2 = e1 - g1 * (e1 - e0) / (g1 - g0);
        e0 = e1;
        g0 = g1;
        e1 = e2;
        g1 = trial(e1, st2, s2);
    }
    trial(e1, st, s);
    return e1;
}

}  // namespace

TEST_CASE("Mohr-Coulomb: triaxial compression reaches the closed-form strength", "[fdm][mc]") {
    for (const real phi : {30.0, 20.0}) {
        const auto prm = soil(10e3, phi, 0.0);
        MohrCoulomb::validate(prm);
        const real p = 100e3, nphi = prm.n_phi();
        const real closed = 2 * prm.cohesion * std::sqrt(nphi) + (nphi - 1) * p;
        MohrCoulomb::state st;
        SymTensor s = iso(p);
        real worst = 0, last = 0, worst_conf = 0;
        int plastic = 0;
        for (int i = 0; i < 4000; ++i) {
            lateral_step(prm, st, s, -2e-5, p, true);
            const auto v = principal(s);
            if (st.shear()) {
                ++plastic;
                const real sig3 = v[2];
                const real closed_now = 2 * prm.cohesion * std::sqrt(nphi) + (nphi - 1) * std::abs(sig3);
                last = (v[2] - v[0] - closed_now) / closed_now;
                worst = std::max(worst, std::abs(last));
                worst_conf = std::max(worst_conf, std::abs(sig3 + p) / p);
                REQUIRE(std::abs(s.xx - s.zz) <= 1e-9 * p);  // the s2 = s3 edge keeps them equal
            }
        }
        const auto v = principal(s);
        std::printf("MC triaxial compression phi = %g: deviator %.6f kPa (closed %.6f), plastic steps %d, "
                    "max rel. error %.2e, confinement error %.2e, plastic shear %.4e\n",
                    phi, (v[2] - v[0]) / 1e3, closed / 1e3, plastic, worst, worst_conf, st.plastic_shear);
        REQUIRE(plastic > 1000);
        REQUIRE(worst <= 1e-6);
        REQUIRE(std::abs((v[2] - v[0]) - closed) <= 1e-6 * closed);
        REQUIRE((st.flags & MohrCoulomb::shear_past) != 0);
        REQUIRE(st.plastic_shear > 0);
        (void)last;
    }
}

TEST_CASE("Mohr-Coulomb: triaxial extension reaches the closed-form strength on the s1 = s2 edge",
          "[fdm][mc]") {
    const auto prm = soil(10e3, 30.0, 0.0);
    const real p = 100e3, nphi = prm.n_phi();
    const real closed = (2 * prm.cohesion * std::sqrt(nphi) + (nphi - 1) * p) / nphi;
    MohrCoulomb::state st;
    SymTensor s = iso(p);
    real worst = 0;
    int plastic = 0;
    for (int i = 0; i < 3000; ++i) {
        lateral_step(prm, st, s, +1e-5, p, true);
        if (st.shear()) {
            ++plastic;
            const auto v = principal(s);
            const real closed_now = (2 * prm.cohesion * std::sqrt(nphi) + (nphi - 1) * std::abs(v[0])) / nphi;
            worst = std::max(worst, std::abs(v[2] - v[0] - closed_now) / closed_now);
            // principal order kept: the two lateral stresses stay equal and below the axial one
            REQUIRE(std::abs(s.xx - s.zz) <= 1e-9 * p);
            REQUIRE(s.yy >= s.xx);
            REQUIRE(std::abs(s.xy) <= 1e-9 * p);
        }
    }
    const auto v = principal(s);
    std::printf("MC triaxial extension: deviator %.6f kPa (closed %.6f), plastic steps %d, max rel. error %.2e\n",
                (v[2] - v[0]) / 1e3, closed / 1e3, plastic, worst);
    REQUIRE(plastic > 1000);
    REQUIRE(worst <= 1e-6);
    REQUIRE(std::abs((v[2] - v[0]) - closed) <= 1e-6 * closed);
}

TEST_CASE("Mohr-Coulomb: phi = 0 is Tresca, maximum shear stress c", "[fdm][mc]") {
    const auto prm = soil(50e3, 0.0, 0.0);
    MohrCoulomb::validate(prm);
    // Three paths: simple shear, plane-strain compression, a rotating mixed path.
    const std::array<SymTensor, 3> paths{{{0, 0, 0, 1e-5}, {0, -2e-5, 0, 0}, {1e-5, -1.5e-5, 0, 0.7e-5}}};
    real worst_over = 0, worst_end = 0;
    for (const SymTensor& de : paths) {
        MohrCoulomb::state st;
        SymTensor s = iso(100e3);
        for (int i = 0; i < 3000; ++i) {
            MohrCoulomb::update(prm, st, s, de);
            const auto v = principal(s);
            worst_over = std::max(worst_over, ((v[2] - v[0]) / 2 - prm.cohesion) / prm.cohesion);
        }
        const auto v = principal(s);
        REQUIRE(st.shear());
        worst_end = std::max(worst_end, std::abs((v[2] - v[0]) / 2 - prm.cohesion) / prm.cohesion);
    }
    std::printf("MC Tresca: max (tau_max - c)/c over all steps %.2e, |tau_max - c|/c at the end %.2e\n",
                worst_over, worst_end);
    REQUIRE(worst_over <= 1e-9);
    REQUIRE(worst_end <= 1e-6);
}

TEST_CASE("Mohr-Coulomb: plastic volumetric over shear strain follows the flow rule", "[fdm][mc]") {
    // Plane strain (de.zz = 0), sigma_xx held at -p, compression in y: a single-surface
    // return with sigma_zz intermediate. Plastic strain = total - elastic compliance * dsigma.
    for (const real psi : {10.0, 0.0}) {
        const auto prm = soil(10e3, 30.0, psi);
        const real p = 100e3, E = prm.E, nu = prm.nu;
        MohrCoulomb::state st;
        SymTensor s = iso(p);
        real worst = 0;
        int plastic = 0;
        for (int i = 0; i < 3000; ++i) {
            const SymTensor s0 = s;
            const real axial = -2e-5;
            const real e1 = lateral_step(prm, st, s, axial, p, false);
            const real ds_x = s.xx - s0.xx, ds_y = s.yy - s0.yy, ds_z = s.zz - s0.zz;
            const real epx = e1 - (ds_x - nu * (ds_y + ds_z)) / E;
            const real epy = axial - (ds_y - nu * (ds_x + ds_z)) / E;
            const real epz = 0 - (ds_z - nu * (ds_x + ds_y)) / E;
            if (st.shear()) {
                ++plastic;
                REQUIRE(s.zz >= s.yy);  // sigma_zz intermediate
                REQUIRE(s.zz <= s.xx);
                const real vol = epx + epy + epz, gam = epx - epy;
                REQUIRE(gam > 0);
                const real err = std::abs(vol / gam - std::sin(psi * deg));
                worst = std::max(worst, psi > 0 ? err / std::sin(psi * deg) : err);
                REQUIRE(std::abs(epz) <= 1e-9 * gam);
            }
        }
        std::printf("MC flow rule psi = %g: plastic steps %d, max %s error of dev^p/dgamma^p vs sin psi = %.4f: %.2e\n",
                    psi, plastic, psi > 0 ? "relative" : "absolute", std::sin(psi * deg), worst);
        REQUIRE(plastic > 1000);
        REQUIRE(worst <= (psi > 0 ? 1e-6 : 1e-9));
    }
}

TEST_CASE("Mohr-Coulomb: the tension cut-off holds under extension", "[fdm][mc]") {
    real worst = -1;
    int tension_steps = 0;
    for (const real sigt : {5e3, std::numeric_limits<real>::infinity()}) {
        auto prm = soil(10e3, 30.0, 10.0);
        prm.tension = sigt;
        MohrCoulomb::validate(prm);
        const real cut = prm.tension_cutoff();
        // Uniaxial strain in y, biaxial in the plane, isotropic, and a rotated uniaxial path.
        const real a = 30 * deg, ca = std::cos(a), sa = std::sin(a);
        const std::array<SymTensor, 4> paths{{{0, 1e-5, 0, 0},
                                              {1e-5, 1e-5, 0, 0},
                                              {1e-5, 1e-5, 1e-5, 0},
                                              {1e-5 * ca * ca, 1e-5 * sa * sa, 0, 1e-5 * ca * sa}}};
        for (const SymTensor& de : paths) {
            MohrCoulomb::state st;
            SymTensor s{};
            bool seen = false;
            for (int i = 0; i < 2000; ++i) {
                MohrCoulomb::update(prm, st, s, de);
                const auto v = principal(s);
                worst = std::max(worst, (v[2] - cut) / cut);
                seen = seen || st.tension();
                if (st.tension()) ++tension_steps;
                // nor is the shear surface left: s1 - s3 N_phi + 2 c sqrt(N_phi) >= 0
                const real fs = v[0] - v[2] * prm.n_phi() + 2 * prm.cohesion * std::sqrt(prm.n_phi());
                REQUIRE(fs >= -1e-9 * prm.cohesion);
            }
            REQUIRE(seen);
            REQUIRE((st.flags & MohrCoulomb::tension_past) != 0);
            const auto v = principal(s);
            REQUIRE(std::abs(v[2] - cut) <= 1e-9 * cut);
        }
    }
    std::printf("MC tension cut-off: max (s3 - sigma_t)/sigma_t over all steps %.2e (%d tension steps)\n", worst,
                tension_steps);
    REQUIRE(worst <= 1e-12);
}

TEST_CASE("Mohr-Coulomb: below yield it is Elastic exactly", "[fdm][mc]") {
    const auto prm = soil(1e9, 30.0, 10.0);  // far from yield
    const fdm::Elastic::params el{prm.E, prm.nu};
    MohrCoulomb::state st;
    fdm::Elastic::state est;
    SymTensor a = iso(50e3), b = a;
    std::uint64_t r = 12345;
    auto rnd = [&r] {
        r = r * 6364136223846793005ULL + 1442695040888963407ULL;
        return static_cast<real>(r >> 11) / static_cast<real>(1ULL << 53) * 2 - 1;
    };
    for (int i = 0; i < 1000; ++i) {
        const SymTensor de{1e-5 * rnd(), 1e-5 * rnd(), 1e-5 * rnd(), 1e-5 * rnd()};
        MohrCoulomb::update(prm, st, a, de);
        fdm::Elastic::update(el, est, b, de);
        REQUIRE(a.xx == b.xx);
        REQUIRE(a.yy == b.yy);
        REQUIRE(a.zz == b.zz);
        REQUIRE(a.xy == b.xy);
        REQUIRE(st.elastic());
    }
    REQUIRE(st.flags == 0);
    REQUIRE(st.plastic_shear == 0);
    REQUIRE(MohrCoulomb::wave_modulus(prm) == fdm::Elastic::wave_modulus(el));
    std::printf("MC elastic: 1000 random increments bit-identical to fdm::Elastic\n");
}

TEST_CASE("Mohr-Coulomb: bad parameters are rejected naming the field", "[fdm][mc]") {
    using Catch::Matchers::Contains;
    const auto good = soil(10e3, 30.0, 10.0);
    REQUIRE_NOTHROW(MohrCoulomb::validate(good));
    REQUIRE_NOTHROW(MohrCoulomb::validate(soil(10e3, 0.0, 0.0)));
    auto with = [&](auto f) {
        auto p = good;
        f(p);
        return p;
    };
    REQUIRE_THROWS_AS(MohrCoulomb::validate(with([](auto& p) { p.E = 0; })), input_error);
    REQUIRE_THROWS_WITH(MohrCoulomb::validate(with([](auto& p) { p.E = 0; })), Contains("MohrCoulomb E"));
    REQUIRE_THROWS_WITH(MohrCoulomb::validate(with([](auto& p) { p.E = -1; })), Contains("MohrCoulomb E"));
    REQUIRE_THROWS_WITH(MohrCoulomb::validate(with([](auto& p) { p.nu = 0.5; })), Contains("MohrCoulomb nu"));
    REQUIRE_THROWS_WITH(MohrCoulomb::validate(with([](auto& p) { p.nu = -1; })), Contains("MohrCoulomb nu"));
    REQUIRE_THROWS_WITH(MohrCoulomb::validate(with([](auto& p) { p.cohesion = -1; })),
                        Contains("MohrCoulomb cohesion"));
    REQUIRE_THROWS_WITH(MohrCoulomb::validate(with([](auto& p) { p.friction = -1; })),
                        Contains("MohrCoulomb friction"));
    REQUIRE_THROWS_WITH(MohrCoulomb::validate(with([](auto& p) { p.friction = 90; })),
                        Contains("MohrCoulomb friction"));
    REQUIRE_THROWS_WITH(MohrCoulomb::validate(with([](auto& p) { p.dilation = 31; })),
                        Contains("MohrCoulomb dilation"));
    REQUIRE_THROWS_WITH(MohrCoulomb::validate(with([](auto& p) { p.dilation = -1; })),
                        Contains("MohrCoulomb dilation"));
    REQUIRE_THROWS_WITH(MohrCoulomb::validate(with([](auto& p) { p.tension = -1; })),
                        Contains("MohrCoulomb tension"));
    // a finite cut-off beyond the cone's apex c / tan phi is refused, not capped
    REQUIRE_THROWS_WITH(MohrCoulomb::validate(with([](auto& p) {
                            p.friction = 30;
                            p.tension = 1e9;
                        })),
                        Contains("MohrCoulomb tension") && Contains("apex"));
    try {
        MohrCoulomb::validate(with([](auto& p) { p.dilation = 31; }));
    } catch (const input_error& e) {
        std::printf("MC bad input: %s\n", e.what());
    }
}

TEST_CASE("Mohr-Coulomb: random strain paths never leave the yield surface", "[fdm][mc]") {
    // Random increments (up to 1e-3, rotating principal axes), the stress reset now and
    // then; after every update no surface may be violated (relative to |s1| + |s3| + c).
    struct Case {
        real c, phi, psi, t;
    };
    const std::array<Case, 6> cases{{{10e3, 30, 10, std::numeric_limits<real>::infinity()},
                                     {10e3, 30, 30, 5e3},
                                     {50e3, 0, 0, std::numeric_limits<real>::infinity()},
                                     {50e3, 0, 0, 1e300},  // a huge but finite cut-off
                                     {50e3, 0, 0, 20e3},
                                     {10e3, 45, 0, 0}}};
    std::uint64_t r = 7;
    auto rnd = [&r] {
        r = r * 6364136223846793005ULL + 1442695040888963407ULL;
        return static_cast<real>(r >> 11) / static_cast<real>(1ULL << 53) * 2 - 1;
    };
    for (const Case& k : cases) {
        auto prm = soil(k.c, k.phi, k.psi);
        prm.tension = k.t;
        MohrCoulomb::validate(prm);
        const real cut = prm.tension_cutoff(), N = prm.n_phi();
        real worst = 0;
        long plastic = 0;
        for (const real mag : {1e-5, 1e-4, 1e-3}) {
            MohrCoulomb::state st;
            SymTensor s = iso(100e3);
            for (int i = 0; i < 20000; ++i) {
                if (i % 1000 == 0)
                    s = SymTensor{-1e5 * std::abs(rnd()), -1e5 * std::abs(rnd()), -1e5 * std::abs(rnd()), 3e4 * rnd()};
                MohrCoulomb::update(prm, st, s, SymTensor{mag * rnd(), mag * rnd(), mag * rnd(), mag * rnd()});
                if (!st.elastic()) ++plastic;
                const auto v = principal(s);
                const real sc = std::abs(v[0]) + std::abs(v[2]) + prm.cohesion;
                const real fs = v[0] - v[2] * N + 2 * prm.cohesion * std::sqrt(N);
                real viol = -fs / sc;
                if (std::isfinite(cut)) viol = std::max(viol, (v[2] - cut) / sc);
                worst = std::max(worst, viol);
                REQUIRE(std::isfinite(s.xx + s.yy + s.zz + s.xy));
            }
        }
        std::printf("MC random paths c = %g phi = %g psi = %g sigma_t = %g: %ld plastic updates, worst violation %.2e\n",
                    k.c, k.phi, k.psi, cut, plastic, worst);
        REQUIRE(plastic > 1000);
        REQUIRE(worst <= 1e-12);
    }
}

TEST_CASE("Mohr-Coulomb: the return is objective (rotated in-plane axes give the rotated stress)", "[fdm][mc]") {
    // The same strain path, once in x-y and once in axes turned by 30 degrees: the
    // stresses must be the rotated ones (the return keeps principal directions).
    const auto prm = soil(10e3, 30.0, 10.0);
    const real a = 30 * deg, c = std::cos(a), s_ = std::sin(a);
    auto rotate = [&](const SymTensor& t) {  // R t R^T for the in-plane part
        return SymTensor{c * c * t.xx + s_ * s_ * t.yy - 2 * c * s_ * t.xy,
                         s_ * s_ * t.xx + c * c * t.yy + 2 * c * s_ * t.xy, t.zz,
                         c * s_ * (t.xx - t.yy) + (c * c - s_ * s_) * t.xy};
    };
    real worst = 0;
    for (const SymTensor& de : {SymTensor{0.3e-5, -1e-5, 0.3e-5, 0}, SymTensor{0.5e-5, -1e-5, 0, 0.2e-5},
                                SymTensor{1e-5, 0.2e-5, 0, 0}}) {
        MohrCoulomb::state st1, st2;
        SymTensor s1 = iso(100e3), s2 = iso(100e3);
        for (int i = 0; i < 3000; ++i) {
            MohrCoulomb::update(prm, st1, s1, de);
            MohrCoulomb::update(prm, st2, s2, rotate(de));
            const SymTensor r = rotate(s1);
            worst = std::max({worst, std::abs(r.xx - s2.xx), std::abs(r.yy - s2.yy), std::abs(r.zz - s2.zz),
                              std::abs(r.xy - s2.xy)});
            REQUIRE(st1.flags == st2.flags);
        }
        REQUIRE((st1.flags & (MohrCoulomb::shear_past | MohrCoulomb::tension_past)) != 0);
    }
    std::printf("MC objectivity: max |R s R^T - s_rotated| = %.2e Pa (of 1e5)\n", worst);
    REQUIRE(worst <= 1e-6);
}

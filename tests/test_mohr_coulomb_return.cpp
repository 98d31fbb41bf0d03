// fdm::MohrCoulomb's fast paths against their references, on random states: the
// closed-form principal stresses against Eigen's eigen-decomposition, and update()
// (closed-form returns chosen without a search) against update_ordered() (every
// return tried in FLAC's order), for Tresca, frictional, dilatant, cut-off and
// apex-at-the-origin materials; the S13 return update() makes in line; and the lane
// update against update() per triangle next to the yield surfaces, where its elastic
// exit without the square root must not hide a violation. Every case prints its
// measured figures.
#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>

#include "dfcouple/fdm/elastic.hpp"
#include "dfcouple/fdm/lanes.hpp"
#include "dfcouple/fdm/mohr_coulomb.hpp"

using namespace dfcouple;
using fdm::MohrCoulomb;

TEST_CASE("Mohr-Coulomb: the closed-form principal stresses are Eigen's eigenvalues", "[fdm][mc]") {
    std::mt19937_64 rng(13);
    std::uniform_real_distribution<real> u(-1, 1);
    real worst = 0;
    int zz_rank[3] = {0, 0, 0};
    for (int i = 0; i < 20000; ++i) {
        const real scale = std::pow(10.0, 6 * (u(rng) + 1) - 3);  // 1e-3 .. 1e9 Pa
        SymTensor s{scale * u(rng), scale * u(rng), scale * u(rng), scale * u(rng)};
        if (i % 4 == 0) s.zz = s.xx;  // ties of zz with an in-plane stress
        if (i % 8 == 1) s.xy = 0;
        const MohrCoulomb::Principal p = MohrCoulomb::principal(s);
        Eigen::Matrix3d m;
        m << s.xx, s.xy, 0, s.xy, s.yy, 0, 0, 0, s.zz;
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m, Eigen::EigenvaluesOnly);
        const Eigen::Vector3d ev = es.eigenvalues();  // ascending
        const real big = ev.cwiseAbs().maxCoeff();
        REQUIRE(p.sig[0] <= p.sig[1]);
        REQUIRE(p.sig[1] <= p.sig[2]);
        for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(p.sig[static_cast<std::size_t>(k)] - ev[k]) / big);
        ++zz_rank[p.kz];
    }
    std::printf("MC principal stresses vs Eigen: 20000 states, max difference %.2e of the largest, zz ranked "
                "1st/2nd/3rd %d/%d/%d times\n",
                worst, zz_rank[0], zz_rank[1], zz_rank[2]);
    CHECK(worst <= 1e-12);
    CHECK(std::min({zz_rank[0], zz_rank[1], zz_rank[2]}) > 1000);
}

TEST_CASE("Mohr-Coulomb: the shortcut returns are FLAC's ordered search", "[fdm][mc]") {
    struct Case {
        const char* name;
        MohrCoulomb::params p;
    };
    const real inf = std::numeric_limits<real>::infinity();
    const Case cases[] = {
        {"Tresca c = 20 kPa", {.E = 4e6, .nu = 0.4, .cohesion = 20e3, .friction = 0}},
        {"phi = 30, psi = 0", {.E = 1e8, .nu = 0.3, .cohesion = 10e3, .friction = 30}},
        {"phi = 30, psi = 10", {.E = 1e8, .nu = 0.3, .cohesion = 10e3, .friction = 30, .dilation = 10}},
        {"phi = psi = 20", {.E = 1e8, .nu = 0.25, .cohesion = 5e3, .friction = 20, .dilation = 20}},
        {"phi = 30, sigma_t = 2 kPa", {.E = 1e8, .nu = 0.3, .cohesion = 10e3, .friction = 30, .tension = 2e3}},
        {"c = 0, phi = 10 (apex at 0)", {.E = 1e8, .nu = 0.3, .cohesion = 0, .friction = 10, .tension = inf}},
    };
    std::mt19937_64 rng(2024);
    std::uniform_real_distribution<real> u(-1, 1);
    for (const Case& k : cases) {
        MohrCoulomb::validate(k.p);
        const MohrCoulomb::prepared prep = MohrCoulomb::prepare(k.p);
        const real c = k.p.cohesion, G = k.p.shear();
        real worst = 0, worst_gamma = 0;
        int plastic = 0, tension = 0, edge = 0, flags_differ = 0;
        const int n = 20000;
        for (int i = 0; i < n; ++i) {
            // a mean stress from tension (near the apex) to deep compression, a deviator
            // up to a few strengths, and a strain increment up to a few yield strains
            const real p = 100e3 * (u(rng) + 0.9), q = (2 * c + 0.5 * std::abs(p)) * (u(rng) + 1);
            SymTensor s{-p + q * u(rng), -p + q * u(rng), -p + q * u(rng), q * u(rng)};
            if (i % 3 == 0) s.zz = s.xx;  // plane strain at rest: sigma_zz = sigma_xx, the s2 = s3 edge
            const real e = (2 * c + 0.5 * std::abs(p) + 1e3) / G;
            const SymTensor de{e * u(rng), e * u(rng), i % 2 ? 0 : e * u(rng), e * u(rng)};
            MohrCoulomb::state a, b;
            a.flags = b.flags = MohrCoulomb::shear_past;
            SymTensor sa = s, sb = s;
            MohrCoulomb::update(prep, a, sa, de);
            MohrCoulomb::update_ordered(prep, b, sb, de);
            // relative to the trial stress: the scale of the round-off (at the apex the
            // returned stress is zero)
            SymTensor tr = s;
            fdm::Elastic::state none;
            fdm::Elastic::update(fdm::Elastic::params{k.p.E, k.p.nu}, none, tr, de);
            const real big = std::max({std::abs(tr.xx), std::abs(tr.yy), std::abs(tr.zz), std::abs(tr.xy), c});
            worst = std::max({worst, std::abs(sa.xx - sb.xx) / big, std::abs(sa.yy - sb.yy) / big,
                              std::abs(sa.zz - sb.zz) / big, std::abs(sa.xy - sb.xy) / big});
            if (b.plastic_shear > 0)
                worst_gamma = std::max(worst_gamma, std::abs(a.plastic_shear - b.plastic_shear) / b.plastic_shear);
            flags_differ += a.flags != b.flags;
            plastic += !b.elastic();
            tension += b.tension();
            const MohrCoulomb::Principal pb = MohrCoulomb::principal(sb);
            edge += b.shear() && (std::abs(pb.sig[1] - pb.sig[2]) <= 1e-9 * big ||
                                  std::abs(pb.sig[0] - pb.sig[1]) <= 1e-9 * big);
        }
        std::printf("MC shortcut vs ordered search, %s: %d states, plastic %d (tension %d, on an edge %d), max "
                    "stress difference %.2e of the largest, plastic shear %.2e, flags differ %d\n",
                    k.name, n, plastic, tension, edge, worst, worst_gamma, flags_differ);
        CHECK(worst <= 1e-12);
        CHECK(worst_gamma <= 1e-12);
        CHECK(flags_differ == 0);
        CHECK(plastic > n / 4);
        CHECK(edge > n / 50);
        if (std::isfinite(prep.st_cut)) CHECK(tension > n / 100);
    }
}

TEST_CASE("Mohr-Coulomb: the in-line S13 return is the ordered search's and lands on the surface", "[fdm][mc]") {
    // trials that yield in shear alone, zz the intermediate stress, away from the edges
    // and the cut-off: the return update() makes in line, without the out-of-line search
    const MohrCoulomb::params par{.E = 1e8, .nu = 0.3, .cohesion = 10e3, .friction = 30, .dilation = 10};
    const MohrCoulomb::prepared prep = MohrCoulomb::prepare(par);
    std::mt19937_64 rng(77);
    std::uniform_real_distribution<real> u(0, 1);
    real worst = 0, worst_f = 0, worst_dir = 0;
    int n = 0;
    for (int i = 0; i < 5000; ++i) {
        const real p = 50e3 + 200e3 * u(rng), th = 3.14159 * u(rng);
        // on the surface, then pushed out by a deviatoric increment along the same axes
        const real r0 = (prep.kc + (prep.nphi - 1) * p) / (prep.nphi + 1), r = r0 * (1.001 + 0.05 * u(rng));
        const real c2 = std::cos(th), s2 = std::sin(th);
        const SymTensor s{-p + r * c2, -p - r * c2, -p + 0.3 * r * (u(rng) - 0.5), r * s2};
        const real e = 1e-4 * u(rng);
        const SymTensor de{e * c2, -e * c2, 0, e * s2};
        MohrCoulomb::state a, b;
        SymTensor sa = s, sb = s;
        MohrCoulomb::update(prep, a, sa, de);
        MohrCoulomb::update_ordered(prep, b, sb, de);
        REQUIRE(a.shear());
        REQUIRE_FALSE(a.tension());
        REQUIRE(a.flags == b.flags);
        ++n;
        const real big = std::max({std::abs(s.xx), std::abs(s.yy), std::abs(s.zz), std::abs(s.xy)});
        worst = std::max({worst, std::abs(sa.xx - sb.xx) / big, std::abs(sa.yy - sb.yy) / big,
                          std::abs(sa.zz - sb.zz) / big, std::abs(sa.xy - sb.xy) / big,
                          std::abs(a.plastic_shear - b.plastic_shear) / b.plastic_shear});
        const MohrCoulomb::Principal pa = MohrCoulomb::principal(sa);
        REQUIRE(pa.kz == 1);
        worst_f = std::max(worst_f, std::abs(-pa.sig[0] + prep.nphi * pa.sig[2] - prep.kc) / big);
        // principal directions kept: the in-plane deviator turned by the same angle
        worst_dir = std::max(worst_dir, std::abs(pa.hd * s2 - sa.xy * c2) / big);
    }
    std::printf("MC in-line S13 return vs ordered search: %d states, max difference %.2e, on the surface to %.2e, "
                "directions kept to %.2e\n",
                n, worst, worst_f, worst_dir);
    CHECK(worst <= 1e-12);
    CHECK(worst_f <= 1e-12);
    CHECK(worst_dir <= 1e-12);
}

TEST_CASE("Mohr-Coulomb: the zone update is update() on each of the four triangles", "[fdm][mc]") {
    // the zone loop's update_zone() (for a zone that yielded, the four square roots in
    // one vector operation) against update() triangle by triangle, on random states
    // elastic and yielding
    const MohrCoulomb::params par{.E = 1e8, .nu = 0.3, .cohesion = 10e3, .friction = 30, .dilation = 5, .tension = 3e3};
    const MohrCoulomb::prepared prep = MohrCoulomb::prepare(par);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<real> u(-1, 1);
    real worst = 0;
    int plastic = 0, identical = 0, flags_differ = 0;
    const int n = 5000;
    for (int i = 0; i < n; ++i) {
        SymTensor s[4], de[4], r[4];
        MohrCoulomb::state a[4], b[4];
        // half the zones yielded in the last step: update_zone's vector path; else its scalar one
        if (i % 2 != 0) a[i % 4].flags = b[i % 4].flags = MohrCoulomb::shear_now | MohrCoulomb::shear_past;
        for (int k = 0; k < 4; ++k) {
            const real p = 100e3 * (u(rng) + 0.9), q = (20e3 + 0.5 * std::abs(p)) * (u(rng) + 1);
            s[k] = {-p + q * u(rng), -p + q * u(rng), -p + q * u(rng), q * u(rng)};
            const real e = 1e-3 * std::abs(u(rng));
            de[k] = {e * u(rng), e * u(rng), 0, e * u(rng)};
            r[k] = s[k];
            MohrCoulomb::update(prep, b[k], r[k], de[k]);
        }
        MohrCoulomb::update_zone(prep, a, s, de);
        for (int k = 0; k < 4; ++k) {
            const real big = std::max({std::abs(r[k].xx), std::abs(r[k].yy), std::abs(r[k].zz), std::abs(r[k].xy), 1e3});
            const real d = std::max({std::abs(s[k].xx - r[k].xx), std::abs(s[k].yy - r[k].yy),
                                     std::abs(s[k].zz - r[k].zz), std::abs(s[k].xy - r[k].xy)});
            worst = std::max(worst, d / big);
            identical += d == 0 && a[k].plastic_shear == b[k].plastic_shear;
            flags_differ += a[k].flags != b[k].flags;
            plastic += !b[k].elastic();
        }
    }
    std::printf("MC zone update vs update() per triangle: %d triangles, plastic %d, bit-identical %d, max "
                "difference %.2e, flags differ %d\n",
                4 * n, plastic, identical, worst, flags_differ);
    CHECK(worst <= 1e-12);
    CHECK(flags_differ == 0);
    CHECK(plastic > n / 2);
}

TEST_CASE("Mohr-Coulomb: the lane update near the yield surface is update() per triangle", "[fdm][mc]") {
    // Zones that stayed elastic skip the square root when the upper bounds of f13 and
    // s3 from |hd| + |xy| lie below zero by a margin: trials placed at relative distances
    // 1e-15 .. 1e-2 on both sides of the shear surface and of the cut-off (the four of a
    // zone at about the same one), zz at every rank, the in-plane directions at 0 (where
    // the bound is the radius: the margin decides) or near 22.5 degrees (where it
    // overestimates the radius most), must give update()'s bits, flags and plastic shear.
    std::mt19937_64 rng(29);
    std::uniform_real_distribution<real> u(-1, 1);
    const MohrCoulomb::params mats[] = {
        {.E = 1e8, .nu = 0.3, .cohesion = 10e3, .friction = 30, .dilation = 5},
        {.E = 1e8, .nu = 0.3, .cohesion = 0, .friction = 10},
        {.E = 1e8, .nu = 0.3, .cohesion = 20e3, .friction = 0, .tension = 5e3},
        {.E = 1e8, .nu = 0.25, .cohesion = 5e3, .friction = 25, .dilation = 5, .tension = 2e3}};
    int differ = 0, plastic = 0, elastic = 0, n = 0;
    for (const auto& par : mats) {
        const MohrCoulomb::prepared c = MohrCoulomb::prepare(par);
        const real nphi = par.n_phi(), kc = 2 * par.cohesion * std::sqrt(nphi), st = par.tension_cutoff();
        for (int z = 0; z < 4000; ++z) {
            SymTensor s[4], de[4];
            MohrCoulomb::state sl[4], ss[4];
            const real eps_zone = (u(rng) < 0 ? -1 : 1) * std::pow(10.0, -15 + 13 * 0.5 * (1 + u(rng)));
            for (int k = 0; k < 4; ++k) {
                // principal stresses on a surface: shear (s1 - N s3 + kc = 0) or, where
                // there is a cut-off, s3 = sigma_t; then the deviator scaled by 1 + eps
                const bool cut = st > 0 && std::isfinite(st) && (z + k) % 3 == 0;
                // shear: s3 on the surface; cut-off: s3 = sigma_t, s1 inside the shear surface
                real s1 = -1e5 * (1.5 + u(rng)), s3 = (s1 + kc) / nphi;
                if (cut) {
                    s3 = st;
                    s1 = st - (st - (nphi * st - kc)) * 0.5 * (1 + u(rng));
                }
                const real s2 = s1 + (s3 - s1) * 0.5 * (1 + u(rng));
                const real eps = eps_zone * (1 + 0.1 * u(rng));
                const real m = (s1 + s2 + s3) / 3;
                real p[3] = {m + (1 + eps) * (s1 - m), m + (1 + eps) * (s2 - m), m + (1 + eps) * (s3 - m)};
                if (cut) p[2] = st * (1 + eps);
                const int rank = static_cast<int>((z + 2 * k) % 3);  // which principal stress is zz
                const real zz = p[rank], a = p[rank == 0 ? 1 : 0], b = p[rank == 2 ? 1 : 2];
                const real cen = (a + b) / 2, rad = (b - a) / 2;
                const real th = z % 2 ? std::numbers::pi / 8 + 0.05 * u(rng) : 0;
                s[k] = {cen + rad * std::cos(2 * th), cen - rad * std::cos(2 * th), zz, rad * std::sin(2 * th)};
                de[k] = {1e-12 * u(rng), 1e-12 * u(rng), 0, 1e-12 * u(rng)};
                sl[k].flags = ss[k].flags = MohrCoulomb::shear_past;  // no flag of the last update: the shortcut may leave
                sl[k].plastic_shear = ss[k].plastic_shear = 1e-3;
            }
            fdm::lanes::V4 xx, yy, zz, xy, dxx, dyy, dzz, dxy;
            fdm::lanes::load(s, xx, yy, zz, xy);
            fdm::lanes::load(de, dxx, dyy, dzz, dxy);
            MohrCoulomb::update_lanes(c, sl, xx, yy, zz, xy, dxx, dyy, dzz, dxy);
            SymTensor out[4];
            fdm::lanes::store(out, xx, yy, zz, xy);
            for (int k = 0; k < 4; ++k) {
                SymTensor r = s[k];
                MohrCoulomb::update(c, ss[k], r, de[k]);
                differ += (r.xx != out[k].xx || r.yy != out[k].yy || r.zz != out[k].zz || r.xy != out[k].xy ||
                           sl[k].flags != ss[k].flags || sl[k].plastic_shear != ss[k].plastic_shear)
                              ? 1
                              : 0;
                (ss[k].elastic() ? elastic : plastic) += 1;
                ++n;
            }
        }
    }
    std::printf("MC lanes near the yield surface vs update(): %d triangles (%d plastic, %d elastic), %d differ\n", n,
                plastic, elastic, differ);
    CHECK(differ == 0);
    CHECK(plastic > n / 4);  // both sides of the surfaces are exercised
    CHECK(elastic > n / 4);
}

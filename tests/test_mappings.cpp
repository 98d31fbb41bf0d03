// Interface mappings: edge shape functions, contact velocities (seed Eqs. 3-7) and
// the two load splits (shape-function and the seed's Omega, Eqs. 15-23), checked with
// the balance helpers users call from their own tests.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "dfcouple/couple/interface.hpp"
#include "dfcouple/couple/shape.hpp"
#include "dfcouple/couple/slice.hpp"
#include "dfcouple/couple/split.hpp"
#include "dfcouple/testing/balance.hpp"

using namespace dfcouple;
using dfcouple::testing::PointLoad;

namespace {

struct RandomEdge {
    Vec2 a, b, va, vb;
};

RandomEdge random_edge(std::mt19937_64& g) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    RandomEdge e;
    e.a = Vec2(u(g), u(g)) * 10;
    do {
        e.b = e.a + Vec2(u(g), u(g)) * std::pow(10.0, 2 * u(g));  // lengths 0.01 .. 100
    } while ((e.b - e.a).norm() < 1e-3);
    e.va = Vec2(u(g), u(g));
    e.vb = Vec2(u(g), u(g));
    return e;
}

// Contacts on the edge face (the contact point is on the wall, as DEM domains report it).
std::vector<WallContact> random_contacts(std::mt19937_64& g, const RandomEdge& e, int n, bool compressive) {
    std::uniform_real_distribution<double> u(-1.0, 1.0), xi(0.0, 1.0);
    const Vec2 t = (e.b - e.a).normalized();
    const Vec2 nrm = perp(t);
    std::vector<WallContact> c;
    for (int k = 0; k < n; ++k) {
        const double s = xi(g);
        const double fn = compressive ? 0.1 + std::abs(u(g)) : u(g);
        c.push_back({e.a + s * (e.b - e.a), (fn * nrm + 0.7 * u(g) * t) * std::pow(10.0, 3 * u(g))});
    }
    return c;
}

template <class Slice>
std::vector<PointLoad> applied(const std::vector<WallContact>& c, const RandomEdge& e, const Slice& slice) {
    std::vector<PointLoad> out;
    for (const WallContact& w : c)
        out.push_back({w.point, slice.factor(w.point) * w.force,
                       edge_velocity(e.va, e.vb, edge_projection(e.a, e.b, w.point))});
    return out;
}

std::vector<PointLoad> nodal(const SplitResult& r, const RandomEdge& e) {
    return {{e.a, r.fa, e.va}, {e.b, r.fb, e.vb}};
}

}  // namespace

TEST_CASE("edge shape functions interpolate linear fields and match Eq. 6 on the segment", "[couple][mapping]") {
    std::mt19937_64 g(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double worst = 0;
    for (int k = 0; k < 1000; ++k) {
        const RandomEdge e = random_edge(g);
        const double xi = u(g);
        const Vec2 p = e.a + xi * (e.b - e.a);
        const EdgeWeights n = edge_shape(edge_projection(e.a, e.b, p));
        CHECK(n.na + n.nb == Approx(1.0).margin(1e-15));
        // a linear field f(x) = c + G x is reproduced exactly
        const Vec2 G(0.3, -1.7);
        const double fa = 2 + G.dot(e.a), fb = 2 + G.dot(e.b), fp = 2 + G.dot(p);
        worst = std::max(worst, std::abs(n.na * fa + n.nb * fb - fp) / (std::abs(fa) + std::abs(fb)));
        const EdgeWeights s = seed_distance_shape(e.a, e.b, p);
        CHECK(s.na == Approx(n.na).margin(1e-9));
        CHECK(s.nb == Approx(n.nb).margin(1e-9));
    }
    CHECK(worst < 1e-13);
    // Off the segment the distance form of Eq. 6 no longer sums to one; the projection does.
    const Vec2 a(0, 0), b(1, 0), off(0.5, 0.5);
    const EdgeWeights s = seed_distance_shape(a, b, off);
    CHECK(std::abs(s.na + s.nb - 1) > 0.1);
    CHECK(edge_projection(a, b, off) == Approx(0.5));
    CHECK(edge_projection(a, b, Vec2(-2, 1)) == 0.0);  // past A: the end-cap contact at A
    CHECK(edge_projection(a, b, Vec2(3, -1)) == 1.0);
}

TEST_CASE("contact velocities follow seed Eqs. 3-5", "[couple][mapping]") {
    // Eq. 4: v + w ez x r; a disc spinning at w = 3 rad/s, contact 0.5 m to its right
    const Vec2 vs = surface_velocity(Vec2(1, 2), 3.0, Vec2(0, 0), Vec2(0.5, 0));
    CHECK(vs.x() == Approx(1.0));
    CHECK(vs.y() == Approx(3.5));
    // Eq. 5 at xi = 0.25
    const Vec2 ve = edge_velocity(Vec2(4, 0), Vec2(0, 8), 0.25);
    CHECK(ve.x() == Approx(3.0));
    CHECK(ve.y() == Approx(2.0));
    // Eq. 3: V = wall point - particle surface point
    const Vec2 V = relative_velocity(ve, vs);
    CHECK(V.x() == Approx(2.0));
    CHECK(V.y() == Approx(-1.5));
}

TEST_CASE("shape-function split keeps force, moment and power to round-off", "[couple][mapping][balance]") {
    std::mt19937_64 g(2024);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    double wf = 0, wm = 0, wp = 0;
    for (int k = 0; k < 2000; ++k) {
        const RandomEdge e = random_edge(g);
        const auto c = random_contacts(g, e, 1 + k % 7, false);
        const SplitResult r = ShapeFunctionSplit{}(e.a, e.b, c, PlaneSlice{});
        const auto app = applied(c, e, PlaneSlice{});
        const auto nod = nodal(r, e);
        const Vec2 o(20 * u(g), 20 * u(g));
        wf = std::max(wf, dfcouple::testing::force_residual(app, nod));
        wm = std::max(wm, dfcouple::testing::moment_residual(app, nod, o));
        wp = std::max(wp, dfcouple::testing::power_residual(app, nod));
    }
    INFO("worst relative residuals: force " << wf << ", moment " << wm << ", power " << wp);
    std::printf("[couple] shape-function split, 2000 random edges: worst force %.2e, moment %.2e, power %.2e\n", wf, wm, wp);
    CHECK(wf <= 1e-12);
    CHECK(wm <= 1e-12);
    CHECK(wp <= 1e-12);
}

TEST_CASE("Omega split keeps force and moment to round-off", "[couple][mapping][balance]") {
    std::mt19937_64 g(99);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    double wf = 0, wm = 0;
    std::size_t clamped = 0;
    for (int k = 0; k < 2000; ++k) {
        const RandomEdge e = random_edge(g);
        const auto c = random_contacts(g, e, 1 + k % 5, k % 2 == 0);  // half with pulling contacts: Omega may leave [0,1]
        const SplitResult r = OmegaSplit{}(e.a, e.b, c, PlaneSlice{});
        if (r.kind == SplitCase::clamped) ++clamped;
        const auto app = applied(c, e, PlaneSlice{});
        const auto nod = nodal(r, e);
        const Vec2 o(20 * u(g), 20 * u(g));
        wf = std::max(wf, dfcouple::testing::force_residual(app, nod));
        wm = std::max(wm, dfcouple::testing::moment_residual(app, nod, o));
    }
    INFO("worst relative residuals: force " << wf << ", moment " << wm << "; clamped cases " << clamped);
    std::printf("[couple] Omega split, 2000 random edges: worst force %.2e, moment %.2e (%zu clamped)\n", wf, wm, clamped);
    CHECK(wf <= 1e-12);
    CHECK(wm <= 1e-12);
    CHECK(clamped > 0);  // the random set does exercise the clamp-with-couple branch
}

TEST_CASE("Omega split: where it is and is not power-consistent", "[couple][mapping][balance]") {
    std::mt19937_64 g(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    double single = 0, parallel = 0, rigid = 0, formula = 0, stretching_min = 1;
    for (int k = 0; k < 1000; ++k) {
        RandomEdge e = random_edge(g);
        const Vec2 t = (e.b - e.a).normalized();
        // one contact: Omega = 1 - xi, identical to the shape-function split
        {
            const auto c = random_contacts(g, e, 1, true);
            const SplitResult r = OmegaSplit{}(e.a, e.b, c, PlaneSlice{});
            single = std::max(single, dfcouple::testing::power_residual(applied(c, e, PlaneSlice{}), nodal(r, e)));
        }
        // several parallel compressive contact forces
        {
            auto c = random_contacts(g, e, 4, true);
            const Vec2 dir = c[0].force.normalized();
            for (auto& w : c) w.force = dir * (0.5 + std::abs(u(g)));
            const SplitResult r = OmegaSplit{}(e.a, e.b, c, PlaneSlice{});
            parallel = std::max(parallel, dfcouple::testing::power_residual(applied(c, e, PlaneSlice{}), nodal(r, e)));
        }
        // general forces, edge moving without stretching: (vb - va) . t = 0
        const auto c = random_contacts(g, e, 4, true);
        {
            RandomEdge rgd = e;
            rgd.vb = rgd.va + u(g) * perp(t);
            const SplitResult r = OmegaSplit{}(rgd.a, rgd.b, c, PlaneSlice{});
            rigid = std::max(rigid, dfcouple::testing::power_residual(applied(c, rgd, PlaneSlice{}), nodal(r, rgd)));
        }
        // general forces on a stretching edge: the power error is
        // (xi* F_t - sum xi_k F_k,t) (vb - va).t, with xi* = sum xi_k F_k,n / F_n
        {
            const SplitResult r = OmegaSplit{}(e.a, e.b, c, PlaneSlice{});
            const auto app = applied(c, e, PlaneSlice{});
            const auto nod = nodal(r, e);
            double p_app = 0, p_nod = 0, scale = 0;
            for (const auto& p : app) { p_app += p.force.dot(p.velocity); scale += p.force.norm() * p.velocity.norm(); }
            for (const auto& p : nod) { p_nod += p.force.dot(p.velocity); scale += p.force.norm() * p.velocity.norm(); }
            const Vec2 nrm = perp(t);
            double fn = 0, ft = 0, xfn = 0, xft = 0;
            for (const auto& w : c) {
                const double xi = edge_projection(e.a, e.b, w.point);
                fn += w.force.dot(nrm);
                ft += w.force.dot(t);
                xfn += xi * w.force.dot(nrm);
                xft += xi * w.force.dot(t);
            }
            REQUIRE(r.kind == SplitCase::regular);
            const double predicted = (xfn / fn * ft - xft) * (e.vb - e.va).dot(t);
            formula = std::max(formula, std::abs((p_nod - p_app) - predicted) / scale);
            stretching_min = std::min(stretching_min, std::abs(p_nod - p_app) / scale);
        }
    }
    INFO("single " << single << ", parallel " << parallel << ", non-stretching " << rigid
                   << ", formula mismatch " << formula << ", smallest stretching error " << stretching_min);
    CHECK(single <= 1e-12);
    CHECK(parallel <= 1e-12);
    CHECK(rigid <= 1e-12);
    CHECK(formula <= 1e-12);  // the power error is exactly the derived expression
}

TEST_CASE("Omega split degenerate cases have defined answers", "[couple][mapping]") {
    const Vec2 a(0, 0), b(2, 0);
    const RandomEdge e{a, b, Vec2::Zero(), Vec2::Zero()};
    auto balanced = [&](const std::vector<WallContact>& c, const SplitResult& r) {
        const auto app = applied(c, e, PlaneSlice{});
        const auto nod = nodal(r, e);
        return dfcouple::testing::force_residual(app, nod) <= 1e-14 &&
               dfcouple::testing::moment_residual(app, nod, Vec2(0.3, 0.7)) <= 1e-14;
    };
    SECTION("resultant parallel to the edge") {
        // a tangential force at xi = 0.75: Eq. 23's denominator is zero
        const std::vector<WallContact> c{{Vec2(1.5, 0), Vec2(3, 0)}};
        const SplitResult r = OmegaSplit{}(a, b, c, PlaneSlice{});
        CHECK(r.kind == SplitCase::parallel);
        CHECK(r.fa.x() == Approx(1.5));
        CHECK(r.fb.x() == Approx(1.5));
        CHECK(balanced(c, r));
        // the same with a moment about the centroid: carried by the normal couple
        const std::vector<WallContact> c2{{Vec2(1.5, 0), Vec2(3, 0)}, {Vec2(0.5, 0), Vec2(0, 1)}, {Vec2(1.5, 0), Vec2(0, -1)}};
        const SplitResult r2 = OmegaSplit{}(a, b, c2, PlaneSlice{});
        CHECK(r2.kind == SplitCase::parallel);
        CHECK(balanced(c2, r2));
        CHECK(r2.fa.y() == Approx(0.5));
        CHECK(r2.fb.y() == Approx(-0.5));
    }
    SECTION("pure couple") {
        const std::vector<WallContact> c{{Vec2(0.5, 0), Vec2(0, 2)}, {Vec2(1.5, 0), Vec2(0, -2)}};
        const SplitResult r = OmegaSplit{}(a, b, c, PlaneSlice{});
        CHECK(r.kind == SplitCase::couple);
        CHECK(balanced(c, r));
        CHECK(r.fa.y() == Approx(1.0));  // M = -2 N m about the centroid, -/+ (M/L) n with n = +y
        CHECK(r.fb.y() == Approx(-1.0));
    }
    SECTION("no load") {
        const SplitResult r = OmegaSplit{}(a, b, std::vector<WallContact>{}, PlaneSlice{});
        CHECK(r.kind == SplitCase::empty);
        CHECK(r.fa.norm() == 0.0);
    }
    SECTION("line of action off the segment") {
        // +1 N at xi = 0.9 and -0.5 N at xi = 0.1: resultant 0.5 N acting at xi* = 1.7
        const std::vector<WallContact> c{{Vec2(1.8, 0), Vec2(0, 1)}, {Vec2(0.2, 0), Vec2(0, -0.5)}};
        const SplitResult clamp = OmegaSplit{}(a, b, c, PlaneSlice{});
        CHECK(clamp.kind == SplitCase::clamped);
        CHECK(clamp.omega == 0.0);
        CHECK(balanced(c, clamp));
        OmegaSplit keep;
        keep.on_outside = OmegaSplit::outside::keep;
        const SplitResult kept = keep(a, b, c, PlaneSlice{});
        CHECK(kept.kind == SplitCase::outside);
        CHECK(kept.omega == Approx(-0.7));
        CHECK(kept.fb.y() == Approx(0.85));  // (1 - Omega) F: node B carries more than the load
        CHECK(balanced(c, kept));
        OmegaSplit strict;
        strict.on_outside = OmegaSplit::outside::error;
        CHECK_THROWS_AS(strict(a, b, c, PlaneSlice{}), instability_error);
        CHECK_THROWS_WITH(strict(a, b, c, PlaneSlice{}), Catch::Contains("Omega = -0.7"));
    }
}

TEST_CASE("slice policies scale contact forces for plane and axisymmetric continua", "[couple][mapping]") {
    const AxisymmetricSlice ax{0.1};
    CHECK(ax.factor(Vec2(2.0, 5.0)) == Approx(20.0));  // F r / t
    CHECK_THROWS_AS(ax.factor(Vec2(-0.1, 0)), input_error);
    CHECK_THROWS_WITH(ax.factor(Vec2(-0.1, 0)), Catch::Contains("radius") && Catch::Contains("-0.1"));
    CHECK(PlaneSlice{0.5}.factor(Vec2(1, 1)) == Approx(2.0));
    using AxInterface = EdgeWallInterface<ShapeFunctionSplit, AxisymmetricSlice>;
    CHECK_THROWS_WITH(AxInterface(ShapeFunctionSplit{}, AxisymmetricSlice{-1.0}),
                      Catch::Contains("AxisymmetricSlice.thickness") && Catch::Contains("-1"));
    // axisymmetric per-radian split keeps the balances of the scaled loads
    std::mt19937_64 g(3);
    double worst = 0;
    for (int k = 0; k < 500; ++k) {
        RandomEdge e = random_edge(g);
        e.a.x() = std::abs(e.a.x()) + 0.5;
        e.b.x() = std::abs(e.b.x()) + 0.5;
        const auto c = random_contacts(g, e, 3, true);
        for (const SplitResult& r : {ShapeFunctionSplit{}(e.a, e.b, c, ax), OmegaSplit{}(e.a, e.b, c, ax)}) {
            const auto app = applied(c, e, ax);
            worst = std::max({worst, dfcouple::testing::force_residual(app, nodal(r, e)),
                              dfcouple::testing::moment_residual(app, nodal(r, e), Vec2(0, 0))});
        }
    }
    CHECK(worst <= 1e-12);
}

// The coupler on the smallest domains a test can write: one disc resting under
// gravity on one wall whose two end nodes hang on springs. The two-body system
// (node pair of mass 2M on springs 2K, disc m on the contact spring kn) has closed-form
// frequencies, so the coupled integrator can be checked for period, energy, momentum,
// the impulse it hands across, and its stable step.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "dfcouple/couple/coupler.hpp"
#include "dfcouple/couple/interface.hpp"
#include "dfcouple/testing/balance.hpp"
#include "dfcouple/testing/disc_wall.hpp"
#include "dfcouple/testing/spring_nodes.hpp"
#include "dfcouple/testing/two_body.hpp"

using namespace dfcouple;
using dfcouple::testing::DiscWallDomain;
using dfcouple::testing::SpringNodes;

namespace {

constexpr dfcouple::testing::TwoBodyParams P{};
constexpr double m = P.disc_mass;
constexpr double kn = P.kn;
constexpr double r = P.radius;
constexpr double g = P.g;
constexpr double half = P.half_length;

using Mode = dfcouple::testing::TwoBodyMode;
Mode mode(bool high) { return dfcouple::testing::two_body_mode(P, high); }

struct Scene : dfcouple::testing::TwoBodyScene {
    Scene(double a_n, double a_p, bool anchored = true, bool gravity = true)
        : TwoBodyScene(P, a_n, a_p, anchored, gravity) {}
};

// Period from upward zero crossings of the disc's displacement about its mean.
double measured_period(Scene& s, Coupler<DiscWallDomain, SpringNodes, EdgeWallInterface<>>& c, double dt, int steps,
                       double y_eq) {
    std::vector<double> crossings;
    double prev = s.disc_y() - y_eq;
    for (int k = 0; k < steps; ++k) {
        c.step(dt);
        const double y = s.disc_y() - y_eq;
        if (prev < 0 && y >= 0) crossings.push_back(c.time() - dt * y / (y - prev));
        prev = y;
    }
    REQUIRE(crossings.size() >= 3);
    return (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
}

struct EnergyTrace {
    double first = 0, last = 0, overall = 0;  ///< largest |E - E0| / E_osc in the first, last tenth, overall
    double drift = 0;                         ///< (mean E over the last tenth - over the first) / E_osc
};

// Relative energy deviation |E - E0| / E_osc, where E_osc is the energy above the
// equilibrium. The leapfrog's stored velocities are half a step off the positions, so
// E oscillates by O((omega dt)^2) without drifting: the drift is read off the means
// (see energy_trace for the velocity estimate used).
template <class StepFn>
EnergyTrace energy_trace(Scene& s, double e_eq, long steps, StepFn&& step) {
    // E at the start of each step: positions x_n with the velocities averaged across the
    // step, (v_{n-1/2} + v_{n+1/2}) / 2, the central-difference estimate of v_n.
    std::array<Vec2, 3> v_old = s.velocities();
    double pe = s.potential();
    const double e0 = pe + s.kinetic(v_old);
    const double eosc = e0 - e_eq;
    EnergyTrace t;
    double mean_first = 0, mean_last = 0;
    const long tenth = std::max(1L, steps / 10);
    for (long k = 0; k < steps; ++k) {
        step();
        const std::array<Vec2, 3> v_new = s.velocities();
        std::array<Vec2, 3> v_mid;
        for (std::size_t i = 0; i < 3; ++i) v_mid[i] = 0.5 * (v_old[i] + v_new[i]);
        const double rel = (pe + s.kinetic(v_mid) - e0) / eosc;
        v_old = v_new;
        pe = s.potential();
        const double dev = std::abs(rel);
        if (!std::isfinite(dev)) {
            t.overall = dev;
            return t;
        }
        if (k < tenth) {
            t.first = std::max(t.first, dev);
            mean_first += rel / tenth;
        }
        if (k >= steps - tenth) {
            t.last = std::max(t.last, dev);
            mean_last += rel / tenth;
        }
        t.overall = std::max(t.overall, dev);
    }
    t.drift = mean_last - mean_first;
    return t;
}

double equilibrium_energy() {
    Scene eq(0, 0);
    return eq.energy();
}

}  // namespace

TEST_CASE("coupled oscillation period matches the two-body mass-spring value", "[couple][coupler]") {
    for (bool high : {false, true}) {
        const Mode md = mode(high);
        const double amp = 0.2 * m * g / kn / std::max(1.0, std::abs(md.ratio - 1));  // keep the contact closed
        Scene s(amp, amp * md.ratio);
        Coupler cpl(s.dem, s.fdm, s.iface);
        const double dt = 0.1 * cpl.stable_step().window;
        const double T = 2 * std::numbers::pi / std::sqrt(md.omega2);
        const double y_eq = s.node_y_eq() + r - s.overlap_eq();
        const double Tm = measured_period(s, cpl, dt, static_cast<int>(12 * T / dt), y_eq);
        INFO((high ? "high" : "low") << " mode: analytic " << T << " s, measured " << Tm << " s, dt " << dt);
        std::printf("[couple] %s mode: period analytic %.6g s, measured %.6g s, relative error %.2e\n",
                    high ? "high" : "low", T, Tm, std::abs(Tm / T - 1));
        CHECK(std::abs(Tm / T - 1) < 0.005);
    }
}

TEST_CASE("coupled stable-step estimate is conservative and within a factor 2 of the measured limit",
          "[couple][coupler]") {
    const Mode md = mode(false);
    const double amp = 0.2 * m * g / kn;
    for (int n : {1, 4}) {
        auto unstable = [&](double dt) {
            Scene s(amp, amp * md.ratio);
            Coupler cpl(s.dem, s.fdm, s.iface, CouplerOptions{n, false});
            const double e_eq = equilibrium_energy();
            const double e0 = s.energy() - e_eq;
            for (int k = 0; k < 4000; ++k) {
                cpl.step(dt);
                if (s.energy() - e_eq > 4 * e0) return true;
            }
            return false;
        };
        Scene probe(amp, amp * md.ratio);
        Coupler cpl(probe.dem, probe.fdm, probe.iface, CouplerOptions{n, true});
        const double est = cpl.stable_step().window;
        CHECK_FALSE(unstable(est));
        double lo = est, hi = 3 * est;
        REQUIRE(unstable(hi));
        for (int it = 0; it < 30; ++it) (unstable(0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
        INFO("substeps " << n << ": estimate " << est << " s, measured limit " << lo << " s, ratio " << lo / est);
        std::printf("[couple] substeps %d: stable-step estimate %.6g s, measured limit %.6g s (ratio %.3f)\n", n, est, lo,
                    lo / est);
        CHECK(lo >= est);
        CHECK(lo <= 2 * est);
        // the check is on by default: a step above the estimate stops with a message
        CHECK_THROWS_AS(cpl.step(1.01 * est), input_error);  // a refused dt, as in the DEM and the FDM
        CHECK_THROWS_WITH(cpl.step(1.01 * est), Catch::Contains("exceeds the stable estimate"));
    }
}

TEST_CASE("the coupled stable step sees the slice: a wall's stiffness reaches the nodes as k / t or k r / t",
          "[couple][coupler]") {
    // one disc resting on a wall whose nodes hang on springs; the same scene with slices t = 1, 0.25 and an
    // axisymmetric slice at radius 0.5 .. 0.6 (factor 0.6 / t on the edge's outer node)
    const auto omega_i2 = [](auto slice, double x0) {
        DiscWallDomain dem(LinearContact::params{kn, 0.5 * kn, 0.5, 0}, Vec2(0, -g));
        SpringNodes fdm;
        fdm.add_node(Vec2(x0, 0), 10, Vec2(1e4, 1e4));
        fdm.add_node(Vec2(x0 + 0.1, 0), 10, Vec2(1e4, 1e4));
        dem.add_wall(Vec2(x0, 0), Vec2(x0 + 0.1, 0));
        dem.add_disc(Vec2(x0 + 0.05, r - 1e-4), r, m);
        dem.compute_forces();
        EdgeWallInterface<ShapeFunctionSplit, decltype(slice)> iface({}, slice);
        iface.add(0, 1, 0);
        Coupler cpl(dem, fdm, iface);
        return cpl.stable_step().interface_omega2;
    };
    const double w1 = omega_i2(PlaneSlice{1.0}, 0.0);
    const double wq = omega_i2(PlaneSlice{0.25}, 0.0);
    const double wa = omega_i2(AxisymmetricSlice{0.25}, 0.5);
    std::printf("[couple] slice stiffness: omega_I^2 %.6g (t = 1), %.6g (t = 0.25), %.6g (axisymmetric, r <= 0.6, t = "
                "0.25) 1/s^2\n",
                w1, wq, wa);
    REQUIRE(w1 > 0);
    CHECK(std::abs(wq / w1 - 4) <= 1e-12);
    CHECK(std::abs(wa / w1 - 0.6 / 0.25) <= 1e-12);
}

TEST_CASE("exchange conserves momentum and hands over exactly the substep impulses", "[couple][coupler]") {
    for (int n : {1, 4, 16}) {
        // free nodes, no gravity: a disc flies into the wall and bounces off
        Scene s(0, 0.002, /*anchored=*/false, /*gravity=*/false);
        s.dem = DiscWallDomain{LinearContact::params{kn, 5e3, 0.3, 0.1}};
        s.dem.add_wall(Vec2(-half, 0), Vec2(half, 0));
        s.dem.add_disc(Vec2(0.01, r + 0.002), r, m, Vec2(0.3, -1.0), 2.0);
        Coupler cpl(s.dem, s.fdm, s.iface, CouplerOptions{n});
        const Vec2 p0 = s.dem.momentum() + s.fdm.momentum();
        const double dt = 0.2 * cpl.stable_step().window;
        double worst_p = 0, worst_j = 0;
        Vec2 handed = Vec2::Zero();
        for (int k = 0; k < 2000; ++k) {
            cpl.step(dt);
            const Vec2 p = s.dem.momentum() + s.fdm.momentum();
            worst_p = std::max(worst_p, (p - p0).norm() / (m * 1.1));
            const ExchangeRecord& rec = cpl.last_exchange();
            const double scale = rec.substep_impulse.norm() + rec.continuum_impulse.norm();
            if (scale > 0) worst_j = std::max(worst_j, (rec.substep_impulse - rec.continuum_impulse).norm() / scale);
            handed += rec.continuum_impulse;
            CHECK(rec.substeps == n);
            CHECK(rec.substep_dt * n == Approx(dt).epsilon(1e-15));
        }
        // independent books: what the discs put on the wall vs what the nodes received
        const Vec2 dem_side = s.dem.wall_impulse(0);
        const Vec2 fdm_side = s.fdm.received_impulse(0) + s.fdm.received_impulse(1);
        REQUIRE(dem_side.norm() > 0.5);  // the bounce did happen
        const double books = (dem_side - fdm_side).norm() / dem_side.norm();
        std::printf("[couple] substeps %d: momentum drift %.2e, per-step impulse mismatch %.2e, DEM/FDM impulse books "
                    "%.2e\n", n, worst_p, worst_j, books);
        INFO("substeps " << n << ": momentum drift " << worst_p << ", per-step impulse mismatch " << worst_j
                         << ", books " << books);
        CHECK(worst_p <= 1e-12);
        CHECK(worst_j <= 1e-12);
        CHECK(books <= 1e-12);
        CHECK((handed - fdm_side).norm() <= 1e-12 * dem_side.norm());
    }
}

TEST_CASE("subcycled impulse converges to the single-step value as the step shrinks", "[couple][coupler]") {
    // dropped from slightly above its rest position: the disc bounces on the springs
    auto impulse = [](int n, double h, double T) {
        Scene s(0, 0.3 * m * g / kn);
        Coupler cpl(s.dem, s.fdm, s.iface, CouplerOptions{n});
        const long windows = std::lround(T / (n * h));
        for (long k = 0; k < windows; ++k) cpl.step(n * h);
        return Vec2(s.fdm.received_impulse(0) + s.fdm.received_impulse(1));
    };
    const double T = 0.192;  // a multiple of 16 h for every h below
    for (int n : {4, 16}) {
        std::vector<double> err;
        for (double h : {1.5e-3, 0.75e-3, 0.375e-3, 0.1875e-3}) {
            const Vec2 j1 = impulse(1, h, T), jn = impulse(n, h, T);
            err.push_back((jn - j1).norm() / j1.norm());
        }
        for (std::size_t k = 1; k < err.size(); ++k) {
            const double rate = std::log2(err[k - 1] / err[k]);
            std::printf("[couple] substeps %d: impulse error %.3e -> %.3e, observed order %.2f\n", n, err[k - 1], err[k],
                        rate);
            CHECK(err[k] < err[k - 1]);
            CHECK(rate > 0.9);
        }
    }
}

TEST_CASE("undamped coupled energy stays bounded over 1e4 periods", "[couple][coupler][slow]") {
    const Mode md = mode(false);
    const double amp = 0.2 * m * g / kn;
    const double T = 2 * std::numbers::pi / std::sqrt(md.omega2);
    const double e_eq = equilibrium_energy();
    for (int n : {1, 4, 16}) {
        Scene s(amp, amp * md.ratio * 0.5);  // both modes excited
        Coupler cpl(s.dem, s.fdm, s.iface, CouplerOptions{n});
        const double dt = 0.5 * cpl.stable_step().window;
        const long steps = std::lround(1e4 * T / dt);
        const EnergyTrace t = energy_trace(s, e_eq, steps, [&] { cpl.step(dt); });
        std::printf("[couple] substeps %d, dt %.4g s, %ld steps (1e4 periods): largest energy deviation first tenth "
                    "%.3e, last tenth %.3e; drift of the mean %.2e\n",
                    n, dt, steps, t.first, t.last, t.drift);
        CHECK(t.last <= 1.05 * t.first + 1e-3);  // the oscillation does not grow
        CHECK(std::abs(t.drift) <= 5e-3);        // and its mean does not drift
        CHECK(t.overall <= 0.25);
    }
}

TEST_CASE("a lagged average of the wall loads is unstable where the impulse splitting is not",
          "[couple][coupler]") {
    const Mode md = mode(false);
    const double amp = 0.2 * m * g / kn;
    const double T = 2 * std::numbers::pi / std::sqrt(md.omega2);
    const double e_eq = equilibrium_energy();
    const int n = 4;
    Scene ref(amp, amp * md.ratio);
    Coupler cpl(ref.dem, ref.fdm, ref.iface, CouplerOptions{n});
    const double dt = 0.5 * cpl.stable_step().window, h = dt / n;
    const long steps = std::lround(300 * T / dt);
    const EnergyTrace ours = energy_trace(ref, e_eq, steps, [&] { cpl.step(dt); });

    // The lagged scheme: continuum first with the previous window's mean load, then the
    // walls move linearly to the new node positions while the discrete domain subcycles.
    Scene s(amp, amp * md.ratio);
    std::vector<Vec2> load(2, Vec2::Zero()), next(2, Vec2::Zero());
    const EnergyTrace lagged = energy_trace(s, e_eq, steps, [&] {
        const Vec2 a0 = s.fdm.node_position(0), b0 = s.fdm.node_position(1);
        for (std::size_t k = 0; k < 2; ++k) s.fdm.set_coupling_force(k, load[k] / dt);
        s.fdm.step(dt);
        const Vec2 a1 = s.fdm.node_position(0), b1 = s.fdm.node_position(1);
        next.assign(2, Vec2::Zero());
        for (int k = 0; k < n; ++k) {
            const double f = static_cast<double>(k) / n;
            s.dem.set_wall(0, WallKinematics{a0 + f * (a1 - a0), b0 + f * (b1 - b0), (a1 - a0) / dt, (b1 - b0) / dt});
            s.dem.compute_forces();
            s.iface.accumulate_loads(s.dem, s.fdm, std::span<Vec2>(next), h);
            s.dem.integrate(h);
        }
        load = next;
    });
    std::printf("[couple] 300 periods, substeps %d: largest energy deviation %.3g (impulse splitting, drift %.2e) and "
                "%.3g (lagged average)\n",
                n, ours.overall, ours.drift, lagged.overall);
    CHECK(ours.overall <= 0.25);
    CHECK(std::abs(ours.drift) <= 5e-3);
    CHECK(lagged.overall > 10.0);  // the lag pumps energy in until the disc is thrown off or through the wall
}

TEST_CASE("interface balance on a live coupled state", "[couple][balance]") {
    Scene s(0, 0.3 * m * g / kn);
    s.dem = DiscWallDomain{LinearContact::params{kn, 5e3, 0.5, 0}, Vec2(0, -g)};
    s.dem.add_wall(s.fdm.node_position(0), s.fdm.node_position(1));
    s.dem.add_disc(Vec2(0.013, s.node_y_eq() + r - 0.5 * s.overlap_eq()), r, m, Vec2(0.2, 0), 3.0);
    s.dem.add_disc(Vec2(-0.021, s.node_y_eq() + r - 0.8 * s.overlap_eq()), r, m, Vec2(-0.1, 0), -1.0);
    Coupler cpl(s.dem, s.fdm, s.iface);
    const double dt = 0.2 * cpl.stable_step().window;
    double wf = 0, wm = 0, wp = 0;
    for (int k = 0; k < 200; ++k) {
        cpl.step(dt);
        s.iface.apply_kinematics(s.fdm, s.dem);  // walls on the nodes' new positions, as the next step starts
        s.dem.compute_forces();
        const auto loads = dfcouple::testing::interface_loads(s.iface, s.dem, s.fdm);
        if (loads.applied.empty()) continue;
        wf = std::max(wf, dfcouple::testing::force_residual(loads.applied, loads.nodal));
        wm = std::max(wm, dfcouple::testing::moment_residual(loads.applied, loads.nodal, Vec2(0.3, -0.2)));
        wp = std::max(wp, dfcouple::testing::power_residual(loads.applied, loads.nodal));
    }
    INFO("force " << wf << ", moment " << wm << ", power " << wp);
    CHECK(wf <= 1e-12);
    CHECK(wm <= 1e-12);
    CHECK(wp <= 1e-12);
}

TEST_CASE("coupler and interface reject bad input with the field and value", "[couple][coupler]") {
    Scene s(0, 0);
    CHECK_THROWS_WITH((Coupler(s.dem, s.fdm, s.iface, CouplerOptions{0})),
                      Catch::Contains("substeps") && Catch::Contains("0"));
    Coupler cpl(s.dem, s.fdm, s.iface);
    CHECK_THROWS_WITH(cpl.step(-1e-3), Catch::Contains("dt") && Catch::Contains("-0.001"));
    CHECK_THROWS_AS(cpl.step(std::nan("")), input_error);
    EdgeWallInterface<> bad;
    bad.add(0, 1, 5);
    CHECK_THROWS_WITH((Coupler(s.dem, s.fdm, bad)), Catch::Contains("wall") && Catch::Contains("5"));
    CHECK_THROWS_WITH(bad.add(1, 1, 0), Catch::Contains("node_b") && Catch::Contains("1"));
    CHECK_THROWS_WITH(bad.add(0, 1, 5), Catch::Contains("already paired"));
    EdgeWallInterface<> far;
    far.add(0, 7, 0);
    CHECK_THROWS_WITH((Coupler(s.dem, s.fdm, far)), Catch::Contains("node_b") && Catch::Contains("7"));
    // an edge takes one wall, in either direction
    EdgeWallInterface<> twice;
    twice.add(0, 1, 0);
    CHECK_THROWS_WITH(twice.add(1, 0, 1), Catch::Contains("edge") && Catch::Contains("already paired with wall 0"));
}

TEST_CASE("an interface element added after the coupler was built is validated and coupled from the next step",
          "[couple][coupler]") {
    // the two-node scene; a third node and a second wall are added after the coupler, then paired
    Scene s(0, 0);
    Coupler cpl(s.dem, s.fdm, s.iface);
    const double dt = 0.2 * cpl.stable_step().window;
    cpl.step(dt);
    REQUIRE(cpl.interface_nodes().size() == 2);
    const std::size_t n2 = s.fdm.add_node(s.fdm.node_position(1) + Vec2(0.1, 0), 10, Vec2(1e4, 1e4));
    const std::size_t w2 = s.dem.add_wall(s.fdm.node_position(1), s.fdm.node_position(n2));
    s.iface.add(1, n2, w2);
    cpl.step(dt);  // validated again, the node list grown: no write past the old arrays
    CHECK(cpl.interface_nodes().size() == 3);
    CHECK(cpl.interface_nodes().back() == n2);
    // an element naming a wall the discrete side does not have is refused before either domain moves
    s.iface.add(n2, 0, 9);
    const Vec2 disc = s.dem.position(0), node = s.fdm.node_position(0);
    CHECK_THROWS_WITH(cpl.step(dt), Catch::Contains("wall") && Catch::Contains("9"));
    CHECK(s.dem.position(0) == disc);
    CHECK(s.fdm.node_position(0) == node);
}

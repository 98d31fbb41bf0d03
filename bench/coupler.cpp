// Coupler benchmark: accuracy against speed of the coupled explicit step
// (dfcouple::Coupler), on the smallest scene of tests/test_coupler.cpp: one disc
// (m = 1 kg, r = 0.01 m) resting under gravity on a wall whose two end nodes
// (M = 10 kg each) hang on springs K = 1e4 N/m; contact kn = 1e4 N/m, no damping,
// no friction. Two families of cases (docs/bench-coupled.md has the table):
//
//   low_mode_n<n>_f<f>   the low mode of the two-body system (stiffness
//                        [[2K + kn, -kn], [-kn, kn]], masses diag(2M, m)) excited
//                        alone, 50 periods at dt = f * stable_step().window with n
//                        substeps; error = |T_measured / T_analytic - 1|, the
//                        period read off the upward zero crossings of the disc's
//                        displacement about its static equilibrium.
//   impulse_n<n>_h<h>    a disc dropped from 0.3 delta_eq above its rest position;
//                        the total interface impulse the nodes receive over
//                        0.192 s, n substeps of DEM step h (window n h); error =
//                        |J - J_ref| / |J_ref| against the n = 1 run at the finest
//                        step, h_ref = h_min / 8 (the case impulse_ref_n1_h<h_ref>,
//                        error null).
//
// There is no peer program for the coupled step, so there is no ratio line.
// Every case is a fresh scene; it runs repeatedly (bench::repeat) and loop_s is
// the fastest run's loop. n = 1 (one particle), so rate = steps / loop_s in
// coupled steps (windows) per second; dofs and dem_steps come as extra fields.
//
// Usage: bench_coupler [--quick]   (quick: substeps 1 and 4 only, each case repeated
// at least twice and for 0.05 s of loops instead of 5 times and 0.4 s; the same
// reference; every line "quick": true)
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bench.hpp"
#include "dfcouple/couple/coupler.hpp"
#include "dfcouple/couple/interface.hpp"
#include "dfcouple/testing/disc_wall.hpp"
#include "dfcouple/testing/spring_nodes.hpp"
#include "dfcouple/testing/two_body.hpp"

using namespace dfcouple;
using dfcouple::testing::DiscWallDomain;
using dfcouple::testing::SpringNodes;
namespace bench = dfcouple::bench;

namespace {

// The scene of tests/test_coupler.cpp (dfcouple/testing/two_body.hpp).
constexpr dfcouple::testing::TwoBodyParams P{};
constexpr double m = P.disc_mass;
constexpr double kn = P.kn;
constexpr double g = P.g;

// Degrees of freedom the two domains integrate: the disc's x, y, rotation and the
// two nodes' x, y.
constexpr int dofs = 3 + 2 * 2;

constexpr const char* bench_name = "coupler";

using Mode = dfcouple::testing::TwoBodyMode;
Mode mode(bool high) { return dfcouple::testing::two_body_mode(P, high); }

struct Scene : dfcouple::testing::TwoBodyScene {
    Scene(double a_n, double a_p) : TwoBodyScene(P, a_n, a_p) {}
};

using SceneCoupler = Coupler<DiscWallDomain, SpringNodes, EdgeWallInterface<>>;

const int threads = bench::env_threads();

// ------------------------------------------------------------------ low mode period

constexpr double periods = 50;

struct PeriodRun {
    bench::Timing timing;
    double window = 0, dt = 0, T_measured = 0;
    long steps = 0;
    std::size_t crossings = 0;
};

PeriodRun period_run(int n, double f, const Mode& md, double T) {
    const bench::Timer wall;
    PeriodRun out;
    const double amp = 0.2 * m * g / kn / std::max(1.0, std::abs(md.ratio - 1));  // keep the contact closed
    Scene s(amp, amp * md.ratio);
    SceneCoupler cpl(s.dem, s.fdm, s.iface, CouplerOptions{n, true});
    out.window = cpl.stable_step().window;
    out.dt = f * out.window;
    out.steps = std::lround(std::ceil(periods * T / out.dt));
    const double dt = out.dt, y_eq = s.disc_y_eq();
    std::vector<double> y(static_cast<std::size_t>(out.steps) + 1);
    y[0] = s.disc_y() - y_eq;

    const bench::Timer loop;
    for (long k = 0; k < out.steps; ++k) {
        cpl.step(dt);
        y[static_cast<std::size_t>(k) + 1] = s.disc_y() - y_eq;
    }
    out.timing.loop_s = loop.seconds();

    // upward zero crossings, linearly interpolated within the step
    std::vector<double> t;
    for (std::size_t k = 1; k < y.size(); ++k)
        if (y[k - 1] < 0 && y[k] >= 0) t.push_back(dt * (static_cast<double>(k) - y[k] / (y[k] - y[k - 1])));
    out.crossings = t.size();
    out.T_measured = t.size() >= 3 ? (t.back() - t.front()) / static_cast<double>(t.size() - 1)
                                   : std::numeric_limits<double>::quiet_NaN();
    out.timing.wall_s = wall.seconds();
    return out;
}

// ------------------------------------------------------------------ interface impulse

constexpr double T_drop = 0.192;  // a multiple of 16 h for every h below

struct ImpulseRun {
    bench::Timing timing;
    double window = 0;
    long windows = 0;
    Vec2 J = Vec2::Zero();
};

ImpulseRun impulse_run(int n, double h) {
    const bench::Timer wall;
    ImpulseRun out;
    // dropped from slightly above its rest position: the disc bounces on the springs
    Scene s(0, 0.3 * m * g / kn);
    SceneCoupler cpl(s.dem, s.fdm, s.iface, CouplerOptions{n, true});
    out.window = cpl.stable_step().window;
    out.windows = std::lround(T_drop / (n * h));
    const double dt = n * h;

    const bench::Timer loop;
    for (long k = 0; k < out.windows; ++k) cpl.step(dt);
    out.timing.loop_s = loop.seconds();

    out.J = s.fdm.received_impulse(0) + s.fdm.received_impulse(1);
    out.timing.wall_s = wall.seconds();
    return out;
}

std::string token(double x) { return fmt::format("{:g}", x); }

}  // namespace

int main(int argc, char** argv) try {
    const bench::Timer total;
    const bool quick = bench::parse_quick_only(argc, argv, "bench_coupler");
    const bench::RepeatPolicy policy = quick ? bench::RepeatPolicy{2, 200, 0.05} : bench::RepeatPolicy{5, 2000, 0.4};
    const std::vector<int> substeps = quick ? std::vector<int>{1, 4} : std::vector<int>{1, 4, 16};
    bench::note("bench_coupler: disc on a spring-supported wall (M = {} kg, K = {:g} N/m, m = {} kg, kn = {:g} N/m), "
                "threads {}\n",
                P.node_mass, P.anchor, m, kn, threads);

    // --- family 1: period of the low mode
    const Mode md = mode(false);
    const double T = 2 * std::numbers::pi / std::sqrt(md.omega2);
    bench::note("low mode: omega = {:.6g} rad/s, T = {:.6g} s, disc/node amplitude ratio {:.6g}; {} periods per case\n",
                std::sqrt(md.omega2), T, md.ratio, periods);
    bench::note("{:>9} {:>5} {:>11} {:>7} {:>11} {:>11} {:>11} {:>6}\n", "substeps", "f", "dt (s)", "steps", "error",
                "loop (s)", "steps/s", "runs");
    for (int n : substeps) {
        for (double f : {0.05, 0.1, 0.2, 0.4, 0.8}) {
            PeriodRun first;
            bool have_first = false;
            const bench::Repeated rep = bench::repeat(
                [&] {
                    PeriodRun p = period_run(n, f, md, T);
                    if (!have_first) {
                        first = p;
                        have_first = true;
                    }
                    return p.timing;
                },
                policy);
            const std::string family = fmt::format("low_mode_n{}", n);
            bench::Record rec{.bench = bench_name,
                              .code = "dfcouple",
                              .case_name = fmt::format("{}_f{}", family, token(f)),
                              .family = family,
                              .n = 1,
                              .steps = first.steps,
                              .threads = threads,
                              .loop_s = rep.best.loop_s,
                              .wall_s = rep.best.wall_s,
                              .error = std::abs(first.T_measured / T - 1)};
            bench::record(rec)
                .add("substeps", n)
                .add("dt", first.dt)
                .add("dt_over_estimate", f)
                .add("window", first.window)
                .add("h", first.dt / n)
                .add("omega_dt", std::sqrt(md.omega2) * first.dt)
                .add("periods", periods)
                .add("crossings", static_cast<std::int64_t>(first.crossings))
                .add("T_analytic", T)
                .add("T_measured", first.T_measured)
                .add("dofs", dofs)
                .add("dem_steps", first.steps * n)
                .add("runs", rep.runs)
                .add("loop_s_median", rep.median_loop_s)
                .add("load1", bench::load_average())
                .print();
            bench::note("{:>9} {:>5} {:>11.4e} {:>7} {:>11.3e} {:>11.3e} {:>11.4g} {:>6}\n", n, token(f), first.dt,
                        first.steps, rec.error, rec.loop_s, rec.rate(), rep.runs);
        }
    }

    // --- family 2: interface impulse of a dropped disc
    const std::vector<double> hs{1.5e-3, 0.75e-3, 0.375e-3, 0.1875e-3, 0.09375e-3};
    const double h_ref = hs.back() / 8;
    bench::note("dropped disc: total interface impulse over {} s against n = 1 at h_ref = {:g} s\n", T_drop, h_ref);
    bench::note("{:>9} {:>11} {:>7} {:>11} {:>11} {:>11} {:>6}\n", "substeps", "h (s)", "windows", "error", "loop (s)",
                "steps/s", "runs");

    struct Case {
        int n;
        double h;
        bool reference;
    };
    std::vector<Case> cases{{1, h_ref, true}};
    for (int n : substeps)
        for (double h : hs) cases.push_back({n, h, false});

    Vec2 J_ref = Vec2::Zero();
    for (const Case& c : cases) {
        ImpulseRun first;
        bool have_first = false;
        const bench::Repeated rep = bench::repeat(
            [&] {
                ImpulseRun p = impulse_run(c.n, c.h);
                if (!have_first) {
                    first = p;
                    have_first = true;
                }
                return p.timing;
            },
            policy);
        if (c.reference) J_ref = first.J;
        const std::string family = c.reference ? "impulse_ref" : fmt::format("impulse_n{}", c.n);
        const std::string case_name =
            c.reference ? fmt::format("impulse_ref_n1_h{}", token(c.h)) : fmt::format("{}_h{}", family, token(c.h));
        const double dt = c.n * c.h;
        bench::Record rec{.bench = bench_name,
                          .code = "dfcouple",
                          .case_name = case_name,
                          .family = family,
                          .n = 1,
                          .steps = first.windows,
                          .threads = threads,
                          .loop_s = rep.best.loop_s,
                          .wall_s = rep.best.wall_s,
                          .error = c.reference ? bench::no_error : (first.J - J_ref).norm() / J_ref.norm()};
        bench::record(rec)
            .add("substeps", c.n)
            .add("dt", dt)
            .add("dt_over_estimate", dt / first.window)
            .add("window", first.window)
            .add("h", c.h)
            .add("t_end", T_drop)
            .add("impulse_x", first.J.x())
            .add("impulse_y", first.J.y())
            .add("reference", c.reference)
            .add("dofs", dofs)
            .add("dem_steps", first.windows * c.n)
            .add("runs", rep.runs)
            .add("loop_s_median", rep.median_loop_s)
            .add("load1", bench::load_average())
            .print();
        bench::note("{:>9} {:>11.4e} {:>7} {:>11} {:>11.3e} {:>11.4g} {:>6}{}\n", c.n, c.h, first.windows,
                    c.reference ? std::string("-") : fmt::format("{:.3e}", rec.error), rec.loop_s, rec.rate(),
                    rep.runs, c.reference ? "  (reference)" : "");
    }
    bench::note("bench_coupler: done in {:.2f} s\n", total.seconds());
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_coupler: %s\n", e.what());
    return 1;
}

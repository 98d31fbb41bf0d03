// DEM speed-accuracy: the time-step safety factor f (dt = f x critical_dt(), the
// Domain's own stability estimate for the bodies before the impact) swept over the
// impacts of tests/test_dem.cpp, against their closed forms:
//
//   normal_<pair>_e<e>_f<f>   linear spring + unclipped dashpot (dem::LinearContact,
//       zeta from e), disc-disc and disc-wall, e = 0.9, 0.5, 0.1:
//       error = |e_measured / e - 1|, e = exp(-pi zeta / sqrt(1 - zeta^2)); the contact
//       duration error against pi / omega_d comes along as duration_error.
//   oblique_theta<deg>_f<f>   a disc hitting a wall at 60 degrees from the normal with
//       friction mu = 0.1, e = 0.9 (gross sliding: tan theta > 3 mu (1 + e)):
//       error = max(|v_t' / v_t'exact - 1|, |omega' / omega'exact - 1|) against the
//       rigid-body impulse solution v_t' = v_t - mu (1 + e) v_n, omega' = -2 mu (1 + e) v_n / r;
//       its two parts come along as vt_error and spin_error. The floor at small f is the
//       model's (docs/bench-dem.md): the torque arm r - overlap shortens the spin (~ overlap / r),
//       and the unclipped dashpot's pull at the end of the contact, under the cap mu |F_n|,
//       adds tangential impulse (vt_error 2.6e-4), which partly cancels the arm in the spin.
//
// Each case runs the impact at 8 contact-onset phases (the gap is closed in 2 + k/8
// steps, k = 0..7): `error` is the mean of the 8 errors, `error_max` the largest; the
// error of a single run depends on where in a step the contact begins.
// Cost: steps of the impact and loop_s (the fastest of repeated runs, bench::repeat);
// n = 1 or 2 bodies. Every run bypasses the Domain's stable-step guard (f may exceed its
// DomainOptions::safety); a run that goes unstable is written with error null and
// "unstable": true.
//
// Every line carries its scene (the impact: normal_<pair>_e<e> or oblique_theta60, the
// Pareto group of scripts/plot_bench.py, so that the corrected and the _plain cases of an
// impact share one front) and timing_correction (DomainOptions::correct_contact_timing).
//
// Usage: bench_dem_impact [--quick]   (quick: f in {0.01, 0.1, 0.5, 0.8}, both timing
// corrections, fewer repeats; every line "quick": true)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bench.hpp"
#include "dfcouple/dem/domain.hpp"

using namespace dfcouple;
namespace bench = dfcouple::bench;

namespace {

constexpr const char* bench_name = "dem_impact";
constexpr double pi = std::numbers::pi;
constexpr double rho = 2650, R = 0.01;

double zeta_of(double e) { return -std::log(e) / std::sqrt(pi * pi + std::log(e) * std::log(e)); }

struct Outcome {
    double vn = 0, vt = 0, w = 0;  // the measured rebound quantities
    long steps = 0, contact_passes = 0;
    bool unstable = false;
};

enum class Scene { pair, wall, oblique };

// DomainOptions::correct_contact_timing of the runs: the sweep runs with it on (the
// default) and off (the plain sampled scheme, family suffix "_plain").
bool timing_correction = true;

dem::Domain<> make(Scene s, double kn, double mu, double zeta, double v, double theta, double gap) {
    dem::DomainOptions o;
    o.check_stable_step = false;
    o.correct_contact_timing = timing_correction;
    dem::Domain<> d(LinearContact::params{kn, kn, mu, zeta}, o);
    if (s == Scene::pair) {
        d.add_disc(Vec2(-R - 0.5 * gap, 0), R, rho, Vec2(v, 0));
        d.add_disc(Vec2(R + 0.5 * gap, 0), R, rho, Vec2(-v, 0));
    } else {
        d.add_wall(Vec2(-1, 0), Vec2(1, 0));
        d.add_disc(Vec2(0, R + gap), R, rho, Vec2(v * std::sin(theta), -v * std::cos(theta)));
    }
    return d;
}

// The impact starts from a gap that the bodies close in `2 + phase` steps, so that the
// contact begins at the fraction `phase` of a step: the onset error depends on it.
Outcome run(Scene s, double kn, double mu, double zeta, double v, double theta, double f, double phase,
            double& dt_out) {
    double dt = 0;
    {
        dem::Domain<> probe = make(s, kn, mu, zeta, v, theta, 1e-4);
        probe.compute_forces();
        dt = f * probe.critical_dt();
    }
    const double closing = s == Scene::pair ? 2 * v : v * std::cos(theta);
    dem::Domain<> d = make(s, kn, mu, zeta, v, theta, (2 + phase) * closing * dt);
    d.compute_forces();
    dt_out = dt;
    Outcome o;
    bool touched = false;
    try {
        d.integrate(dt);
        for (long k = 1; k < 10000000; ++k) {
            d.compute_forces();
            const bool c = d.contact_count() + d.wall_contact_count() > 0;
            if (c) {
                touched = true;
                ++o.contact_passes;
            } else if (touched) {
                d.integrate(dt);  // the pass after the release carries its timing correction
                break;
            }
            d.integrate(dt);
            o.steps = k + 1;
        }
    } catch (const instability_error&) {
        o.unstable = true;
        return o;
    }
    if (s == Scene::pair) {
        o.vn = d.velocity(1).x() - d.velocity(0).x();
    } else {
        o.vn = d.velocity(0).y();
        o.vt = d.velocity(0).x();
        o.w = d.spin(0);
    }
    return o;
}

}  // namespace

int main(int argc, char** argv) try {
    const bool quick = bench::parse_quick_only(argc, argv, "bench_dem_impact");
    const std::vector<double> factors = quick ? std::vector<double>{0.01, 0.1, 0.5, 0.8}
                                              : std::vector<double>{0.005, 0.01, 0.02, 0.05, 0.1, 0.2,
                                                                    0.4,   0.5,  0.6,  0.8,  0.95};
    const bench::RepeatPolicy policy = quick ? bench::RepeatPolicy{.min_runs = 2, .max_runs = 10, .min_total_s = 0.005}
                                             : bench::RepeatPolicy{.min_runs = 3, .max_runs = 50, .min_total_s = 0.02};
    constexpr int phases = 8;  // contact onsets at 0, 1/8, ..., 7/8 of a step
    const double v = 0.5;
    bench::note("{:<22} {:>5} {:>7} {:>10} {:>10} {:>10} {:>9}\n", "case", "f", "steps", "mean err", "max err",
                "2nd err", "loop_s");
    // One case: the impact at every onset phase, timed together (repeat()), the error the
    // mean over the phases of |measured / exact - 1| (the max comes along).
    struct Errors {
        double main = 0, second = 0;
        double vt = 0, spin = 0;  // the oblique impact's two parts of `main`
    };
    auto sweep = [&](Scene s, const std::string& scene, const std::string& family, const char* second_name, double kn,
                     double mu, double zeta, double theta, auto&& errors) {
        for (double f : factors) {
            bench::Timer wall;
            std::vector<Outcome> out(phases);
            double dt = 0;
            const bench::Repeated rep = bench::repeat(
                [&] {
                    bench::Timer t;
                    for (int k = 0; k < phases; ++k) out[k] = run(s, kn, mu, zeta, v, theta, f, k / double(phases), dt);
                    const double each = t.seconds() / phases;
                    return bench::Timing{each, each};
                },
                policy);
            double mean = 0, mx = 0, second = 0, steps = 0, vt = 0, spin = 0;
            bool unstable = false;
            for (const Outcome& o : out) {
                unstable = unstable || o.unstable;
                const Errors e = errors(o, dt);
                mean += e.main / phases;
                mx = std::max(mx, e.main);
                second += e.second / phases;
                vt += e.vt / phases;
                spin += e.spin / phases;
                steps += static_cast<double>(o.steps) / phases;
            }
            bench::Record r{.bench = bench_name,
                            .case_name = fmt::format("{}_f{}", family, f),
                            .family = family,
                            .n = s == Scene::pair ? 2 : 1,
                            .steps = std::lround(steps),
                            .threads = 1,
                            .loop_s = rep.best.loop_s,
                            .wall_s = wall.seconds(),
                            .error = unstable ? bench::no_error : mean};
            bench::JsonLine line = bench::record(r);
            line.add("scene", scene)
                .add("timing_correction", timing_correction)
                .add("safety", f)
                .add("dt", dt)
                .add("error_max", unstable ? bench::no_error : mx)
                .add(second_name, unstable ? bench::no_error : second)
                .add("phases", phases)
                .add("unstable", unstable)
                .add("runs", rep.runs);
            if (s == Scene::oblique)
                line.add("vt_error", unstable ? bench::no_error : vt).add("spin_error", unstable ? bench::no_error : spin);
            line.print();
            bench::note("{:<22} {:>5} {:>7.1f} {:>10.3e} {:>10.3e} {:>10.3e} {:>9.2e}{}\n", family, f, steps, mean, mx,
                        second, rep.best.loop_s, unstable ? " unstable" : "");
        }
    };
    for (bool corrected : {true, false}) {
    timing_correction = corrected;
    const std::string suffix = corrected ? "" : "_plain";
    // normal impacts: restitution, and the contact duration as the second error
    const double kn = 1e5;
    for (const Scene s : {Scene::pair, Scene::wall})
        for (double e : {0.9, 0.5, 0.1}) {
            const double zeta = zeta_of(e);
            const double m = rho * pi * R * R, meff = s == Scene::pair ? m / 2 : m;
            const double wn = std::sqrt(kn / meff), tc = pi / (wn * std::sqrt(1 - zeta * zeta));
            const std::string scene = fmt::format("normal_{}_e{}", s == Scene::pair ? "pair" : "wall", e);
            sweep(s, scene, scene + suffix, "duration_error", kn, 0, zeta, 0, [&](const Outcome& o, double dt) {
                const double e_meas = s == Scene::pair ? o.vn / (2 * v) : o.vn / v;
                return Errors{std::abs(e_meas / e - 1), std::abs(static_cast<double>(o.contact_passes) * dt / tc - 1)};
            });
        }
    // oblique impact, gross sliding: tangential and angular rebound; the normal
    // restitution as the second error
    {
        const double kn_o = 1e8, mu = 0.1, e = 0.9, theta = 60 * pi / 180;
        const double vn = v * std::cos(theta), vt = v * std::sin(theta);
        const double vt_exact = vt - mu * (1 + e) * vn, w_exact = -2 * mu * (1 + e) * vn / R;
        sweep(Scene::oblique, "oblique_theta60", "oblique_theta60" + suffix, "restitution_error", kn_o, mu, zeta_of(e),
              theta, [&](const Outcome& o, double) {
                  const double vt_err = std::abs(o.vt / vt_exact - 1), spin_err = std::abs(o.w / w_exact - 1);
                  return Errors{std::max(vt_err, spin_err), std::abs(o.vn / (e * vn) - 1), vt_err, spin_err};
              });
    }
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_dem_impact: %s\n", e.what());
    return 1;
}

// FDM zone-loop benchmark: zone-steps per second of fdm::Domain on square grids of
// 1 m zones (100x100, 200x200, 400x400), the scene of the yardstick kernel
// ../shared/limits/flac2d.cpp: rho = 2000 kg/m^3, E = 100 MPa, nu = 0.3, gravity,
// fixed base, rollers on the sides, local damping 0.8, plane strain, mixed
// discretization. Cases (family "<material>_t<threads>", case "<family>_<n>"):
//
//   elastic      fdm::Elastic
//   mc           fdm::MohrCoulomb c = 10 kPa, phi = 30 (the yardstick's; no zone yields)
//   mc_yield     fdm::MohrCoulomb c = 0, phi = 10, every zone yielding at every step:
//                the geostatic stress at the active limit (sigma_xx = K_a sigma_yy,
//                K_a = 1 / N_phi = 0.70; sigma_zz halfway, the intermediate one) and a
//                slow uniform oedometric compression (the top moved down at 1e-5 H per
//                second, the nodes started on the linear velocity profile, so nothing
//                waits for a wave): the elastic trial heads for K0 = 0.43 < K_a, out of
//                the cone, in every triangle (yield_fraction; yield_fraction_min below)
//
// each with 1 and 2 OpenMP threads (omp_set_num_threads; a build without OpenMP runs
// 1 thread only). Every case is a fresh domain stepped for a warm-up, then timed
// (bench::repeat, the fastest loop). Extra fields: ns_per_zone_step, yield_fraction
// (of the last timed step), speedup (2 threads over 1, same case), load (the 1-minute
// load average).
//
// Then, on one thread, the three cases interleaved (the machine's speed drifts by tens
// of percent within minutes, so separate cases do not compare): per size one domain
// of each, warmed up, then rounds of a timed chunk of steps of each in turn; a line per
// size (case "interleaved_<n>") with the median ns per zone-step of each over the
// rounds, the ratios of the medians to elastic's (mc_ratio, mc_yield_ratio) and the
// least yield fraction of mc_yield over every step of its warm-up and after every
// chunk (yield_fraction_min).
//
// Then our elastic step and the yardstick interleaved (as bench/dem_dense.cpp does ours
// and LAMMPS): the yardstick is compiled (g++ -O3 -march=native, into a temporary
// folder), and per size one elastic domain of ours, warmed up, and the yardstick take
// turns (7, 5 quick): the median of 7 timed chunks of S steps of ours in a row, then
// one run of the yardstick process on the same grid, which times itself the same way
// (a warm-up chunk, then the median of 7 chunks of S steps; it is a separate program,
// so a turn is a whole run of it). S is set from our warm-up so that a chunk (a
// sample) lasts >= 0.2 s (0.1 s quick). Per size a yardstick line
// ("code": "yardstick", the median of its turns) and a ratio line (rate: the median
// over the turns of our rate over the yardstick's in the same turn; ratio_min,
// ratio_max: the spread; sample_s_min: the shortest turn's median chunk of either
// code); the LAST line is
//   {"ratio_vs_yardstick_200": R}
// (R > 1: dfcouple is faster). The yardstick's path can be overridden with the
// environment variable DFCOUPLE_YARDSTICK_FLAC2D; when it cannot be built, R is null.
//
// Usage: bench_fdm_zones [--quick] [--only cases|interleaved|yardstick]
//   --quick  the separate cases (one timed run each) and the interleaved ones on 100x100
//            and 200x200 with fewer steps and rounds, the yardstick on 200x200 alone; every line also
//            carries "quick": true (the whole run well under a minute)
//   --only   one part of the run (for profiling; the last line is printed only with
//            the yardstick part)
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "bench.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/fdm/mohr_coulomb.hpp"

using namespace dfcouple;
namespace bench = dfcouple::bench;

namespace {

constexpr const char* bench_name = "fdm_zones";
constexpr double rho = 2000, E = 1e8, nu = 0.3;

fdm::Mesh square_grid(std::size_t n) {
    const auto xs = fdm::graded_axis(0, static_cast<real>(n), n);
    return fdm::rectangle_grid(xs, xs);
}

template <class Domain>
void set_up(Domain& d) {
    d.fix("bottom", fdm::Fix::xy);
    d.fix("left", fdm::Fix::x);
    d.fix("right", fdm::Fix::x);
    d.set_gravity(Vec2(0, -9.81));
}

// mc_yield's start: the geostatic stress at the active limit, the top moved down and
// every node on the linear velocity profile of a uniform compression (1e-5 / s).
template <class Domain>
void start_yielding(Domain& d, const fdm::MohrCoulomb::params& p, std::size_t n) {
    const real H = static_cast<real>(n), ka = 1 / p.n_phi(), gamma = rho * 9.81, rate = 1e-5;
    d.initialize_stress([&](const Vec2& c) {
        const real syy = -gamma * (H - c.y());
        return SymTensor{ka * syy, syy, 0.5 * (1 + ka) * syy, 0};
    });
    d.prescribe_velocity("top", Vec2(0, -rate * H), fdm::Fix::y);
    for (std::size_t i = 0; i < d.node_count(); ++i) d.set_node_velocity(i, Vec2(0, -rate * d.node_position(i).y()));
}

template <class Domain>
double yield_fraction(const Domain& d) {
    if constexpr (std::is_same_v<typename Domain::constitutive_type, fdm::MohrCoulomb>) {
        std::size_t y = 0;
        for (std::size_t z = 0; z < d.zone_count(); ++z)
            for (int t = 0; t < 4; ++t) y += d.triangle_state(z, t).elastic() ? 0 : 1;
        return static_cast<double>(y) / (4.0 * static_cast<double>(d.zone_count()));
    } else {
        return 0.0;
    }
}

bool quick_run = false;  // --quick: every line says so

struct Result {
    bench::Record rec;
    double yield = 0;
};

// warm: steps before timing (lets the MC cases reach their plastic state).
template <class Domain>
Result run_case(const std::string& material, const typename Domain::params& mat, std::size_t n, int threads,
                std::int64_t steps, std::int64_t warm, bool yielding = false) {
#ifdef _OPENMP
    omp_set_num_threads(threads);
#endif
    Result out;
    const auto rep = bench::repeat(
        [&] {
            bench::Timer wall;
            Domain d(square_grid(n), mat, rho);
            set_up(d);
            if constexpr (std::is_same_v<typename Domain::constitutive_type, fdm::MohrCoulomb>)
                if (yielding) start_yielding(d, mat, n);
            const real dt = 0.9 * d.critical_dt();
            for (std::int64_t s = 0; s < warm; ++s) d.step(dt);
            bench::Timer loop;
            for (std::int64_t s = 0; s < steps; ++s) d.step(dt);
            const double loop_s = loop.seconds();
            out.yield = yield_fraction(d);
            bench::do_not_optimize(d.unbalanced_force_ratio());
            return bench::Timing{loop_s, wall.seconds()};
        },
        quick_run ? bench::RepeatPolicy{.min_runs = 1, .max_runs = 2, .min_total_s = 0.2}
                  : bench::RepeatPolicy{.min_runs = 2, .max_runs = 5, .min_total_s = 0.5});
    const std::string family = fmt::format("{}_t{}", material, threads);
    out.rec = bench::Record{.bench = bench_name,
                            .case_name = fmt::format("{}_{}", family, n),
                            .family = family,
                            .n = static_cast<std::int64_t>(n * n),
                            .steps = steps,
                            .threads = threads,
                            .loop_s = rep.best.loop_s,
                            .wall_s = rep.best.wall_s};
    return out;
}

// The median of v (NaN when empty).
double median(std::vector<double> v) {
    if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
    std::sort(v.begin(), v.end());
    const std::size_t k = v.size() / 2;
    return v.size() % 2 ? v[k] : 0.5 * (v[k - 1] + v[k]);
}

// The interleaved comparison on one thread (see the header): median ns per zone-step
// of each case over `rounds` rounds of `chunk` steps each.
struct Interleaved {
    double elastic = 0, mc = 0, mc_yield = 0, yield_min = 1;
};
Interleaved interleaved(std::size_t n, const fdm::Elastic::params& el, const fdm::MohrCoulomb::params& mc,
                        const fdm::MohrCoulomb::params& mcy, int rounds, std::int64_t chunk) {
#ifdef _OPENMP
    omp_set_num_threads(1);
#endif
    fdm::Domain<fdm::Elastic> de(square_grid(n), el, rho);
    fdm::Domain<fdm::MohrCoulomb> dm(square_grid(n), mc, rho), dy(square_grid(n), mcy, rho);
    set_up(de);
    set_up(dm);
    set_up(dy);
    start_yielding(dy, mcy, n);
    const real dte = 0.9 * de.critical_dt(), dtm = 0.9 * dm.critical_dt(), dty = 0.9 * dy.critical_dt();
    Interleaved r;
    for (std::int64_t s = 0; s < chunk; ++s) {  // warm-up; mc_yield's fraction checked at every step
        de.step(dte);
        dm.step(dtm);
        dy.step(dty);
        r.yield_min = std::min(r.yield_min, yield_fraction(dy));
    }
    std::vector<double> te, tm, ty;
    const double zs = static_cast<double>(n * n) * static_cast<double>(chunk);
    auto timed = [&](auto& d, real dt) {
        bench::Timer t;
        for (std::int64_t s = 0; s < chunk; ++s) d.step(dt);
        return 1e9 * t.seconds() / zs;
    };
    for (int k = 0; k < rounds; ++k) {
        te.push_back(timed(de, dte));
        tm.push_back(timed(dm, dtm));
        ty.push_back(timed(dy, dty));
        r.yield_min = std::min(r.yield_min, yield_fraction(dy));
    }
    bench::do_not_optimize(de.unbalanced_force_ratio() + dm.unbalanced_force_ratio() + dy.unbalanced_force_ratio());
    r.elastic = median(te);
    r.mc = median(tm);
    r.mc_yield = median(ty);
    return r;
}

// The yardstick: build once, run per size; its rate from "-> R zone-steps/s".
struct Yardstick {
    std::filesystem::path exe;
    bool ok = false;

    Yardstick() {
        const char* env = std::getenv("DFCOUPLE_YARDSTICK_FLAC2D");
        const std::filesystem::path src = env && *env ? env : "/work/shared/limits/flac2d.cpp";
        const std::filesystem::path dir = std::filesystem::temp_directory_path() / "dfcouple_bench_fdm_zones";
        std::error_code ec;
        std::filesystem::create_directories(dir, ec);
        exe = dir / "flac2d";
        if (!std::filesystem::exists(src)) {
            bench::note("yardstick source {} not found: no ratio\n", src.string());
            return;
        }
        const std::string cmd =
            fmt::format("g++ -O3 -march=native -std=c++17 '{}' -o '{}' 2>&1", src.string(), exe.string());
        bench::note("building the yardstick: {}\n", cmd);
        ok = std::system(cmd.c_str()) == 0;
        if (!ok) bench::note("yardstick build failed: no ratio\n");
    }

    // zone-steps/s of `flac2d n steps` (7 timed repetitions of steps / 7), NaN on failure.
    [[nodiscard]] double rate(std::size_t n, std::int64_t steps, double& loop_s) const {
        loop_s = std::numeric_limits<double>::quiet_NaN();
        if (!ok) return std::numeric_limits<double>::quiet_NaN();
        const std::filesystem::path out = exe.parent_path() / fmt::format("out_{}.txt", n);
        const std::string cmd = fmt::format("'{}' {} {} > '{}'", exe.string(), n, steps, out.string());
        if (std::system(cmd.c_str()) != 0) return std::numeric_limits<double>::quiet_NaN();
        std::ifstream f(out);
        std::stringstream ss;
        ss << f.rdbuf();
        const std::string text = ss.str();
        bench::note("yardstick: {}", text);
        const auto arrow = text.find("-> ");
        const auto med = text.find("median ");
        if (arrow == std::string::npos) return std::numeric_limits<double>::quiet_NaN();
        if (med != std::string::npos) loop_s = std::strtod(text.c_str() + med + 7, nullptr);
        return std::strtod(text.c_str() + arrow + 3, nullptr);
    }
};

// Our elastic single-thread step and the yardstick interleaved on the n x n grid (see
// the header): `samples` turns of each, a sample >= sample_s. Per turn our ns per
// zone-step, the yardstick's (the median of its process's repetitions) and the ratio.
struct AgainstYardstick {
    std::int64_t steps = 0;
    std::vector<double> ours_ns, peer_ns, ours_s, peer_s, ratio;
};
AgainstYardstick against_yardstick(const Yardstick& y, std::size_t n, const fdm::Elastic::params& el, int samples,
                                   double sample_s) {
#ifdef _OPENMP
    omp_set_num_threads(1);
#endif
    fdm::Domain<fdm::Elastic> d(square_grid(n), el, rho);
    set_up(d);
    const real dt = 0.9 * d.critical_dt();
    // warm-up, which also sets the steps of a sample: at least 20 steps and a quarter sample
    std::int64_t warm = 0;
    bench::Timer t;
    while (warm < 20 || t.seconds() < 0.25 * sample_s) {
        d.step(dt);
        ++warm;
    }
    const double step_s = t.seconds() / static_cast<double>(warm);
    AgainstYardstick r;
    // 1.5 x: on a loaded machine the warm-up's pace wanders by tens of percent
    r.steps = static_cast<std::int64_t>(std::ceil(1.5 * sample_s / step_s));
    const double zs = static_cast<double>(n * n) * static_cast<double>(r.steps);
    for (int k = 0; k < samples && y.ok; ++k) {
        // ours as the yardstick's process times itself: the median of 7 chunks in a row
        std::vector<double> chunks;
        for (int j = 0; j < 7; ++j) {
            bench::Timer c;
            for (std::int64_t s = 0; s < r.steps; ++s) d.step(dt);
            chunks.push_back(c.seconds());
        }
        const double ours = median(chunks);
        double peer = 0;
        const double rate = y.rate(n, 7 * r.steps, peer);
        if (!std::isfinite(rate) || !std::isfinite(peer)) return AgainstYardstick{};
        r.ours_s.push_back(ours);
        r.peer_s.push_back(peer);
        r.ours_ns.push_back(1e9 * ours / zs);
        r.peer_ns.push_back(1e9 * peer / zs);
        r.ratio.push_back(peer / ours);
        bench::note("  {}x{} sample {}: ours {:.1f}, yardstick {:.1f} ns/zone-step, ratio {:.3f}\n", n, n, k,
                    r.ours_ns.back(), r.peer_ns.back(), r.ratio.back());
    }
    bench::do_not_optimize(d.unbalanced_force_ratio());
    return r;
}

double least(const std::vector<double>& v) {
    return v.empty() ? std::numeric_limits<double>::quiet_NaN() : *std::min_element(v.begin(), v.end());
}
double most(const std::vector<double>& v) {
    return v.empty() ? std::numeric_limits<double>::quiet_NaN() : *std::max_element(v.begin(), v.end());
}

void emit(bench::JsonLine j) {
    if (quick_run) j.add("quick", true);
    j.print();
}

[[noreturn]] void usage(const std::string& bad) {
    bench::note("bench_fdm_zones: unknown argument '{}'; usage: bench_fdm_zones [--quick] [--only "
                "cases|interleaved|yardstick]\n",
                bad);
    std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
    std::string only;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--quick" || a == "quick") {
            quick_run = true;
        } else if (a == "--only" && i + 1 < argc) {
            only = argv[++i];
            if (only != "cases" && only != "interleaved" && only != "yardstick") usage(only);
        } else {
            usage(a);
        }
    }
    const bool quick = quick_run;
    const auto part = [&](const char* name) { return only.empty() || only == name; };
    std::vector<std::size_t> sizes{100, 200};
    if (!quick) sizes.push_back(400);
    // about 1e7 zone-steps per timed elastic loop (2.5e6 quick), a quarter for Mohr-Coulomb
    const auto steps_for = [&](std::size_t n) {
        return static_cast<std::int64_t>((quick ? 2.5e6 : 1e7) / static_cast<double>(n * n)) + 1;
    };
#ifdef _OPENMP
    const std::vector<int> thread_counts{1, 2};
#else
    const std::vector<int> thread_counts{1};
    bench::note("built without OpenMP: 1 thread only\n");
#endif
    const fdm::Elastic::params el{E, nu};
    const fdm::MohrCoulomb::params mc{.E = E, .nu = nu, .cohesion = 1e4, .friction = 30};
    const fdm::MohrCoulomb::params mcy{.E = E, .nu = nu, .cohesion = 0, .friction = 10};
    for (const std::size_t n : part("cases") ? sizes : std::vector<std::size_t>{}) {
        for (const std::string material : {"elastic", "mc", "mc_yield"}) {
            // Mohr-Coulomb steps cost several elastic ones: a quarter of the zone-steps
            const std::int64_t steps = material == "elastic" ? steps_for(n) : steps_for(n) / 4 + 1;
            const std::int64_t warm = std::max<std::int64_t>(20, steps / 4);
            double rate1 = 0;
            for (const int th : thread_counts) {
                Result r;
                if (material == "elastic")
                    r = run_case<fdm::Domain<fdm::Elastic>>(material, el, n, th, steps, warm);
                else
                    r = run_case<fdm::Domain<fdm::MohrCoulomb>>(material, material == "mc" ? mc : mcy, n, th,
                                                                steps, warm, material == "mc_yield");
                const double rate = r.rec.rate();
                if (th == 1) rate1 = rate;
                bench::JsonLine j = bench::record(r.rec);
                j.add("ns_per_zone_step", 1e9 / rate).add("yield_fraction", r.yield);
                if (th > 1) j.add("speedup", rate / rate1);
                j.add("load", bench::load_average());
                emit(j);
                bench::note("{:>9} {}x{} threads {}: {:.3e} zone-steps/s, {:.1f} ns/zone-step, yield {:.1f} %\n",
                            material, n, n, th, rate, 1e9 / rate, 100 * r.yield);
            }
        }
    }
    for (const std::size_t n : part("interleaved") ? sizes : std::vector<std::size_t>{}) {
        // rounds of about 1e6 zone-steps per case (2.5e5 quick)
        const std::int64_t chunk = static_cast<std::int64_t>((quick ? 2.5e5 : 1e6) / static_cast<double>(n * n)) + 1;
        const int rounds = quick ? 5 : 9;
        const Interleaved r = interleaved(n, el, mc, mcy, rounds, chunk);
        emit(bench::JsonLine()
                 .add("bench", bench_name)
                 .add("code", "dfcouple")
                 .add("case", fmt::format("interleaved_{}", n))
                 .add("n", static_cast<std::int64_t>(n * n))
                 .add("steps", chunk)
                 .add("rounds", rounds)
                 .add("threads", 1)
                 .add("elastic_ns", r.elastic)
                 .add("mc_ns", r.mc)
                 .add("mc_yield_ns", r.mc_yield)
                 .add("mc_ratio", r.mc / r.elastic)
                 .add("mc_yield_ratio", r.mc_yield / r.elastic)
                 .add("yield_fraction_min", r.yield_min)
                 .add("load", bench::load_average()));
        bench::note("interleaved {}x{}, 1 thread, medians of {} rounds: elastic {:.1f}, mc {:.1f} ({:.2f}x), mc_yield "
                    "{:.1f} ({:.2f}x, yield >= {:.1f} %) ns/zone-step\n",
                    n, n, rounds, r.elastic, r.mc, r.mc / r.elastic, r.mc_yield, r.mc_yield / r.elastic,
                    100 * r.yield_min);
    }
    if (!part("yardstick")) return 0;
    const Yardstick y;
    double ratio200 = std::numeric_limits<double>::quiet_NaN();
    const int samples = quick ? 5 : 7;
    const double sample_s = quick ? 0.1 : 0.2;
    for (const std::size_t n : quick ? std::vector<std::size_t>{200} : sizes) {
        bench::note("elastic against the yardstick, {}x{}, 1 thread, {} samples in turns ...\n", n, n, samples);
        const AgainstYardstick r = against_yardstick(y, n, el, samples, sample_s);
        const double nan = std::numeric_limits<double>::quiet_NaN();
        const auto zs = static_cast<std::int64_t>(n * n);
        const bench::Record ours{.bench = bench_name,
                                 .case_name = fmt::format("elastic_t1_{}", n),
                                 .family = "elastic_t1",
                                 .n = zs,
                                 .steps = r.steps,
                                 .threads = 1,
                                 .loop_s = r.ratio.empty() ? nan : median(r.ours_s)};
        bench::Record peer = ours;
        peer.code = "yardstick";
        peer.loop_s = r.ratio.empty() ? nan : median(r.peer_s);
        bench::JsonLine pj = bench::record(peer);
        pj.add("ns_per_zone_step", median(r.peer_ns))
            .add("samples", static_cast<std::int64_t>(r.ratio.size()))
            .add("load", bench::load_average());
        emit(pj);
        const double rm = median(r.ratio);
        bench::JsonLine rj = bench::ratio_record(ours, peer);
        rj.add("rate", rm)  // the median of the per-turn ratios (replaces the ratio of the medians)
            .add("ratio_min", least(r.ratio))
            .add("ratio_max", most(r.ratio))
            .add("samples", static_cast<std::int64_t>(r.ratio.size()))
            .add("sample_s_min", std::min(least(r.ours_s), least(r.peer_s)))
            .add("ours_ns", median(r.ours_ns))
            .add("peer_ns", median(r.peer_ns))
            .add("interleaved", true)
            .add("load", bench::load_average());
        emit(rj);
        bench::note("  {}x{}: ours {:.1f}, yardstick {:.1f} ns/zone-step (medians); ratio median {:.3f} (min {:.3f}, "
                    "max {:.3f}) over {} samples of {} steps\n",
                    n, n, median(r.ours_ns), median(r.peer_ns), rm, least(r.ratio), most(r.ratio), r.ratio.size(),
                    r.steps);
        if (n == 200) ratio200 = rm;
    }
    emit(bench::JsonLine().add("ratio_vs_yardstick_200", ratio200));
    return 0;
}

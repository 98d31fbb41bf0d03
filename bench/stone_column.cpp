// Stone column bench: the unit cell of scenes/stone_column.hpp (docs/stone-column.md),
// its coupling overhead and its accuracy against cost. It owns this bench alone; it
// touches the cell only through StoneColumn's public API (install, advance, settlement,
// column_stress, scene) and bench.hpp's helpers.
//
// 1. Overhead (the main job's step: D = 40 mm, the default spec, seed 1). The cell is
//    installed and loaded to S = 3 mm (contacts on the platen, the column bulging), then
//    timed in interleaved rounds (bench::interleave): `steps` coupled steps of the cell
//    (advance(): the platen moves, default_dt() is taken afresh, the coupler's phase
//    account on), a copy of its DEM stepped alone (compute_forces + integrate at the last
//    coupled dt, the walls where the last coupled step put them), a copy of its clay
//    stepped alone (its coupling forces those of the last coupled step). One line, case
//    "overhead", with no error:
//      overhead_ratio = coupled / (DEM alone + FDM alone), medians per step, target <= 1.10
//      overhead_ratio_cpu  the same in processor time; interface_share (kinematics +
//      loads + coupling forces) / the coupled step; stable_share, discrete_share, ...
//    n = discs + zones, so rate is particle-steps + zone-steps per second of the loop.
//
// 2. Accuracy against cost. Each setting is run for seeds 1, 2, 3 (single packings
//    scatter by +-35 % at S = 15 mm, docs/results.md): install, then load to S_end =
//    15 mm, recording the column stress at the first step with S >= 5 mm (the S5
//    quantity, a point value) and the mean stress over the steps with 10 <= S <= 15 mm
//    (the S15 quantity: the point value at 15 mm scatters too much; it comes along as
//    s15_point_kPa). The settings, each knob swept alone:
//      rate       platen speed 0.08, 0.04, 0.02 (default), 0.01 m/s, the default spec
//    and, each from "rate_0.08" (the base: the cheapest, so that the set stays within
//    its budget; change_from_base is the knob's own effect, base_paired_noise its noise):
//      particles  d_min, d_max scaled together by 1.5625, 1.25, 0.8 (1: the base)
//      zones      clay zone size 10, 7.07, 3.54 mm (5: the base)
//      thickness  slice thickness 20, 80 mm (40: the base)
//      geometry   plane strain (axisymmetric: the base)
//      substeps   2 DEM steps per coupled step (StoneColumnSpec::substeps, the coupler's
//                 impulse splitting; 1: the base)
//    The reference is the finest affordable run: the default spec at rate 0.01 m/s
//    (case "rate_0.01", 400 000 loading steps a seed; finer particles or zones than
//    the default at the default rate would cost as much again a setting). A point's error =
//    |mean over seeds - reference mean| / reference mean, one line per setting and
//    scene ("stone_column_S5", "stone_column_S15"); with it the seed spread ((max - min)
//    / 2 / mean over the seeds, the "+-" of docs/results.md), paired_noise (the standard
//    error of the mean over seeds of the per-seed difference from the reference, over
//    the reference mean: the part of the error the seeds can explain), each seed's
//    value, loop_s (the loading loops summed over the seeds), wall_s (installation
//    included), steps (the loading steps summed), loop_cpu_s and the knobs. The rate,
//    zone and particle sweeps are refinement sequences of constant ratio (2, sqrt 2,
//    1.25): each gets a Richardson line (code "richardson", no error) from its three
//    finest settings: the observed order, the extrapolated limit, and the finest
//    setting's and the reference's distance from that limit (null where the sequence
//    is not monotone), and the same with the order taken as 1.
//    The runs are independent processes (fork): DFCOUPLE_STONE_JOBS of them (default 2)
//    take the (setting, seed) runs from a queue; the overhead is timed afterwards, alone.
//
// --quick: the overhead with 3 rounds of 200 steps after S = 0.5 mm, and one coarse
// setting (particles x 1.5625, zones 10 mm, rate 0.04 m/s, the reference of the quick
// set) against it at rate 0.08 m/s, seeds 1-3, to S_end = 2 mm (scenes
// "stone_column_S1", "stone_column_S2": the point at 1 mm, the mean over 1.33-2 mm).
//
// Usage: bench_stone_column [--quick] [overhead|sweep]   (one part alone; the environment
// variables DFCOUPLE_STONE_ROUNDS and DFCOUPLE_STONE_STEPS override the overhead's rounds and
// steps per round; DFCOUPLE_STONE_JOBS the processes of the sweep; DFCOUPLE_STONE_CACHE a
// folder where each run is kept and from which a later invocation takes it: a resumed set)
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include "bench.hpp"
#include "dfcouple/couple/coupler.hpp"
#include "dfcouple/scenes/stone_column.hpp"

using namespace dfcouple;
namespace bench = dfcouple::bench;

namespace {

constexpr const char* bench_name = "stone_column";
using Axi = scenes::StoneColumn<fdm::Axisymmetric>;
using Plane = scenes::StoneColumn<fdm::PlaneStrain>;
const double nan = std::numeric_limits<double>::quiet_NaN();

/// One setting of the sweep: the default spec with some knobs changed.
struct Setting {
    std::string name;    ///< the case: "<family>_<value>"
    std::string family;  ///< the knob swept
    double particle_scale = 1, zone_size = 0.005, rate = 0.02, thickness = 0.040;
    bool plane = false;
    int substeps = 1;

    [[nodiscard]] scenes::StoneColumnSpec spec(std::uint64_t seed) const {
        scenes::StoneColumnSpec s;
        s.d_min *= particle_scale;
        s.d_max *= particle_scale;
        s.zone_size = zone_size;
        s.rate = rate;
        s.slice_thickness = thickness;
        s.substeps = substeps;
        s.seed = seed;
        return s;
    }
};

struct Plan {
    bool quick = false;
    double s_point = 0.005, s_window = 0.010, s_end = 0.015;  ///< m
    std::vector<std::uint64_t> seeds{1, 2, 3};
    std::vector<Setting> settings;
    std::string reference;  ///< the reference setting's name
    std::string base;       ///< the setting the other knobs change (change_from_base)
    /// Refinement sequences, coarse to fine at a constant ratio: settings' names, ratio.
    std::vector<std::pair<std::vector<std::string>, double>> sequences;
    double overhead_preload = 0.003;
    int rounds = 9;
    std::int64_t steps = 1000;
};

/// What one (setting, seed) run measured.
struct Run {
    double s_point = nan, s_window = nan, s_end = nan;  ///< Pa
    double loop_s = 0, loop_cpu_s = 0, wall_s = 0, install_s = 0, dt = 0;
    std::int64_t steps = 0, install_steps = 0, discs = 0, zones = 0;
};

template <class Cell>
Run run_cell(const scenes::StoneColumnSpec& spec, const Plan& plan) {
    Run r;
    const bench::Timer wall;
    Cell cell(spec);
    (void)cell.install();
    r.install_s = wall.seconds();
    r.install_steps = static_cast<std::int64_t>(cell.install_steps());
    r.discs = static_cast<std::int64_t>(cell.scene().dem().body_count());
    r.zones = static_cast<std::int64_t>(cell.scene().soil().zone_count());
    double sum = 0;
    std::int64_t in_window = 0;
    const bench::Timer loop;
    const double c0 = bench::cpu_seconds();
    while (cell.settlement() < plan.s_end) {
        cell.advance();
        ++r.steps;
        const double S = cell.settlement(), sigma = cell.column_stress();
        if (std::isnan(r.s_point) && S >= plan.s_point) r.s_point = sigma;
        if (S >= plan.s_window) {
            sum += sigma;
            ++in_window;
        }
        r.s_end = sigma;
    }
    r.loop_s = loop.seconds();
    r.loop_cpu_s = bench::cpu_seconds() - c0;
    r.wall_s = wall.seconds();
    r.s_window = in_window > 0 ? sum / static_cast<double>(in_window) : nan;
    r.dt = cell.dt();
    return r;
}

Run run_setting(const Setting& s, std::uint64_t seed, const Plan& plan) {
    return s.plane ? run_cell<Plane>(s.spec(seed), plan) : run_cell<Axi>(s.spec(seed), plan);
}

// ------------------------------------------------------------------ the runs, in processes

/// A run as one text line through a pipe (shorter than PIPE_BUF, so one write() is atomic).
std::string encode(std::size_t job, const Run& r) {
    return fmt::format("{} {} {} {} {} {} {} {} {} {} {} {} {}\n", job, r.s_point, r.s_window, r.s_end, r.loop_s,
                       r.loop_cpu_s, r.wall_s, r.install_s, r.dt, r.steps, r.install_steps, r.discs, r.zones);
}

bool decode(const std::string& line, std::size_t& job, Run& r) {
    long long steps = 0, install = 0, discs = 0, zones = 0;
    unsigned long long j = 0;
    const int got = std::sscanf(line.c_str(), "%llu %lf %lf %lf %lf %lf %lf %lf %lf %lld %lld %lld %lld", &j,
                                &r.s_point, &r.s_window, &r.s_end, &r.loop_s, &r.loop_cpu_s, &r.wall_s, &r.install_s,
                                &r.dt, &steps, &install, &discs, &zones);
    job = static_cast<std::size_t>(j);
    r.steps = steps;
    r.install_steps = install;
    r.discs = discs;
    r.zones = zones;
    return got == 13;
}

/// run_setting(), or the run a former invocation left in DFCOUPLE_STONE_CACHE (a folder:
/// one file per setting, seed and plan; a long set can then be resumed where it stopped,
/// each run keeping the timings it had when it ran).
Run cached_run(const Setting& s, std::uint64_t seed, const Plan& plan) {
    const char* dir = std::getenv("DFCOUPLE_STONE_CACHE");
    if (!dir || !*dir) return run_setting(s, seed, plan);
    const std::string path = fmt::format("{}/{}_{}_seed{}.run", dir, plan.quick ? "quick" : "full", s.name, seed);
    if (std::FILE* f = std::fopen(path.c_str(), "r")) {
        char line[1024] = {};
        const bool got = std::fgets(line, sizeof line, f) != nullptr;
        std::fclose(f);
        std::size_t job = 0;
        Run r;
        if (got && decode(line, job, r)) return r;
    }
    const Run r = run_setting(s, seed, plan);
    if (std::FILE* f = std::fopen(path.c_str(), "w")) {
        fmt::print(f, "{}", encode(0, r));
        std::fclose(f);
    }
    return r;
}

struct Job {
    std::size_t setting = 0;
    std::uint64_t seed = 0;
};

/// Runs every job in `workers` forked processes that take job numbers from a queue
/// (a pipe: reads of 4 bytes are atomic) and send their results back through another.
/// Returns the runs in job order; throws if a run failed.
std::vector<Run> run_jobs(const std::vector<Job>& jobs, const Plan& plan, int workers) {
    int queue[2], results[2];
    if (pipe(queue) != 0 || pipe(results) != 0) throw std::runtime_error(fmt::format("pipe: {}", std::strerror(errno)));
    for (std::size_t j = 0; j < jobs.size(); ++j) {
        const auto k = static_cast<std::uint32_t>(j);
        if (write(queue[1], &k, sizeof k) != static_cast<ssize_t>(sizeof k))
            throw std::runtime_error("write to the job queue failed");
    }
    close(queue[1]);
    std::fflush(nullptr);
    std::vector<pid_t> pids;
    for (int w = 0; w < workers; ++w) {
        const pid_t pid = fork();
        if (pid < 0) throw std::runtime_error(fmt::format("fork: {}", std::strerror(errno)));
        if (pid == 0) {
            close(results[0]);
            std::uint32_t k = 0;
            int status = 0;
            while (read(queue[0], &k, sizeof k) == static_cast<ssize_t>(sizeof k)) {
                const Job& job = jobs[k];
                const Setting& s = plan.settings[job.setting];
                try {
                    const Run r = cached_run(s, job.seed, plan);
                    const std::string line = encode(k, r);
                    if (write(results[1], line.data(), line.size()) != static_cast<ssize_t>(line.size())) status = 1;
                    bench::note("stone_column: {} seed {}: S5 {:.1f} kPa, S10-15 mean {:.1f} kPa, loading {} steps "
                                "in {:.1f} s\n",
                                s.name, job.seed, r.s_point / 1e3, r.s_window / 1e3, r.steps, r.loop_s);
                } catch (const std::exception& e) {
                    bench::note("bench_stone_column: {} seed {}: {}\n", s.name, job.seed, e.what());
                    status = 1;
                }
            }
            std::fflush(nullptr);
            _exit(status);
        }
        pids.push_back(pid);
    }
    close(queue[0]);
    close(results[1]);
    std::string text;
    char buf[4096];
    for (;;) {
        const ssize_t got = read(results[0], buf, sizeof buf);
        if (got > 0) {
            text.append(buf, static_cast<std::size_t>(got));
        } else if (got == 0 || errno != EINTR) {
            break;
        }
    }
    close(results[0]);
    bool failed = false;
    for (const pid_t pid : pids) {
        int st = 0;
        if (waitpid(pid, &st, 0) != pid || !WIFEXITED(st) || WEXITSTATUS(st) != 0) failed = true;
    }
    std::vector<std::optional<Run>> out(jobs.size());
    std::size_t at = 0;
    while (at < text.size()) {
        const std::size_t eol = text.find('\n', at);
        const std::string line = text.substr(at, eol == std::string::npos ? std::string::npos : eol - at);
        at = eol == std::string::npos ? text.size() : eol + 1;
        std::size_t job = 0;
        Run r;
        if (decode(line, job, r) && job < out.size()) out[job] = r;
    }
    std::vector<Run> runs;
    for (std::size_t j = 0; j < out.size(); ++j) {
        if (!out[j]) failed = true;
        runs.push_back(out[j].value_or(Run{}));
    }
    if (failed) throw std::runtime_error("a run failed (its message is above)");
    return runs;
}

// ------------------------------------------------------------------ statistics, lines

struct SeedStats {
    std::vector<double> v;  ///< per seed
    [[nodiscard]] double mean() const {
        double s = 0;
        for (double x : v) s += x;
        return s / static_cast<double>(v.size());
    }
    /// (max - min) / 2 / mean: the "+-" of docs/results.md's seed table.
    [[nodiscard]] double spread() const {
        const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
        return (*hi - *lo) / 2 / std::abs(mean());
    }
};

/// The standard error of the mean of the per-seed differences a - b, over |ref|.
double paired_noise(const SeedStats& a, const SeedStats& b, double ref) {
    const std::size_t n = a.v.size();
    if (n < 2) return nan;
    std::vector<double> d(n);
    double m = 0;
    for (std::size_t i = 0; i < n; ++i) m += (d[i] = a.v[i] - b.v[i]);
    m /= static_cast<double>(n);
    double ss = 0;
    for (double x : d) ss += (x - m) * (x - m);
    return std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n)) / std::abs(ref);
}

struct Quantity {
    std::string scene, label;
    double Run::*field;
};

std::string value_text(double v) { return fmt::format("{:g}", v); }

/// The Richardson line of a refinement sequence (coarse to fine, constant ratio r):
/// the three finest values q1, q2, q3; order p = ln((q1 - q2) / (q2 - q3)) / ln r when
/// the sequence is monotone; limit q3 + (q3 - q2) / (r^p - 1).
void richardson_line(const Plan& plan, const std::string& family, const std::vector<std::size_t>& seq, double ratio,
                     const std::vector<SeedStats>& stats, const Quantity& q, double ref_mean) {
    const std::size_t k = seq.size();
    const double q1 = stats[seq[k - 3]].mean(), q2 = stats[seq[k - 2]].mean(), q3 = stats[seq[k - 1]].mean();
    const double rr = (q1 - q2) / (q2 - q3);
    const bool monotone = std::isfinite(rr) && rr > 0;
    const double p = monotone ? std::log(rr) / std::log(ratio) : nan;
    const double limit = monotone ? q3 + (q3 - q2) / (std::pow(ratio, p) - 1) : nan;
    const double limit_p1 = q3 + (q3 - q2) / (ratio - 1);  // first order assumed
    const std::string fam = plan.quick ? family + "_quick" : family;
    bench::JsonLine j = bench::record({.bench = bench_name,
                                       .code = "richardson",
                                       .case_name = fmt::format("richardson_{}", family),
                                       .family = fam,
                                       .steps = 0});
    j.add("scene", q.scene)
        .add("quantity", q.label)
        .add("sequence", fmt::format("{}, {}, {}", plan.settings[seq[k - 3]].name, plan.settings[seq[k - 2]].name,
                                     plan.settings[seq[k - 1]].name))
        .add("ratio", ratio)
        .add("values_kPa", fmt::format("{:.2f}, {:.2f}, {:.2f}", q1 / 1e3, q2 / 1e3, q3 / 1e3))
        .add("monotone", monotone)
        .add("order", p)
        .add("limit_kPa", limit / 1e3)
        .add("finest_from_limit", monotone ? std::abs(q3 - limit) / std::abs(limit) : nan)
        .add("reference_from_limit", monotone ? std::abs(ref_mean - limit) / std::abs(limit) : nan)
        .add("limit_order1_kPa", limit_p1 / 1e3)
        .add("finest_from_limit_order1", std::abs(q3 - limit_p1) / std::abs(limit_p1))
        .add("load1", bench::load_average());
    j.print();
}

std::size_t index_of(const Plan& plan, const std::string& name) {
    for (std::size_t k = 0; k < plan.settings.size(); ++k)
        if (plan.settings[k].name == name) return k;
    throw std::runtime_error(fmt::format("no setting '{}' in the sweep", name));
}

void sweep(const Plan& plan) {
    std::vector<Job> jobs;
    for (std::size_t s = 0; s < plan.settings.size(); ++s)
        for (const std::uint64_t seed : plan.seeds) jobs.push_back({s, seed});
    // the dearest first, so that the queue ends on short runs (a cost guess: steps go
    // as 1 / rate, particles as 1 / scale^2 with a step as scale, zones as 1 / size)
    const auto guess = [&](const Job& j) {
        const Setting& s = plan.settings[j.setting];
        const double p = s.particle_scale;
        return (0.02 / s.rate) * (1 / (p * p * p) + 0.005 / s.zone_size) * (s.substeps > 1 ? 1.5 : 1.0);
    };
    std::stable_sort(jobs.begin(), jobs.end(), [&](const Job& a, const Job& b) { return guess(a) > guess(b); });
    const char* env = std::getenv("DFCOUPLE_STONE_JOBS");
    const int workers = std::clamp(env && *env ? std::atoi(env) : 2, 1, 8);
    bench::note("stone_column: {} settings x {} seeds in {} processes, to S = {} mm\n", plan.settings.size(),
                plan.seeds.size(), workers, plan.s_end * 1e3);
    const std::vector<Run> runs = run_jobs(jobs, plan, workers);

    // per setting, the seeds' runs in seed order
    std::vector<std::vector<Run>> by(plan.settings.size());
    for (const std::uint64_t seed : plan.seeds)
        for (std::size_t j = 0; j < jobs.size(); ++j)
            if (jobs[j].seed == seed) by[jobs[j].setting].push_back(runs[j]);
    const std::size_t ref = index_of(plan, plan.reference), base = index_of(plan, plan.base);

    const std::string mm_point = value_text(plan.s_point * 1e3), mm_end = value_text(plan.s_end * 1e3);
    const std::vector<Quantity> quantities{
        {fmt::format("stone_column_S{}", mm_point), fmt::format("stress at S = {} mm (point)", mm_point), &Run::s_point},
        {fmt::format("stone_column_S{}", mm_end),
         fmt::format("mean stress over S = {}-{} mm", value_text(plan.s_window * 1e3), mm_end), &Run::s_window}};
    for (const Quantity& q : quantities) {
        std::vector<SeedStats> stats(plan.settings.size());
        for (std::size_t s = 0; s < by.size(); ++s)
            for (const Run& r : by[s]) stats[s].v.push_back(r.*(q.field));
        const double ref_mean = stats[ref].mean();
        for (std::size_t s = 0; s < plan.settings.size(); ++s) {
            const Setting& st = plan.settings[s];
            double loop = 0, loop_cpu = 0, wall = 0, install = 0;
            std::int64_t steps = 0;
            SeedStats end;
            for (const Run& r : by[s]) {
                loop += r.loop_s;
                loop_cpu += r.loop_cpu_s;
                wall += r.wall_s;
                install += r.install_s;
                steps += r.steps;
                end.v.push_back(r.s_end);
            }
            const Run& first = by[s].front();
            const std::string fam = plan.quick ? st.family + "_quick" : st.family;
            bench::JsonLine j = bench::record({.bench = bench_name,
                                               .case_name = st.name,
                                               .family = fam,
                                               .n = first.discs + first.zones,
                                               .steps = steps,
                                               .threads = bench::env_threads(),
                                               .loop_s = loop,
                                               .wall_s = wall,
                                               .error = std::abs(stats[s].mean() - ref_mean) / std::abs(ref_mean)});
            j.add("scene", q.scene)
                .add("quantity", q.label)
                .add("reference", plan.reference)
                .add("is_reference", s == ref)
                .add("stress_kPa", stats[s].mean() / 1e3)
                .add("reference_kPa", ref_mean / 1e3)
                .add("seed_spread", stats[s].spread())
                .add("paired_noise", s == ref ? 0.0 : paired_noise(stats[s], stats[ref], ref_mean))
                .add("seeds", static_cast<std::int64_t>(stats[s].v.size()))
                .add("base", plan.base)
                .add("change_from_base", (stats[s].mean() - stats[base].mean()) / std::abs(stats[base].mean()))
                .add("base_paired_noise", s == base ? 0.0 : paired_noise(stats[s], stats[base], stats[base].mean()));
            for (std::size_t k = 0; k < stats[s].v.size(); ++k)
                j.add(fmt::format("seed{}_kPa", plan.seeds[k]), stats[s].v[k] / 1e3);
            j.add(fmt::format("s{}_point_kPa", mm_end), end.mean() / 1e3)
                .add("particle_scale", st.particle_scale)
                .add("d_min_m", st.spec(1).d_min)
                .add("d_max_m", st.spec(1).d_max)
                .add("zone_size_m", st.zone_size)
                .add("rate_m_s", st.rate)
                .add("slice_thickness_m", st.thickness)
                .add("geometry", st.plane ? "plane_strain" : "axisymmetric")
                .add("substeps", st.substeps)
                .add("discs", first.discs)
                .add("zones", first.zones)
                .add("dt_s", first.dt)
                .add("loop_cpu_s", loop_cpu)
                .add("install_s", install)
                .add("install_steps", first.install_steps)
                .add("s_end_mm", plan.s_end * 1e3)
                .add("jobs", std::getenv("DFCOUPLE_STONE_JOBS") ? std::getenv("DFCOUPLE_STONE_JOBS") : "2")
                .add("load1", bench::load_average());
            j.print();
        }
        for (const auto& [names, ratio] : plan.sequences) {
            std::vector<std::size_t> seq;
            for (const std::string& n : names) seq.push_back(index_of(plan, n));
            richardson_line(plan, plan.settings[seq.front()].family, seq, ratio, stats, q, ref_mean);
        }
    }
}

// ------------------------------------------------------------------ overhead

void overhead(const Plan& plan) {
    const bench::Timer wall;
    scenes::StoneColumnSpec spec;  // the main job's cell
    Axi cell(spec);
    (void)cell.install();
    while (cell.settlement() < plan.overhead_preload) cell.advance();
    using Grains = Axi::Grains;
    using Clay = Axi::Clay;
    CouplerPhaseTimes phases;
    const bench::InterleavedTimes t = bench::interleave(
        plan.rounds, plan.steps,
        [&](std::int64_t n) {
            cell.scene().coupler().set_phase_times(&phases);
            for (std::int64_t s = 0; s < n; ++s) cell.advance();
            cell.scene().coupler().set_phase_times(nullptr);
        },
        [&](std::int64_t n) {
            Grains d = cell.scene().dem();
            const double dt = cell.dt();
            for (std::int64_t s = 0; s < n; ++s) {
                d.compute_forces();
                d.integrate(dt);
            }
            bench::do_not_optimize(d.unbalanced_force_ratio());
        },
        [&](std::int64_t n) {
            Clay f = cell.scene().soil();
            const double dt = cell.dt();
            for (std::int64_t s = 0; s < n; ++s) f.step(dt);
            bench::do_not_optimize(f.unbalanced_force_ratio());
        });
    const std::size_t discs = cell.scene().dem().body_count(), zones = cell.scene().soil().zone_count();
    const double c = bench::median(t.coupled), d = bench::median(t.discrete), f = bench::median(t.continuum);
    const double total = phases.total(), per = static_cast<double>(phases.steps);
    const std::string fam = plan.quick ? "overhead_quick" : "overhead";
    bench::JsonLine j = bench::record({.bench = bench_name,
                                       .case_name = "overhead",
                                       .family = fam,
                                       .n = static_cast<std::int64_t>(discs + zones),
                                       .steps = static_cast<std::int64_t>(plan.rounds) * plan.steps,
                                       .threads = bench::env_threads(),
                                       .loop_s = t.coupled_total_s,
                                       .wall_s = wall.seconds()});
    j.add("scene", "stone_column_overhead")
        .add("discs", discs)
        .add("zones", zones)
        .add("wall_contacts", cell.scene().dem().wall_contact_count())
        .add("platen_stress_kPa", cell.column_stress() / 1e3)
        .add("settlement_mm", cell.settlement() * 1e3)
        .add("rounds", plan.rounds)
        .add("steps_per_round", plan.steps)
        .add("dt", cell.dt());
    bench::add_overhead(j, t)
        .add("interface_share", phases.interface() / total)
        .add("stable_share", phases.stable_step / total)
        .add("keep_share", phases.keep / total)
        .add("discrete_share", phases.discrete / total)
        .add("continuum_share", phases.continuum / total)
        .add("interface_step_s", phases.interface() / per)
        .add("stable_step_s", phases.stable_step / per)
        .add("coupled_step_min_s", *std::min_element(t.coupled.begin(), t.coupled.end()))
        .add("coupled_step_max_s", *std::max_element(t.coupled.begin(), t.coupled.end()))
        .add("load1", bench::load_average());
    j.print();
    bench::note("stone_column overhead: {} discs, {} zones at S = {:.2f} mm; coupled {:.4g} ms/step, DEM alone {:.4g} "
                "+ FDM alone {:.4g} ms/step: overhead ratio {:.4f} (processor time {:.4f}); interface share {:.4f}, "
                "stable-step share {:.4f}\n",
                discs, zones, cell.settlement() * 1e3, 1e3 * c, 1e3 * d, 1e3 * f, t.overhead_ratio(),
                t.overhead_ratio_cpu(), phases.interface() / total, phases.stable_step / total);
}

Plan make_plan(bool quick) {
    Plan p;
    p.quick = quick;
    if (quick) {
        p.s_point = 0.001;
        p.s_window = 0.002 * 2 / 3;
        p.s_end = 0.002;
        p.overhead_preload = 0.0005;
        p.rounds = 3;
        p.steps = 200;
        const Setting coarse{.name = "coarse_rate_0.04", .family = "rate", .particle_scale = 1.5625,
                             .zone_size = 0.010, .rate = 0.04};
        Setting fast = coarse;
        fast.name = "coarse_rate_0.08";
        fast.rate = 0.08;
        p.settings = {fast, coarse};
        p.reference = coarse.name;
        p.base = fast.name;
        return p;
    }
    const Setting base{.name = "default", .family = "default"};
    p.settings.push_back(base);
    const auto with = [&](std::string family, std::string value, double rate, auto&& change) {
        Setting s = base;
        s.family = family;
        s.name = family + "_" + value;
        s.rate = rate;
        change(s);
        p.settings.push_back(s);
    };
    // the rate at the default resolution; the other knobs at the fastest rate (their
    // change from "rate_0.08" is their own effect, change_from_base)
    with("rate", "0.08", 0.08, [](Setting&) {});
    with("rate", "0.04", 0.04, [](Setting&) {});
    with("rate", "0.01", 0.01, [](Setting&) {});
    constexpr double fast = 0.08;
    with("particles", "1.5625", fast, [](Setting& s) { s.particle_scale = 1.5625; });
    with("particles", "1.25", fast, [](Setting& s) { s.particle_scale = 1.25; });
    with("particles", "0.8", fast, [](Setting& s) { s.particle_scale = 0.8; });
    with("zones", "10mm", fast, [](Setting& s) { s.zone_size = 0.010; });
    with("zones", "7.07mm", fast, [](Setting& s) { s.zone_size = 0.005 * std::sqrt(2.0); });
    with("zones", "3.54mm", fast, [](Setting& s) { s.zone_size = 0.005 / std::sqrt(2.0); });
    with("thickness", "20mm", fast, [](Setting& s) { s.thickness = 0.020; });
    with("thickness", "80mm", fast, [](Setting& s) { s.thickness = 0.080; });
    with("geometry", "plane_strain", fast, [](Setting& s) { s.plane = true; });
    with("substeps", "2", fast, [](Setting& s) { s.substeps = 2; });
    p.reference = "rate_0.01";
    p.base = "rate_0.08";
    p.sequences = {{{"rate_0.08", "rate_0.04", "default", "rate_0.01"}, 2.0},
                   {{"particles_1.5625", "particles_1.25", "rate_0.08", "particles_0.8"}, 1.25},
                   {{"zones_10mm", "zones_7.07mm", "rate_0.08", "zones_3.54mm"}, std::sqrt(2.0)}};
    return p;
}

}  // namespace

int main(int argc, char** argv) try {
    const bool quick = bench::parse_quick(argc, argv);
    const std::string only = argc > 1 ? argv[1] : "";
    if (argc > 2 || (only != "" && only != "overhead" && only != "sweep")) {
        std::fprintf(stderr, "bench_stone_column: unknown argument '%s' (usage: [--quick] [overhead|sweep])\n",
                     argv[argc > 2 ? 2 : 1]);
        return 2;
    }
    Plan plan = make_plan(quick);
    if (const char* r = std::getenv("DFCOUPLE_STONE_ROUNDS")) plan.rounds = std::max(1, std::atoi(r));
    if (const char* n = std::getenv("DFCOUPLE_STONE_STEPS")) plan.steps = std::max(1, std::atoi(n));
    if (only != "overhead") sweep(plan);
    if (only != "sweep") overhead(plan);
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_stone_column: %s\n", e.what());
    return 1;
}

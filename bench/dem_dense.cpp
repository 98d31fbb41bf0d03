// DEM throughput against LAMMPS: the dense2d scene of ../shared/peers/README.md (a
// settled packing of discs in a box, the peers' viscous hooke law with shear history
// and Coulomb cap, walls x = 0, x = W, y = 0, gravity, skin 1 mm, dt = 1.3356556e-5 s),
// run for the same number of steps in dfcouple (dem::Domain<dem::ViscousHooke>) and in
// LAMMPS (lmp -in ../shared/peers/lammps/in.dense2d) in the same invocation, timing the
// stepping loop alone in both (LAMMPS's "Loop time of T"). Cases dense2d_<N>, N = 10 000
// and 40 000 (and 160 000 with DFCOUPLE_DENSE_160K=1). Per run one JSON line with the
// standard fields plus peak memory (ru_maxrss; for LAMMPS the child's) and marginal bytes per disc
// between sizes (and, ours only, the resident set at the end of the run and the bytes
// dem::Domain::memory_bytes() reports per disc, held_bytes_per_disc), contacts
// per disc 2 N_c / N (disc-disc contacts with overlap > 0) and the end state (centre-of-
// mass height, kinetic and rotational energy); then a ratio line per N, an agreement
// line per N (contacts per disc within 3 %, centre-of-mass height within 0.1 %); then,
// for the flat-cost figure, all sizes once more in one process, in turns of 100 steps
// (family "dense2d_interleaved", one line per N, and a line of code "flat_cost" with the
// largest over the smallest cost per particle-step and the largest deviation from their
// mean): a shared machine's speed drifts by tens of percent over minutes, and runs of
// the sizes one after another would chart the drift; last {"ratio_vs_lammps_40k": R}.
//
// Usage: bench_dem_dense [--quick]   (quick: the 10 000-disc packing alone, both codes,
// so ratio_vs_lammps_40k is null; result lines "quick": true)
// Environment: DFCOUPLE_DENSE_STEPS (default 5000), DFCOUPLE_DENSE_160K=1,
// DFCOUPLE_PEERS (the peers' directory; default ../shared/peers from the repository
// root, or /work/shared/peers), DFCOUPLE_LAMMPS (the binary, default lmp),
// DFCOUPLE_DENSE_N (a comma-free single N to run alone, e.g. for profiling),
// DFCOUPLE_DENSE_NO_LAMMPS=1 (our side only), DFCOUPLE_DENSE_REPEAT (default 1: runs of
// each code per N, taken in turns, the fastest loop reported; the end state is the same
// in every run), DFCOUPLE_DENSE_INTERLEAVE=0 (no interleaved run of the sizes),
// DFCOUPLE_DENSE_THREAD_AB=0 (no interleaved run of 1 and 2 threads at 40 000 discs:
// with OpenMP and at least 2 CPUs in the process's affinity mask (not under taskset -c 0),
// one scene stepped on 1 thread and its twin on 2 in turns of 100 steps,
// a line of family "dense2d_interleaved_<k>threads" for each, and one of code
// "thread_speedup").
// OMP_NUM_THREADS sets our side's threads (the record's "threads"; dem::Domain's pair
// pass and body loops use OpenMP); LAMMPS runs serial (one MPI rank) in every case.
#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "bench.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/dem/lammps_data.hpp"
#include "dfcouple/dem/viscous_hooke.hpp"

using namespace dfcouple;
namespace bench = dfcouple::bench;
namespace fs = std::filesystem;

namespace {

constexpr const char* bench_name = "dem_dense";
constexpr double rho = 2650, g = 9.81, dt = 1.3356556e-5, skin = 1e-3;
constexpr long sort_every = 1000;  ///< steps between renumberings of the bodies (LAMMPS: atom_modify sort 1000)
constexpr dem::ViscousHooke::params law{4.2e6, 2.1e6, 5973.74, 0.75};

struct EndState {
    double loop_s = 0, wall_s = 0;
    double contacts_per_disc = 0, ycm = 0, ke = 0, erot = 0;
    double peak_bytes = 0;
    double rss_end_bytes = 0;  ///< resident set at the end of the run, the domain alive (ours only)
    double held_bytes = 0;     ///< dem::Domain::memory_bytes() at the end (ours only)
    long builds = 0;
};

double peak_bytes(int who) {
    rusage u{};
    getrusage(who, &u);
    return 1024.0 * static_cast<double>(u.ru_maxrss);
}

/// The resident set size now (/proc/self/statm), NaN where there is none.
double rss_bytes() {
    double pages = std::numeric_limits<double>::quiet_NaN();
    if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
        double size = 0;
        if (std::fscanf(f, "%lf %lf", &size, &pages) != 2) pages = std::numeric_limits<double>::quiet_NaN();
        std::fclose(f);
    }
    return pages * static_cast<double>(sysconf(_SC_PAGESIZE));
}

std::string env_or(const char* name, const std::string& def) {
    const char* s = std::getenv(name);
    return s && *s ? std::string(s) : def;
}

fs::path peers_dir() {
    if (const char* s = std::getenv("DFCOUPLE_PEERS"); s && *s) return s;
    for (const char* p : {"../shared/peers", "/work/shared/peers"})
        if (fs::exists(fs::path(p) / "lammps" / "in.dense2d")) return fs::absolute(p);
    throw io_error("dfcouple: bench_dem_dense: the peers' directory (../shared/peers) was not found; set DFCOUPLE_PEERS");
}

using Dense = dem::Domain<dem::ViscousHooke>;

/// The dense2d scene from a packing file, its bodies in bin order and its first force
/// pass done (the neighbour lists built), as LAMMPS's setup.
std::unique_ptr<Dense> make_scene(const fs::path& data) {
    dem::DomainOptions opt;
    opt.gravity = Vec2(0, -g);
    opt.skin = skin;
    opt.energy_accounts = false;          // LAMMPS keeps no such books
    opt.correct_contact_timing = false;   // LAMMPS's plain sampled contacts: the same scheme
    auto d = std::make_unique<Dense>(law, opt);
    {
        const dem::LammpsData in = dem::read_lammps_data(data);
        const double w = in.hi.x(), top = 4 * in.hi.y() + 1;
        d->add_wall(Vec2(0, -0.1), Vec2(0, top));  // x = 0
        d->add_wall(Vec2(w, -0.1), Vec2(w, top));  // x = W
        d->add_wall(Vec2(-0.1, 0), Vec2(w + 0.1, 0));  // floor
        d->reserve(in.discs.size());
        for (const dem::LammpsDisc& a : in.discs) d->add_disc(a.x, a.radius, rho, a.v, a.omega);
    }
    // bodies renumbered in bin order (sort_bodies) before the setup and every sort_every steps
    // in the loop, as LAMMPS sorts its atoms (atom_modify sort, every 1000 steps by default)
    d->sort_bodies();
    d->compute_forces();  // the first build outside the loop, as LAMMPS's setup
    return d;
}

/// Step s of the loop (s = 0, 1, ...): the first integrates the setup's forces.
void loop_step(Dense& d, long s) {
    if (s == 0) {
        d.integrate(dt);
        return;
    }
    if (s % sort_every == 0) d.sort_bodies();
    d.step(dt);
}

EndState run_dfcouple(const fs::path& data, long steps) {
    bench::Timer wall;
    EndState r;
    const std::unique_ptr<Dense> scene = make_scene(data);
    Dense& d = *scene;
    bench::Timer t;
    for (long s = 0; s < steps; ++s) loop_step(d, s);
    r.loop_s = t.seconds();
    d.compute_forces();  // the end state's contacts
    const std::size_t n = d.body_count();
    r.contacts_per_disc = 2.0 * static_cast<double>(d.contact_count()) / static_cast<double>(n);
    double m = 0, my = 0;
    for (std::size_t b = 0; b < n; ++b) {
        m += d.mass(b);
        my += d.mass(b) * d.position(b).y();
    }
    r.ycm = my / m;
    r.ke = d.translational_kinetic_energy();
    r.erot = d.rotational_kinetic_energy();
    r.builds = static_cast<long>(d.neighbour_builds());
    r.peak_bytes = peak_bytes(RUSAGE_SELF);
    r.rss_end_bytes = rss_bytes();
    r.held_bytes = static_cast<double>(d.memory_bytes());
    r.wall_s = wall.seconds();
    return r;
}

/// Scenes side by side in one process, in turns of `turn` steps each, so that all of
/// them see the same spells of a shared machine (whose speed drifts by tens of percent
/// over minutes): the loop and setup time of each, for the flat-cost figure (one scene
/// per size) and the thread speed-up (one file twice, `threads` set before each scene's
/// turn with OpenMP; empty: the threads as they are).
struct Interleaved {
    double loop_s = 0, setup_s = 0;
    long builds = 0;
};
std::vector<Interleaved> run_interleaved(const std::vector<fs::path>& files, long steps, long turn,
                                         [[maybe_unused]] const std::vector<int>& threads = {}) {
    std::vector<Interleaved> out(files.size());
    std::vector<std::unique_ptr<Dense>> scenes;
    for (std::size_t k = 0; k < files.size(); ++k) {
        bench::Timer t;
        scenes.push_back(make_scene(files[k]));
        out[k].setup_s = t.seconds();
    }
#ifdef _OPENMP
    const int before = omp_get_max_threads();
#endif
    for (long s0 = 0; s0 < steps; s0 += turn)
        for (std::size_t k = 0; k < scenes.size(); ++k) {
#ifdef _OPENMP
            if (!threads.empty()) omp_set_num_threads(threads.at(k));
#endif
            bench::Timer t;
            for (long s = s0; s < std::min(steps, s0 + turn); ++s) loop_step(*scenes[k], s);
            out[k].loop_s += t.seconds();
        }
#ifdef _OPENMP
    omp_set_num_threads(before);
#endif
    for (std::size_t k = 0; k < scenes.size(); ++k) out[k].builds = static_cast<long>(scenes[k]->neighbour_builds());
    return out;
}

#ifdef _OPENMP
/// The CPUs this process may run on (its affinity mask, as taskset sets it), 0 when unknown.
int usable_cpus() {
    cpu_set_t set;
    CPU_ZERO(&set);
    return sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : 0;
}
#endif

std::optional<EndState> run_lammps(const fs::path& peers, const fs::path& data, long steps) {
    const std::string lmp = env_or("DFCOUPLE_LAMMPS", "lmp");
    const std::string cmd = fmt::format("{} -log none -in '{}' -var data '{}' -var nsteps {} 2>&1", lmp,
                                        (peers / "lammps" / "in.dense2d").string(), data.string(), steps);
    bench::Timer wall;
    std::FILE* p = popen(cmd.c_str(), "r");
    if (!p) return std::nullopt;
    std::string out;
    char buf[4096];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
    const int rc = pclose(p);
    EndState r;
    r.wall_s = wall.seconds();
    if (rc != 0) {
        bench::note("bench_dem_dense: '{}' failed (status {}); its output:\n{}\n", cmd, rc, out);
        return std::nullopt;
    }
    // the thermo line of the last step follows the "Step Atoms KinEng c_erot v_ycm v_zc CPU" header
    std::istringstream in(out);
    std::string line;
    bool in_thermo = false, have_end = false, have_loop = false;
    while (std::getline(in, line)) {
        if (line.rfind("Step ", 0) == 0 || line.find(" Step ") != std::string::npos) {
            in_thermo = true;
            continue;
        }
        if (line.rfind("Loop time of", 0) == 0) {
            in_thermo = false;
            double t = 0;
            long s = 0;
            if (std::sscanf(line.c_str(), "Loop time of %lf on %*d procs for %ld steps", &t, &s) == 2 && s == steps) {
                r.loop_s = t;
                have_loop = true;
            }
            continue;
        }
        if (in_thermo) {
            long step = 0, atoms = 0;
            double ke = 0, erot = 0, ycm = 0, zc = 0, cpu = 0;
            if (std::sscanf(line.c_str(), "%ld %ld %lf %lf %lf %lf %lf", &step, &atoms, &ke, &erot, &ycm, &zc, &cpu) ==
                    7 &&
                step == steps) {
                r.ke = ke;
                r.erot = erot;
                r.ycm = ycm;
                r.contacts_per_disc = zc;
                have_end = true;
            }
        }
    }
    if (!have_loop || !have_end) {
        bench::note("bench_dem_dense: could not parse LAMMPS's output of '{}':\n{}\n", cmd, out);
        return std::nullopt;
    }
    r.peak_bytes = peak_bytes(RUSAGE_CHILDREN);
    return r;
}

bench::Record make_record(const char* code, long n, long steps, const EndState& e) {
    return bench::Record{.bench = bench_name,
                         .code = code,
                         .case_name = fmt::format("dense2d_{}", n),
                         .n = n,
                         .steps = steps,
                         .threads = std::string(code) == "lammps" ? 1 : bench::env_threads(),
                         .loop_s = e.loop_s,
                         .wall_s = e.wall_s};
}

void print_run(const bench::Record& rec, const EndState& e, std::optional<double> marginal,
               std::optional<double> marginal_end = std::nullopt) {
    bench::record(rec)
        .add("ns_per_particle_step", 1e9 / rec.rate())
        .add("peak_rss_bytes", e.peak_bytes)
        .add("marginal_bytes_per_disc", marginal)
        .add("rss_end_bytes", e.rss_end_bytes > 0 ? std::optional<double>(e.rss_end_bytes) : std::nullopt)
        .add("marginal_end_bytes_per_disc", marginal_end)
        .add("held_bytes_per_disc", e.held_bytes > 0 ? std::optional<double>(e.held_bytes / static_cast<double>(rec.n))
                                                     : std::nullopt)
        .add("contacts_per_disc", e.contacts_per_disc)
        .add("ycm", e.ycm)
        .add("ke", e.ke)
        .add("erot", e.erot)
        .add("load1", bench::load_average())
        .print();
}

}  // namespace

int main(int argc, char** argv) try {
    const bool quick = bench::parse_quick_only(argc, argv, "bench_dem_dense");  // the rest is environment
    const fs::path peers = peers_dir();
    const long steps = std::stol(env_or("DFCOUPLE_DENSE_STEPS", "5000"));
    // quick: the smallest packing alone (so no interleaved sizes, no 40 000-disc thread run)
    std::vector<long> sizes = quick ? std::vector<long>{10000} : std::vector<long>{10000, 40000};
    if (!quick && env_or("DFCOUPLE_DENSE_160K", "0") == "1") sizes.push_back(160000);
    if (const char* s = std::getenv("DFCOUPLE_DENSE_N"); s && *s) sizes = {std::stol(s)};
    const bool with_lammps = env_or("DFCOUPLE_DENSE_NO_LAMMPS", "0") != "1";
    const int repeats = std::max(1, std::stoi(env_or("DFCOUPLE_DENSE_REPEAT", "1")));
    bench::note("bench_dem_dense: dfcouple on {} thread(s) (OMP_NUM_THREADS), LAMMPS serial\n", bench::env_threads());

    std::optional<double> ratio40;
    bool all_agree = true;
    std::optional<std::pair<long, double>> prev_ours, prev_peer;  // (n, peak bytes) of the previous size
    double prev_rss_end = 0;
    std::vector<std::pair<long, fs::path>> ran;  // the sizes whose file was found
    for (const long n : sizes) {
        const fs::path data = peers / "data" / fmt::format("dense_{}.data", n);
        if (!fs::exists(data)) {
            bench::note("bench_dem_dense: {} not found, skipped\n", data.string());
            continue;
        }
        ran.emplace_back(n, data);
        bench::note("bench_dem_dense: N = {}, {} steps: dfcouple{} ...\n", n, steps, with_lammps ? " and LAMMPS" : "");
        EndState ours = run_dfcouple(data, steps);
        std::optional<EndState> peer;
        if (with_lammps) peer = run_lammps(peers, data, steps);
        // repeats alternate between the codes, so that both see the same spells of a shared machine
        for (int k = 1; k < repeats; ++k) {
            ours.loop_s = std::min(ours.loop_s, run_dfcouple(data, steps).loop_s);
            if (peer)
                if (const auto again = run_lammps(peers, data, steps)) peer->loop_s = std::min(peer->loop_s, again->loop_s);
        }
        std::optional<double> m_ours, m_ours_end;
        if (prev_ours) {
            m_ours = (ours.peak_bytes - prev_ours->second) / static_cast<double>(n - prev_ours->first);
            m_ours_end = (ours.rss_end_bytes - prev_rss_end) / static_cast<double>(n - prev_ours->first);
        }
        prev_ours = std::pair{n, ours.peak_bytes};
        prev_rss_end = ours.rss_end_bytes;
        const bench::Record ro = make_record("dfcouple", n, steps, ours);
        print_run(ro, ours, m_ours, m_ours_end);
        bench::note("  dfcouple: loop {:.3f} s, {:.1f} ns per particle-step, contacts/disc {:.4f}, y_cm {:.7f} m, "
                    "KE {:.4g} J, {} neighbour builds\n",
                    ours.loop_s, 1e9 / ro.rate(), ours.contacts_per_disc, ours.ycm, ours.ke, ours.builds);
        if (!with_lammps) continue;
        if (!peer) {
            all_agree = false;
            continue;
        }
        std::optional<double> m_peer;
        if (prev_peer) m_peer = (peer->peak_bytes - prev_peer->second) / static_cast<double>(n - prev_peer->first);
        prev_peer = std::pair{n, peer->peak_bytes};
        const bench::Record rp = make_record("lammps", n, steps, *peer);
        print_run(rp, *peer, m_peer);
        bench::note("  LAMMPS:   loop {:.3f} s, {:.1f} ns per particle-step, contacts/disc {:.4f}, y_cm {:.7f} m, "
                    "KE {:.4g} J\n",
                    peer->loop_s, 1e9 / rp.rate(), peer->contacts_per_disc, peer->ycm, peer->ke);
        bench::ratio_record(ro, rp).print();
        const double dz = std::abs(ours.contacts_per_disc / peer->contacts_per_disc - 1);
        const double dy = std::abs(ours.ycm / peer->ycm - 1);
        const bool ok = dz <= 0.03 && dy <= 1e-3;
        all_agree = all_agree && ok;
        bench::JsonLine()
            .add("bench", bench_name)
            .add("code", "agreement")
            .add("case", ro.case_name)
            .add("n", n)
            .add("contacts_per_disc_rel_diff", dz)
            .add("ycm_rel_diff", dy)
            .add("agree", ok)
            .print();
        bench::note("  end state: contacts/disc differ by {:.2f} % (limit 3 %), y_cm by {:.4f} % (limit 0.1 %): {}\n",
                    100 * dz, 100 * dy, ok ? "agree" : "DISAGREE");
        bench::note("  ratio (dfcouple / LAMMPS particle-steps/s): {:.2f}\n", ro.rate() / rp.rate());
        if (n == 40000) ratio40 = ro.rate() / rp.rate();
    }
    // the flat-cost figure: every size once more, interleaved (DFCOUPLE_DENSE_INTERLEAVE=0: not)
    if (ran.size() >= 2 && env_or("DFCOUPLE_DENSE_INTERLEAVE", "1") != "0") {
        constexpr long turn = 100;
        bench::note("bench_dem_dense: the {} sizes interleaved in turns of {} steps, {} steps each ...\n", ran.size(),
                    turn, steps);
        std::vector<fs::path> files;
        for (const auto& [n, f] : ran) files.push_back(f);
        const std::vector<Interleaved> t = run_interleaved(files, steps, turn);
        std::vector<double> ns;
        for (std::size_t k = 0; k < ran.size(); ++k) {
            const bench::Record rec{.bench = bench_name,
                                    .code = "dfcouple",
                                    .case_name = fmt::format("dense2d_{}", ran[k].first),
                                    .family = "dense2d_interleaved",
                                    .n = ran[k].first,
                                    .steps = steps,
                                    .threads = bench::env_threads(),
                                    .loop_s = t[k].loop_s,
                                    .wall_s = t[k].loop_s + t[k].setup_s};
            ns.push_back(1e9 / rec.rate());
            bench::record(rec)
                .add("ns_per_particle_step", ns.back())
                .add("neighbour_builds", t[k].builds)
                .add("turn_steps", turn)
                .add("load1", bench::load_average())
                .print();
            bench::note("  interleaved N = {}: {:.1f} ns per particle-step, {} neighbour builds\n", ran[k].first,
                        ns.back(), t[k].builds);
        }
        const auto [lo, hi] = std::minmax_element(ns.begin(), ns.end());
        double mean = 0;
        for (const double x : ns) mean += x / static_cast<double>(ns.size());
        double dev = 0;
        for (const double x : ns) dev = std::max(dev, std::abs(x / mean - 1));
        bench::JsonLine()
            .add("bench", bench_name)
            .add("code", "flat_cost")
            .add("case", "dense2d_interleaved")
            .add("n_min", ran.front().first)
            .add("n_max", ran.back().first)
            .add("max_over_min", *hi / *lo)
            .add("max_dev_from_mean", dev)
            .print();
        bench::note("  cost per particle-step, interleaved: largest / smallest {:.3f}, largest deviation from the mean "
                    "{:.1f} %\n",
                    *hi / *lo, 100 * dev);
    }
    // the two-thread speed-up at 40 000 discs, both counts interleaved (DFCOUPLE_DENSE_THREAD_AB=0: not)
#ifdef _OPENMP
    const auto at40 = std::find_if(ran.begin(), ran.end(), [](const auto& r) { return r.first == 40000; });
    constexpr int threads = 2;
    if (at40 != ran.end() && env_or("DFCOUPLE_DENSE_THREAD_AB", "1") != "0" && usable_cpus() < threads) {
        bench::note("bench_dem_dense: 1 and {} threads not compared: this process may run on {} CPU(s) only "
                    "(taskset?); run the bench at N = 40000 without pinning for it\n",
                    threads, usable_cpus());
    } else if (at40 != ran.end() && env_or("DFCOUPLE_DENSE_THREAD_AB", "1") != "0") {
        constexpr long turn = 100;
        bench::note("bench_dem_dense: N = 40000, 1 and {} threads interleaved in turns of {} steps, {} steps each ...\n",
                    threads, turn, steps);
        const std::vector<Interleaved> r = run_interleaved({at40->second, at40->second}, steps, turn, {1, threads});
        const double t1 = r[0].loop_s, tn = r[1].loop_s;
        for (const auto& [th, t] : {std::pair{1, t1}, std::pair{threads, tn}}) {
            const bench::Record rec{.bench = bench_name,
                                    .code = "dfcouple",
                                    .case_name = "dense2d_40000",
                                    .family = fmt::format("dense2d_interleaved_{}threads", th),
                                    .n = 40000,
                                    .steps = steps,
                                    .threads = th,
                                    .loop_s = t,
                                    .wall_s = t + r[0].setup_s};
            bench::record(rec)
                .add("ns_per_particle_step", 1e9 / rec.rate())
                .add("turn_steps", turn)
                .add("load1", bench::load_average())
                .print();
        }
        bench::JsonLine()
            .add("bench", bench_name)
            .add("code", "thread_speedup")
            .add("case", "dense2d_40000")
            .add("n", 40000)
            .add("threads", threads)
            .add("speedup", t1 / tn)
            .print();
        bench::note("  1 thread {:.1f}, {} threads {:.1f} ns per particle-step: speed-up {:.2f}\n",
                    1e9 * t1 / (40000.0 * static_cast<double>(steps)), threads,
                    1e9 * tn / (40000.0 * static_cast<double>(steps)), t1 / tn);
    }
#endif
    bench::JsonLine().add("ratio_vs_lammps_40k", ratio40).print();
    return all_agree ? 0 : 1;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_dem_dense: %s\n", e.what());
    return 1;
}

// DEM speed-accuracy: the plane moduli of the regular hexagonal (triangular) lattice of
// equal discs with linear normal and shear contact springs, measured by a strain-
// controlled test, against the closed form of the perfect lattice
// (dfcouple/testing/hex_lattice.hpp, ../shared/reference/dem.md):
//   lambda = (sqrt 3 / 4)(k_n - k_s) / t,  mu = (sqrt 3 / 4)(k_n + k_s) / t,
//   E_2D = 2 sqrt 3 k_n (k_n + k_s) / (t (3 k_n + k_s)),  nu_2D = (k_n - k_s) / (3 k_n + k_s);
// here k_n = 4.2e6 N/m, k_s = 2.1e6 N/m, t = 1 m: E = 6.2354 MPa, nu = 1/7.
//
// The test (the protocol of tests/test_dem_verify.cpp, the same construction):
// n x n discs (R = 10 mm, 2650 kg/m^3, friction 10: no sliding) in rows of a box of four
// walls, pre-compressed by 0.1 % of the diameter so that every contact stays closed, local
// damping alpha, dt = 0.45 (0.9 x DomainOptions{}.safety) x the smallest critical_dt of a
// 10-step probe.
// Setup: the lattice settles until the largest unbalanced force is below 1e-9 k_n delta0
// (once per n and alpha; its steps and seconds come along as settle_steps, settle_s, and
// are in every case's wall_s). Then the loading, timed (loop_s):
//   ramp (case ..._de<de>): the roof moves down at a constant speed, the strain increment
//       de per step (the quasi-static loading speed), for eps / de steps up to the
//       uniaxial strain eps = 2e-4; measured at the end of the ramp, without settling;
//   settle (case ..._settle): the roof moves down by eps H at once, then the lattice
//       settles to 1e-9 k_n delta0 (the test's protocol: the quasi-static limit at the
//       cost of a full settle).
// Measured in the interior (bodies more than five spacings from every wall): the stress
// increment (Love-Weber) and the strain increment (least-squares displacement gradient)
// give lambda, mu (two normal equations), hence E and nu. Each setting writes two lines,
// scene "hex_lattice_E" (error |E / E_exact - 1|) and scene "hex_lattice_nu" (error
// |nu / nu_exact - 1|), with the other modulus, lambda, mu and the interior strain as
// fields, and the contacts at the start and the end of the loading.
// What the slowest loadings keep (E about 2e-3 low, nu 5e-4 to 2e-3 off) is the test's own
// floor, not the loading speed's: it does not fall with n, mu comes out 0.2 % low at every
// n, and it scales with the pre-compression (squeeze 1e-4 instead of 1e-3: the E floor
// falls to about 4e-4 at n = 16 and 24), as the softening by the compressive initial
// contact forces (a term of order k_n x squeeze, which the closed form leaves out) would.
// The jump and settle stays within 3e-3 at n <= 32 but not at n = 48 (nu 4e-3 to
// 1e-2 off): the jump of eps H at the roof is several pre-compression overlaps there, and
// the settled state keeps the path the rows took (the shear springs are incremental).
// Knobs: n (discs across, also the rows), de, alpha. Cost: steps of the loading, loop_s
// (the fastest of runs that add up to 0.1 s, one run for longer loadings; each run starts
// from a copy of the settled lattice, the copy untimed), wall_s (that run with its share
// of setup: the settle of its lattice). load1 comes along (a loaded machine slows every rate).
//
// Full set: n = 16, 24, 32, 48; alpha = 0.3, 0.7, 0.9; de = 1e-5 ... 2e-8 (20 to 10 000
// steps) and settle.
// Usage: bench_dem_lattice [--quick]   (quick: n = 16, 24; alpha = 0.7; de = 2e-6, 5e-7, 2e-7
// and settle; every line "quick": true)
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "bench.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/testing/hex_lattice.hpp"

using namespace dfcouple;
namespace bench = dfcouple::bench;

namespace {

constexpr const char* bench_name = "dem_lattice";
constexpr double kn = 4.2e6, ks = 2.1e6, friction = 10;
constexpr double radius = 0.01, density = 2650, squeeze = 0.001;
constexpr double eps = 2e-4;         // the uniaxial strain of the loading
constexpr double settle_tol = 1e-9;  // of k_n delta0
constexpr long max_settle = 2000000;
// dt = safety x the probe's critical_dt: 0.9 of DomainOptions' default 0.5, a margin for
// the stiffness sums the settling and the loading refresh
const double safety = 0.9 * dem::DomainOptions{}.safety;

using Lattice = dem::Domain<LinearContact, dem::LocalDamping>;

// One lattice, settled: the setup every loading of it starts from.
struct Settled {
    Lattice d;
    testing::HexBox box;
    double dt = 0, f0 = 0, settle_s = 0;
    long settle_steps = 0;
};

Settled settled_lattice(int n, double alpha) {
    bench::Timer t;
    Lattice d(LinearContact::params{kn, ks, friction, 0}, dem::DomainOptions{}, dem::LocalDamping{alpha});
    const testing::HexBox box = testing::hex_box(
        d, testing::HexBoxSpec{.nx = n, .ny = n, .radius = radius, .density = density, .squeeze = squeeze});
    const double dt = safety * testing::probe_critical_dt(d, 10);
    const double f0 = kn * box.delta0;
    const long steps = testing::settle(d, dt, f0, settle_tol, max_settle);
    if (steps >= max_settle)
        throw std::runtime_error(fmt::format("the {0} x {0} lattice (alpha {1}) did not settle in {2} steps", n,
                                             alpha, max_settle));
    return Settled{std::move(d), box, dt, f0, t.seconds(), steps};
}

struct Loading {
    testing::HexModuliProbe::Result m;
    long steps = 0;
    double loop_s = 0;
    std::size_t interior = 0;
    std::size_t contacts_start = 0, contacts_end = 0;  // disc-disc and disc-wall, with overlap
};

// The loading from the settled state: de > 0 a ramp of eps / de steps, de = 0 the jump
// and settle.
Loading load(const Settled& s, double de) {
    Lattice d = s.d;
    d.compute_forces();
    const testing::HexModuliProbe probe(d, s.box, 5 * s.box.s);
    const double H = s.box.top - s.box.bottom;
    Loading out;
    out.interior = probe.interior_count();
    out.contacts_start = d.contact_count() + d.wall_contact_count();
    bench::Timer t;
    if (de > 0) {
        const long steps = std::lround(eps / de);
        const double v = eps * H / (static_cast<double>(steps) * s.dt);
        for (long k = 1; k <= steps; ++k) {
            testing::lower_roof(d, s.box, eps * H * static_cast<double>(k) / static_cast<double>(steps), v);
            d.step(s.dt);
        }
        testing::lower_roof(d, s.box, eps * H, 0);
        d.compute_forces();
        out.steps = steps;
    } else {
        testing::lower_roof(d, s.box, eps * H, 0);
        out.steps = testing::settle(d, s.dt, s.f0, settle_tol, max_settle);
    }
    out.loop_s = t.seconds();
    out.contacts_end = d.contact_count() + d.wall_contact_count();
    out.m = probe.measure(d);
    return out;
}

}  // namespace

int main(int argc, char** argv) try {
    const bool quick = bench::parse_quick_only(argc, argv, "bench_dem_lattice");
    const std::vector<int> sizes = quick ? std::vector<int>{16, 24} : std::vector<int>{16, 24, 32, 48};
    const std::vector<double> alphas = quick ? std::vector<double>{0.7} : std::vector<double>{0.3, 0.7, 0.9};
    // strain increments per step; 0: the jump and settle
    const std::vector<double> rates = quick ? std::vector<double>{2e-6, 5e-7, 2e-7, 0}
                                            : std::vector<double>{1e-5, 5e-6, 2e-6, 1e-6, 5e-7, 2e-7, 1e-7, 5e-8, 2e-8, 0};
    const testing::HexLatticeModuli exact = testing::hex_lattice_moduli(kn, ks, dem::DomainOptions{}.thickness);
    const int threads = bench::env_threads();
    bench::note("closed form: E = {:.6g} Pa, nu = {:.6g}, lambda = {:.6g} Pa, mu = {:.6g} Pa\n", exact.E, exact.nu,
                exact.lambda, exact.mu);
    bench::note("{:<18} {:>9} {:>8} {:>10} {:>10} {:>10} {:>9}\n", "family", "de", "steps", "E err", "nu err",
                "eps_yy", "loop_s");
    for (const int n : sizes)
        for (const double alpha : alphas) {
            const Settled s = settled_lattice(n, alpha);
            const std::string family = fmt::format("n{}_a{}", n, alpha);
            for (const double de : rates) {
                // short loadings run again until they add up to 0.1 s (the fastest loop counts;
                // every run gives the same numbers)
                Loading l;
                const bench::Repeated rep = bench::repeat(
                    [&] {
                        bench::Timer wall;
                        l = load(s, de);
                        return bench::Timing{l.loop_s, wall.seconds()};
                    },
                    bench::RepeatPolicy{.min_runs = 1, .max_runs = quick ? 5 : 20, .min_total_s = 0.1});
                const double lambda = l.m.lambda, mu = l.m.mu;
                const double E = 4 * mu * (lambda + mu) / (lambda + 2 * mu), nu = lambda / (lambda + 2 * mu);
                const double e_err = std::abs(E / exact.E - 1), nu_err = std::abs(nu / exact.nu - 1);
                const std::string tail = de > 0 ? fmt::format("de{}", de) : std::string("settle");
                const double wall_s = rep.best.wall_s + s.settle_s;
                for (const bool is_e : {true, false}) {
                    bench::Record r{.bench = bench_name,
                                    .case_name = fmt::format("{}_{}_{}", is_e ? "E" : "nu", family, tail),
                                    .family = family,
                                    .n = n * n,
                                    .steps = l.steps,
                                    .threads = threads,
                                    .loop_s = rep.best.loop_s,
                                    .wall_s = wall_s,
                                    .error = is_e ? e_err : nu_err};
                    bench::record(r)
                        .add("scene", is_e ? "hex_lattice_E" : "hex_lattice_nu")
                        .add("across", n)
                        .add("alpha", alpha)
                        .add("protocol", de > 0 ? "ramp" : "settle")
                        .add("strain_per_step", de > 0 ? de : bench::no_error)
                        .add("strain", eps)
                        .add("safety", safety)
                        .add("dt", s.dt)
                        .add(is_e ? "nu_error" : "E_error", is_e ? nu_err : e_err)
                        .add("E", E)
                        .add("nu", nu)
                        .add("lambda", lambda)
                        .add("mu", mu)
                        .add("lambda_exact", exact.lambda)
                        .add("mu_exact", exact.mu)
                        .add("eps_xx", l.m.e(0, 0))
                        .add("eps_yy", l.m.e(1, 1))
                        .add("interior", static_cast<std::int64_t>(l.interior))
                        .add("contacts_start", static_cast<std::int64_t>(l.contacts_start))
                        .add("contacts_end", static_cast<std::int64_t>(l.contacts_end))
                        .add("settle_steps", s.settle_steps)
                        .add("settle_s", s.settle_s)
                        .add("runs", rep.runs)
                        .add("load1", bench::load_average())
                        .print();
                }
                bench::note("{:<18} {:>9} {:>8} {:>10.3e} {:>10.3e} {:>10.3e} {:>9.3f}\n", family, tail, l.steps, e_err,
                            nu_err, l.m.e(1, 1), rep.best.loop_s);
            }
        }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_dem_lattice: %s\n", e.what());
    return 1;
}

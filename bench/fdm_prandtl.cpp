// bench_fdm_prandtl: speed against accuracy of the FDM domain on the rigid footings
// of weightless Tresca clay, the published set-up of ../shared/reference/continuum.md
// (G = 0.1 GPa, K = 0.2 GPa, c = 0.1 MPa; far side 20 m and bottom 10 m from the axis;
// half width or radius 1 m; fdm::tresca_footing_soil of fdm/footing.hpp):
//   scene "prandtl_strip":    plane strain, half symmetry, q_ult = (2 + pi) c_u (smooth
//                             and rough alike);
//   scene "circular_footing": axisymmetric, 5.69 c_u smooth (Shield), 6.05 c_u rough
//                             (Eason & Shield).
// It sweeps the mesh (zones across the footing, graded edge_ratio:1 towards the edge)
// against the other knobs of a run: the damping (fdm::LocalDamping with FLAC's
// alpha = 0.8 or 0.6, or none: the only policies of fdm/damping.hpp), the masses
// (physical or FLAC's mass scaling), the discretization (mixed or plain constant-strain
// triangles), the footing rate (a fraction of the edge zone's size per step) and the
// contact (smooth or rough). One JSON line per run: zones (n), steps, loop_s / wall_s,
// q_ult and the relative error against the closed form, with every knob.
//
// Richardson lines: for each family (every knob but the mesh), the estimate from two
// meshes n1 < n2 assuming the error falls as 1/n (q* = (n2 q2 - n1 q1) / (n2 - n1)),
// and from three meshes with the order p fitted; their own error, and as cost the
// summed loop_s, wall_s and steps of the runs they combine ("richardson": true).
//
//   bench_fdm_prandtl            the full set (minutes on one core)
//   bench_fdm_prandtl --quick    the quick set (smooth strip and circle, 4 and 6 zones
//                                across, mass scaling on the coarsest; every line "quick": true)
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bench.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/footing.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/fdm/mohr_coulomb.hpp"

using namespace dfcouple;

namespace {

enum class Damp { local08, local06, none };
const char* damp_name(Damp d) { return d == Damp::local08 ? "local_0.8" : d == Damp::local06 ? "local_0.6" : "none"; }

// One setting: every knob of a run.
struct Setting {
    bool axisymmetric = false;
    fdm::FootingBase base = fdm::FootingBase::smooth;
    std::size_t nf = 4;          // zones across the half footing / the radius
    real edge_ratio = 4;         // zone at the axis over the zone at the edge
    bool mass_scaling = false;
    Damp damping = Damp::local08;
    bool mixed = true;           // false: plain constant-strain triangles
    real per_edge_zone = 1e-4;   // footing settlement per step, in edge-zone sizes

    [[nodiscard]] std::string family() const {
        return fmt::format("{}_{}_{}_{}_{}_er{:g}_r{:g}", axisymmetric ? "circle" : "strip", fdm::to_string(base),
                           mass_scaling ? "mass_scaled" : "physical", damp_name(damping),
                           mixed ? "mixed" : "plain", edge_ratio, per_edge_zone);
    }
    [[nodiscard]] real reference() const {
        const real c = fdm::TrescaFootingSoil{}.c;
        if (!axisymmetric) return fdm::prandtl_factor * c;
        return (base == fdm::FootingBase::smooth ? fdm::shield_smooth_factor : fdm::eason_shield_rough_factor) * c;
    }
};

struct Run {
    Setting s;
    std::size_t zones = 0, steps = 0;
    double loop_s = 0, wall_s = 0;
    real q = 0, settlement = 0, settlement_per_step = 0;
    bool plateau = false;
};

template <class Geometry, class Damping, class Discretization>
Run run_with(const Setting& s, Damping damping) {
    const auto t0 = std::chrono::steady_clock::now();
    const fdm::FootingGridSpec grid{.footing = 1, .zones_footing = s.nf, .fine_beyond = 0.2, .fine_depth = 0.3,
                                    .width = 20, .depth = 10, .growth = 1.15, .edge_ratio = s.edge_ratio};
    const std::vector<real> under = fdm::graded_axis(0, 1, s.nf, 1.0 / s.edge_ratio);
    const real settlement_per_step = s.per_edge_zone * (under[s.nf] - under[s.nf - 1]);
    using Soil = fdm::Domain<fdm::MohrCoulomb, Geometry, Damping, Discretization>;
    Soil soil = fdm::tresca_footing_soil<Soil>(fdm::footing_grid(grid), {}, damping);
    if (s.mass_scaling) soil.enable_mass_scaling(1.0);
    fdm::RigidFooting footing(soil, "footing", 1.0, s.base);
    const auto t1 = std::chrono::steady_clock::now();
    const fdm::LoadSettlement r = fdm::load_settlement(
        footing, {.settlement_per_step = settlement_per_step, .max_settlement = 0.08, .ramp_steps = 1000,
                  .record_every = 100, .plateau_window = 0.01, .plateau_tolerance = 2e-3});
    const auto t2 = std::chrono::steady_clock::now();
    Run out;
    out.s = s;
    out.zones = soil.zone_count();
    out.steps = r.steps;
    out.loop_s = std::chrono::duration<double>(t2 - t1).count();
    out.wall_s = std::chrono::duration<double>(t2 - t0).count();
    out.q = r.limit_pressure;
    out.settlement = r.curve.back().settlement;
    out.plateau = r.plateau;
    out.settlement_per_step = settlement_per_step;
    return out;
}

template <class Geometry, class Discretization>
Run run_damped(const Setting& s) {
    switch (s.damping) {
        case Damp::local08: return run_with<Geometry, fdm::LocalDamping, Discretization>(s, {.alpha = 0.8});
        case Damp::local06: return run_with<Geometry, fdm::LocalDamping, Discretization>(s, {.alpha = 0.6});
        case Damp::none: break;
    }
    return run_with<Geometry, fdm::NoDamping, Discretization>(s, {});
}

template <class Geometry>
Run run_geometry(const Setting& s) {
    return s.mixed ? run_damped<Geometry, fdm::Mixed>(s) : run_damped<Geometry, fdm::ConstantStrain>(s);
}

Run run(const Setting& s) {
    return s.axisymmetric ? run_geometry<fdm::Axisymmetric>(s) : run_geometry<fdm::PlaneStrain>(s);
}

bench::JsonLine knobs(const Setting& s, const char* case_name) {
    bench::JsonLine line;
    line.add("bench", "fdm_prandtl")
        .add("code", "dfcouple")
        .add("case", case_name)
        .add("family", s.family())
        .add("scene", s.axisymmetric ? "circular_footing" : "prandtl_strip")
        .add("geometry", s.axisymmetric ? "axisymmetric" : "plane_strain")
        .add("base", fdm::to_string(s.base))
        .add("mass_scaling", s.mass_scaling)
        .add("damping", damp_name(s.damping))
        .add("discretization", s.mixed ? "mixed" : "constant_strain")
        .add("edge_ratio", s.edge_ratio)
        .add("per_edge_zone", s.per_edge_zone)
        .add("q_ref", s.reference());
    return line;
}

void print_run(const Run& r, int threads) {
    const real err = r.q / r.s.reference() - 1;
    const std::string name = fmt::format("{}_nf{}", r.s.family(), r.s.nf);
    bench::JsonLine line = knobs(r.s, name.c_str());
    line.add("n", r.zones)
        .add("steps", r.steps)
        .add("threads", threads)
        .add("loop_s", r.loop_s)
        .add("wall_s", r.wall_s)
        .add("rate", static_cast<double>(r.zones) * static_cast<double>(r.steps) / r.loop_s)
        .add("error", std::abs(err))
        .add("signed_error", err)
        .add("zones_footing", r.s.nf)
        .add("q_ult", r.q)
        .add("plateau", r.plateau)
        .add("settlement", r.settlement)
        .add("settlement_per_step", r.settlement_per_step)
        .add("richardson", false)
        .add("load1", bench::load_average());
    if (bench::quick()) line.add("quick", true);
    line.print();
    bench::note("{:<58} {:>3} {:>6} {:>7} {:>8.2f} {:>10.6g} {:>+7.2f}% {}\n", r.s.family(), r.s.nf, r.zones, r.steps,
                r.loop_s, r.q, 100 * err, r.plateau ? "" : "no plateau");
}

// The order p with (q1 - q2) / (q2 - q3) = (n1^-p - n2^-p) / (n2^-p - n3^-p), by
// bisection on [0.2, 4]; 0 when the differences do not shrink monotonically.
real fitted_order(const Run& a, const Run& b, const Run& c) {
    const real d12 = a.q - b.q, d23 = b.q - c.q;
    if (!(d12 * d23 > 0) || std::abs(d23) >= std::abs(d12)) return 0;
    const real target = d12 / d23;
    const auto ratio = [&](real p) {
        const real h1 = std::pow(static_cast<real>(a.s.nf), -p), h2 = std::pow(static_cast<real>(b.s.nf), -p),
                   h3 = std::pow(static_cast<real>(c.s.nf), -p);
        return (h1 - h2) / (h2 - h3);
    };
    real lo = 0.2, hi = 4;
    if ((ratio(lo) - target) * (ratio(hi) - target) > 0) return 0;
    for (int k = 0; k < 60; ++k) {
        const real mid = 0.5 * (lo + hi);
        ((ratio(lo) - target) * (ratio(mid) - target) <= 0 ? hi : lo) = mid;
    }
    return 0.5 * (lo + hi);
}

void print_extrapolation(const std::vector<const Run*>& runs, real p, real q, int threads) {
    const Setting& s = runs.front()->s;
    std::string meshes;
    std::size_t steps = 0, zones = 0;
    double loop_s = 0, wall_s = 0;
    for (const Run* r : runs) {
        meshes += fmt::format("{}{}", meshes.empty() ? "" : "+", r->s.nf);
        steps += r->steps;
        zones = std::max(zones, r->zones);
        loop_s += r->loop_s;
        wall_s += r->wall_s;
    }
    const real err = q / s.reference() - 1;
    const std::string name = fmt::format("{}_richardson{}_nf{}", s.family(), runs.size() == 2 ? "" : "_fit", meshes);
    bench::JsonLine line = knobs(s, name.c_str());
    line.add("n", zones)
        .add("steps", steps)
        .add("threads", threads)
        .add("loop_s", loop_s)
        .add("wall_s", wall_s)
        .add("error", std::abs(err))
        .add("signed_error", err)
        .add("meshes", meshes)
        .add("q_ult", q)
        .add("order", p)
        .add("richardson", true)
        .add("load1", bench::load_average());
    if (bench::quick()) line.add("quick", true);
    line.print();
    bench::note("{:<58} {:>10} p = {:.2f}: {:>10.6g} {:>+7.2f}% ({:.1f} s)\n", "  Richardson", meshes, p, q, 100 * err,
                loop_s);
}

// A family's Richardson lines: every consecutive pair (p = 1) and triple (p fitted).
void extrapolate(const std::vector<Run>& family, int threads) {
    for (std::size_t k = 0; k + 1 < family.size(); ++k) {
        const Run &a = family[k], &b = family[k + 1];
        const real n1 = static_cast<real>(a.s.nf), n2 = static_cast<real>(b.s.nf);
        print_extrapolation({&a, &b}, 1, (n2 * b.q - n1 * a.q) / (n2 - n1), threads);
    }
    for (std::size_t k = 0; k + 2 < family.size(); ++k) {
        const Run &a = family[k], &b = family[k + 1], &c = family[k + 2];
        const real p = fitted_order(a, b, c);
        if (p == 0) continue;  // not in the asymptotic range
        const real h2 = std::pow(static_cast<real>(b.s.nf), -p), h3 = std::pow(static_cast<real>(c.s.nf), -p);
        print_extrapolation({&a, &b, &c}, p, c.q - (b.q - c.q) * h3 / (h2 - h3), threads);
    }
}

struct Sweep {
    Setting s;
    std::vector<std::size_t> meshes;
};

}  // namespace

int main(int argc, char** argv) {
    const bool quick = bench::parse_quick(argc, argv);
    if (argc > 1) {
        std::fprintf(stderr, "bench_fdm_prandtl: unknown argument '%s' (usage: bench_fdm_prandtl [--quick])\n", argv[1]);
        return 2;
    }
    const int threads = bench::env_threads();
    using fdm::FootingBase;
    const Setting strip{}, circle{.axisymmetric = true, .edge_ratio = 6};
    const auto with = [](Setting s, auto&& f) {
        f(s);
        return s;
    };
    std::vector<Sweep> sweeps;
    if (quick) {
        sweeps = {{strip, {4, 6}},
                  {with(strip, [](Setting& s) { s.mass_scaling = true; }), {4}},
                  {circle, {4, 6}}};
    } else {
        sweeps = {
            {strip, {4, 6, 8, 12, 16, 24, 32, 48}},
            {with(strip, [](Setting& s) { s.mass_scaling = true; }), {4, 6, 8, 12, 16, 24, 32}},
            {with(strip, [](Setting& s) { s.damping = Damp::local06; }), {4, 8, 16}},
            {with(strip, [](Setting& s) { s.damping = Damp::none; }), {4, 8}},
            {with(strip, [](Setting& s) { s.mixed = false; }), {4, 8, 16}},
            {with(strip, [](Setting& s) { s.edge_ratio = 8; }), {6, 12, 24}},
            {with(strip, [](Setting& s) { s.per_edge_zone = 5e-5; }), {4, 8, 16}},
            {with(strip, [](Setting& s) { s.per_edge_zone = 4e-4; }), {4, 8, 16}},
            {with(strip, [](Setting& s) { s.base = FootingBase::rough; }), {4, 8, 16}},
            {circle, {4, 6, 8, 12, 16, 24, 32}},
            {with(circle, [](Setting& s) { s.mass_scaling = true; }), {4, 8, 16}},
            {with(circle, [](Setting& s) { s.base = FootingBase::rough; }), {4, 6, 8, 12, 16, 24}},
            {with(circle, [](Setting& s) { s.mixed = false; }), {4, 8, 16}},
            {with(circle, [](Setting& s) { s.edge_ratio = 3; }), {6, 12, 24}},
            {with(circle, [](Setting& s) { s.per_edge_zone = 5e-5; }), {4, 8, 16}},
        };
    }
    bench::note("fdm_prandtl: rigid footings on Tresca clay, q_ult against the closed forms\n");
    bench::note("{:<58} {:>3} {:>6} {:>7} {:>8} {:>10} {:>8}\n", "family", "nf", "zones", "steps", "loop_s",
                "q_ult (Pa)", "error");
    for (const Sweep& sw : sweeps) {
        std::vector<Run> family;
        for (const std::size_t nf : sw.meshes) {
            Setting s = sw.s;
            s.nf = nf;
            family.push_back(run(s));
            print_run(family.back(), threads);
        }
        extrapolate(family, threads);
    }
    return 0;
}

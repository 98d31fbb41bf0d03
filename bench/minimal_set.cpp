// "Model no more than a scene needs", measured: the full-width block on an elastic layer
// (the scene of examples/block_on_layer.cpp, step 2, at bench size) built with
//   minimal      dem::Domain<LinearContact, dem::NoDamping> (no energy books, no contact
//                timing correction), fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::NoDamping>;
//   full_unused  every policy of the full set on but unused: dem::LocalDamping{0} and
//                fdm::LocalDamping{0} (damping with zero coefficient), the energy books on,
//                the contact timing correction on (the law has no dashpot, so nothing
//                jumps), a bond pass that makes no bond (bond_touching with a predicate
//                that refuses every pair), fdm::MohrCoulomb clay whose strength is never
//                reached (c = 1e12 Pa);
// and then each extra feature on alone, used (on the minimal set):
//   mc_yielding  fdm::MohrCoulomb, c = 0, phi = 10 deg: the layer yields under its own
//                weight (K0 = 0.43 < K_a = 0.70);
//   energy_books dem::DomainOptions::energy_accounts = true;
//   damping      dem::LocalDamping{0.7}, fdm::LocalDamping{0.8};
//   bonds        every touching disc pair bonded (dem::Domain::bond_touching).
//
// Policies the templates take (the list the full set draws from): dem::Domain<Law,
// Damping> with DomainOptions {energy_accounts, correct_contact_timing, check_stable_step}
// and its bond list (runtime, empty unless bonds are made); fdm::Domain<Constitutive,
// Geometry, Damping, Discretization>; scenes::Scene<Dem, Soil, Split, Slice> with
// CouplerOptions {substeps, check_stable_step}. Geometry (PlaneStrain), Discretization
// (Mixed), Split (ShapeFunctionSplit), Slice (PlaneSlice) and substeps = 1 are the same in
// every variant: they are not features a scene can leave out, they choose its physics.
//
// All variants live in one process and are stepped in turns (rounds of `steps` coupled
// steps each, every variant once per round), as bench/dem_dense.cpp interleaves its sizes:
// a shared machine's speed drifts, and the medians over the rounds compare like with like.
// The step is the scene's default_dt() (half the coupled window, taken afresh every step).
// The coupler's phase account splits each step into the DEM's share (ns per particle-step)
// and the FDM's (ns per zone-step).
//
// JSON lines (docs/bench.md; n = discs + zones, rate = item-steps per second of the
// coupled loop, median round): one per variant, with
//   coupled_step_s, dem_ns_per_particle_step, fdm_ns_per_zone_step (medians),
//   *_ratio (the same over the minimal set's, from the same rounds),
//   and for full_unused the identity: max_rel_diff_positions (max |dx| / disc radius),
//   max_rel_diff_settlement, max_rel_diff_stress (max |d sigma| / max |sigma|),
//   bit_identical (all three exactly 0); error = the largest of the three.
//
// Usage: bench_minimal_set [--quick]   (quick: smaller scene, fewer rounds; < 60 s)
// It owns its scenes and measurements; it touches the library only through its public API
// and writes only to stdout (JSON lines) and stderr (a table).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <exception>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "bench.hpp"
#include "dfcouple/couple/coupler.hpp"
#include "dfcouple/dem/damping.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/mohr_coulomb.hpp"
#include "dfcouple/scenes/block_on_layer.hpp"
#include "dfcouple/scenes/block_parts.hpp"
#include "dfcouple/scenes/scene.hpp"

using namespace dfcouple;
namespace bench = dfcouple::bench;

namespace {

constexpr const char* bench_name = "minimal_set";
constexpr double g = 9.81, rho_soil = 2000, rho_grain = 2650;
constexpr double E = 10e6, nu = 0.3;
const LinearContact::params law{.kn = 1e6, .ks = 5e5, .mu = 0.5, .damping = 0};

struct Size {
    const char* name = "full";
    double width = 1.0, depth = 0.5, radius = 0.005;
    std::size_t zones_x = 64, zones_y = 32, rows = 20;
    std::int64_t settle = 300, steps = 500;
    int rounds = 11;
};

/// What a variant switches on. The defaults are the minimal set.
struct Features {
    double dem_alpha = -1, fdm_alpha = -1;  ///< < 0: NoDamping; >= 0: LocalDamping(alpha)
    bool energy_books = false, contact_timing = false;
    bool bond_pass = false, bonds_made = false;  ///< bond_touching called; and it bonds
    double mc_cohesion = -1, mc_friction = 0;    ///< < 0: Elastic clay
};

/// The state the identity is judged on.
struct Snapshot {
    std::vector<Vec2> x;         ///< disc centres
    std::vector<SymTensor> s;    ///< zone stresses
    double settlement = 0;       ///< trapezoidal mean of the surface chain (m)
};

class Variant {
public:
    virtual ~Variant() = default;
    virtual void step(std::int64_t n) = 0;
    [[nodiscard]] virtual Snapshot snapshot() const = 0;
    [[nodiscard]] virtual CouplerPhaseTimes take_times() = 0;
    [[nodiscard]] virtual std::size_t discs() const = 0;
    [[nodiscard]] virtual std::size_t zones() const = 0;
    [[nodiscard]] virtual std::size_t bonds() const = 0;
    /// Shares of the triangles yielding in the last update, and that yielded at some update.
    [[nodiscard]] virtual std::pair<double, double> yielding_share() const = 0;
};

template <class Grains, class Soil>
class Run final : public Variant {
public:
    Run(const Size& z, const Features& f, typename Grains::damping_params dd, typename Soil::params clay,
        typename Soil::damping_type fd)
        : scene_(make_soil(z, clay, fd), make_grains(z, f, dd)) {
        // the surface walls take the side walls' law (wall law 0), frictionless like the example's
        top_ = &scene_.couple("top", law, scenes::ParticleSide::right_of_edges(), {.friction = 0.0});
        if (f.bond_pass) {
            const dem::BondParams bp{.normal_strength = 1e6, .shear_strength = 1e6};
            if (f.bonds_made)
                (void)scene_.dem().bond_touching(bp, 1e-9 * z.radius);
            else  // the pass runs over every candidate pair and makes no bond
                (void)scene_.dem().bond_touching(bp, 1e-9 * z.radius, [](std::size_t, std::size_t) { return false; });
        }
        scene_.coupler().set_phase_times(&times_);
    }
    void step(std::int64_t n) override {
        for (std::int64_t k = 0; k < n; ++k) scene_.step();
    }
    [[nodiscard]] Snapshot snapshot() const override {
        Snapshot s;
        for (std::size_t b = 0; b < scene_.dem().body_count(); ++b) s.x.push_back(scene_.dem().position(b));
        for (std::size_t q = 0; q < scene_.soil().zone_count(); ++q) s.s.push_back(scene_.soil().zone_stress(q));
        s.settlement = scenes::surface_settlement(scene_.soil(), top_->nodes);
        return s;
    }
    [[nodiscard]] CouplerPhaseTimes take_times() override { return std::exchange(times_, CouplerPhaseTimes{}); }
    [[nodiscard]] std::size_t discs() const override { return scene_.dem().body_count(); }
    [[nodiscard]] std::size_t zones() const override { return scene_.soil().zone_count(); }
    [[nodiscard]] std::size_t bonds() const override { return scene_.dem().bond_count(); }
    [[nodiscard]] std::pair<double, double> yielding_share() const override {
        std::size_t now = 0, ever = 0;
        if constexpr (std::is_same_v<typename Soil::constitutive_type, fdm::MohrCoulomb>) {
            constexpr auto past = fdm::MohrCoulomb::shear_past | fdm::MohrCoulomb::tension_past;
            for (std::size_t q = 0; q < scene_.soil().zone_count(); ++q)
                for (int t = 0; t < 4; ++t) {
                    const auto& st = scene_.soil().triangle_state(q, t);
                    now += st.elastic() ? 0 : 1;
                    ever += (st.flags & past) ? 1 : 0;
                }
        }
        const auto all = static_cast<double>(4 * scene_.soil().zone_count());
        return {static_cast<double>(now) / all, static_cast<double>(ever) / all};
    }

private:
    static scenes::LayerSpec layer_of(const Size& z) {
        return {.width = z.width, .depth = z.depth, .zones_x = z.zones_x, .zones_y = z.zones_y, .gravity = g};
    }
    static Soil make_soil(const Size& z, const typename Soil::params& clay, typename Soil::damping_type fd) {
        const scenes::LayerSpec layer = layer_of(z);
        Soil soil(scenes::layer_mesh(layer), clay, rho_soil, fd);
        scenes::support_layer(soil, layer);
        return soil;
    }
    static Grains make_grains(const Size& z, const Features& f, typename Grains::damping_params dd) {
        dem::DomainOptions o;
        o.gravity = Vec2(0, -g);
        o.energy_accounts = f.energy_books;
        o.correct_contact_timing = f.contact_timing;
        Grains grains(law, o, dd);
        scenes::add_side_walls(grains, layer_of(z), 0.3);
        const double top = 2 * z.radius + static_cast<double>(z.rows - 1) * std::sqrt(3.0) * z.radius + 1e-9;
        for (const Vec2& x : scenes::hex_pack(Vec2(0, 0), Vec2(z.width, top), z.radius))
            grains.add_disc(x, z.radius, rho_grain);
        return grains;
    }
    scenes::Scene<Grains, Soil> scene_;
    const scenes::EdgeWalls* top_ = nullptr;
    CouplerPhaseTimes times_;
};

using Mc = fdm::MohrCoulomb;

std::unique_ptr<Variant> make(const Size& z, const Features& f) {
    const fdm::Elastic::params el{.E = E, .nu = nu};
    const Mc::params mc{.E = E, .nu = nu, .cohesion = f.mc_cohesion, .friction = f.mc_friction, .dilation = 0};
    // the four damping x constitutive combinations the variants need
    if (f.mc_cohesion >= 0) {
        if (f.dem_alpha >= 0)
            return std::make_unique<Run<dem::Domain<LinearContact, dem::LocalDamping>,
                                        fdm::Domain<Mc, fdm::PlaneStrain, fdm::LocalDamping>>>(
                z, f, dem::LocalDamping{f.dem_alpha}, mc, fdm::LocalDamping{f.fdm_alpha});
        return std::make_unique<Run<dem::Domain<LinearContact, dem::NoDamping>,
                                    fdm::Domain<Mc, fdm::PlaneStrain, fdm::NoDamping>>>(z, f, dem::NoDamping{}, mc,
                                                                                        fdm::NoDamping{});
    }
    if (f.dem_alpha >= 0)
        return std::make_unique<Run<dem::Domain<LinearContact, dem::LocalDamping>,
                                    fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::LocalDamping>>>(
            z, f, dem::LocalDamping{f.dem_alpha}, el, fdm::LocalDamping{f.fdm_alpha});
    return std::make_unique<Run<dem::Domain<LinearContact, dem::NoDamping>,
                                fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::NoDamping>>>(z, f, dem::NoDamping{}, el,
                                                                                              fdm::NoDamping{});
}

/// Processor time of the process (s): the benchmark runs one thread unless OMP_NUM_THREADS says otherwise.
double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t k = v.size() / 2;
    return v.size() % 2 ? v[k] : 0.5 * (v[k - 1] + v[k]);
}

struct Diff {
    double positions = 0, settlement = 0, stress = 0;
    [[nodiscard]] double max() const { return std::max({positions, settlement, stress}); }
};

Diff compare(const Snapshot& a, const Snapshot& b, double radius) {
    Diff d;
    for (std::size_t i = 0; i < a.x.size(); ++i) d.positions = std::max(d.positions, (a.x[i] - b.x[i]).norm() / radius);
    double smax = 0, dmax = 0;
    for (std::size_t q = 0; q < a.s.size(); ++q) {
        const SymTensor& p = a.s[q];
        const SymTensor& r = b.s[q];
        smax = std::max({smax, std::abs(p.xx), std::abs(p.yy), std::abs(p.zz), std::abs(p.xy)});
        dmax = std::max({dmax, std::abs(p.xx - r.xx), std::abs(p.yy - r.yy), std::abs(p.zz - r.zz),
                         std::abs(p.xy - r.xy)});
    }
    d.stress = smax > 0 ? dmax / smax : dmax;
    d.settlement = std::abs(a.settlement - b.settlement) / std::abs(a.settlement);
    return d;
}

/// The build may fuse a * b + c into one instruction (-march=native on x86-64 has FMA):
/// then two instantiations of the same expression can round differently.
#ifdef __FMA__
constexpr bool fused_multiply_add = true;
#else
constexpr bool fused_multiply_add = false;
#endif

struct Case {
    const char* name;
    Features f;
};

}  // namespace

int main(int argc, char** argv) try {
    bool quick = false;
    for (int a = 1; a < argc; ++a) {
        const std::string arg = argv[a];
        if (arg == "--quick" || arg == "quick") {
            quick = true;
        } else {
            std::fprintf(stderr, "bench_minimal_set: unknown argument '%s' (usage: [--quick])\n", argv[a]);
            return 2;
        }
    }
    const Size z = quick ? Size{.name = "quick", .width = 0.5, .depth = 0.25, .radius = 0.005, .zones_x = 32,
                                .zones_y = 16, .rows = 12, .settle = 200, .steps = 200, .rounds = 7}
                         : Size{};
    const bench::Timer wall;
    const std::vector<Case> cases{
        {"minimal", {}},
        {"full_unused",
         {.dem_alpha = 0, .fdm_alpha = 0, .energy_books = true, .contact_timing = true, .bond_pass = true,
          .bonds_made = false, .mc_cohesion = 1e12, .mc_friction = 30}},
        {"mc_yielding", {.mc_cohesion = 0, .mc_friction = 10}},
        {"energy_books", {.energy_books = true}},
        {"damping", {.dem_alpha = 0.7, .fdm_alpha = 0.8}},
        {"bonds", {.bond_pass = true, .bonds_made = true}},
    };
    std::vector<std::unique_ptr<Variant>> runs;
    for (const Case& c : cases) runs.push_back(make(z, c.f));

    // settle (not timed), then the interleaved rounds
    for (auto& r : runs) {
        r->step(z.settle);
        (void)r->take_times();
    }
    // the identity of full_unused against minimal as the run goes on: after the settle
    // and after every round (round-off, where there is any, grows with the steps)
    const auto identity_line = [&](std::int64_t after) {
        const Diff d = compare(runs[1]->snapshot(), runs[0]->snapshot(), z.radius);
        bench::Record rec{.bench = bench_name,
                          .case_name = fmt::format("{}_identity_{}", quick ? "block_quick" : "block", after),
                          .family = quick ? "identity_quick" : "identity",
                          .n = static_cast<std::int64_t>(runs[0]->discs() + runs[0]->zones()),
                          .steps = after,
                          .threads = bench::env_threads(),
                          .error = d.max()};
        bench::record(rec)
            .add("max_rel_diff_positions", d.positions)
            .add("max_rel_diff_settlement", d.settlement)
            .add("max_rel_diff_stress", d.stress)
            .add("bit_identical", d.max() == 0)
            .add("fma", fused_multiply_add)
            .add("quick", quick)
            .print();
        return d;
    };
    const Diff at_settle = identity_line(z.settle);
    const std::size_t nv = runs.size();
    // per round and variant: wall and processor time per coupled step; the DEM's and the
    // FDM's shares of the step from the phase account, applied to the processor time (on
    // a shared machine wall-clock time includes waiting for a core)
    std::vector<std::vector<double>> coupled(nv), coupled_cpu(nv), dem_ns(nv), fdm_ns(nv);
    for (int round = 0; round < z.rounds; ++round) {
        for (std::size_t v = 0; v < nv; ++v) {
            const bench::Timer t;
            const double c0 = cpu_seconds();
            runs[v]->step(z.steps);
            const double s = t.seconds(), cpu = cpu_seconds() - c0;
            const CouplerPhaseTimes pt = runs[v]->take_times();
            const double st = static_cast<double>(z.steps), total = pt.total();
            coupled[v].push_back(s / st);
            coupled_cpu[v].push_back(cpu / st);
            dem_ns[v].push_back(1e9 * cpu * (pt.discrete / total) / (st * static_cast<double>(runs[v]->discs())));
            fdm_ns[v].push_back(1e9 * cpu * (pt.continuum / total) / (st * static_cast<double>(runs[v]->zones())));
        }
        (void)identity_line(z.settle + static_cast<std::int64_t>(round + 1) * z.steps);
    }
    const Snapshot ref = runs[0]->snapshot();
    const std::string family = quick ? "block_quick" : "block";
    const std::int64_t timed = static_cast<std::int64_t>(z.rounds) * z.steps;
    const std::int64_t total_steps = z.settle + timed;
    const double c0 = median(coupled[0]), p0 = median(coupled_cpu[0]), d0 = median(dem_ns[0]), f0 = median(fdm_ns[0]);
    for (std::size_t v = 0; v < nv; ++v) {
        const Snapshot s = runs[v]->snapshot();
        const Diff d = compare(s, ref, z.radius);
        const double c = median(coupled[v]), p = median(coupled_cpu[v]), dn = median(dem_ns[v]), fn = median(fdm_ns[v]);
        const std::size_t bonds = runs[v]->bonds();
        const auto [yielding, yielded] = runs[v]->yielding_share();
        const std::int64_t n = static_cast<std::int64_t>(runs[v]->discs() + runs[v]->zones());
        bench::Record rec{.bench = bench_name,
                          .case_name = fmt::format("{}_{}", family, cases[v].name),
                          .family = family,
                          .n = n,
                          .steps = timed,
                          .threads = bench::env_threads(),
                          .loop_s = c * static_cast<double>(timed),  // the median round, so rate is its rate
                          .wall_s = wall.seconds()};
        const bool identity = std::string(cases[v].name) == "full_unused" || v == 0;
        if (identity) rec.error = d.max();
        bench::JsonLine j = bench::record(rec);
        j.add("variant", cases[v].name)
            .add("discs", runs[v]->discs())
            .add("zones", runs[v]->zones())
            .add("rounds", z.rounds)
            .add("steps_per_round", z.steps)
            .add("settle_steps", z.settle)
            .add("coupled_step_s", c)
            .add("coupled_cpu_step_s", p)
            .add("dem_ns_per_particle_step", dn)
            .add("fdm_ns_per_zone_step", fn)
            .add("coupled_ratio", c / c0)
            .add("coupled_cpu_ratio", p / p0)
            .add("dem_ratio", dn / d0)
            .add("fdm_ratio", fn / f0)
            .add("speed_ratio", p0 / p)
            .add("bonds", bonds)
            .add("yielding_triangle_share", yielding)
            .add("yielded_triangle_share", yielded);
        if (identity) {
            j.add("settle_max_rel_diff", v == 0 ? 0.0 : at_settle.max())
                .add("compared_after_steps", total_steps)
                .add("max_rel_diff_positions", d.positions)
                .add("max_rel_diff_settlement", d.settlement)
                .add("max_rel_diff_stress", d.stress)
                .add("bit_identical", d.max() == 0)
                .add("fma", fused_multiply_add);
        }
        j.add("quick", quick).add("load1", bench::load_average());
        j.print();
        bench::note("{:13s} {:5d} discs {:5d} zones: {:8.4f} ms/step ({:.3f} x minimal, processor time {:.3f}); DEM {:7.1f} ns/particle-step "
                    "({:.3f}), FDM {:7.1f} ns/zone-step ({:.3f}); bonds {}, yielding {:.3f} (ever {:.3f}); vs minimal: positions "
                    "{:.3g}, settlement {:.3g}, stress {:.3g} \n",
                    cases[v].name, runs[v]->discs(), runs[v]->zones(), 1e3 * c, c / c0, p / p0, dn, dn / d0, fn, fn / f0,
                    bonds, yielding, yielded,
                    d.positions, d.settlement, d.stress);
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_minimal_set: %s\n", e.what());
    return 1;
}

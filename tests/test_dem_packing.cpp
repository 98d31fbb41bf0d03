// DEM packings and the peers' files: LAMMPS data files (dem/lammps_data.hpp), the
// peers' viscous hooke law (dem/viscous_hooke.hpp) against the closed-form restitution
// and the Coulomb cap, and seeded packings (dem/packing.hpp).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "dfcouple/dem/domain.hpp"
#include "dfcouple/dem/lammps_data.hpp"
#include "dfcouple/dem/viscous_hooke.hpp"
#include "fixtures.hpp"

using namespace dfcouple;
using dem::Domain;
using dem::ViscousHooke;

static_assert(ContactModel<ViscousHooke>);
static_assert(DiscreteDomain<Domain<ViscousHooke>>);

namespace {

constexpr double pi = std::numbers::pi;
using test::rel;

std::filesystem::path peers_data() {
    for (const char* p : {"/work/shared/peers/data", "../shared/peers/data", "../../shared/peers/data"})
        if (std::filesystem::exists(std::filesystem::path(p) / "dense_10000.data")) return p;
    return {};
}

std::filesystem::path scratch(const std::string& name) { return test::out_dir("dem_packing") / name; }

void write_text(const std::filesystem::path& p, const std::string& s) {
    std::ofstream(p) << s;
}

}  // namespace

TEST_CASE("the peers' dense_10000 packing reads with its count, box and radius range", "[dem][lammps][data]") {
    const auto dir = peers_data();
    if (dir.empty()) {
        WARN("../shared/peers/data not found: skipped");
        return;
    }
    const dem::LammpsData d = dem::read_lammps_data(dir / "dense_10000.data");
    REQUIRE(d.discs.size() == 10000);
    CHECK(d.has_velocities);
    CHECK(d.lo.x() == 0.0);
    CHECK(d.hi.x() == 0.66);
    CHECK(d.lo.y() == 0.0);
    CHECK(d.hi.y() == 0.6732);
    double rmin = 1, rmax = 0, ymax = 0;
    for (const auto& a : d.discs) {
        rmin = std::min(rmin, a.radius);
        rmax = std::max(rmax, a.radius);
        ymax = std::max(ymax, a.x.y() + a.radius);
        CHECK(a.x.x() - a.radius > -1e-4);  // inside the walls, up to an overlap
    }
    std::printf("[dem][lammps] dense_10000: %zu discs, radii %.6g .. %.6g m, top %.6g m\n", d.discs.size(), rmin, rmax,
                ymax);
    CHECK(rmin >= 1.5e-3);
    CHECK(rmax <= 3.0e-3);
    CHECK(rmin < 1.51e-3);
    CHECK(rmax > 2.99e-3);
    // first row: 1 1 0.004249859618 ... and its velocity row
    CHECK(d.discs[0].id == 1);
    CHECK(d.discs[0].radius == 0.5 * 0.004249859618);
    CHECK(d.discs[0].omega == -2.9310574372253626);

    SECTION("write and read back identically") {
        const auto p = scratch("dense_10000_copy.data");
        dem::write_lammps_data(p, d);
        const dem::LammpsData e = dem::read_lammps_data(p);
        std::filesystem::remove(p);
        REQUIRE(e.discs.size() == d.discs.size());
        CHECK(e.lo == d.lo);
        CHECK(e.hi == d.hi);
        CHECK(e.zlo == d.zlo);
        CHECK(e.zhi == d.zhi);
        std::size_t diff = 0;
        for (std::size_t i = 0; i < d.discs.size(); ++i) {
            const auto &a = d.discs[i], &b = e.discs[i];
            const bool same = a.id == b.id && a.type == b.type && a.radius == b.radius && a.density == b.density &&
                              a.x == b.x && a.z == b.z && a.image == b.image && a.v == b.v && a.vz == b.vz &&
                              a.wx == b.wx && a.wy == b.wy && a.omega == b.omega;
            diff += same ? 0 : 1;
        }
        CHECK(diff == 0);
    }
}

TEST_CASE("bad LAMMPS data files are reported with file, line and field", "[dem][lammps][data]") {
    const auto p = scratch("bad.data");
    const std::string head = "title\n\n2 atoms\n1 atom types\n0 1 xlo xhi\n0 1 ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n";
    auto message = [&](const std::string& text) -> std::string {
        write_text(p, text);
        try {
            (void)dem::read_lammps_data(p);
        } catch (const input_error& e) {
            return e.what();
        }
        return "no error";
    };
    {
        const std::string m = message(head + "1 1 0.004 2650 0.1 0.1 0 0 0 0\n2 1 abc 2650 0.2 0.1 0 0 0 0\n");
        INFO(m);
        CHECK(m.find("line 12") != std::string::npos);
        CHECK(m.find("'diameter'") != std::string::npos);
        CHECK(m.find("abc") != std::string::npos);
        CHECK(m.find(p.string()) != std::string::npos);
    }
    {
        const std::string m = message(head + "1 1 0.004 2650 0.1 0.1 0 0 0 0\n");
        INFO(m);
        CHECK(m.find("1 Atoms rows, but the header declares 2") != std::string::npos);
    }
    {
        const std::string m = message(head + "1 1 -0.004 2650 0.1 0.1 0 0 0 0\n2 1 0.004 2650 0.2 0.1 0 0 0 0\n");
        INFO(m);
        CHECK(m.find("must be > 0") != std::string::npos);
    }
    {
        const std::string m =
            message(head + "1 1 0.004 2650 0.1 0.1 0 0 0 0\n2 1 0.004 2650 0.2 0.1 0 0 0 0\n\nVelocities\n\n3 0 0 0 0 0 0\n");
        INFO(m);
        CHECK(m.find("atom id 3") != std::string::npos);
    }
    {
        const std::string m = message("title\n\n2 atoms\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 0 xy xz yz\n");
        INFO(m);
        CHECK(m.find("unsupported") != std::string::npos);
    }
    std::filesystem::remove(p);
    CHECK_THROWS_AS(dem::read_lammps_data(scratch("does_not_exist.data")), io_error);
}

// Two equal discs and a disc on a wall, the peers' stiffness, gamma_n chosen for e;
// omega_n dt = 0.005 (the restitution error of the domain's dashpot falls as dt^2).
TEST_CASE("viscous hooke: restitution of a pair and on a wall against exp(-pi zeta / sqrt(1 - zeta^2))",
          "[dem][lammps][hooke]") {
    const double kn = 4.2e6, r = 2e-3, rho = 2650, v = 0.2;
    const double m = rho * pi * r * r;
    for (double e : {0.9, 0.5, 0.1}) {
        for (const bool wall : {false, true}) {
            const double meff = wall ? m : m / 2;
            const ViscousHooke::params p{kn, 0.5 * kn, ViscousHooke::gamma_for_restitution(kn, meff, e), 0.75};
            CHECK(rel(ViscousHooke::restitution(p, meff), e) < 1e-12);
            Domain<ViscousHooke> d(p);
            if (wall) {
                d.add_wall(Vec2(-1, 0), Vec2(1, 0));
                d.add_disc(Vec2(0, r + 1e-6), r, rho, Vec2(0, -v));
            } else {
                d.add_disc(Vec2(-r - 1e-6, 0), r, rho, Vec2(v, 0));
                d.add_disc(Vec2(r + 1e-6, 0), r, rho, Vec2(-v, 0));
            }
            const double wn = std::sqrt(kn / meff), dt = 0.005 / wn;
            bool touched = false;
            long passes = 0;
            for (long k = 0; k < 100000; ++k) {
                d.compute_forces();
                const bool c = d.contact_count() + d.wall_contact_count() > 0;
                if (c) {
                    touched = true;
                    ++passes;
                } else if (touched) {
                    break;
                }
                d.integrate(dt);
            }
            const double got = wall ? d.velocity(0).y() / v : (d.velocity(1).x() - d.velocity(0).x()) / (2 * v);
            const double zeta = ViscousHooke::damping_ratio(p, meff);
            const double tc = pi / (wn * std::sqrt(1 - zeta * zeta));
            std::printf("[dem][hooke] %s e = %.1f (zeta %.4f): restitution %.6f, error %.2e; duration error %.2e\n",
                        wall ? "disc-wall" : "disc-disc", e, zeta, got, rel(got, e), rel(passes * dt, tc));
            CHECK(rel(got, e) < 5e-3);
            CHECK(rel(passes * dt, tc) < 5e-3);
        }
    }
}

TEST_CASE("viscous hooke: the Coulomb cap uses the normal force including the dashpot", "[dem][lammps][hooke]") {
    const ViscousHooke::params p{4.2e6, 2.1e6, 5973.74, 0.75};
    ContactKinematics k;
    k.overlap = 1e-5;
    k.normal = Vec2(0.6, 0.8);
    k.mass = 0.02;
    k.velocity = -0.1 * k.normal;                      // closing at 0.1 m/s
    const Vec2 t = perp(k.normal);
    ViscousHooke::state s;
    // small tangential step: elastic
    k.displacement = 1e-7 * t;
    ContactForce f = ViscousHooke::force(p, s, k);
    const double fn = p.kn * k.overlap + k.mass * p.gamma_n * 0.1;
    CHECK(rel(f.normal, fn) < 1e-14);
    CHECK(rel(f.shear, -p.kt * 1e-7) < 1e-14);
    CHECK(!f.sliding);
    // a large one: capped at mu |F_n| with the damping part in F_n (elastic part alone: 31.5 N)
    k.displacement = 1e-4 * t;
    f = ViscousHooke::force(p, s, k);
    std::printf("[dem][hooke] cap: F_n = %.6g N (spring %.6g N), |F_s| = %.6g N = mu |F_n| (rel. error %.1e)\n",
                f.normal, p.kn * k.overlap, std::abs(f.shear), rel(std::abs(f.shear), 0.75 * fn));
    CHECK(f.sliding);
    CHECK(rel(std::abs(f.shear), p.mu * fn) < 1e-14);
    CHECK(f.shear < 0);
    CHECK(rel(s.shear, f.shear) < 1e-14);
    CHECK((f.force - (f.normal * k.normal + f.shear * t)).norm() < 1e-12 * fn);
    // an opening pair whose dashpot makes F_n negative: the cap is mu |F_n| (not zero)
    k.velocity = 0.5 * k.normal;  // F_n = 42 - 59.7 N < 0, cap 13.3 N below the stored 40.5 N
    k.displacement = Vec2::Zero();
    f = ViscousHooke::force(p, s, k);
    CHECK(f.normal < 0);
    CHECK(rel(std::abs(f.shear), p.mu * std::abs(f.normal)) < 1e-14);
    // separated: force and history reset
    k.overlap = -1e-6;
    f = ViscousHooke::force(p, s, k);
    CHECK(f.force.isZero(0));
    CHECK(s.shear == 0);
    CHECK_THROWS_AS(ViscousHooke::validate(ViscousHooke::params{0, 1, 1, 1}), input_error);
    CHECK_THROWS_AS(ViscousHooke::validate(ViscousHooke::params{1, 1, -1, 1}), input_error);
}

// ---------------------------------------------------------------- packings

#include "dfcouple/dem/packing.hpp"

namespace {

// Porosity measured independently of the packer: the void fraction of a fine grid of
// points inside the polygon (a point is solid when it lies in some disc), so overlaps
// and discs crossing the edges count against the target.
double sampled_porosity(const dem::Packing& p, int per_side) {
    Vec2 lo = p.polygon[0], hi = p.polygon[0];
    for (const Vec2& v : p.polygon) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
    }
    double rmax = 0;
    for (double r : p.radii) rmax = std::max(rmax, r);
    dem::packing_detail::Buckets b(lo - Vec2::Constant(rmax), hi + Vec2::Constant(rmax), 2 * rmax);
    for (std::size_t i = 0; i < p.centres.size(); ++i) b.insert(p.centres[i], i);
    long in = 0, solid = 0;
    for (int a = 0; a < per_side; ++a)
        for (int c = 0; c < per_side; ++c) {
            const Vec2 x(lo.x() + (a + 0.5) * (hi.x() - lo.x()) / per_side, lo.y() + (c + 0.5) * (hi.y() - lo.y()) / per_side);
            if (!dem::packing_detail::inside(p.polygon, x)) continue;
            ++in;
            bool s = false;
            b.near(x, [&](std::size_t i) { s = s || (x - p.centres[i]).squaredNorm() < p.radii[i] * p.radii[i]; });
            solid += s ? 1 : 0;
        }
    return 1 - static_cast<double>(solid) / static_cast<double>(in);
}

}  // namespace

TEST_CASE("radius expansion reaches the target porosity in a box and in a polygon", "[dem][packing][expansion]") {
    struct Case {
        const char* name;
        std::vector<Vec2> polygon;
        double porosity;
    };
    const std::vector<Case> cases{
        {"box", {Vec2(0, 0), Vec2(0.056, 0), Vec2(0.056, 0.047), Vec2(0, 0.047)}, 0.22},
        {"pentagon", {Vec2(0, 0), Vec2(0.056, 0), Vec2(0.067, 0.034), Vec2(0.028, 0.056), Vec2(-0.011, 0.034)}, 0.25},
    };
    for (const Case& c : cases) {
        dem::PackingSpec spec;
        spec.polygon = c.polygon;
        spec.count = 100;
        spec.rmin = 1.5e-3;
        spec.rmax = 3e-3;
        spec.seed = 42;
        const dem::Packing p = dem::pack_by_expansion(spec, c.porosity);
        const double sampled = sampled_porosity(p, 800);
        std::printf("[dem][packing] expansion %s: target porosity %.3f, nominal %.6f, sampled %.4f (error %.4f), "
                    "largest overlap %.2e r, largest edge penetration %.2e r, %ld steps\n",
                    c.name, c.porosity, p.porosity, sampled, sampled - c.porosity, p.max_overlap_ratio,
                    p.max_outside_ratio, p.steps);
        CHECK(std::abs(p.porosity - c.porosity) < 1e-12);
        CHECK(std::abs(sampled - c.porosity) < 0.01);
        CHECK(p.max_overlap_ratio < 0.005);
        CHECK(p.max_outside_ratio < 0.005);
        REQUIRE(p.centres.size() == 100);
        for (const Vec2& x : p.centres) CHECK(dem::packing_detail::inside(c.polygon, x));
        // the radius ratio of the spec survives the scaling
        const auto [mn, mx] = std::minmax_element(p.radii.begin(), p.radii.end());
        CHECK(*mx / *mn <= 2.0 + 1e-12);
        // same seed, same packing, bit for bit (checked on the box)
        if (std::string(c.name) == "box") {
            const dem::Packing q = dem::pack_by_expansion(spec, c.porosity);
            CHECK(q.centres == p.centres);
            CHECK(q.radii == p.radii);
        }
    }
}

TEST_CASE("impossible packing requests are refused with a message", "[dem][packing][errors]") {
    dem::PackingSpec spec;
    spec.polygon = {Vec2(0, 0), Vec2(0.05, 0), Vec2(0.05, 0.05), Vec2(0, 0.05)};
    spec.count = 100;
    spec.rmin = 1.5e-3;
    spec.rmax = 3e-3;
    auto message = [&](auto&& f) -> std::string {
        try {
            f();
        } catch (const input_error& e) {
            return e.what();
        }
        return "no error";
    };
    std::string m = message([&] { (void)dem::pack_by_expansion(spec, 0.05); });
    INFO(m);
    CHECK(m.find("hexagonal") != std::string::npos);
    m = message([&] { (void)dem::pack_by_expansion(spec, 1.2); });
    CHECK(m.find("(0, 1)") != std::string::npos);
    dem::PackingOptions quick;
    quick.stage_steps = 400;
    quick.max_steps = 2000;
    m = message([&] { (void)dem::pack_by_expansion(spec, 0.11, quick); });
    std::printf("[dem][packing] porosity 0.11: %s\n", m.c_str());
    CHECK(m.find("not reachable") != std::string::npos);
    auto bow = spec;
    bow.polygon = {Vec2(0, 0), Vec2(0.05, 0.05), Vec2(0.05, 0), Vec2(0, 0.05)};
    m = message([&] { (void)dem::pack_by_expansion(bow, 0.3); });
    CHECK(m.find("not simple") != std::string::npos);
    auto many = spec;
    many.count = 2000;
    m = message([&] { (void)dem::pack_by_deposition(many); });
    CHECK(m.find("make it taller") != std::string::npos);
    auto bad = spec;
    bad.rmax = 1e-3;
    m = message([&] { (void)dem::pack_by_deposition(bad); });
    CHECK(m.find("rmax") != std::string::npos);
}

TEST_CASE("gravity deposition settles inside the polygon without large overlaps", "[dem][packing][deposition]") {
    dem::PackingSpec spec;
    // a container with a sloping floor
    // a trapezoidal container: flat floor, walls leaning outwards
    spec.polygon = {Vec2(0, 0), Vec2(0.04, 0), Vec2(0.05, 0.09), Vec2(-0.01, 0.09)};
    spec.count = 60;
    spec.rmin = 1.5e-3;
    spec.rmax = 3e-3;
    spec.seed = 7;
    const dem::Packing p = dem::pack_by_deposition(spec);
    double top = 0;
    for (std::size_t i = 0; i < p.centres.size(); ++i) top = std::max(top, p.centres[i].y() + p.radii[i]);
    std::printf("[dem][packing] deposition: %zu discs settled in %ld steps, unbalanced ratio %.2e, largest overlap "
                "%.2e r, edge penetration %.2e r, bed top %.4f m\n",
                p.centres.size(), p.steps, p.unbalanced_ratio, p.max_overlap_ratio, p.max_outside_ratio, top);
    CHECK(p.unbalanced_ratio < 1e-3);
    CHECK(p.max_overlap_ratio < 0.005);
    CHECK(p.max_outside_ratio < 0.005);
    for (const Vec2& x : p.centres) CHECK(dem::packing_detail::inside(spec.polygon, x));
    CHECK(top < 0.045);  // the discs started at up to 0.09 m
    const dem::Packing q = dem::pack_by_deposition(spec);
    CHECK(q.centres == p.centres);
}

// Fuzzing of the state files (core/state.hpp, dem/state_io.hpp, fdm/state_io.hpp): a
// rich valid state (a coupled scene of discs, a clump, a bond and wall laws on a
// two-material Mohr-Coulomb block; an axisymmetric elastic block with mass scaling) is
// saved, then mutated thousands of times with a seeded RNG (truncations, bit flips,
// forged counts at the offsets the writer reports, byte ranges and doubles overwritten).
// Every mutated file must be refused with a dfcouple error (io_error; state_error where
// the FDM section does not fit the domain's types or mesh), leaving the part exactly as
// it was (its save is byte for byte the original), or restored to a state whose values
// are finite and that steps without any error but dfcouple's. Never anything else.
// Tags: [state][fuzz] (1 000 mutations, ctest io.state_fuzz), [state][fuzz][slow] (10 000).
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "dfcouple/core/state.hpp"
#include "dfcouple/couple/coupler.hpp"
#include "dfcouple/couple/interface.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/fdm/mohr_coulomb.hpp"
#include "fixtures.hpp"

using namespace dfcouple;
using dfcouple::test::out_dir;
using dfcouple::test::read_bytes;
using dfcouple::test::write_bytes;

namespace {

// Discs (two of them bonded), a two-pebble clump and a rough wall law on the top of a
// 4 x 2 zone Mohr-Coulomb block (weak top row, gravity, a side load), coupled through
// the four top edges. Built in place: the coupler holds references to the parts.
struct Scene {
    using Dem = dem::Domain<>;
    using Fdm = fdm::Domain<fdm::MohrCoulomb>;
    Dem dem{LinearContact::params{1e6, 5e5, 0.5, 0.2}, [] {
                dem::DomainOptions o;
                o.gravity = Vec2(0, -9.81);
                return o;
            }()};
    Fdm fdm{fdm::rectangle_grid(fdm::graded_axis(0, 1, 4), fdm::graded_axis(0, 0.5, 2)),
            fdm::MohrCoulomb::params{.E = 1e7, .nu = 0.3, .cohesion = 2e4, .friction = 30, .dilation = 0}, 1800};
    EdgeWallInterface<> iface;
    std::unique_ptr<Coupler<Dem, Fdm, EdgeWallInterface<>>> cpl;

    Scene() {
        fdm.fix("bottom", fdm::Fix::xy);
        fdm.fix("left", fdm::Fix::x);
        fdm.set_gravity(Vec2(0, -9.81));
        const std::size_t weak = fdm.add_material(
            fdm::MohrCoulomb::params{.E = 5e6, .nu = 0.3, .cohesion = 50, .friction = 20, .dilation = 0}, 1700);
        fdm.assign_material([](const Vec2& c) { return c.y() > 0.25; }, weak);
        fdm.add_node_force(fdm.mesh().node_group("right")[1], Vec2(-2e3, 0));
        const std::vector<std::size_t>& top = fdm.mesh().node_group("top");
        for (std::size_t k = 0; k + 1 < top.size(); ++k) {
            dem.add_wall(fdm.node_position(top[k]), fdm.node_position(top[k + 1]));
            iface.add(top[k], top[k + 1], k);
        }
        dem.set_wall_law(3, dem.add_wall_law(LinearContact::params{2e6, 1e6, 0.8, 0.1}));
        // every body starts 0.1 mm into its support, so that contacts carry shear history
        dem.add_disc(Vec2(0.12, 0.5799), 0.08, 2600);
        dem.add_disc(Vec2(0.28, 0.5799), 0.08, 2600);  // touching the first: bonded below
        dem.add_disc(Vec2(0.45, 0.5699), 0.07, 2600, Vec2(0.05, 0), 0.3);
        dem.add_disc(Vec2(0.45 + 0.1299 * std::cos(0.9), 0.5699 + 0.1299 * std::sin(0.9)), 0.06, 2600);  // on it
        dem.add_clump(dem::ClumpTemplate{{{Vec2(-0.05, 0), 0.06}, {Vec2(0.05, 0), 0.06}}}, Vec2(0.75, 0.5599), 0,
                      2400);
        dem.bond(0, 1, dem::BondParams{.normal_strength = 1e3, .shear_strength = 1e3});
        cpl = std::make_unique<Coupler<Dem, Fdm, EdgeWallInterface<>>>(dem, fdm, iface, CouplerOptions{2});
        dem.compute_forces();
    }
    [[nodiscard]] double dt() const { return 0.5 * dem.options().safety * cpl->stable_step().window; }
};

using Axi = fdm::Domain<fdm::Elastic, fdm::Axisymmetric>;
Axi axisymmetric_block() {
    Axi a(fdm::rectangle_grid(fdm::graded_axis(0, 0.6, 3), fdm::graded_axis(0, 0.4, 2)), fdm::Elastic::params{2e7, 0.3},
          1900);
    a.fix("bottom", fdm::Fix::xy);
    a.add_pressure("top", 1e4);
    a.enable_mass_scaling();
    for (int k = 0; k < 20; ++k) a.step(1.0);
    return a;
}

/// The bytes a part saves now, with the offsets of its counts.
template <class Save>
std::string saved(const std::filesystem::path& p, Save&& save, std::vector<std::uint64_t>* counts = nullptr) {
    StateWriter w(p);
    save(w);
    w.close();
    if (counts) *counts = w.count_offsets();
    return read_bytes(p);
}

bool finite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

/// A restored DEM: every value finite and positive where it must be; three steps that
/// throw nothing but a dfcouple error (a state that is valid but unstable is one).
/// Returns false when a value is not.
bool dem_consistent(Scene::Dem& d) {
    const auto fail = [](const char* why) {
        std::printf("    inconsistent: %s\n", why);
        return false;
    };
    for (std::size_t b = 0; b < d.body_count(); ++b)
        if (!(finite(d.position(b)) && finite(d.velocity(b)) && finite(d.force(b)) && std::isfinite(d.spin(b)) &&
              std::isfinite(d.angle(b)) && std::isfinite(d.torque(b)) && d.mass(b) > 0 && d.inertia(b) > 0))
            return fail("a body value");
    for (const Vec2& x : d.pebble_positions())
        if (!finite(x)) return fail("a pebble position");
    const double crit = d.critical_dt();
    if (!(std::isfinite(crit) && crit > 0)) return fail("critical_dt");
    try {
        for (int k = 0; k < 3; ++k) d.step(0.25 * crit);
    } catch (const dfcouple::error&) {
    }
    // a step that was taken (or refused) left finite values (a huge but finite spin may
    // make the kinetic energy overflow: that is no inconsistency)
    for (std::size_t b = 0; b < d.body_count(); ++b)
        if (!(finite(d.position(b)) && finite(d.velocity(b)) && std::isfinite(d.spin(b)))) return fail("after steps");
    return true;
}
template <class F>
bool fdm_consistent(F& f) {
    for (std::size_t i = 0; i < f.node_count(); ++i)
        if (!(finite(f.node_position(i)) && finite(f.node_velocity(i)) && f.node_mass(i) > 0)) return false;
    const double crit = f.critical_dt();
    if (!(std::isfinite(crit) && crit > 0)) return false;
    try {
        for (int k = 0; k < 3; ++k) f.step(0.5 * crit);
    } catch (const dfcouple::error&) {
    }
    return true;
}

enum class Outcome { restored, refused_io, refused_state, refused_other, inconsistent, crashed };

struct Counts {
    std::map<Outcome, std::size_t> by_outcome;
    std::map<std::string, std::map<Outcome, std::size_t>> by_kind;
    std::map<std::string, std::string> first_refusal;  ///< per kind of mutation, the first message
    std::vector<std::string> crashes;
    std::size_t changed_by_refusal = 0;  ///< refused files that changed the part (must be 0)
};

/// One fuzz target: the original file, its count offsets, and restore-and-check on a copy.
struct Target {
    std::string name;
    std::string original;
    std::vector<std::uint64_t> counts;
    /// Restores the file into a fresh copy (or the scene); returns whether the state is
    /// consistent; sets `unchanged` after a refusal (the part's save is the original).
    /// step false: only restores, and returns unchanged() (a round trip).
    std::function<bool(const std::filesystem::path&, bool step)> restore;
    std::function<bool()> unchanged;
};

std::string mutate(const Target& t, std::mt19937_64& rng, std::string& kind) {
    std::string s = t.original;
    const auto pick = [&rng](std::uint64_t n) { return std::uniform_int_distribution<std::uint64_t>(0, n - 1)(rng); };
    switch (pick(6)) {
    case 0:
        kind = "truncation";
        s.resize(pick(s.size()));
        break;
    case 1:
        kind = "one bit flip";
        s[pick(s.size())] ^= static_cast<char>(1U << pick(8));
        break;
    case 2: {
        kind = "several bit flips";
        const auto n = 2 + pick(15);
        for (std::uint64_t k = 0; k < n; ++k) s[pick(s.size())] ^= static_cast<char>(1U << pick(8));
        break;
    }
    case 3: {
        kind = "forged count";
        const std::uint64_t at = t.counts[pick(t.counts.size())];
        std::uint64_t v = 0;
        std::memcpy(&v, s.data() + at, sizeof v);
        const std::uint64_t forged[] = {v + 1, v - 1, 0, std::uint64_t{1} << 32, std::uint64_t{1} << 62,
                                        ~std::uint64_t{0}, static_cast<std::uint64_t>(-static_cast<std::int64_t>(v)),
                                        2 * v, v + 8, s.size()};
        v = forged[pick(std::size(forged))];
        std::memcpy(s.data() + at, &v, sizeof v);
        break;
    }
    case 4: {
        kind = "byte range overwritten";
        const auto at = pick(s.size());
        const auto n = std::min<std::uint64_t>(1 + pick(32), s.size() - at);
        const auto fill = pick(3);  // random bytes, zeros, 0xff
        for (std::uint64_t k = 0; k < n; ++k)
            s[at + k] = fill == 0 ? static_cast<char>(pick(256)) : fill == 1 ? '\0' : static_cast<char>(0xff);
        break;
    }
    default: {
        kind = "double overwritten";
        const double values[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                                 -1.0, 0.0, -0.0, 1e308, 1e-310, 2.0};
        const double v = values[pick(std::size(values))];
        const auto at = pick(s.size() - sizeof v + 1);
        std::memcpy(s.data() + at, &v, sizeof v);
        break;
    }
    }
    return s;
}

Counts fuzz(std::size_t n, std::uint64_t seed) {
    // a folder of its own per count: ctest runs the 1 000 and the 10 000 variants at once
    const auto dir = out_dir(fmt::format("state_fuzz_{}", n));
    Scene scene;
    const double dt = scene.dt();
    for (int k = 0; k < 300; ++k) scene.cpl->step(dt);
    Axi axi = axisymmetric_block();
    std::size_t yielded = 0;
    for (std::size_t z = 0; z < scene.fdm.zone_count(); ++z)
        for (int t = 0; t < 4; ++t) yielded += scene.fdm.triangle_state(z, t).flags != 0;
    std::printf("state fuzz scene (t = %.4g s): %zu bodies, %zu pebbles, %zu bonds, %zu contacts, %zu wall contacts; %zu of %zu "
                "Mohr-Coulomb triangles have yielded\n",
                scene.cpl->time(), scene.dem.body_count(), scene.dem.pebble_count(), scene.dem.bond_count(), scene.dem.contact_count(),
                scene.dem.wall_contact_count(), yielded, 4 * scene.fdm.zone_count());
    REQUIRE(scene.dem.bond_count() == 1);
    REQUIRE(scene.dem.contact_count() >= 1);
    REQUIRE(scene.dem.wall_contact_count() >= 3);

    std::vector<Target> targets(5);
    const auto scratch = dir / "scratch.bin";
    // a part's own file, restored into a fresh copy of the part
    const auto copy_target = [&](Target& t, const char* name, const char* file, const auto& part, auto consistent) {
        using Part = std::decay_t<decltype(part)>;
        t.name = name;
        t.original = saved(dir / file, [&](StateWriter& w) { part.save(w); }, &t.counts);
        auto copy = std::make_shared<Part>(part);
        t.restore = [&part, &t, copy, consistent](const std::filesystem::path& p, bool step) {
            *copy = part;
            copy->restore(p);
            return step ? consistent(*copy) : t.unchanged();
        };
        t.unchanged = [copy, &t, scratch] { return saved(scratch, [&](StateWriter& w) { copy->save(w); }) == t.original; };
    };
    copy_target(targets[0], "dem", "dem.bin", scene.dem, [](Scene::Dem& d) { return dem_consistent(d); });
    copy_target(targets[1], "fdm Mohr-Coulomb", "fdm.bin", scene.fdm, [](Scene::Fdm& f) { return fdm_consistent(f); });
    copy_target(targets[2], "fdm axisymmetric elastic", "axi.bin", axi, [](Axi& f) { return fdm_consistent(f); });
    {
        Target& t = targets[3];
        t.name = "coupled";
        t.original = saved(dir / "coupled.bin", [&](StateWriter& w) { scene.cpl->save(w); }, &t.counts);
        t.restore = [&scene, &t, dir](const std::filesystem::path& p, bool step) {
            scene.cpl->restore(p);
            if (!step) return t.unchanged();
            bool ok = dem_consistent(scene.dem) && fdm_consistent(scene.fdm);
            try {
                for (int k = 0; k < 2; ++k) scene.cpl->step(scene.dt());
            } catch (const dfcouple::error&) {
            }
            write_bytes(dir / "reset.bin", t.original);
            try {
                scene.cpl->restore(dir / "reset.bin");  // back to the original for the next mutation
            } catch (const dfcouple::error& e) {
                throw std::logic_error(fmt::format("the original coupled file no longer restores: {}", e.what()));
            }
            return ok;
        };
        t.unchanged = [&scene, &t, scratch] {
            return saved(scratch, [&](StateWriter& w) { scene.cpl->save(w); }) == t.original;
        };
    }
    {
        // the DEM file into a domain of no bodies: the restored arrays are not sized by the old ones
        Target& t = targets[4];
        t.name = "dem into an empty domain";
        t.original = targets[0].original;
        t.counts = targets[0].counts;
        const auto empty = std::make_shared<Scene::Dem>(scene.dem.contact_params());
        const std::string blank = saved(dir / "empty.bin", [&](StateWriter& w) { empty->save(w); });
        auto copy = std::make_shared<Scene::Dem>(*empty);
        t.restore = [&t, empty, copy, scratch](const std::filesystem::path& p, bool step) {
            *copy = *empty;
            copy->restore(p);
            return step ? dem_consistent(*copy)
                        : saved(scratch, [&](StateWriter& w) { copy->save(w); }) == t.original;
        };
        t.unchanged = [copy, blank, scratch] {  // after a refusal: still empty
            return saved(scratch, [&](StateWriter& w) { copy->save(w); }) == blank;
        };
    }
    for (const Target& t : targets) {  // the unmutated files restore, and save as they were
        write_bytes(scratch, t.original);
        CAPTURE(t.name);
        REQUIRE(t.restore(scratch, false));
        REQUIRE(t.restore(scratch, true));
    }

    Counts c;
    std::mt19937_64 rng(seed);
    const auto file = dir / "mutated.bin";
    for (std::size_t i = 0; i < n; ++i) {
        const Target& t = targets[i % targets.size()];
        std::string kind;
        write_bytes(file, mutate(t, rng, kind));
        Outcome o = Outcome::crashed;
        std::string msg;
        try {
            o = t.restore(file, true) ? Outcome::restored : Outcome::inconsistent;
            if (o == Outcome::inconsistent) {
                c.crashes.push_back(fmt::format("mutation {} ({}, {}): restored to an inconsistent state", i, t.name, kind));
                write_bytes(dir / fmt::format("inconsistent_{}.bin", i), read_bytes(file));
            }
        } catch (const io_error& e) {
            o = Outcome::refused_io;
            msg = e.what();
        } catch (const state_error& e) {
            o = Outcome::refused_state;
            msg = e.what();
        } catch (const dfcouple::error& e) {
            o = Outcome::refused_other;
            msg = e.what();
        } catch (const std::exception& e) {
            c.crashes.push_back(fmt::format("mutation {} ({}, {}): {}", i, t.name, kind, e.what()));
        } catch (...) {
            c.crashes.push_back(fmt::format("mutation {} ({}, {}): a non-std exception", i, t.name, kind));
        }
        if (!msg.empty()) {
            if (!t.unchanged()) ++c.changed_by_refusal;
            c.first_refusal.try_emplace(t.name + ", " + kind, msg);
        }
        ++c.by_outcome[o];
        ++c.by_kind[kind][o];
    }
    return c;
}

void report(const Counts& c, std::size_t n, double seconds) {
    const auto get = [](const std::map<Outcome, std::size_t>& m, Outcome o) {
        const auto it = m.find(o);
        return it == m.end() ? std::size_t{0} : it->second;
    };
    std::printf("state fuzz, %zu mutations (%.2f s): %zu restored, %zu refused (io_error %zu, state_error %zu, other "
                "dfcouple error %zu), %zu inconsistent, %zu crashed; %zu refusals changed the part\n",
                n, seconds, get(c.by_outcome, Outcome::restored),
                get(c.by_outcome, Outcome::refused_io) + get(c.by_outcome, Outcome::refused_state) +
                    get(c.by_outcome, Outcome::refused_other),
                get(c.by_outcome, Outcome::refused_io), get(c.by_outcome, Outcome::refused_state),
                get(c.by_outcome, Outcome::refused_other), get(c.by_outcome, Outcome::inconsistent),
                get(c.by_outcome, Outcome::crashed), c.changed_by_refusal);
    for (const auto& [kind, m] : c.by_kind)
        std::printf("  %-24s restored %5zu  refused %5zu (io %zu, state %zu)\n", kind.c_str(), get(m, Outcome::restored),
                    get(m, Outcome::refused_io) + get(m, Outcome::refused_state) + get(m, Outcome::refused_other),
                    get(m, Outcome::refused_io), get(m, Outcome::refused_state));
    for (const auto& [where, msg] : c.first_refusal) std::printf("  e.g. %s: %s\n", where.c_str(), msg.c_str());
    for (const std::string& s : c.crashes) std::printf("  CRASH %s\n", s.c_str());
}

void run(std::size_t n) {
    const auto t0 = std::chrono::steady_clock::now();
    const Counts c = fuzz(n, 0x5eed'f11e'0000'0015ULL);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    report(c, n, s);
    std::size_t total = 0;
    for (const auto& [o, k] : c.by_outcome) total += k;
    CHECK(total == n);
    CHECK(c.crashes.empty());
    CHECK(c.by_outcome.count(Outcome::crashed) == 0);
    CHECK(c.by_outcome.count(Outcome::inconsistent) == 0);
    CHECK(c.by_outcome.count(Outcome::refused_other) == 0);  // only io_error and state_error refuse a file
    CHECK(c.changed_by_refusal == 0);
    // both outcomes occur: the mutations reach the checks and pass values that are valid
    CHECK(c.by_outcome.count(Outcome::restored) == 1);
    CHECK(c.by_outcome.count(Outcome::refused_io) == 1);
}

}  // namespace

namespace {

/// The bytes of values, as a state file holds them.
template <class... T>
std::string bytes_of(const T&... v) {
    std::string s;
    (s.append(reinterpret_cast<const char*>(&v), sizeof v), ...);
    return s;
}
/// `file` with the bytes at `skip` past the one occurrence of `pattern` replaced by `put`.
std::string forged(const std::string& file, const std::string& pattern, std::size_t skip, const std::string& put) {
    const std::size_t at = file.find(pattern);
    REQUIRE(at != std::string::npos);
    REQUIRE(file.find(pattern, at + 1) == std::string::npos);
    std::string s = file;
    s.replace(at + skip, put.size(), put);
    return s;
}

/// Restores the forged bytes into a copy of `part`: the io_error's message, and the
/// copy unchanged (its save is the original).
template <class Part>
std::string refused(const Part& part, const std::string& original, const std::string& bad) {
    const auto dir = out_dir("state_fuzz");
    write_bytes(dir / "forged.bin", bad);
    Part copy = part;
    const std::string msg = dfcouple::test::message_of<io_error>([&] { copy.restore(dir / "forged.bin"); });
    CHECK(saved(dir / "scratch.bin", [&](StateWriter& w) { copy.save(w); }) == original);
    std::printf("  %s\n", msg.c_str());
    return msg;
}

}  // namespace

TEST_CASE("state fuzz: forged values are refused naming the field, the index and the value", "[state][fuzz]") {
    const auto dir = out_dir("state_fuzz");
    Scene scene;
    for (int k = 0; k < 300; ++k) scene.cpl->step(scene.dt());
    const std::string dem = saved(dir / "t_dem.bin", [&](StateWriter& w) { scene.dem.save(w); });
    const std::string fdm = saved(dir / "t_fdm.bin", [&](StateWriter& w) { scene.fdm.save(w); });
    const Axi axi = axisymmetric_block();
    const std::string ax = saved(dir / "t_axi.bin", [&](StateWriter& w) { axi.save(w); });
    const double nan = std::numeric_limits<double>::quiet_NaN();
    std::printf("forged state files:\n");

    // DEM: a NaN position, a pebble given to another body, a flag byte of 2
    const Vec2 x0 = scene.dem.position(0), x1 = scene.dem.position(1);
    const std::string xs = bytes_of(std::uint64_t{5}, x0.x(), x0.y(), x1.x(), x1.y());  // the pebbles' count is 6
    CHECK_THAT(refused(scene.dem, dem, forged(dem, xs, 8 + 16, bytes_of(nan))),
               Catch::Contains("body position[1] = (nan, ") && Catch::Contains("must be finite"));
    const std::string bodies =
        bytes_of(std::uint64_t{6}, dem::index_t{0}, dem::index_t{1}, dem::index_t{2}, dem::index_t{3}, dem::index_t{4},
                 dem::index_t{4});
    CHECK_THAT(refused(scene.dem, dem, forged(dem, bodies, 8 + 5 * 4, bytes_of(dem::index_t{9}))),
               Catch::Contains("pebble body[5] = 9: must be 4 (its range)"));
    std::string flag = dem;
    flag[flag.size() - 3 * 8 - 2] = 2;  // the lists-stale flag: before stiff_pass, then time, steps, passes
    CHECK_THAT(refused(scene.dem, dem, flag), Catch::Contains("the lists-stale flag = 2") &&
                                                  Catch::Contains("where a flag (0 or 1) was expected"));

    // FDM: a friction angle the model refuses, a node mass off its derivation by one ulp, a fixity of 4
    const std::string mc = bytes_of(1e7, 0.3, 2e4, 30.0);
    CHECK_THAT(refused(scene.fdm, fdm, forged(fdm, mc, 3 * 8, bytes_of(95.0))),
               Catch::Contains("material 0") && Catch::Contains("friction") && Catch::Contains("95"));
    const double m3 = scene.fdm.node_mass(3);
    std::string masses = bytes_of(std::uint64_t{scene.fdm.node_count()});
    for (std::size_t i = 0; i < scene.fdm.node_count(); ++i) masses += bytes_of(scene.fdm.node_mass(i));
    CHECK_THAT(refused(scene.fdm, fdm, forged(fdm, masses, 8 + 3 * 8, bytes_of(std::nextafter(m3, 0.0)))),
               Catch::Contains("node mass[3] = ") && Catch::Contains("(derived from the mesh and materials)"));
    std::string fixity = bytes_of(std::uint64_t{scene.fdm.node_count()});
    for (std::size_t i = 0; i < scene.fdm.node_count(); ++i)
        fixity += static_cast<char>(scene.fdm.is_fixed(i, 0) + 2 * scene.fdm.is_fixed(i, 1));
    CHECK_THAT(refused(scene.fdm, fdm, forged(fdm, fixity, 8, std::string(1, '\4'))),
               Catch::Contains("node fixity[0] = 4: must be 0..3"));

    // axisymmetry: node 4, at r = 0 above the fixed bottom, loses its u_r = 0
    std::string axis = bytes_of(std::uint64_t{axi.node_count()});
    for (std::size_t i = 0; i < axi.node_count(); ++i)
        axis += static_cast<char>(axi.is_fixed(i, 0) + 2 * axi.is_fixed(i, 1));
    REQUIRE(axi.node_position(4).x() == 0);
    REQUIRE(axis[8 + 4] == 1);
    CHECK_THAT(refused(axi, ax, forged(ax, axis, 8 + 4, std::string(1, '\0'))),
               Catch::Contains("node fixity[4] = 0: must fix x (u_r = 0: the node is on the axis)"));
}

TEST_CASE("state fuzz: 1 000 mutated state files are refused or restored consistent, never a crash",
          "[state][fuzz]") {
    run(1000);
}

TEST_CASE("state fuzz: 10 000 mutated state files are refused or restored consistent, never a crash",
          "[state][fuzz][slow]") {
    run(10000);
}

// The one binary state format (core/state.hpp) and the coupled save/restore
// (Coupler::save / restore over dem::Domain and fdm::Domain): bit-identical restarts,
// and the files that must be refused (other policy types, truncation, forged counts).
// Tags: [io][state] for the format itself, [couple][state] for the coupled scene.
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "dfcouple/core/state.hpp"
#include "dfcouple/core/type_name.hpp"
#include "dfcouple/couple/coupler.hpp"
#include "dfcouple/couple/interface.hpp"
#include "dfcouple/dem/bond_list.hpp"
#include "dfcouple/dem/bonded_contact.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/dem/hertz_mindlin.hpp"
#include "dfcouple/dem/viscous_hooke.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/fdm/mohr_coulomb.hpp"
#include "dfcouple/testing/disc_wall.hpp"
#include "dfcouple/testing/spring_nodes.hpp"
#include "fixtures.hpp"

using namespace dfcouple;
using dfcouple::test::message_of;
using dfcouple::test::out_dir;
using dfcouple::test::read_bytes;
using dfcouple::test::write_bytes;

namespace {

// Discs dropped on the top surface of an elastic block (4 x 2 zones, 1 m x 0.5 m,
// bottom fixed): each top edge of the grid is an interface element paired with one
// DEM wall. Built in place: the coupler holds references to the three parts.
struct CoupledScene {
    using Dem = dem::Domain<>;
    using Fdm = fdm::Domain<>;
    Dem dem{LinearContact::params{1e6, 5e5, 0.5, 0.2}, [] {
                dem::DomainOptions o;
                o.gravity = Vec2(0, -9.81);
                return o;
            }()};
    Fdm fdm{fdm::rectangle_grid(fdm::graded_axis(0, 1, 4), fdm::graded_axis(0, 0.5, 2)),
            fdm::Elastic::params{1e7, 0.3}, 1800};
    EdgeWallInterface<> iface;
    std::unique_ptr<Coupler<Dem, Fdm, EdgeWallInterface<>>> cpl;

    explicit CoupledScene(int substeps) {
        fdm.fix("bottom", fdm::Fix::xy);
        const std::vector<std::size_t>& top = fdm.mesh().node_group("top");
        for (std::size_t k = 0; k + 1 < top.size(); ++k) {
            dem.add_wall(fdm.node_position(top[k]), fdm.node_position(top[k + 1]));
            iface.add(top[k], top[k + 1], k);
        }
        const double xs[] = {0.12, 0.37, 0.63};  // above walls 0, 1, 2, off their shared vertices
        for (int i = 0; i < 3; ++i) dem.add_disc(Vec2(xs[i], 0.5 + 0.08 + 0.004 * (i + 1)), 0.08, 2600);
        cpl = std::make_unique<Coupler<Dem, Fdm, EdgeWallInterface<>>>(dem, fdm, iface, CouplerOptions{substeps});
        dem.compute_forces();
    }
    [[nodiscard]] double dt() const { return 0.5 * dem.options().safety * cpl->stable_step().window; }
};

// Every position, velocity and force of both domains and the coupler's clock, with ==.
std::size_t differences(const CoupledScene& a, const CoupledScene& b) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < a.dem.body_count(); ++i)
        n += (a.dem.position(i) != b.dem.position(i)) + (a.dem.velocity(i) != b.dem.velocity(i)) +
             (a.dem.force(i) != b.dem.force(i)) + (a.dem.spin(i) != b.dem.spin(i)) +
             (a.dem.torque(i) != b.dem.torque(i));
    for (std::size_t i = 0; i < a.fdm.node_count(); ++i)
        n += (a.fdm.node_position(i) != b.fdm.node_position(i)) + (a.fdm.node_velocity(i) != b.fdm.node_velocity(i)) +
             (a.fdm.node_force(i) != b.fdm.node_force(i));
    n += (a.cpl->time() != b.cpl->time()) + (a.cpl->step_count() != b.cpl->step_count());
    n += a.cpl->last_exchange().continuum_impulse != b.cpl->last_exchange().continuum_impulse;
    return n;
}

}  // namespace

TEST_CASE("state file: sections round-trip and a forged count or a short file is an io_error", "[io][state]") {
    const auto file = out_dir("state") / "sections.bin";
    {
        StateWriter w(file);
        w.begin_section("first");
        w.value(std::uint32_t{7});
        w.vector(std::vector<double>{1.5, -2.25, 3});
        w.end_section();
        w.begin_section("second");
        w.vector(std::vector<int>{4, 5});
        w.end_section();
        w.close();
    }
    {
        StateReader r(file);
        r.section("first");
        CHECK(r.value<std::uint32_t>() == 7);
        std::vector<double> v;
        r.vector(v);
        CHECK(v == std::vector<double>{1.5, -2.25, 3});
        r.section("second");
        CHECK(r.vector<int>(2) == std::vector<int>{4, 5});
        r.end();
    }
    const std::string good = read_bytes(file);
    // a wrong section name, a section read short of its end
    {
        StateReader r(file);
        CHECK_THAT(message_of<io_error>([&] { r.section("second"); }),
                   Catch::Contains("'first'") && Catch::Contains("'second'") && Catch::Contains("sections.bin"));
    }
    {
        StateReader r(file);
        r.section("first");
        CHECK_THAT(message_of<io_error>([&] { r.section("second"); }), Catch::Contains("left unread"));
    }
    // the array count of "first" (after magic 8, version 4, name 4 + 5, length 8, value 4) forged to 2^40
    const std::size_t at = 8 + 4 + 4 + 5 + 8 + 4;
    std::uint64_t n = 0;
    std::memcpy(&n, good.data() + at, sizeof n);
    REQUIRE(n == 3);
    for (const std::uint64_t forged : {std::uint64_t{1} << 40, std::numeric_limits<std::uint64_t>::max(),
                                       std::uint64_t{4}}) {
        std::string bad = good;
        std::memcpy(bad.data() + at, &forged, sizeof forged);
        write_bytes(out_dir("state") / "forged.bin", bad);
        StateReader r(out_dir("state") / "forged.bin");
        r.section("first");
        CHECK(r.value<std::uint32_t>() == 7);
        std::vector<double> v;
        CHECK_THAT(message_of<io_error>([&] { r.vector(v); }),
                   Catch::Contains("forged.bin") && Catch::Contains(std::to_string(forged)) &&
                       Catch::Contains("entries"));
        CHECK(v.empty());
    }
    // every truncation is refused with an io_error (never another exception)
    const auto read_all = [](const std::filesystem::path& p) {
        StateReader r(p);
        r.section("first");
        (void)r.value<std::uint32_t>();
        std::vector<double> v;
        r.vector(v);
        r.section("second");
        (void)r.vector<int>(2);
        r.end();
    };
    std::size_t refused = 0;
    for (std::size_t len = 0; len < good.size(); ++len) {
        write_bytes(out_dir("state") / "cut.bin", good.substr(0, len));
        try {
            read_all(out_dir("state") / "cut.bin");
        } catch (const io_error&) {
            ++refused;
        }
    }
    CHECK(refused == good.size());
    // a foreign file and trailing bytes
    write_bytes(out_dir("state") / "foreign.bin", "not a state file at all");
    CHECK_THAT(message_of<io_error>([&] { StateReader r(out_dir("state") / "foreign.bin"); }),
               Catch::Contains("bad magic") && Catch::Contains("foreign.bin"));
    write_bytes(out_dir("state") / "trailing.bin", good + "x");
    CHECK_THAT(message_of<io_error>([&] { read_all(out_dir("state") / "trailing.bin"); }),
               Catch::Contains("1 bytes of trailing data"));
}

TEST_CASE("state file: a stored record's bytes are all its members' (no padding reaches the file)", "[io][state]") {
    // Padding holds whatever the memory held: two saves of one state would differ (a
    // wall pair's 6 trailing bytes did, between a restored run and its twin). Every
    // record stored raw names its spare bytes instead (GCC can tell; clang cannot).
    if constexpr (detail::padding_detectable) {
        CHECK_FALSE(detail::has_padding<dem::WallPair<LinearContact>>());
        CHECK_FALSE(detail::has_padding<dem::WallPair<dem::HertzMindlin>>());
        CHECK_FALSE(detail::has_padding<dem::WallPair<dem::BondedContact<>>>());
        CHECK_FALSE(detail::has_padding<dem::PairContact<dem::BondedContact<>>>());
        CHECK_FALSE(detail::has_padding<dem::PairContact<dem::ViscousHooke>>());
        CHECK_FALSE(detail::has_padding<dem::Bond>());
        CHECK_FALSE(detail::has_padding<fdm::MohrCoulomb::state>());
        CHECK_FALSE(detail::has_padding<fdm::Quad>());
        CHECK_FALSE(detail::has_padding<dem::EnergyAccounts>());
        // and a padded one is refused at its first write, naming it
        struct Padded {
            double x = 1;
            char c = 2;
        };
        REQUIRE(detail::has_padding<Padded>());
        StateWriter w(out_dir("state") / "padded.bin");
        w.begin_section("padded");
        CHECK_THROWS_WITH(w.value(Padded{}), Catch::Contains("has padding") && Catch::Contains("Padded"));
        CHECK_THROWS_AS(w.vector(std::vector<Padded>(2)), state_error);
    }
    // an empty policy's one byte is written as 0, whatever its memory holds
    const auto file = out_dir("state") / "empty.bin";
    {
        alignas(damping::None) unsigned char raw[sizeof(damping::None)];
        std::memset(raw, 0xab, sizeof raw);
        const auto* none = ::new (raw) damping::None;
        StateWriter w(file);
        w.begin_section("empty");
        w.value(*none);
        w.vector(std::vector<fdm::Elastic::state>(3));
        w.end_section();
        w.close();
    }
    std::ifstream in(file, std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    REQUIRE(bytes.size() > 12);
    const std::string tail = bytes.substr(bytes.size() - 12);  // the None byte, the count (3), 3 zero bytes
    CHECK(tail == std::string("\0\x03\0\0\0\0\0\0\0\0\0\0", 12));
}

TEST_CASE("state file: a DEM state of another contact law is refused naming both types", "[io][state]") {
    CHECK(type_name<LinearContact>() == "dfcouple::LinearContact");
    CHECK(type_name<dem::ViscousHooke>() == "dfcouple::dem::ViscousHooke");
    dem::Domain<> a(LinearContact::params{1e5, 5e4, 0.5, 0.1});
    a.add_disc(Vec2(0, 0), 0.1, 1000, Vec2(1, 0));
    a.add_disc(Vec2(0.25, 0), 0.1, 1000);
    for (int k = 0; k < 10; ++k) a.step(1e-4);
    const auto file = out_dir("state") / "linear.bin";
    a.save(file);
    dem::Domain<dem::ViscousHooke> b(dem::ViscousHooke::params{1e5, 5e4, 0.5, 0.5});
    const std::string msg = message_of<io_error>([&] { b.restore(file); });
    CHECK_THAT(msg, Catch::Contains("linear.bin") && Catch::Contains("dfcouple::LinearContact") &&
                        Catch::Contains("dfcouple::dem::ViscousHooke") && Catch::Contains("contact law"));
    CHECK(b.body_count() == 0);  // unchanged

    // a forged body count (the uint64 before the first body's x) is an io_error, not bad_alloc
    const std::string good = read_bytes(file);
    std::string pattern(sizeof(std::uint64_t) + sizeof(double), '\0');
    const std::uint64_t two = 2;
    const double x0 = 0;
    std::memcpy(pattern.data(), &two, sizeof two);
    std::memcpy(pattern.data() + sizeof two, &x0, sizeof x0);
    const std::size_t at = good.find(pattern);
    REQUIRE(at != std::string::npos);
    std::string bad = good;
    const std::uint64_t forged = std::uint64_t{1} << 40;
    std::memcpy(bad.data() + at, &forged, sizeof forged);
    write_bytes(out_dir("state") / "linear_forged.bin", bad);
    dem::Domain<> c(LinearContact::params{1e5, 5e4, 0.5, 0.1});
    CHECK_THAT(message_of<io_error>([&] { c.restore(out_dir("state") / "linear_forged.bin"); }),
               Catch::Contains("linear_forged.bin") && Catch::Contains("1099511627776"));
    CHECK(c.body_count() == 0);
    c.restore(file);  // the good file still restores
    CHECK(c.position(0) == a.position(0));
}

TEST_CASE("state file: an FDM state of another constitutive model is refused naming both types", "[io][state]") {
    const auto mesh = [] { return fdm::rectangle_grid(fdm::graded_axis(0, 1, 2), fdm::graded_axis(0, 1, 2)); };
    fdm::Domain<fdm::MohrCoulomb> mc(mesh(), fdm::MohrCoulomb::params{.E = 1e7, .nu = 0.3, .cohesion = 1e4,
                                                                         .friction = 30, .dilation = 0},
                                     1800);
    const auto file = out_dir("state") / "mohr_coulomb.bin";
    mc.save(file);
    fdm::Domain<> elastic(mesh(), fdm::Elastic::params{1e7, 0.3}, 1800);
    CHECK_THAT(message_of<state_error>([&] { elastic.restore(file); }),
               Catch::Contains("mohr_coulomb.bin") && Catch::Contains("constitutive model") &&
                   Catch::Contains("'dfcouple::fdm::MohrCoulomb'") && Catch::Contains("'dfcouple::fdm::Elastic'"));
    fdm::Domain<fdm::MohrCoulomb> again(mesh(), fdm::MohrCoulomb::params{.E = 2e7, .nu = 0.2, .cohesion = 0,
                                                                            .friction = 20, .dilation = 0},
                                        2000);
    again.restore(file);
    CHECK(again.material().cohesion == 1e4);
}

// The coupler offers save/restore only over domains that offer them: the toy pair of
// the examples (no state of its own) still couples.
template <class Cp>
concept coupler_saves = requires(const Cp& c, Cp& m, const std::filesystem::path& p) {
    c.save(p);
    m.restore(p);
};
static_assert(coupler_saves<Coupler<dem::Domain<>, fdm::Domain<>, EdgeWallInterface<>>>);
static_assert(!coupler_saves<Coupler<testing::DiscWallDomain, testing::SpringNodes, EdgeWallInterface<>>>);

TEST_CASE("coupled save/restore: DEM on an FDM block restarts bit-identically", "[couple][state]") {
    for (const int substeps : {1, 3}) {
        const int n_steps = 300, m_steps = 200;
        CoupledScene a(substeps);
        const double dt = a.dt();
        for (int k = 0; k < n_steps; ++k) a.cpl->step(dt);
        const auto file = out_dir("state") / fmt::format("coupled_{}.bin", substeps);
        a.cpl->save(file);
        for (int k = 0; k < m_steps; ++k) a.cpl->step(dt);
        CHECK(a.dem.wall_contact_count() == 3);  // the discs rest on the block

        CoupledScene b(substeps);
        b.cpl->restore(file);
        CHECK(b.cpl->step_count() == static_cast<std::size_t>(n_steps));
        CHECK(b.cpl->time() > 0);
        for (int k = 0; k < m_steps; ++k) b.cpl->step(dt);
        const std::size_t diff = differences(a, b);
        std::printf("coupled save/restore (3 discs on a 4 x 2 zone block, substeps %d): %d steps, save (%ju bytes), %d "
                    "more vs restore + %d: %zu values differ; settlement of the top centre %.6g m\n",
                    substeps, n_steps, static_cast<std::uintmax_t>(std::filesystem::file_size(file)), m_steps, m_steps,
                    diff, -(b.fdm.node_position(b.fdm.mesh().node_group("top")[2]).y() - 0.5));
        CHECK(diff == 0);
        CHECK(b.cpl->step_count() == a.cpl->step_count());
        CHECK(b.cpl->time() == a.cpl->time());
    }
}

TEST_CASE("coupled save/restore: truncated, forged and foreign files are refused, the scene unchanged",
          "[couple][state]") {
    CoupledScene a(1);
    const double dt = a.dt();
    for (int k = 0; k < 100; ++k) a.cpl->step(dt);
    const auto file = out_dir("state") / "coupled_refuse.bin";
    a.cpl->save(file);
    const std::string good = read_bytes(file);

    CoupledScene b(1);
    for (int k = 0; k < 10; ++k) b.cpl->step(dt);
    const Vec2 x0 = b.dem.position(0);
    const Vec2 n0 = b.fdm.node_position(2);
    for (const std::size_t len : {good.size() / 2, good.size() - 1, std::size_t{40}}) {
        write_bytes(out_dir("state") / "coupled_cut.bin", good.substr(0, len));
        CHECK_THAT(message_of<io_error>([&] { b.cpl->restore(out_dir("state") / "coupled_cut.bin"); }),
                   Catch::Contains("coupled_cut.bin") && Catch::Contains("truncated"));
    }
    // the coupler's section length forged to 2^40 bytes
    std::string bad = good;
    const std::size_t at = 8 + 4 + 4 + std::strlen("Coupler");
    const std::uint64_t forged = std::uint64_t{1} << 40;
    std::memcpy(bad.data() + at, &forged, sizeof forged);
    write_bytes(out_dir("state") / "coupled_forged.bin", bad);
    CHECK_THROWS_AS(b.cpl->restore(out_dir("state") / "coupled_forged.bin"), io_error);
    // a DEM file alone is not a coupled state
    a.dem.save(out_dir("state") / "dem_only.bin");
    CHECK_THAT(message_of<io_error>([&] { b.cpl->restore(out_dir("state") / "dem_only.bin"); }),
               Catch::Contains("'dem::Domain'") && Catch::Contains("'Coupler'"));
    CHECK(b.cpl->step_count() == 10);
    CHECK(b.dem.position(0) == x0);
    CHECK(b.fdm.node_position(2) == n0);
    b.cpl->restore(file);
    CHECK(b.cpl->step_count() == 100);
}

// io::History and the standard probe sets of dem/, fdm/ and couple/: a DEM, an FDM and
// a coupled history written for a few steps and read back, each value equal (==) to
// what the domain reported at that row; the refused inputs and their messages.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "dfcouple/couple/coupler.hpp"
#include "dfcouple/couple/history.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/dem/history.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/fdm/mohr_coulomb.hpp"
#include "dfcouple/fdm/history.hpp"
#include "dfcouple/io/history.hpp"
#include "dfcouple/testing/two_body.hpp"
#include "fixtures.hpp"

using namespace dfcouple;

namespace {

struct Csv {
    std::string header;
    std::vector<std::vector<double>> rows;
};

// Header line, then rows of numbers parsed with strtod (every field must parse whole).
Csv read_csv(const std::filesystem::path& path) {
    std::ifstream in(path);
    Csv out;
    std::getline(in, out.header);
    std::string line;
    while (std::getline(in, line)) {
        std::vector<double> row;
        std::stringstream ss(line);
        std::string field;
        while (std::getline(ss, field, ',')) {
            char* end = nullptr;
            row.push_back(std::strtod(field.c_str(), &end));
            REQUIRE(*end == '\0');
        }
        out.rows.push_back(row);
    }
    return out;
}

std::filesystem::path history_dir() { return test::out_dir("history"); }

}  // namespace

TEST_CASE("a DEM history every 5th step reads back equal to the domain's values", "[io][history]") {
    dem::DomainOptions o;
    o.gravity = Vec2(0, -9.81);
    dem::Domain<LinearContact> d(LinearContact::params{1e6, 5e5, 0.5, 0.05}, o);
    test::add_lattice(d, 4, 4, 0.01, 2600, 7);
    test::add_box(d, 0.08, 0.09);
    d.compute_forces();
    const double dt = 0.2 * d.critical_dt();
    const auto path = history_dir() / "dem.csv";
    io::History h(path, d, {.every = 5});
    dem::add_history_probes(h, d);
    std::vector<std::vector<double>> want;
    for (int k = 0; k < 400; ++k) {
        d.step(dt);
        if (h.record())
            want.push_back({static_cast<double>(d.step_count()), d.time(), d.kinetic_energy(),
                            d.unbalanced_force_ratio(), static_cast<double>(d.contact_count()),
                            d.coordination_number(), d.contact_statistics().max_overlap});
    }
    h.close();
    const Csv got = read_csv(path);
    CHECK(got.header == "step,time,kinetic_energy,unbalanced_force_ratio,contact_count,coordination_number,max_overlap");
    REQUIRE(want.size() == 80);
    REQUIRE(got.rows.size() == want.size());
    CHECK(h.rows() == 80);
    for (std::size_t r = 0; r < want.size(); ++r) {
        INFO("row " << r);
        CHECK(got.rows[r] == want[r]);
    }
    CHECK(got.rows[0][0] == 1);       // the 1st call
    CHECK(got.rows[1][0] == 6);       // the 6th
    CHECK(want.back()[4] > 0);        // the discs have landed: the contact columns carry numbers
    CHECK(want.back()[6] > 0);
}

TEST_CASE("an FDM history with prefixed probes reads back equal to the domain's values", "[io][history]") {
    using MC = fdm::Domain<fdm::MohrCoulomb>;
    const fdm::MohrCoulomb::params mc{.E = 1e7, .nu = 0.3, .cohesion = 1e3, .friction = 20};
    MC d(fdm::rectangle_grid(fdm::graded_axis(0, 2, 4), fdm::graded_axis(0, 1, 2)), mc, 1800);
    d.fix("bottom", fdm::Fix::xy);
    d.add_pressure("top", 40e3);
    const auto path = history_dir() / "fdm.csv";
    io::History h(path, d);
    fdm::add_history_probes(h, d, "soil_");
    std::vector<std::vector<double>> want;
    for (int k = 0; k < 12; ++k) {
        d.step(d.critical_dt());
        if (k == 2 || k == 7 || k == 11) {  // explicit rows
            h.record_now();
            double umax = 0;
            for (std::size_t i = 0; i < d.node_count(); ++i) umax = std::max(umax, d.node_displacement(i).norm());
            const double step = static_cast<double>(d.step_count());
            want.push_back({step, d.time(), step, d.time(), d.unbalanced_force_ratio(), d.kinetic_energy(), umax});
        }
    }
    h.close();
    const Csv got = read_csv(path);
    CHECK(got.header == "step,time,soil_step,soil_time,soil_unbalanced_force_ratio,soil_kinetic_energy,soil_max_displacement");
    REQUIRE(got.rows.size() == 3);
    for (std::size_t r = 0; r < 3; ++r) {
        INFO("row " << r);
        CHECK(got.rows[r] == want[r]);
    }
    CHECK(got.rows[2][0] == 12);
    CHECK(want[2][6] > 0);
}

TEST_CASE("a coupled history reads back the coupler's step, time and exchange impulses", "[io][history]") {
    constexpr testing::TwoBodyParams P{};
    testing::TwoBodyScene s(P, 0, 0.002, /*anchored=*/false, /*gravity=*/false);
    s.dem = testing::DiscWallDomain{LinearContact::params{P.kn, 5e3, 0.3, 0.1}};
    s.dem.add_wall(Vec2(-P.half_length, 0), Vec2(P.half_length, 0));
    s.dem.add_disc(Vec2(0.01, P.radius + 0.002), P.radius, P.disc_mass, Vec2(0.3, -1.0), 2.0);
    Coupler cpl(s.dem, s.fdm, s.iface, CouplerOptions{4});
    const double dt = 0.2 * cpl.stable_step().window;
    const auto path = history_dir() / "coupled.csv";
    io::History h(path, cpl, {.every = 10});
    add_history_probes(h, cpl);
    std::vector<std::vector<double>> want;
    double largest = 0;
    for (int k = 0; k < 2000; ++k) {
        cpl.step(dt);
        if (h.record()) {
            const ExchangeRecord& e = cpl.last_exchange();
            want.push_back({static_cast<double>(cpl.step_count()), cpl.time(), 4.0, e.substep_impulse.x(),
                            e.substep_impulse.y(), e.continuum_impulse.x(), e.continuum_impulse.y()});
            largest = std::max(largest, e.continuum_impulse.norm());
        }
    }
    h.close();
    const Csv got = read_csv(path);
    CHECK(got.header ==
          "step,time,substeps,substep_impulse_x,substep_impulse_y,continuum_impulse_x,continuum_impulse_y");
    REQUIRE(got.rows.size() == 200);
    for (std::size_t r = 0; r < want.size(); ++r) {
        INFO("row " << r);
        CHECK(got.rows[r] == want[r]);
    }
    CHECK(largest > 0);  // the disc hit the wall while the history was sampling
}

TEST_CASE("io::History keeps its rows without close() and refuses bad input by name", "[io][history]") {
    const auto dir = history_dir();
    std::size_t step = 3;
    double t = 0.25;
    const auto clock_step = [&] { return step; };
    const auto clock_time = [&] { return t; };
    {
        io::History h(dir / "unclosed.csv", clock_step, clock_time);
        h.add("x", [&] { return 0.1 * t; });
        h.record();
        step = 4;
        t = 1.0 / 3.0;
        h.record();
        // a run that dies here: the rows are on disk already
        const Csv got = read_csv(dir / "unclosed.csv");
        CHECK(got.header == "step,time,x");
        REQUIRE(got.rows.size() == 2);
        CHECK(got.rows[1] == std::vector<double>{4, 1.0 / 3.0, 0.1 * (1.0 / 3.0)});

        const std::string late = test::message_of<state_error>([&] { h.add("late", [] { return 0.0; }); });
        CHECK_THAT(late, Catch::Contains("\"late\"") && Catch::Contains("unclosed.csv"));
        h.close();
    }
    io::History h(dir / "names.csv", clock_step, clock_time);
    h.add("ke", [] { return 1.0; });
    const std::string twice = test::message_of<input_error>([&] { h.add("ke", [] { return 2.0; }); });
    CHECK_THAT(twice, Catch::Contains("\"ke\"") && Catch::Contains("names.csv") && Catch::Contains("twice"));
    const std::string clash = test::message_of<input_error>([&] { h.add("time", [] { return 2.0; }); });
    CHECK_THAT(clash, Catch::Contains("\"time\"") && Catch::Contains("names.csv"));
    CHECK_THAT(test::message_of<input_error>([&] { h.add("", [] { return 2.0; }); }),
               Catch::Contains("column 3") && Catch::Contains("names.csv"));
    CHECK(h.columns() == std::vector<std::string>{"step", "time", "ke"});

    const auto missing = dir / "no_such_folder" / "h.csv";
    const std::string unwritable = test::message_of<io_error>([&] { io::History bad(missing, clock_step, clock_time); });
    CHECK_THAT(unwritable, Catch::Contains(missing.string()));
    const std::string every = test::message_of<input_error>(
        [&] { io::History bad(dir / "every.csv", clock_step, clock_time, {.every = 0}); });
    CHECK_THAT(every, Catch::Contains("every = 0") && Catch::Contains("every.csv"));
}

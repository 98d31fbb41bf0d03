// The output folder of a coupled scene (scenes/output.hpp): three discs on the top of
// a 4 x 3 elastic grid, 13 coupled steps with a history row every 2nd step and a VTK
// snapshot every 4th plus one on demand. The history is read back and compared with
// the values of the run; the VTK files and .pvd lists are checked; the interface
// .vtp's nodal coupling forces are read back and summed against the walls' loads.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "dfcouple/dem/domain.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/scenes/output.hpp"
#include "dfcouple/scenes/scene.hpp"

#include "fixtures.hpp"

using namespace dfcouple;

namespace {

constexpr std::size_t nx = 4, ny = 3;
constexpr double h = 0.1, R = 0.02, rho = 2650, g = 9.81;
const LinearContact::params wall_law{2e5, 1e5, 0.5, 0};

using Soil = fdm::Domain<fdm::Elastic>;
using Dem = dem::Domain<LinearContact>;
using S = scenes::Scene<Dem, Soil>;

S small_scene() {
    std::vector<double> xs, ys;
    for (std::size_t i = 0; i <= nx; ++i) xs.push_back(h * static_cast<double>(i));
    for (std::size_t j = 0; j <= ny; ++j) ys.push_back(h * static_cast<double>(j));
    Soil soil(fdm::rectangle_grid(xs, ys), {.E = 1e7, .nu = 0.3}, 2000.0);
    soil.fix("bottom", fdm::Fix::xy);
    dem::DomainOptions o;
    o.gravity = Vec2(0, -g);
    S scene(std::move(soil), Dem(LinearContact::params{1e5, 5e4, 0.5, 0}, o));
    (void)scene.couple("top", wall_law, scenes::ParticleSide::right_of_edges(), {.friction = 0.3});
    // discs 0.1 mm deep on the middles of walls 0, 2 and 3, a fourth resting on the first
    const double top = h * ny;
    for (const double x : {0.05, 0.25, 0.35}) scene.dem().add_disc(Vec2(x, top + R - 1e-4), R, rho);
    scene.dem().add_disc(Vec2(0.05, top + 3 * R - 2e-4), R, rho);
    return scene;
}

struct Csv {
    std::vector<std::string> header;
    std::vector<std::vector<double>> rows;
    [[nodiscard]] std::size_t col(const std::string& name) const {
        for (std::size_t i = 0; i < header.size(); ++i)
            if (header[i] == name) return i;
        FAIL("no column " << name);
        return 0;
    }
};

Csv read_csv(const std::filesystem::path& path) {
    std::ifstream in(path);
    REQUIRE(in.good());
    Csv out;
    std::string line, field;
    std::getline(in, line);
    std::stringstream hs(line);
    while (std::getline(hs, field, ',')) out.header.push_back(field);
    while (std::getline(in, line)) {
        std::stringstream ss(line);
        std::vector<double> row;
        while (std::getline(ss, field, ',')) {
            char* end = nullptr;
            row.push_back(std::strtod(field.c_str(), &end));
            REQUIRE(*end == '\0');
        }
        REQUIRE(row.size() == out.header.size());
        out.rows.push_back(row);
    }
    return out;
}

std::string slurp(const std::filesystem::path& path) {
    std::ifstream in(path);
    REQUIRE(in.good());
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// The values of DataArray `name` of an ASCII VTK XML file.
std::vector<double> data_array(const std::string& text, const std::string& name) {
    const std::size_t at = text.find("Name=\"" + name + "\"");
    REQUIRE(at != std::string::npos);
    const std::size_t begin = text.find('>', at) + 1, end = text.find("</DataArray>", at);
    std::stringstream ss(text.substr(begin, end - begin));
    std::vector<double> v;
    for (double x; ss >> x;) v.push_back(x);
    return v;
}

struct Expected {
    double step, time, impulse_x, impulse_y, dem_ke, fdm_u;
};

}  // namespace

TEST_CASE("scenes::SceneOutput: a history row every 2nd step and VTK every 4th, read back against the run",
          "[scene][output]") {
    const std::filesystem::path dir = test::out_dir("scene_output");
    std::filesystem::remove_all(dir);
    S scene = small_scene();
    scenes::SceneOutput out(dir, scene, {.history_every = 2, .vtk_every = 4});
    int user_calls = 0;
    out.history().add("user_disc0_y", [&] {
        ++user_calls;
        return scene.dem().position(0).y();
    });

    const double dt = 0.25 * scene.default_dt();
    std::vector<Expected> want;
    std::vector<double> disc0_y;
    double t = 0;
    const auto record = [&] {
        const scenes::SceneOutput<S>::Recorded r = out.record();
        const auto& ex = scene.coupler().last_exchange();
        CHECK(r.row == (scene.step_count() % 2 == 0));
        CHECK(r.vtk == (scene.step_count() % 4 == 0));
        if (r.row) {
            want.push_back({static_cast<double>(scene.step_count()), t, ex.continuum_impulse.x(),
                            ex.continuum_impulse.y(), scene.dem().kinetic_energy(), fdm::max_displacement(scene.soil())});
            disc0_y.push_back(scene.dem().position(0).y());
        }
        const scenes::SceneOutput<S>::Recorded again = out.record();  // once per step, however often called
        CHECK_FALSE(again.row);
        CHECK_FALSE(again.vtk);
    };
    record();
    for (int k = 0; k < 13; ++k) {
        scene.step(dt);
        t += dt;
        record();
    }
    out.write_vtk();  // on demand, at step 13
    out.close();
    REQUIRE_THROWS_AS(out.history().add("late", [] { return 0.0; }), state_error);

    // the history: 7 rows (steps 0, 2, ..., 12), columns equal to the run's values
    const Csv csv = read_csv(dir / "history.csv");
    REQUIRE(csv.rows.size() == 7);
    CHECK(out.rows() == 7);
    CHECK(user_calls == 7);
    CHECK(csv.header[0] == "step");
    CHECK(csv.header[1] == "time");
    const std::size_t cx = csv.col("continuum_impulse_x"), cy = csv.col("continuum_impulse_y"),
                      ke = csv.col("dem_kinetic_energy"), u = csv.col("fdm_max_displacement"),
                      ft = csv.col("fdm_time"), dy = csv.col("user_disc0_y");
    (void)csv.col("substep_impulse_y");
    (void)csv.col("dem_unbalanced_force_ratio");
    double time_err = 0, impulse_max = 0;
    for (std::size_t r = 0; r < csv.rows.size(); ++r) {
        const std::vector<double>& row = csv.rows[r];
        CHECK(row[0] == 2.0 * static_cast<double>(r));
        CHECK(row[0] == want[r].step);
        CHECK(row[1] == want[r].time);  // bit-identical: the coupler adds dt as the test does
        time_err = std::max(time_err, std::abs(row[1] - row[0] * dt));
        CHECK(row[ft] == row[1]);  // the soil started at t = 0 and steps with the coupler
        CHECK(row[cx] == want[r].impulse_x);
        CHECK(row[cy] == want[r].impulse_y);
        CHECK(row[ke] == want[r].dem_ke);
        CHECK(row[u] == want[r].fdm_u);
        CHECK(row[dy] == disc0_y[r]);
        impulse_max = std::max(impulse_max, std::abs(row[cy]));
    }
    CHECK(time_err <= 1e-12 * 12 * dt);
    CHECK(csv.rows[0][cy] == 0.0);  // no exchange before the first step
    CHECK(impulse_max > 0);         // the discs push the soil

    // VTK: snapshots at steps 0, 4, 8, 12 and the one on demand at 13, in four .pvd lists
    REQUIRE(out.snapshots() == 5);
    for (const std::string series : {"particles", "contacts", "zones", "interface"}) {
        const std::string ext = series == "zones" ? "vtu" : "vtp";
        const std::string pvd = slurp(dir / (series + ".pvd"));
        REQUIRE(out.series(series).entries().size() == 5);
        for (std::size_t i = 0; i < 5; ++i) {
            const std::string name = fmt::format("{}_{:04d}.{}", series, i, ext);
            CHECK(std::filesystem::is_regular_file(dir / name));
            CHECK(pvd.find("file=\"" + name + "\"") != std::string::npos);
            const double step = i < 4 ? 4.0 * static_cast<double>(i) : 13.0;
            CHECK(std::abs(out.series(series).entries()[i].time - step * dt) <= 1e-12 * 13 * dt);
        }
        CHECK_FALSE(std::filesystem::exists(dir / fmt::format("{}_0005.{}", series, ext)));
    }
    CHECK(slurp(dir / "particles_0004.vtp").find("NumberOfPoints=\"4\"") != std::string::npos);
    CHECK(slurp(dir / "zones_0004.vtu").find("NumberOfCells=\"12\"") != std::string::npos);

    // the interface at step 13: 5 nodes, 4 walls; the nodal coupling forces sum to the walls' loads
    const std::string iface = slurp(dir / "interface_0004.vtp");
    CHECK(iface.find("NumberOfPoints=\"5\"") != std::string::npos);
    CHECK(iface.find("NumberOfLines=\"4\"") != std::string::npos);
    const std::vector<double> fc = data_array(iface, "coupling_force"), load = data_array(iface, "load"),
                              count = data_array(iface, "contact_count");
    REQUIRE(fc.size() == 15);
    REQUIRE(load.size() == 12);
    REQUIRE(count.size() == 4);
    Vec2 nodal = Vec2::Zero(), walls = Vec2::Zero();
    double scale = 0, contacts = 0;
    for (std::size_t p = 0; p < 5; ++p) nodal += Vec2(fc[3 * p], fc[3 * p + 1]);
    for (std::size_t k = 0; k < 4; ++k) {
        walls += Vec2(load[3 * k], load[3 * k + 1]);
        scale += Vec2(load[3 * k], load[3 * k + 1]).norm();
        contacts += count[k];
    }
    REQUIRE(scale > 0);
    const double balance = (nodal - walls).norm() / scale;
    const Vec2 from_exchange = scene.coupler().last_exchange().continuum_impulse / dt;
    const double exchange = (nodal - from_exchange).norm() / scale;
    std::printf("[scene][output] %zu rows, %zu snapshots, dt = %.4g s; |t - step dt| <= %.2e s; interface at step %zu: "
                "%g wall contacts, sum of nodal coupling forces (%.9g, %.9g) N/m vs walls' loads (%.9g, %.9g) N/m: "
                "%.2e relative, vs the last exchange %.2e\n",
                out.rows(), out.snapshots(), dt, time_err, scene.step_count(), contacts, nodal.x(), nodal.y(),
                walls.x(), walls.y(), balance, exchange);
    CHECK(contacts == 3);
    CHECK(balance <= 1e-12);
    CHECK(exchange <= 1e-12);
    CHECK(walls.y() < 0);  // the discs push down
}

TEST_CASE("scenes::SceneOutput: bad options and an unwritable folder are refused, naming them", "[scene][output]") {
    const std::filesystem::path dir = test::out_dir("scene_output_errors");
    S scene = small_scene();
    REQUIRE_THROWS_WITH(scenes::SceneOutput(dir / "a", scene, {.history_every = 0}),
                        Catch::Contains("SceneOutputOptions.history_every") && Catch::Contains("0"));
    REQUIRE_THROWS_WITH(scenes::SceneOutput(std::filesystem::path(), scene), Catch::Contains("folder"));
    // a folder below a regular file cannot be created
    const std::filesystem::path file = dir / "plain_file";
    std::ofstream(file) << "x";
    const std::filesystem::path bad = file / "run";
    REQUIRE_THROWS_AS(scenes::SceneOutput(bad, scene), io_error);
    REQUIRE_THROWS_WITH(scenes::SceneOutput(bad, scene), Catch::Contains(bad.string()));
    scenes::SceneOutput ok(dir / "b", scene);
    REQUIRE_THROWS_WITH(ok.series("walls"), Catch::Contains("\"walls\""));
    // a scene without a coupled edge group has no coupler to be the history's clock
    S bare(small_scene().soil(), Dem(LinearContact::params{1e5, 5e4, 0.5, 0}));
    REQUIRE_THROWS_AS(scenes::SceneOutput(dir / "c", bare), state_error);
}

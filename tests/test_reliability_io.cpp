// Reliability of the files (docs/reliability.md): a file that cannot be read or written
// is an io_error naming the path and the system's reason; nothing is kept of a failed
// write. Tags [io][reliability].
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include "dfcouple/dem/domain.hpp"
#include "dfcouple/dem/lammps_data.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/io/pvd.hpp"
#include "fixtures.hpp"

using namespace dfcouple;
using Catch::Contains;
using test::message_of;
namespace fs = std::filesystem;

namespace {

bool have_dev_full() { return fs::exists("/dev/full"); }

dem::LammpsData two_discs() {
    dem::LammpsData d;
    d.title = "two discs";
    d.lo = Vec2(0, 0);
    d.hi = Vec2(1, 1);
    dem::LammpsDisc a;
    a.id = 1;
    a.radius = 0.01;
    a.density = 2600;
    a.x = Vec2(0.2, 0.2);
    d.discs.push_back(a);
    a.id = 2;
    a.x = Vec2(0.5, 0.2);
    d.discs.push_back(a);
    return d;
}

}  // namespace

TEST_CASE("a directory given as a LAMMPS data file says so", "[io][reliability]") {
    const fs::path dir = test::out_dir("reliability") / "a_folder.data";
    fs::create_directories(dir);
    CHECK(message_of<io_error>([&] { (void)dem::read_lammps_data(dir); }) ==
          "dfcouple: LAMMPS data file " + dir.string() + " is a directory, not a file");
    const fs::path missing = test::out_dir("reliability") / "no_such.data";
    fs::remove(missing);
    CHECK(message_of<io_error>([&] { (void)dem::read_lammps_data(missing); }) ==
          "dfcouple: cannot open LAMMPS data file " + missing.string() + " for reading: No such file or directory");
}

TEST_CASE("the LAMMPS writer reports the system's reason", "[io][reliability]") {
    const fs::path dir = test::out_dir("reliability") / "a_folder.data";
    fs::create_directories(dir);
    CHECK(message_of<io_error>([&] { dem::write_lammps_data(dir, two_discs()); }) ==
          "dfcouple: cannot open LAMMPS data file " + dir.string() + " for writing: Is a directory");
    if (!have_dev_full()) {
        WARN("no /dev/full here; skipped");
        return;
    }
    CHECK(message_of<io_error>([&] { dem::write_lammps_data("/dev/full", two_discs()); }) ==
          "dfcouple: write error on LAMMPS data file /dev/full: No space left on device");
    // and a good path still works
    const fs::path ok = test::out_dir("reliability") / "two.data";
    dem::write_lammps_data(ok, two_discs());
    CHECK(dem::read_lammps_data(ok).discs.size() == 2);
}

TEST_CASE("DEM and FDM saves report the system's reason", "[io][reliability]") {
    dem::Domain<> grains(LinearContact::params{1e5, 1e5, 0.5, 0});
    grains.add_disc(Vec2(0, 0), 0.01, 2600);
    const auto xs = fdm::graded_axis(0, 1.0, 2), ys = fdm::graded_axis(0, 1.0, 2);
    const fdm::Domain<> soil(fdm::rectangle_grid(xs, ys), fdm::Elastic::params{4e6, 0.4}, 1800);
    const fs::path nowhere = test::out_dir("reliability") / "no_such_folder" / "x.state";
    fs::remove_all(nowhere.parent_path());
    CHECK(message_of<io_error>([&] { grains.save(nowhere); }) ==
          "dfcouple: cannot open the state file '" + nowhere.string() +
              "' for writing: No such file or directory");
    CHECK(message_of<io_error>([&] { soil.save(nowhere); }) ==
          "dfcouple: cannot open the state file '" + nowhere.string() +
              "' for writing: No such file or directory");
    const fs::path dir = test::out_dir("reliability");
    CHECK_THAT(message_of<io_error>([&] { grains.save(dir); }), Contains("for writing: Is a directory"));
    if (!have_dev_full()) {
        WARN("no /dev/full here; skipped");
        return;
    }
    CHECK(message_of<io_error>([&] { grains.save("/dev/full"); }) ==
          "dfcouple: writing the state file '/dev/full' failed: No space left on device");
    CHECK(message_of<io_error>([&] { soil.save("/dev/full"); }) ==
          "dfcouple: writing the state file '/dev/full' failed: No space left on device");
}

TEST_CASE("a PvdWriter entry whose write failed is not kept", "[io][reliability]") {
    const fs::path dir = test::out_dir("reliability") / "pvd";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const fs::path path = dir / "series.pvd";
    io::PvdWriter series(path);
    series.add(0.0, "step_0.vtp");
    REQUIRE(series.entries().size() == 1);
    // the writer writes beside the target and renames: a folder there makes the write fail
    fs::create_directories(path.string() + ".tmp");
    const std::string msg = message_of<io_error>([&] { series.add(1.0, "step_1.vtp"); });
    CHECK_THAT(msg, Contains(path.string() + ".tmp"));
    CHECK(series.entries().size() == 1);  // the collection on disc has one entry: so has the writer
    fs::remove_all(path.string() + ".tmp");
    series.add(2.0, "step_2.vtp");
    REQUIRE(series.entries().size() == 2);
    CHECK(series.entries()[1].time == 2.0);
    std::ifstream in(path);
    const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    CHECK_THAT(text, Contains("step_0.vtp") && Contains("step_2.vtp") && !Contains("step_1.vtp"));
}

TEST_CASE("a LAMMPS data file declaring more atoms than it can hold is refused before any allocation",
          "[io][reliability]") {
    const fs::path dir = test::out_dir("reliability_io");
    const fs::path p = dir / "forged_count.data";
    {
        std::ofstream f(p);
        f << "forged\n\n1000000000000 atoms\n1 atom types\n\n0 1 xlo xhi\n0 1 ylo yhi\n\nAtoms # sphere\n\n"
             "1 1 0.02 2600 0.5 0.5 0\n";
    }
    const std::string m = message_of<input_error>([&] { (void)dem::read_lammps_data(p); });
    CHECK_THAT(m, Contains("field 'atoms' = 1000000000000 cannot fit"));
    CHECK_THAT(m, Contains(p.string()));
    CHECK_THROWS_AS(dem::read_lammps_data(p), input_error);
}

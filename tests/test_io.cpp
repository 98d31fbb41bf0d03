// Tests of the CSV and VTK writers (dfcouple/io). Files go to
// $DFCOUPLE_TEST_OUT/io (or a temp folder); the [vtkfiles] case writes the
// fixed set that tests/check_vtk.py reads back with VTK's own readers, so the
// formulas in namespace vtkfiles below must match that script.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/io/csv.hpp"
#include "dfcouple/io/vtk.hpp"
#include "fixtures.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using dfcouple::real;
using dfcouple::SymTensor;
using dfcouple::Vec2;
using dfcouple::io::CsvWriter;
using dfcouple::io::PvdWriter;
using dfcouple::io::VtpWriter;
using dfcouple::io::VtuWriter;

namespace {

using dfcouple::test::message_of;
using dfcouple::test::out_dir;

/// A path whose folder does not exist.
fs::path missing_folder_path(const std::string& file) {
    const fs::path dir = out_dir("io") / "no_such_folder";
    fs::remove_all(dir);
    return dir / file;
}

bool have_dev_full() { return fs::exists("/dev/full"); }

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    REQUIRE(in);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

std::vector<std::string> split(const std::string& line, char sep) {
    std::vector<std::string> out;
    std::string cell;
    std::istringstream s(line);
    while (std::getline(s, cell, sep)) out.push_back(cell);
    return out;
}


}  // namespace

// ---------------------------------------------------------------- CSV

TEST_CASE("CsvWriter writes a header and rows that read back bit-identical", "[io]") {
    const fs::path path = out_dir("io") / "roundtrip.csv";
    const std::vector<std::vector<real>> rows = {
        {0.1, 1.0 / 3.0, std::numbers::pi},
        {1e-300, std::numeric_limits<real>::denorm_min(), -0.0},
        {std::numeric_limits<real>::max(), 9007199254740993.0, -123456.789e10},
        {std::numeric_limits<real>::quiet_NaN(), std::numeric_limits<real>::infinity(),
         -std::numeric_limits<real>::infinity()},
    };
    {
        CsvWriter w(path, {"t", "x", "y"});
        w.row(std::span<const real>(rows[0]));
        w.row({rows[1][0], rows[1][1], rows[1][2]});
        w.row(rows[2][0], rows[2][1], rows[2][2]);
        w.row(std::span<const real>(rows[3]));
        CHECK(w.rows() == 4);
        w.close();
    }
    std::istringstream in(slurp(path));
    std::string line;
    REQUIRE(std::getline(in, line));
    CHECK(line == "t,x,y");
    for (const auto& expected : rows) {
        REQUIRE(std::getline(in, line));
        const auto cells = split(line, ',');
        REQUIRE(cells.size() == 3);
        for (std::size_t i = 0; i < 3; ++i) {
            const real got = std::strtod(cells[i].c_str(), nullptr);
            INFO("cell '" << cells[i] << "'");
            if (std::isnan(expected[i])) {
                CHECK(std::isnan(got));
            } else {
                CHECK(got == expected[i]);
                CHECK(std::signbit(got) == std::signbit(expected[i]));
            }
        }
    }
    CHECK_FALSE(std::getline(in, line));
}

TEST_CASE("CsvWriter takes any numbers and writes them compactly", "[io]") {
    const fs::path path = out_dir("io") / "numbers.csv";
    CsvWriter w(path, {"step", "x"}, CsvWriter::Flush::buffered);
    w.row(12, 0.001f);  // an int and a float, converted to real
    w.row(std::size_t{3}, 0.5);
    w.close();
    CHECK(slurp(path) == "step,x\n12,0.0010000000474974513\n3,0.5\n");
}

TEST_CASE("CsvWriter checks each row against the header", "[io]") {
    const fs::path path = out_dir("io") / "count.csv";
    CsvWriter w(path, {"t", "x", "y"});
    const std::string msg = message_of<dfcouple::input_error>([&] { w.row(1.0, 2.0); });
    CHECK_THAT(msg, Contains("2 values, expected 3"));
    CHECK_THAT(msg, Contains(path.string()));
    w.row(1.0, 2.0, 3.0);  // a refused row leaves the file usable
    w.close();
    CHECK(slurp(path) == "t,x,y\n1,2,3\n");
    CHECK_THROWS_AS(w.row(1.0, 2.0, 3.0), dfcouple::state_error);  // closed
}

TEST_CASE("CsvWriter checks and quotes column names", "[io]") {
    const fs::path path = out_dir("io") / "names.csv";
    CHECK_THROWS_AS(CsvWriter(path, {}), dfcouple::input_error);
    CHECK_THAT(message_of<dfcouple::input_error>([&] { CsvWriter(path, {"a", ""}); }), Contains("column 1"));
    CHECK_THAT(message_of<dfcouple::input_error>([&] {
                   CsvWriter(path, {"a", "b", "a"});
               }),
               Contains("'a' appears twice"));
    {
        CsvWriter w(path, {"sigma_v [kPa]", "a,b", "say \"hi\""});
        w.row(1, 2, 3);
        w.close();
    }
    CHECK(slurp(path) == "sigma_v [kPa],\"a,b\",\"say \"\"hi\"\"\"\n1,2,3\n");
}

TEST_CASE("CsvWriter: a missing folder is an io_error naming the path", "[io]") {
    const fs::path path = missing_folder_path("x.csv");
    const std::string msg = message_of<dfcouple::io_error>([&] { CsvWriter(path, {"a"}); });
    CHECK_THAT(msg, Contains("'" + path.string() + "'"));
    CHECK_THAT(msg, Contains("No such file or directory"));
}

TEST_CASE("CsvWriter: a full device is an io_error, with or without buffering", "[io]") {
    if (!have_dev_full()) {
        WARN("no /dev/full here; skipped");
        return;
    }
    // each_row flushes the header in the constructor, so the failure shows there.
    std::string msg = message_of<dfcouple::io_error>([] { CsvWriter("/dev/full", {"a"}); });
    CHECK_THAT(msg, Contains("'/dev/full'"));
    CHECK_THAT(msg, Contains("No space left on device"));

    // buffered: nothing reaches the device before close().
    CsvWriter w("/dev/full", {"a", "b"}, CsvWriter::Flush::buffered);
    w.row(1.0, 2.0);
    msg = message_of<dfcouple::io_error>([&] { w.close(); });
    CHECK_THAT(msg, Contains("'/dev/full'"));
    CHECK_THROWS_AS(w.row(1.0, 2.0), dfcouple::state_error);  // the failure closed it

    // The destructor must not throw even when it is the one that finds the
    // failure (it prints one warning line to stderr instead).
    CHECK_NOTHROW([] {
        CsvWriter lost("/dev/full", {"a"}, CsvWriter::Flush::buffered);
        lost.row(1.0);
    }());
}

TEST_CASE("CsvWriter moves", "[io]") {
    const fs::path path = out_dir("io") / "moved.csv";
    std::vector<CsvWriter> writers;
    writers.push_back(CsvWriter(path, {"a"}));
    writers.front().row(7.0);
    writers.front().close();
    CHECK(slurp(path) == "a\n7\n");
}

// ---------------------------------------------------------------- VTK

namespace {

std::vector<Vec2> line_of_points(std::size_t n) {
    std::vector<Vec2> p;
    for (std::size_t i = 0; i < n; ++i) p.emplace_back(static_cast<real>(i), 0.0);
    return p;
}

}  // namespace

TEST_CASE("VtpWriter writes particles with point fields and contacts with cell fields", "[io]") {
    const std::size_t n = 5;
    std::vector<Vec2> x, v;
    std::vector<real> radius;
    std::vector<std::int64_t> clump;
    for (std::size_t i = 0; i < n; ++i) {
        x.emplace_back(0.01 * static_cast<real>(i), 0.1);
        v.emplace_back(0.5, -0.25 * static_cast<real>(i));
        radius.push_back(0.001 * static_cast<real>(i + 1));
        clump.push_back(static_cast<std::int64_t>(i / 2));
    }
    const fs::path path = out_dir("io") / "particles.vtp";
    VtpWriter w(x);
    w.vertices().point_scalar("radius", radius).point_vector("velocity", v).point_int("clump", clump);
    CHECK(w.point_count() == n);
    CHECK(w.cell_count() == n);
    w.write(path);
    const std::string text = slurp(path);
    CHECK_THAT(text, Contains("NumberOfPoints=\"5\" NumberOfVerts=\"5\" NumberOfLines=\"0\""));
    CHECK_THAT(text, Contains("<DataArray type=\"Float64\" Name=\"radius\" NumberOfComponents=\"1\" format=\"ascii\">\n"
                              "0.001\n0.002\n0.003\n0.004\n0.005\n</DataArray>"));
    CHECK_THAT(text, Contains("Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n0.5 -0 0\n0.5 -0.25 0\n"));
    CHECK_THAT(text,
               Contains("type=\"Int64\" Name=\"clump\" NumberOfComponents=\"1\" format=\"ascii\">\n0\n0\n1\n1\n2\n"));
    CHECK_THAT(text, Contains("0.04 0.1 0\n"));  // z = 0
    CHECK(text.substr(text.size() - 11) == "</VTKFile>\n");

    const std::vector<VtpWriter::Line> pairs = {{0, 1}, {1, 2}, {3, 4}};
    const std::vector<real> force = {10.0, 20.0, 30.5};
    const fs::path cpath = out_dir("io") / "contacts.vtp";
    VtpWriter(x).lines(pairs).cell_scalar("force", force).write(cpath);
    const std::string ctext = slurp(cpath);
    CHECK_THAT(ctext, Contains("NumberOfVerts=\"0\" NumberOfLines=\"3\""));
    CHECK_THAT(ctext, Contains("Name=\"connectivity\" format=\"ascii\">\n0 1\n1 2\n3 4\n"));
    CHECK_THAT(ctext, Contains("Name=\"offsets\" format=\"ascii\">\n2 4 6\n"));
    CHECK_THAT(ctext, Contains("Name=\"force\" NumberOfComponents=\"1\" format=\"ascii\">\n10\n20\n30.5\n"));
}

TEST_CASE("VtuWriter writes a 3x2 quad grid with point vectors and cell fields", "[io]") {
    std::vector<Vec2> nodes;
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 4; ++i) nodes.emplace_back(0.5 * i, 0.25 * j);
    std::vector<VtuWriter::Quad> quads;
    for (std::size_t j = 0; j < 2; ++j)
        for (std::size_t i = 0; i < 3; ++i) {
            const std::size_t a = 4 * j + i;
            quads.push_back({a, a + 1, a + 5, a + 4});
        }
    std::vector<Vec2> u(nodes.size(), Vec2(1e-3, -2e-3));
    std::vector<real> sxx(quads.size(), -1.5e3);
    std::vector<SymTensor> stress(quads.size(), SymTensor{-1.0, -2.0, -3.0, 0.5});
    std::vector<std::int32_t> plastic = {0, 1, 0, 0, 1, 1};

    const fs::path path = out_dir("io") / "zones.vtu";
    VtuWriter w(nodes, quads);
    w.point_vector("displacement", u)
        .cell_scalar("sxx", sxx)
        .cell_tensor("stress", stress)
        .cell_int("plastic", plastic);
    w.write(path);
    const std::string text = slurp(path);
    CHECK_THAT(text, Contains("<Piece NumberOfPoints=\"12\" NumberOfCells=\"6\">"));
    CHECK_THAT(text, Contains("Name=\"connectivity\" format=\"ascii\">\n0 1 5 4\n1 2 6 5\n"));
    CHECK_THAT(text, Contains("Name=\"offsets\" format=\"ascii\">\n4 8 12 16 20 24\n"));
    CHECK_THAT(text, Contains("Name=\"types\" format=\"ascii\">\n9 9 9 9 9 9\n"));
    CHECK_THAT(text, Contains("NumberOfComponents=\"9\" format=\"ascii\">\n-1 0.5 0 0.5 -2 0 0 0 -3\n"));
    CHECK_THAT(text, Contains("type=\"Int32\" Name=\"plastic\" NumberOfComponents=\"1\" format=\"ascii\">\n0\n1\n0\n"));
    CHECK_THAT(text, Contains("0.001 -0.002 0\n"));
}

TEST_CASE("PvdWriter keeps a valid collection after every step", "[io]") {
    const fs::path dir = out_dir("io");
    const fs::path path = dir / "series.pvd";
    PvdWriter pvd(path);
    CHECK_THAT(slurp(path), Contains("<Collection>\n</Collection>"));  // valid (empty) before any step
    for (int s = 0; s < 2; ++s) {
        const std::string file = "series_" + std::to_string(s) + ".vtp";
        VtpWriter(line_of_points(3)).vertices().write(dir / file);
        pvd.add(0.25 * s, file);
        const std::string text = slurp(path);
        CHECK_THAT(text, Contains("<DataSet timestep=\"" + std::string(s == 0 ? "0" : "0.25") +
                                  "\" group=\"\" part=\"0\" file=\"" + file + "\"/>"));
        CHECK_FALSE(fs::exists(path.string() + ".tmp"));
    }
    CHECK(pvd.entries().size() == 2);
    pvd.add(0.5, "a&b \"quoted\".vtu", 1);
    CHECK_THAT(slurp(path), Contains("part=\"1\" file=\"a&amp;b &quot;quoted&quot;.vtu\"/>"));
    CHECK_THROWS_AS(pvd.add(std::nan(""), "x.vtp"), dfcouple::input_error);
    CHECK_THROWS_AS(pvd.add(1.0, ""), dfcouple::input_error);
    CHECK_THROWS_AS(pvd.add(1.0, "x.vtp", -1), dfcouple::input_error);
}

TEST_CASE("VTK writers: a missing folder is an io_error naming the path", "[io]") {
    const std::vector<Vec2> pts = line_of_points(4);
    const std::vector<VtuWriter::Quad> quad = {{0, 1, 2, 3}};
    for (const char* name : {"x.vtp", "x.vtu", "x.pvd"}) {
        const fs::path path = missing_folder_path(name);
        const std::string msg = message_of<dfcouple::io_error>([&] {
            const std::string ext = path.extension().string();
            if (ext == ".vtp") VtpWriter(pts).vertices().write(path);
            if (ext == ".vtu") VtuWriter(pts, quad).write(path);
            if (ext == ".pvd") PvdWriter{path};
        });
        CHECK_THAT(msg, Contains(path.string()));
        CHECK_THAT(msg, Contains("No such file or directory"));
    }
}

TEST_CASE("VTK writers: a full device is an io_error", "[io]") {
    if (!have_dev_full()) {
        WARN("no /dev/full here; skipped");
        return;
    }
    const std::vector<Vec2> pts = line_of_points(4);
    const std::vector<VtuWriter::Quad> quad = {{0, 1, 2, 3}};
    std::string msg = message_of<dfcouple::io_error>([&] { VtpWriter(pts).vertices().write("/dev/full"); });
    CHECK_THAT(msg, Contains("'/dev/full'"));
    CHECK_THAT(msg, Contains("No space left on device"));
    msg = message_of<dfcouple::io_error>([&] { VtuWriter(pts, quad).write("/dev/full"); });
    CHECK_THAT(msg, Contains("'/dev/full'"));
    // A device is written in place (no temporary beside it).
    msg = message_of<dfcouple::io_error>([] { PvdWriter{"/dev/full"}; });
    CHECK_THAT(msg, Contains("'/dev/full'"));
    CHECK(fs::is_character_file("/dev/full"));
    CHECK_FALSE(fs::exists("/dev/full.tmp"));
}

TEST_CASE("VTK writers: a field of the wrong length is an input_error naming it", "[io]") {
    const std::vector<Vec2> pts = line_of_points(4);
    const std::vector<real> three = {1, 2, 3};
    const std::vector<Vec2> three_v(3, Vec2(1, 2));

    std::string msg = message_of<dfcouple::input_error>([&] { VtpWriter(pts).point_scalar("radius", three); });
    CHECK_THAT(msg, Contains("point field 'radius' has 3 values, expected 4 (one per point)"));
    msg = message_of<dfcouple::input_error>([&] { VtpWriter(pts).point_vector("velocity", three_v); });
    CHECK_THAT(msg, Contains("'velocity' has 3 values, expected 4"));

    // Vertices and lines together: VTK's cell order is vertices first, and the message says so.
    const std::vector<VtpWriter::Line> pairs = {{0, 1}, {2, 3}};
    msg =
        message_of<dfcouple::input_error>([&] { VtpWriter(pts).vertices().lines(pairs).cell_scalar("force", three); });
    CHECK_THAT(msg, Contains("cell field 'force' has 3 values, expected 6 (one per cell: 4 vertices, then 2 lines)"));

    const std::vector<VtuWriter::Quad> quad = {{0, 1, 2, 3}};
    const std::vector<std::int32_t> flags = {1, 0};
    msg = message_of<dfcouple::input_error>([&] { VtuWriter(pts, quad).cell_int("plastic", flags); });
    CHECK_THAT(msg, Contains("cell field 'plastic' has 2 values, expected 1 (one per quad)"));
    msg = message_of<dfcouple::input_error>([&] { VtuWriter(pts, quad).point_scalar("p", three); });
    CHECK_THAT(msg, Contains("point field 'p' has 3 values, expected 4 (one per node)"));
}

TEST_CASE("VTK writers refuse bad geometry, names and call order", "[io]") {
    const std::vector<Vec2> pts = line_of_points(4);
    const std::vector<real> four = {1, 2, 3, 4};
    const std::vector<VtpWriter::Line> bad_line = {{0, 4}};
    CHECK_THAT(message_of<dfcouple::input_error>([&] { VtpWriter(pts).lines(bad_line); }),
               Contains("line 0 = (0, 4): point index 4 must be < 4"));
    const std::vector<VtuWriter::Quad> bad_quad = {{0, 1, 2, 7}};
    CHECK_THAT(message_of<dfcouple::input_error>([&] { VtuWriter(pts, bad_quad); }),
               Contains("quad 0 = (0, 1, 2, 7): node index 7 must be < 4"));
    CHECK_THAT(
        message_of<dfcouple::input_error>([&] { VtpWriter(pts).point_scalar("r", four).point_scalar("r", four); }),
        Contains("point field 'r' is given twice"));
    CHECK_THROWS_AS(VtpWriter(pts).point_scalar("", four), dfcouple::input_error);

    // Cells after a cell field would change the field's meaning.
    VtpWriter w(pts);
    w.vertices().cell_scalar("c", four);
    const std::vector<VtpWriter::Line> pairs = {{0, 1}};
    CHECK_THAT(message_of<dfcouple::state_error>([&] { w.lines(pairs); }), Contains("give the geometry first"));
    CHECK_NOTHROW(w.vertices());  // the same count again is harmless
}

TEST_CASE("VTK writers: nan and +inf are written, -inf is refused by name", "[io]") {
    const real inf = std::numeric_limits<real>::infinity();
    const std::vector<Vec2> pts = line_of_points(3);
    const std::vector<real> ok = {std::nan(""), -std::nan(""), inf};
    const fs::path path = out_dir("io") / "nonfinite.vtp";
    VtpWriter(pts).vertices().point_scalar("probe", ok).write(path);
    CHECK_THAT(slurp(path), Contains("Name=\"probe\" NumberOfComponents=\"1\" format=\"ascii\">\nnan\nnan\ninf\n"));

    const std::vector<real> bad = {1.0, -inf, 2.0};
    CHECK_THAT(message_of<dfcouple::input_error>([&] { VtpWriter(pts).point_scalar("probe", bad); }),
               Contains("point field 'probe' = -inf at tuple 1"));
    const std::vector<Vec2> bad_v = {Vec2(0, 0), Vec2(0, 0), Vec2(1, -inf)};
    CHECK_THAT(message_of<dfcouple::input_error>([&] { VtpWriter(pts).point_vector("velocity", bad_v); }),
               Contains("point field 'velocity' = -inf at tuple 2, component 1"));
    const std::vector<SymTensor> bad_t = {SymTensor{0, 0, -inf, 0}};
    const std::vector<VtuWriter::Quad> quad = {{0, 1, 2, 0}};
    CHECK_THAT(message_of<dfcouple::input_error>([&] { VtuWriter(pts, quad).cell_tensor("stress", bad_t); }),
               Contains("cell field 'stress' = -inf"));
    CHECK_THAT(message_of<dfcouple::input_error>([&] { VtpWriter{bad_v}; }), Contains("points = -inf at tuple 2"));

    // A refused field is not kept: the same name can be given again, correctly.
    VtpWriter w(pts);
    CHECK_THROWS_AS(w.point_scalar("probe", bad), dfcouple::input_error);
    CHECK_NOTHROW(w.point_scalar("probe", ok));
}

// ---------------------------------------------------------------- files for check_vtk.py

namespace vtkfiles {

// Each value is one IEEE operation on exact inputs, so Python computes the same doubles.
constexpr std::size_t n = 10;  // particles
constexpr std::size_t k = 6;   // contacts (i, i+1)

real d(std::size_t i) { return static_cast<real>(i); }

std::vector<Vec2> centres() {
    std::vector<Vec2> x;
    for (std::size_t i = 0; i < n; ++i) x.emplace_back(0.01 * d(i), 0.02 * d(i % 3));
    return x;
}
std::vector<real> radius() {
    std::vector<real> r;
    for (std::size_t i = 0; i < n; ++i) r.push_back(0.001 * d(i + 1));
    return r;
}

void write_all(const fs::path& dir) {
    const std::vector<Vec2> x = centres();
    const std::vector<real> r = radius();

    // particles.vtp: vertices; radius, velocity (0.1 i, -0.05 i), clump i/3 (Int64), probe (nan, inf, i/3).
    std::vector<Vec2> v;
    std::vector<std::int64_t> clump;
    std::vector<real> probe;
    for (std::size_t i = 0; i < n; ++i) {
        v.emplace_back(0.1 * d(i), -0.05 * d(i));
        clump.push_back(static_cast<std::int64_t>(i / 3));
        probe.push_back(i == 0 ? std::nan("") : i == 1 ? std::numeric_limits<real>::infinity() : (1.0 / 3.0) * d(i));
    }
    VtpWriter(x)
        .vertices()
        .point_scalar("radius", r)
        .point_vector("velocity", v)
        .point_int("clump", clump)
        .point_scalar("probe", probe)
        .write(dir / "particles.vtp");

    // contacts.vtp: lines (c, c+1); force 0.3 (c+1), kind c % 2 (Int32).
    std::vector<VtpWriter::Line> pairs;
    std::vector<real> force;
    std::vector<std::int32_t> kind;
    for (std::size_t c = 0; c < k; ++c) {
        pairs.push_back({c, c + 1});
        force.push_back(0.3 * d(c + 1));
        kind.push_back(static_cast<std::int32_t>(c % 2));
    }
    VtpWriter(x).lines(pairs).cell_scalar("force", force).cell_int("kind", kind).write(dir / "contacts.vtp");

    // mixed.vtp: 3 points, 3 vertices then 2 lines; tag 0.5 c over the 5 cells.
    const std::vector<Vec2> three = line_of_points(3);
    const std::vector<VtpWriter::Line> two = {{0, 1}, {1, 2}};
    const std::vector<real> tag = {0.0, 0.5, 1.0, 1.5, 2.0};
    VtpWriter(three).vertices().lines(two).cell_scalar("tag", tag).write(dir / "mixed.vtp");

    // zones.vtu: 4x3 nodes (0.5 i, 0.25 j), node 4 j + i; quads (a, a+1, a+5, a+4), a = 4 j + i;
    // displacement (1e-4 n, -2e-4 n); sxx -0.1 (c+1); stress xx, yy, zz, xy = -0.1, -0.2, -0.15, 0.01 times (c+1);
    // plastic c % 2 (Int32).
    std::vector<Vec2> nodes, u;
    for (std::size_t j = 0; j < 3; ++j)
        for (std::size_t i = 0; i < 4; ++i) nodes.emplace_back(0.5 * d(i), 0.25 * d(j));
    for (std::size_t m = 0; m < nodes.size(); ++m) u.emplace_back(1e-4 * d(m), -2e-4 * d(m));
    std::vector<VtuWriter::Quad> quads;
    std::vector<real> sxx;
    std::vector<SymTensor> stress;
    std::vector<std::int32_t> plastic;
    for (std::size_t j = 0; j < 2; ++j)
        for (std::size_t i = 0; i < 3; ++i) {
            const std::size_t a = 4 * j + i, c = quads.size();
            quads.push_back({a, a + 1, a + 5, a + 4});
            sxx.push_back(-0.1 * d(c + 1));
            stress.push_back({-0.1 * d(c + 1), -0.2 * d(c + 1), -0.15 * d(c + 1), 0.01 * d(c + 1)});
            plastic.push_back(static_cast<std::int32_t>(c % 2));
        }
    VtuWriter(nodes, quads)
        .point_vector("displacement", u)
        .cell_scalar("sxx", sxx)
        .cell_tensor("stress", stress)
        .cell_int("plastic", plastic)
        .write(dir / "zones.vtu");

    // series.pvd: steps s = 0, 1 at t = 0.5 s, files series_<s>.vtp (the particles, radius, step s as Int32).
    PvdWriter pvd(dir / "series.pvd");
    for (std::size_t s = 0; s < 2; ++s) {
        const std::string file = "series_" + std::to_string(s) + ".vtp";
        const std::vector<std::int32_t> step(n, static_cast<std::int32_t>(s));
        VtpWriter(x).vertices().point_scalar("radius", r).point_int("step", step).write(dir / file);
        pvd.add(0.5 * d(s), file);
    }

    // empty.vtp / empty.vtu: no points, no cells (a step with no contacts must still open).
    VtpWriter({}).vertices().point_scalar("radius", {}).write(dir / "empty.vtp");
    VtuWriter({}, {}).cell_scalar("sxx", {}).write(dir / "empty.vtu");
}

}  // namespace vtkfiles

TEST_CASE("write the VTK files that tests/check_vtk.py reads back", "[io][vtkfiles]") {
    const fs::path dir = out_dir("vtk");
    for (const char* f : {"particles.vtp", "contacts.vtp", "mixed.vtp", "zones.vtu", "series.pvd", "series_0.vtp",
                          "series_1.vtp", "empty.vtp", "empty.vtu"})
        fs::remove(dir / f);  // stale files must not hide a failure here
    REQUIRE_NOTHROW(vtkfiles::write_all(dir));
    CHECK(fs::file_size(dir / "particles.vtp") > 0);
}

#pragma once
// Reading and writing LAMMPS data files of 2D disc packings (atom_style sphere), the
// format of the peers' packings (../shared/peers/data):
//
//   <title line>
//   N atoms
//   T atom types
//   xlo xhi / ylo yhi / zlo zhi      box bounds
//   Atoms # sphere                   rows: id type diameter density x y z ix iy iz
//   Velocities                       rows: id vx vy vz wx wy wz
//
// Only these parts are understood; any other header keyword or section (tilted boxes,
// Masses, bonds, ...) is an input_error naming the file and line, never skipped. The
// density column is kept as read: LAMMPS's 2D runs reset it (set density/disc), so a
// scene computes its own masses from the radii. Numbers are written with the shortest
// text that reads back to the same double, so write -> read is exact.
#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <unordered_map>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::dem {

/// One disc of a data file.
struct LammpsDisc {
    std::int64_t id = 0;
    int type = 1;
    real radius = 0;   ///< half the file's diameter (m)
    real density = 0;  ///< the file's density column, as written (LAMMPS units)
    Vec2 x = Vec2::Zero();
    real z = 0;
    std::array<int, 3> image{0, 0, 0};
    Vec2 v = Vec2::Zero();  ///< from the Velocities section; zero without it
    real vz = 0, wx = 0, wy = 0;
    real omega = 0;  ///< wz (rad/s)
};

/// A whole data file: box, atom types and discs in file order.
struct LammpsData {
    std::string title = "dfcouple LAMMPS data file";
    Vec2 lo = Vec2::Zero(), hi = Vec2::Zero();
    real zlo = -0.5, zhi = 0.5;
    int atom_types = 1;
    bool has_velocities = false;
    std::vector<LammpsDisc> discs;
};

namespace detail::lammps {

inline std::string_view trim(std::string_view s) {
    const auto b = s.find_first_not_of(" \t\r");
    if (b == std::string_view::npos) return {};
    const auto e = s.find_last_not_of(" \t\r");
    return s.substr(b, e - b + 1);
}

inline std::string_view strip_comment(std::string_view s) {
    const auto h = s.find('#');
    return trim(h == std::string_view::npos ? s : s.substr(0, h));
}

inline std::vector<std::string_view> split(std::string_view s) {
    std::vector<std::string_view> out;
    std::size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
        const std::size_t b = i;
        while (i < s.size() && s[i] != ' ' && s[i] != '\t') ++i;
        if (i > b) out.push_back(s.substr(b, i - b));
    }
    return out;
}

/// The parse context that every error message names.
struct Where {
    const std::filesystem::path& path;
    std::size_t line;
    [[noreturn]] void fail(std::string_view what) const {
        throw input_error(fmt::format("dfcouple: LAMMPS data file {}, line {}: {}", path.string(), line, what));
    }
};

template <class T>
T number(const Where& w, std::string_view token, std::string_view field) {
    T v{};
    const char* end = token.data() + token.size();
    std::from_chars_result r{};
    if constexpr (std::is_floating_point_v<T>)
        r = std::from_chars(token.data(), end, v, std::chars_format::general);
    else
        r = std::from_chars(token.data(), end, v);
    if (r.ec != std::errc() || r.ptr != end)
        w.fail(fmt::format("field '{}' = '{}' is not a valid {}", field, token,
                           std::is_floating_point_v<T> ? "number" : "integer"));
    if constexpr (std::is_floating_point_v<T>) {
        if (!std::isfinite(v)) w.fail(fmt::format("field '{}' = '{}' must be finite", field, token));
    }
    return v;
}

}  // namespace detail::lammps

/// Reads a LAMMPS data file of atom_style sphere (2D discs). Throws io_error when the
/// file cannot be opened and input_error naming the file, line and field on bad content
/// (unknown sections, wrong column counts, a count that does not match the header, a
/// non-positive diameter, velocities of unknown or repeated ids).
[[nodiscard]] inline LammpsData read_lammps_data(const std::filesystem::path& path) {
    using namespace detail::lammps;
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw io_error(fmt::format("dfcouple: LAMMPS data file {} is a directory, not a file", path.string()));
    errno = 0;
    std::ifstream in(path);
    if (!in)
        throw io_error(fmt::format("dfcouple: cannot open LAMMPS data file {} for reading: {}", path.string(),
                                   errno_reason(errno)));
    LammpsData d;
    std::string raw;
    std::size_t line = 0;
    std::int64_t declared = -1;
    bool have_x = false, have_y = false;
    enum class Section { header, atoms, velocities } sec = Section::header;
    std::unordered_map<std::int64_t, std::size_t> by_id;
    std::vector<char> vel_seen;
    std::size_t vel_rows = 0;
    if (!std::getline(in, raw)) throw input_error(fmt::format("dfcouple: LAMMPS data file {} is empty", path.string()));
    ++line;
    d.title = std::string(trim(raw));
    while (std::getline(in, raw)) {
        ++line;
        const Where w{path, line};
        const std::string_view s = strip_comment(raw);
        if (s.empty()) continue;
        const auto tok = split(s);
        // a section keyword line
        if (tok.size() == 1 && (tok[0] == "Atoms" || tok[0] == "Velocities")) {
            if (declared < 0) w.fail("section before the 'atoms' count of the header");
            if (tok[0] == "Atoms") {
                const std::string_view full = trim(raw);
                const auto h = full.find('#');
                if (h != std::string_view::npos && trim(full.substr(h + 1)) != "sphere")
                    w.fail(fmt::format("Atoms section of style '{}': only 'sphere' is supported",
                                       trim(full.substr(h + 1))));
                if (!d.discs.empty()) w.fail("a second Atoms section");
                sec = Section::atoms;
                // an Atoms row takes at least 14 bytes ("1 1 1 1 0 0 0\n"): a count the file
                // cannot hold is refused before anything is reserved for it
                const auto bytes = std::filesystem::file_size(path, ec);
                if (!ec && static_cast<std::uint64_t>(declared) > bytes / 14)
                    w.fail(fmt::format("field 'atoms' = {} cannot fit in the file's {} bytes (an Atoms row takes "
                                       "at least 14)",
                                       declared, bytes));
                d.discs.reserve(static_cast<std::size_t>(declared));
            } else {
                if (d.discs.empty() && declared > 0) w.fail("Velocities section before the Atoms section");
                if (d.has_velocities) w.fail("a second Velocities section");
                d.has_velocities = true;
                vel_seen.assign(d.discs.size(), 0);
                sec = Section::velocities;
            }
            continue;
        }
        switch (sec) {
            case Section::header: {
                if (tok.size() == 2 && tok[1] == "atoms") {
                    declared = number<std::int64_t>(w, tok[0], "atoms");
                    if (declared < 0) w.fail(fmt::format("field 'atoms' = {} must be >= 0", declared));
                } else if (tok.size() == 3 && tok[1] == "atom" && tok[2] == "types") {
                    d.atom_types = number<int>(w, tok[0], "atom types");
                    if (d.atom_types < 1) w.fail(fmt::format("field 'atom types' = {} must be >= 1", d.atom_types));
                } else if (tok.size() == 4 && tok[2] == "xlo" && tok[3] == "xhi") {
                    d.lo.x() = number<real>(w, tok[0], "xlo");
                    d.hi.x() = number<real>(w, tok[1], "xhi");
                    have_x = true;
                } else if (tok.size() == 4 && tok[2] == "ylo" && tok[3] == "yhi") {
                    d.lo.y() = number<real>(w, tok[0], "ylo");
                    d.hi.y() = number<real>(w, tok[1], "yhi");
                    have_y = true;
                } else if (tok.size() == 4 && tok[2] == "zlo" && tok[3] == "zhi") {
                    d.zlo = number<real>(w, tok[0], "zlo");
                    d.zhi = number<real>(w, tok[1], "zhi");
                } else {
                    w.fail(fmt::format("unsupported header or section line '{}' (understood: atoms, atom types, "
                                       "xlo xhi, ylo yhi, zlo zhi, Atoms # sphere, Velocities)",
                                       s));
                }
                break;
            }
            case Section::atoms: {
                if (tok.size() != 7 && tok.size() != 10)
                    w.fail(fmt::format("Atoms row has {} fields; atom_style sphere has 7 (id type diameter density "
                                       "x y z) or 10 (with ix iy iz)",
                                       tok.size()));
                if (static_cast<std::int64_t>(d.discs.size()) >= declared)
                    w.fail(fmt::format("more Atoms rows than the {} atoms of the header", declared));
                LammpsDisc a;
                a.id = number<std::int64_t>(w, tok[0], "id");
                a.type = number<int>(w, tok[1], "type");
                if (a.type < 1 || a.type > d.atom_types)
                    w.fail(fmt::format("field 'type' = {} must lie in [1, {}]", a.type, d.atom_types));
                const real dia = number<real>(w, tok[2], "diameter");
                if (!(dia > 0)) w.fail(fmt::format("field 'diameter' = {} must be > 0 (a disc)", dia));
                a.radius = 0.5 * dia;
                a.density = number<real>(w, tok[3], "density");
                a.x = Vec2(number<real>(w, tok[4], "x"), number<real>(w, tok[5], "y"));
                a.z = number<real>(w, tok[6], "z");
                if (tok.size() == 10)
                    for (int k = 0; k < 3; ++k)
                        a.image[static_cast<std::size_t>(k)] =
                            number<int>(w, tok[static_cast<std::size_t>(7 + k)], k == 0 ? "ix" : (k == 1 ? "iy" : "iz"));
                if (!by_id.emplace(a.id, d.discs.size()).second) w.fail(fmt::format("atom id {} appears twice", a.id));
                d.discs.push_back(a);
                break;
            }
            case Section::velocities: {
                if (tok.size() != 7)
                    w.fail(fmt::format("Velocities row has {} fields; expected 7 (id vx vy vz wx wy wz)", tok.size()));
                const auto id = number<std::int64_t>(w, tok[0], "id");
                const auto it = by_id.find(id);
                if (it == by_id.end()) w.fail(fmt::format("velocity of atom id {} that has no Atoms row", id));
                if (vel_seen[it->second]) w.fail(fmt::format("velocity of atom id {} given twice", id));
                vel_seen[it->second] = 1;
                LammpsDisc& a = d.discs[it->second];
                a.v = Vec2(number<real>(w, tok[1], "vx"), number<real>(w, tok[2], "vy"));
                a.vz = number<real>(w, tok[3], "vz");
                a.wx = number<real>(w, tok[4], "wx");
                a.wy = number<real>(w, tok[5], "wy");
                a.omega = number<real>(w, tok[6], "wz");
                ++vel_rows;
                break;
            }
        }
    }
    if (in.bad()) throw io_error(fmt::format("dfcouple: read error in LAMMPS data file {}", path.string()));
    const Where end{path, line};
    if (declared < 0) end.fail("no 'atoms' count in the header");
    if (!have_x || !have_y) end.fail("the header lacks the 'xlo xhi' or 'ylo yhi' box bounds");
    if (static_cast<std::int64_t>(d.discs.size()) != declared)
        end.fail(fmt::format("{} Atoms rows, but the header declares {} atoms", d.discs.size(), declared));
    if (d.has_velocities && vel_rows != d.discs.size())
        end.fail(fmt::format("{} Velocities rows for {} atoms", vel_rows, d.discs.size()));
    return d;
}

/// Writes `d` as a LAMMPS data file (atom_style sphere, with a Velocities section),
/// numbers in their shortest round-trip form. Throws io_error naming the path.
inline void write_lammps_data(const std::filesystem::path& path, const LammpsData& d) {
    errno = 0;
    std::FILE* f = std::fopen(path.string().c_str(), "w");
    if (!f)
        throw io_error(fmt::format("dfcouple: cannot open LAMMPS data file {} for writing: {}", path.string(),
                                   errno_reason(errno)));
    std::string out;
    out.reserve(160 * (d.discs.size() + 8));
    auto it = std::back_inserter(out);
    fmt::format_to(it, "{}\n\n{} atoms\n{} atom types\n\n", d.title, d.discs.size(), d.atom_types);
    fmt::format_to(it, "{} {} xlo xhi\n{} {} ylo yhi\n{} {} zlo zhi\n\nAtoms # sphere\n\n", d.lo.x(), d.hi.x(), d.lo.y(), d.hi.y(),
        d.zlo, d.zhi);
    for (const LammpsDisc& a : d.discs)
        fmt::format_to(it, "{} {} {} {} {} {} {} {} {} {}\n", a.id, a.type, 2 * a.radius, a.density, a.x.x(), a.x.y(), a.z,
            a.image[0], a.image[1], a.image[2]);
    fmt::format_to(it, "\nVelocities\n\n");
    for (const LammpsDisc& a : d.discs)
        fmt::format_to(it, "{} {} {} {} {} {} {}\n", a.id, a.v.x(), a.v.y(), a.vz, a.wx, a.wy, a.omega);
    errno = 0;
    const bool ok = std::fwrite(out.data(), 1, out.size(), f) == out.size() && std::fflush(f) == 0;
    int err = errno;
    const bool closed = std::fclose(f) == 0;
    if (err == 0) err = errno;
    if (!closed || !ok)
        throw io_error(fmt::format("dfcouple: write error on LAMMPS data file {}: {}", path.string(), errno_reason(err)));
}

}  // namespace dfcouple::dem

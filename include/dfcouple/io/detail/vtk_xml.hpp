#pragma once
// Serialisation shared by the VTK XML writers: the file envelope, DataArrays
// (ASCII, one tuple per line) and the PointData/CellData sections. ASCII keeps
// the files readable and diffable; values are written to round-trip exactly.
#include <cstddef>
#include <span>
#include <string>
#include <string_view>

#include "dfcouple/core/types.hpp"
#include "dfcouple/io/detail/out_file.hpp"
#include "dfcouple/io/detail/vtk_fields.hpp"

namespace dfcouple::io::detail {

/// Text safe inside a double-quoted XML attribute.
[[nodiscard]] inline std::string xml_escape(std::string_view s) {
    std::string out;
    out.reserve(s.size());
    for (const char c : s) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            case '\'': out += "&apos;"; break;
            default: out += c;
        }
    }
    return out;
}

/// `<?xml ...?><VTKFile type=...>`; version 1.0 with 64-bit headers (VTK >= 6 reads it).
inline void begin_vtk_file(OutFile& f, std::string_view type) {
    f.print(
        "<?xml version=\"1.0\"?>\n"
        "<VTKFile type=\"{}\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
        "<{}>\n",
        type, type);
}

inline void end_vtk_file(OutFile& f, std::string_view type) { f.print("</Piece>\n</{}>\n</VTKFile>\n", type); }

inline void write_field(OutFile& f, const Field& field) {
    f.print("<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"ascii\">\n",
            vtk_type_name(field.type), xml_escape(field.name), field.components);
    const auto nc = static_cast<std::size_t>(field.components);
    const std::size_t n = field.type == VtkType::float64 ? field.reals.size() : field.ints.size();
    for (std::size_t i = 0; i < n; ++i) {
        if (field.type == VtkType::float64)
            f.real(field.reals[i]);
        else
            f.print("{}", field.ints[i]);
        f.write((i + 1) % nc == 0 ? "\n" : " ");
    }
    f.write("</DataArray>\n");
}

/// `<PointData>` or `<CellData>` with every field in the order it was added.
inline void write_attributes(OutFile& f, std::string_view tag, const FieldList& list) {
    f.print("<{}>\n", tag);
    for (const Field& field : list.fields()) write_field(f, field);
    f.print("</{}>\n", tag);
}

/// `<Points>`: 2D positions with z = 0.
inline void write_points(OutFile& f, std::span<const Vec2> points) {
    f.write("<Points>\n<DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for (const Vec2& p : points) {
        f.real(p.x());
        f.write(" ");
        f.real(p.y());
        f.write(" 0\n");
    }
    f.write("</DataArray>\n</Points>\n");
}

/// An Int64 index array of `n` values, value(i) for i in [0, n), `per_line` to a line.
template <class Value>
void write_index_array(OutFile& f, std::string_view name, std::size_t n, std::size_t per_line, Value value) {
    f.print("<DataArray type=\"Int64\" Name=\"{}\" format=\"ascii\">\n", name);
    for (std::size_t i = 0; i < n; ++i) {
        f.print("{}", value(i));
        f.write((i + 1) % per_line == 0 || i + 1 == n ? "\n" : " ");
    }
    f.write("</DataArray>\n");
}

/// Cells of `size` nodes each (vertices 1, lines 2, quads 4): connectivity
/// node(c, k) and the end offsets that VTK's XML format wants.
template <class Node>
void write_cell_arrays(OutFile& f, std::size_t cells, std::size_t size, Node node) {
    write_index_array(f, "connectivity", cells * size, size, [&](std::size_t i) { return node(i / size, i % size); });
    write_index_array(f, "offsets", cells, 8, [&](std::size_t c) { return (c + 1) * size; });
}

/// Throws input_error for a coordinate that cannot be written (-inf; see check_writable).
inline void check_points(std::span<const Vec2> points) {
    for (std::size_t i = 0; i < points.size(); ++i) {
        check_writable("points", i, 0, points[i].x());
        check_writable("points", i, 1, points[i].y());
    }
}

}  // namespace dfcouple::io::detail

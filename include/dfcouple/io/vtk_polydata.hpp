#pragma once
// VTK PolyData (.vtp) for particles and contact networks.
//
//   io::VtpWriter w(centres);               // points, 2D, written with z = 0
//   w.vertices();                           // one vertex cell per point, so ParaView draws them
//   w.point_scalar("radius", radii).point_vector("velocity", v).point_int("clump", ids);
//   w.write("out/particles_0001.vtp");
//
//   io::VtpWriter c(centres);               // a force chain: lines between particle centres
//   c.lines(pairs).cell_scalar("force", magnitudes).write("out/contacts_0001.vtp");
//
// Cells are counted as VTK orders them: vertex cells first, then lines, so a
// cell field has one value per vertex cell followed by one per line. Keep
// particles and contacts in two files and each cell field has the plain
// length you expect. Give the cells before any cell field.
#include <array>
#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/io/detail/out_file.hpp"
#include "dfcouple/io/detail/vtk_fields.hpp"
#include "dfcouple/io/detail/vtk_xml.hpp"

namespace dfcouple::io {

class VtpWriter : public detail::AttributeBuilder<VtpWriter> {
public:
    using Line = std::array<std::size_t, 2>;

    /// The points (copied). Point fields have one value per point.
    explicit VtpWriter(std::span<const Vec2> points) : points_(points.begin(), points.end()) {
        detail::check_points(points);
        point_.set_count(points_.size(), "one per point", "VtpWriter");
        set_cells(false, 0, "VtpWriter");
    }

    /// One vertex cell per point (VTK_VERTEX).
    VtpWriter& vertices() {
        set_cells(true, lines_.size(), "vertices");
        vertices_ = true;
        return *this;
    }

    /// Line cells (VTK_LINE) between point indices, e.g. the two particles of a contact; replaces earlier lines.
    VtpWriter& lines(std::span<const Line> lines) {
        for (std::size_t k = 0; k < lines.size(); ++k)
            for (const std::size_t p : lines[k])
                if (p >= points_.size())
                    throw input_error(
                        fmt::format("dfcouple: line {} = ({}, {}): point index {} must be < {} (the point count)", k,
                                    lines[k][0], lines[k][1], p, points_.size()));
        set_cells(vertices_, lines.size(), "lines");
        lines_.assign(lines.begin(), lines.end());
        return *this;
    }

    /// Writes the file (ASCII VTK XML); io_error naming the path on any failure.
    void write(const std::filesystem::path& path) const {
        detail::OutFile f(path);
        detail::begin_vtk_file(f, "PolyData");
        f.print(
            "<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" "
            "NumberOfPolys=\"0\">\n",
            points_.size(), vertex_count(), lines_.size());
        detail::write_attributes(f, "PointData", point_);
        detail::write_attributes(f, "CellData", cell_);
        detail::write_points(f, points_);
        if (vertices_) {
            f.write("<Verts>\n");
            detail::write_cell_arrays(f, points_.size(), 1, [](std::size_t c, std::size_t) { return c; });
            f.write("</Verts>\n");
        }
        if (!lines_.empty()) {
            f.write("<Lines>\n");
            detail::write_cell_arrays(f, lines_.size(), 2, [&](std::size_t c, std::size_t k) { return lines_[c][k]; });
            f.write("</Lines>\n");
        }
        detail::end_vtk_file(f, "PolyData");
        f.close();
    }

private:
    [[nodiscard]] std::size_t vertex_count() const noexcept { return vertices_ ? points_.size() : 0; }

    // Sets the cell count before the caller commits its change, so a refused call changes nothing.
    void set_cells(bool vertices, std::size_t lines, const char* caller) {
        const std::size_t verts = vertices ? points_.size() : 0;
        const std::string meaning = verts > 0 && lines > 0
                                        ? fmt::format("one per cell: {} vertices, then {} lines", verts, lines)
                                    : vertices  ? "one per vertex cell"
                                    : lines > 0 ? "one per line"
                                                : "no cells given yet";
        cell_.set_count(verts + lines, meaning, caller);
    }

    std::vector<Vec2> points_;
    bool vertices_ = false;
    std::vector<Line> lines_;
};

}  // namespace dfcouple::io

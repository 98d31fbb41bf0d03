#pragma once
// VTK UnstructuredGrid (.vtu) for continuum zones: quadrilateral cells over nodes.
//
//   io::VtuWriter w(node_positions, zones);     // zones: 4 node indices each, counter-clockwise
//   w.point_vector("displacement", u).point_vector("velocity", v);
//   w.cell_tensor("stress", sigma).cell_int("plastic", flags);
//   w.write("out/zones_0001.vtu");
//
// Node order within a zone is VTK_QUAD's (corners in turn around the quad);
// 2D points and vectors are written with z = 0. Stress keeps the library's
// sign (tension positive).
#include <array>
#include <cstddef>
#include <filesystem>
#include <span>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/io/detail/out_file.hpp"
#include "dfcouple/io/detail/vtk_fields.hpp"
#include "dfcouple/io/detail/vtk_xml.hpp"

namespace dfcouple::io {

class VtuWriter : public detail::AttributeBuilder<VtuWriter> {
public:
    using Quad = std::array<std::size_t, 4>;
    static constexpr int vtk_quad = 9;  // VTK_QUAD

    /// Nodes and quads (copied). Point fields: one value per node; cell fields: one per quad.
    VtuWriter(std::span<const Vec2> points, std::span<const Quad> quads)
        : points_(points.begin(), points.end()), quads_(quads.begin(), quads.end()) {
        detail::check_points(points);
        for (std::size_t c = 0; c < quads.size(); ++c)
            for (const std::size_t n : quads[c])
                if (n >= points.size())
                    throw input_error(
                        fmt::format("dfcouple: quad {} = ({}, {}, {}, {}): node index {} must be < {} (the node count)",
                                    c, quads[c][0], quads[c][1], quads[c][2], quads[c][3], n, points.size()));
        point_.set_count(points_.size(), "one per node", "VtuWriter");
        cell_.set_count(quads_.size(), "one per quad", "VtuWriter");
    }

    /// Writes the file (ASCII VTK XML); io_error naming the path on any failure.
    void write(const std::filesystem::path& path) const {
        detail::OutFile f(path);
        detail::begin_vtk_file(f, "UnstructuredGrid");
        f.print("<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", points_.size(), quads_.size());
        detail::write_attributes(f, "PointData", point_);
        detail::write_attributes(f, "CellData", cell_);
        detail::write_points(f, points_);
        f.write("<Cells>\n");
        detail::write_cell_arrays(f, quads_.size(), 4, [&](std::size_t c, std::size_t k) { return quads_[c][k]; });
        f.write("<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
        for (std::size_t c = 0; c < quads_.size(); ++c)
            f.print("{}{}", vtk_quad, (c + 1) % 16 == 0 || c + 1 == quads_.size() ? '\n' : ' ');
        f.write("</DataArray>\n</Cells>\n");
        detail::end_vtk_file(f, "UnstructuredGrid");
        f.close();
    }

private:
    std::vector<Vec2> points_;
    std::vector<Quad> quads_;
};

}  // namespace dfcouple::io

#pragma once
// VTK PolyData output of a dem::Domain (io/vtk_polydata.hpp), for ParaView:
//
//   dem::write_particles_vtp(domain, "out/particles_0010.vtp");
//   dem::write_contacts_vtp(domain, "out/contacts_0010.vtp");
//
// Particles: one point per pebble (a disc is one pebble; a clump shows all its
// pebbles) with vertex cells and the point fields
//   radius (m), velocity (m/s, of the material point at the pebble centre),
//   spin (rad/s, the body's), body (the body index: pebbles of one clump share it).
// In ParaView, "Glyph" with a sphere source scaled by `radius` draws the discs.
// Contact network: the pebble centres as points, then one point per wall contact
// (its contact point on the wall); one line per contact of for_each_contact() (pebble
// pairs and bonds between the two centres, wall contacts from the centre to the
// contact point) with the cell fields
//   force (|F^[C]|, N), normal_force (N, > 0 in compression), shear_force (N),
//   kind (0 pebble-pebble, 1 pebble-wall), bonded (1 for an intact bond).
// The forces are those of the last force pass (write right after compute_forces()
// for an exact snapshot; see Domain::for_each_contact).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "dfcouple/core/types.hpp"
#include "dfcouple/dem/bodies.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/io/vtk_polydata.hpp"

namespace dfcouple::dem {

/// What a write_*_vtp call wrote.
struct VtpCounts {
    std::size_t points = 0, cells = 0;
};

template <class Domain>
VtpCounts write_particles_vtp(const Domain& d, const std::filesystem::path& path) {
    const std::span<const Vec2> x = d.pebble_positions();
    const BodyArrays& b = d.bodies();
    const std::size_t n = x.size();
    std::vector<real> spin(n);
    std::vector<Vec2> vel(n);
    std::vector<std::int64_t> body(n);
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t k = d.pebble_body(i);
        spin[i] = b.omega[k];
        vel[i] = b.v[k] + cross(b.omega[k], Vec2(x[i] - b.x[k]));
        body[i] = static_cast<std::int64_t>(k);
    }
    io::VtpWriter w(x);
    w.vertices();
    w.point_scalar("radius", d.pebble_radii()).point_vector("velocity", vel).point_scalar("spin", spin).point_int("body", body);
    w.write(path);
    return {n, n};
}

template <class Domain>
VtpCounts write_contacts_vtp(const Domain& d, const std::filesystem::path& path) {
    const std::span<const Vec2> x = d.pebble_positions();
    std::vector<Vec2> points(x.begin(), x.end());
    std::vector<io::VtpWriter::Line> lines;
    std::vector<real> force, fn, fs;
    std::vector<std::int32_t> kind, bonded;
    d.for_each_contact([&](const ContactInfo& c) {
        std::size_t other = c.side2;
        if (c.kind == ContactKind::pebble_wall) {
            other = points.size();
            points.push_back(c.point);
        }
        lines.push_back({c.pebble1, other});
        force.push_back(c.force.norm());
        fn.push_back(c.normal_force);
        fs.push_back(c.shear_force);
        kind.push_back(c.kind == ContactKind::pebble_wall ? 1 : 0);
        bonded.push_back(c.bonded ? 1 : 0);
    });
    io::VtpWriter w(points);
    w.lines(lines);
    w.cell_scalar("force", force)
        .cell_scalar("normal_force", fn)
        .cell_scalar("shear_force", fs)
        .cell_int("kind", kind)
        .cell_int("bonded", bonded);
    w.write(path);
    return {points.size(), lines.size()};
}

}  // namespace dfcouple::dem

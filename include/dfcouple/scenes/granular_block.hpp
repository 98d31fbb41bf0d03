#pragma once
// The granular block on an elastic layer: a rectangle of equal discs in a hexagonal
// packing (scenes::hex_pack) held together by contact bonds, standing on the layer of
// scenes/block_on_layer.hpp; and the measured contact pressure under it, edge by edge,
// for an FDM-only twin that carries it as tractions. Shared by
// tests/test_granular_block.cpp and bench/coupled_block.cpp.
//
//   scenes::GranularBlockSpec spec{.x0 = 0.8, .width = 0.4, .height = 0.1, .radius = 0.01};
//   const scenes::GranularBlock blk = scenes::add_granular_block(scene.dem(), spec);
//   ... run to equilibrium ...
//   auto loads = scenes::edge_loads(scene.dem(), scene.soil(), scene.interface(), scene.couplings()[0]);
//   // twin: a layer mesh with one edge group per top edge (layer_mesh_with_top_edges),
//   // soil.add_traction(top_edge_group(k), loads[k].traction) for each loaded edge
//
// The block: discs of radius r in the box [x0, x0 + width] x [base, base + height]
// (hex_pack: rows r sqrt(3) apart, the bottom row's discs touching y = base), every
// touching pair of the block's discs bonded (dem::Domain::bond_touching, gap 1e-9 r:
// hex_pack's neighbours touch to round-off). The bonds hold in tension and shear; the
// caller picks strengths it can check are never reached (broken_bond_count()).
//
// The measured contact pressure of an edge: the resultant of the wall contact forces
// on its wall (the slice factor applied, as the interface does) over the edge's
// reference length, a vector traction (normal and shear). fdm add_traction shares a
// uniform traction half and half on the edge's nodes: the twin carries each edge's
// measured resultant, not its position along the edge.
// It owns the block's geometry and bonding and the edge-load reading; it touches the
// domains only through their public API.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/dem/bond_list.hpp"
#include "dfcouple/fdm/mesh.hpp"
#include "dfcouple/scenes/block_on_layer.hpp"
#include "dfcouple/scenes/edge_walls.hpp"

namespace dfcouple::scenes {

struct GranularBlockSpec {
    real x0 = 0;          ///< left side of the block's box (m)
    real width = 0.4;     ///< B (m), >= 2 r
    real height = 0.1;    ///< height of the box (m), >= 2 r; the rows that fit
    real base = 0;        ///< y of the box's bottom (m): the bottom row touches it
    real radius = 0.01;   ///< r (m)
    real density = 2650;  ///< disc density (kg/m^3)
    dem::BondParams bond{.normal_strength = 1e9, .shear_strength = 1e9};

    void validate() const {
        require_finite("GranularBlockSpec.x0", x0);
        require_finite("GranularBlockSpec.base", base);
        require_positive("GranularBlockSpec.radius", radius);
        require_positive("GranularBlockSpec.density", density);
        if (!(width >= 2 * radius)) fail_input("GranularBlockSpec.width", width, fmt::format("must be >= 2 r = {}", 2 * radius));
        if (!(height >= 2 * radius))
            fail_input("GranularBlockSpec.height", height, fmt::format("must be >= 2 r = {}", 2 * radius));
        require_positive("GranularBlockSpec.bond.normal_strength", bond.normal_strength);
        require_positive("GranularBlockSpec.bond.shear_strength", bond.shear_strength);
        require_non_negative("GranularBlockSpec.bond.kn", bond.kn);
        require_non_negative("GranularBlockSpec.bond.ks", bond.ks);
    }
};

/// What add_granular_block made: bodies [first_body, first_body + discs).
struct GranularBlock {
    std::size_t first_body = 0;
    std::size_t discs = 0;
    std::size_t rows = 0;
    std::size_t bonds = 0;  ///< bonds made
    real mass = 0;          ///< total mass (kg per the DEM's thickness)
    real x_min = 0, x_max = 0;  ///< the discs' outer extent in x (m)
};

/// Adds the block of `spec` to `dem` and bonds its touching discs (only pairs of the
/// block's own discs). The DEM must hold no bond yet on these bodies.
template <class Dem>
GranularBlock add_granular_block(Dem& dem, const GranularBlockSpec& spec) {
    spec.validate();
    const real r = spec.radius;
    const std::vector<Vec2> centres =
        hex_pack(Vec2(spec.x0, spec.base), Vec2(spec.x0 + spec.width, spec.base + spec.height), r);
    GranularBlock out;
    out.first_body = dem.body_count();
    out.discs = centres.size();
    out.x_min = spec.x0 + spec.width;
    out.x_max = spec.x0;
    dem.reserve(dem.body_count() + centres.size());
    real last_y = -std::numeric_limits<real>::infinity();
    for (const Vec2& x : centres) {
        const std::size_t b = dem.add_disc(x, r, spec.density);
        out.mass += dem.mass(b);
        out.x_min = std::min(out.x_min, x.x() - r);
        out.x_max = std::max(out.x_max, x.x() + r);
        if (x.y() > last_y) {
            ++out.rows;
            last_y = x.y();
        }
    }
    const std::size_t lo = out.first_body, hi = out.first_body + out.discs;
    out.bonds = dem.bond_touching(spec.bond, 1e-9 * r, [lo, hi](std::size_t i, std::size_t j) {
        return i >= lo && i < hi && j >= lo && j < hi;
    });
    return out;
}

/// The name of the twin's edge group of top edge k.
[[nodiscard]] inline std::string top_edge_group(std::size_t k) { return fmt::format("top_edge_{}", k); }

/// layer_mesh(spec) with one more edge group per edge of "top", named
/// top_edge_group(k) for the k-th edge of "top" (in that group's order), so that a
/// twin can load each edge alone.
[[nodiscard]] inline fdm::Mesh layer_mesh_with_top_edges(const LayerSpec& spec) {
    fdm::Mesh m = layer_mesh(spec);
    const std::vector<fdm::Edge> top = m.edge_group("top");
    for (std::size_t k = 0; k < top.size(); ++k) m.add_edge_group(top_edge_group(k), {top[k]});
    return m;
}

/// One coupled edge's measured load.
struct EdgeLoad {
    fdm::Edge edge{};
    real length = 0;                ///< reference length (m)
    Vec2 force = Vec2::Zero();      ///< resultant of its wall's (scaled) contact forces on the continuum (N/m)
    Vec2 traction = Vec2::Zero();   ///< force / length (Pa)
    std::size_t contacts = 0;
};

/// The measured loads of the edges of `walls` (one coupled edge group), in the group's
/// order (k-th entry: walls.edges[k]), from the DEM's last force pass.
template <class Dem, class Soil, class Interface>
[[nodiscard]] std::vector<EdgeLoad> edge_loads(const Dem& dem, const Soil& soil, const Interface& iface,
                                               const EdgeWalls& walls) {
    std::vector<EdgeLoad> out(walls.edges.size());
    for (std::size_t k = 0; k < walls.edges.size(); ++k) {
        EdgeLoad& l = out[k];
        l.edge = walls.edges[k];
        l.length = (soil.node_reference_position(l.edge.b) - soil.node_reference_position(l.edge.a)).norm();
        for (const WallContact& c : dem.wall_contacts(walls.walls[k])) {
            l.force += iface.slice().factor(c.point) * c.force;
            ++l.contacts;
        }
        l.traction = l.force / l.length;
    }
    return out;
}

}  // namespace dfcouple::scenes

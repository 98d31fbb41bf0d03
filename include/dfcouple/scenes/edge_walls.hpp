#pragma once
// scenes::build_edge_walls: couples a DEM region to an FDM boundary. It takes an edge
// group of an fdm::Domain's mesh and a dem::Domain, and creates one DEM wall per
// boundary edge (end points at the edge's nodes), sets the particle-continuum contact
// parameters (the DEM's wall law; the interface friction is a parameter of the scene)
// and adds the (node_a, node_b, wall) elements to an EdgeWallInterface. It owns the
// checks of the edge group; it touches the DEM only through add_wall and
// set_wall_contact_params, the interface only through add, and reads the FDM.
//
//   auto side = scenes::ParticleSide::containing({0.2, 0.5});  // a point among the particles
//   EdgeWallInterface<> iface;
//   auto built = scenes::build_edge_walls(soil, dem, iface, "top", wall_params, side,
//                                         {.friction = 0.3});
//   Coupler cpl(dem, soil, iface);
//
// Checks, each an input_error naming the first offending edge by its index in the group
// and its nodes (nothing is added to the DEM or the interface when one of the first
// three fails):
//   - the group is a simple chain: no zero-length edge, no edge given twice (in either
//     direction), no node shared by three edges (a branch), one connected piece (no gap);
//     an open chain or a closed loop;
//   - every edge is a boundary edge of the mesh (an edge of exactly one zone);
//   - the particles lie on the edge's outward side (away from its zone): the wall's face
//     that the particles touch looks out of the continuum into the particle region;
//   - after the walls are made: each wall's end points coincide with its nodes' current
//     positions within `coincidence` x the edge length.
// Walls of one group share their end points exactly (both are the shared node's
// position), so a disc at a shared vertex gets one contact (dem/walls.hpp).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/couple/interface.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/mesh.hpp"

namespace dfcouple::scenes {

/// On which side of the edges the particles are. Either a point inside the particle
/// region (each edge's line must have it strictly on the edge's outward side: for a
/// region that is not convex, give the side by direction instead), or the side of each
/// edge's direction a -> b (left or right, for the whole group). For the edge groups of
/// fdm::structured_grid the edges run counter-clockwise around their zones, so the
/// particles outside the continuum are on the right.
struct ParticleSide {
    enum class Kind { point, left, right };
    Kind kind = Kind::right;
    Vec2 point = Vec2::Zero();

    [[nodiscard]] static ParticleSide containing(const Vec2& p) { return {Kind::point, p}; }
    [[nodiscard]] static ParticleSide left_of_edges() { return {Kind::left, Vec2::Zero()}; }
    [[nodiscard]] static ParticleSide right_of_edges() { return {Kind::right, Vec2::Zero()}; }
};

struct EdgeWallOptions {
    /// The interface friction coefficient: when set, it replaces the wall law's `mu`.
    std::optional<real> friction;
    /// Largest distance of a wall end from its node, relative to the edge length.
    real coincidence = 1e-12;
    /// false: the parameters become the DEM's wall law 0 (the default of every wall that
    /// has no other law, e.g. side walls of the same friction); true: the group's walls get
    /// a wall law of their own (dem::Domain::add_wall_law), and other walls keep theirs
    /// (e.g. a smooth symmetry axis next to a rough particle-soil interface).
    bool own_law = false;
};

/// What build_edge_walls made. Indices k are the edges' positions in the group.
struct EdgeWalls {
    std::string group;
    std::vector<fdm::Edge> edges;      ///< the group's edges, as given
    std::vector<std::size_t> walls;    ///< DEM wall of edge k
    std::vector<std::size_t> elements; ///< interface element of edge k
    std::size_t law = 0;               ///< the DEM wall law of the group's walls
    std::vector<std::size_t> chain;    ///< the edges in chain order, from one end (from node_a of edge 0 when closed)
    std::vector<std::size_t> nodes;    ///< the chain's nodes in order (edges + 1 when open, edges when closed)
    bool closed = false;               ///< the chain is a loop
};

namespace detail {

[[noreturn]] inline void fail_edge(std::string_view group, std::size_t k, const fdm::Edge& e, std::string_view why) {
    fail_input(fmt::format("edge walls: fdm edge group \"{}\" edge {}", group, k), fmt::format("(nodes {}, {})", e.a, e.b),
               why);
}

/// Edge k's chain position and the chain order; throws on a non-chain.
inline void order_chain(std::string_view group, const std::vector<fdm::Edge>& edges, EdgeWalls& out) {
    const std::size_t n = edges.size();
    std::map<std::size_t, std::vector<std::size_t>> at;  // node -> edges using it
    std::map<std::pair<std::size_t, std::size_t>, std::size_t> seen;
    for (std::size_t k = 0; k < n; ++k) {
        const fdm::Edge& e = edges[k];
        if (e.a == e.b) fail_edge(group, k, e, "has zero length (its two nodes are the same)");
        const auto key = std::minmax(e.a, e.b);
        if (const auto it = seen.find(key); it != seen.end())
            fail_edge(group, k, e,
                      fmt::format("repeats edge {} (nodes {}, {}): an edge may be used once, in one direction", it->second,
                                  edges[it->second].a, edges[it->second].b));
        seen.emplace(key, k);
        for (const std::size_t v : {e.a, e.b}) {
            auto& list = at[v];
            list.push_back(k);
            if (list.size() > 2)
                fail_edge(group, k, e,
                          fmt::format("makes a branch at node {} (edges {}, {} and {} meet there): the group must be a "
                                      "simple chain",
                                      v, list[0], list[1], list[2]));
        }
    }
    // the start: the first end node (degree 1) in group order, else node_a of edge 0 (a loop)
    std::size_t start = edges[0].a;
    bool open = false;
    for (std::size_t k = 0; k < n && !open; ++k)
        for (const std::size_t v : {edges[k].a, edges[k].b})
            if (at[v].size() == 1) {
                start = v;
                open = true;
                break;
            }
    std::vector<bool> used(n, false);
    std::size_t v = start;
    out.nodes.push_back(v);
    for (;;) {
        std::size_t next = n;
        for (const std::size_t k : at[v])
            if (!used[k]) {
                next = k;
                break;
            }
        if (next == n) break;
        used[next] = true;
        out.chain.push_back(next);
        v = edges[next].a == v ? edges[next].b : edges[next].a;
        if (v == start) break;  // closed the loop
        out.nodes.push_back(v);
    }
    for (std::size_t k = 0; k < n; ++k)
        if (!used[k])
            fail_edge(group, k, edges[k],
                      fmt::format("is not connected to the chain that starts at node {} (a gap: the group must be one "
                                  "connected chain)",
                                  start));
    out.closed = !open;
}

}  // namespace detail

/// Builds the walls of edge group `group` of `soil`'s mesh in `dem`, gives them the wall
/// contact parameters `wall_params` (with options.friction as its mu when set; as wall
/// law 0 or, with options.own_law, as a new wall law of their own) and pairs each edge with
/// its wall in `iface`. Positions are the nodes' current ones. See the file comment for
/// the checks.
template <class Law, class DDamping, class Constitutive, class Geometry, class FDamping, class Discretization,
          class Split, class Slice>
EdgeWalls build_edge_walls(const fdm::Domain<Constitutive, Geometry, FDamping, Discretization>& soil,
                           dem::Domain<Law, DDamping>& dem, EdgeWallInterface<Split, Slice>& iface,
                           std::string_view group, typename Law::params wall_params, const ParticleSide& side,
                           const EdgeWallOptions& options = {}) {
    const fdm::Mesh& mesh = soil.mesh();
    const std::vector<fdm::Edge>& edges = mesh.edge_group(group);
    if (edges.empty()) fail_input(fmt::format("edge walls: fdm edge group \"{}\" size", group), 0, "must be >= 1");
    if (!(std::isfinite(options.coincidence) && options.coincidence > 0 && options.coincidence < 1))
        fail_input("EdgeWallOptions.coincidence", options.coincidence, "must lie in (0, 1)");
    if (side.kind == ParticleSide::Kind::point) {
        require_finite("ParticleSide point x", side.point.x());
        require_finite("ParticleSide point y", side.point.y());
    }
    if (options.friction) {
        if constexpr (requires { wall_params.mu; }) {
            require_non_negative("EdgeWallOptions.friction", *options.friction);
            wall_params.mu = *options.friction;
        } else {
            fail_input("EdgeWallOptions.friction", *options.friction,
                       "the wall law has no friction coefficient mu: leave it unset and give the law's own parameters");
        }
    }
    Law::validate(wall_params);

    EdgeWalls out;
    out.group = std::string(group);
    out.edges = edges;
    detail::order_chain(group, edges, out);

    // the zones that own each edge (one for a boundary edge)
    std::map<std::pair<std::size_t, std::size_t>, std::vector<std::size_t>> owners;
    for (const auto& e : edges) owners[std::minmax(e.a, e.b)];
    for (std::size_t z = 0; z < mesh.zone_count(); ++z) {
        const fdm::Quad& q = mesh.zone(z);
        for (int c = 0; c < 4; ++c)
            if (const auto it = owners.find(std::minmax(q[c], q[(c + 1) % 4])); it != owners.end()) it->second.push_back(z);
    }
    for (std::size_t k = 0; k < edges.size(); ++k) {
        const fdm::Edge& e = edges[k];
        const Vec2 a = soil.node_position(e.a), b = soil.node_position(e.b);
        const real L = (b - a).norm();
        if (!(L > 0)) detail::fail_edge(group, k, e, fmt::format("has zero length (both nodes at ({}, {}))", a.x(), a.y()));
        const std::vector<std::size_t>& zs = owners.at(std::minmax(e.a, e.b));
        if (zs.size() != 1)
            detail::fail_edge(group, k, e,
                              zs.empty() ? std::string("is not an edge of any zone")
                                         : fmt::format("is not a boundary edge (zones {} and {} share it): particles "
                                                       "cannot touch it",
                                                       zs[0], zs[1]));
        const fdm::Quad& q = mesh.zone(zs[0]);
        Vec2 centre = Vec2::Zero();
        for (const std::size_t v : q) centre += soil.node_position(v) / 4;
        const Vec2 t = (b - a) / L;
        Vec2 out_n(t.y(), -t.x());  // right of a -> b
        if (out_n.dot(0.5 * (a + b) - centre) < 0) out_n = -out_n;
        // the side the particles are on, as a unit normal of the edge
        Vec2 particles = Vec2::Zero();
        switch (side.kind) {
            case ParticleSide::Kind::left: particles = Vec2(-t.y(), t.x()); break;
            case ParticleSide::Kind::right: particles = Vec2(t.y(), -t.x()); break;
            case ParticleSide::Kind::point: {
                const real s = cross(b - a, side.point - a) / L;  // > 0: left of a -> b
                if (!(std::abs(s) > options.coincidence * L))
                    detail::fail_edge(group, k, e,
                                      fmt::format("has the particle point ({}, {}) on its line: give a point inside "
                                                  "the particle region, off the boundary",
                                                  side.point.x(), side.point.y()));
                particles = s > 0 ? Vec2(-t.y(), t.x()) : Vec2(t.y(), -t.x());
                break;
            }
        }
        if (particles.dot(out_n) < 0)
            detail::fail_edge(group, k, e,
                              fmt::format("would face its wall into the continuum: the particles are on the side of "
                                          "zone {} (outward normal ({:.6g}, {:.6g})); give the particle side of this "
                                          "boundary",
                                          zs[0], out_n.x(), out_n.y()));
    }

    // build: walls in group order, then the parameters and the interface elements
    if (options.own_law) {
        out.law = dem.add_wall_law(wall_params);
    } else {
        dem.set_wall_contact_params(wall_params);
        out.law = 0;
    }
    out.walls.reserve(edges.size());
    out.elements.reserve(edges.size());
    for (std::size_t k = 0; k < edges.size(); ++k) {
        const fdm::Edge& e = edges[k];
        const Vec2 a = soil.node_position(e.a), b = soil.node_position(e.b);
        const std::size_t w = dem.add_wall(a, b, out.law);
        const WallKinematics& wk = dem.wall(w);
        const real tol = options.coincidence * (b - a).norm();
        if (!((wk.a - a).norm() <= tol && (wk.b - b).norm() <= tol))
            detail::fail_edge(group, k, e,
                              fmt::format("wall {} from ({}, {}) to ({}, {}) does not coincide with the edge within "
                                          "{:.3g} m",
                                          w, wk.a.x(), wk.a.y(), wk.b.x(), wk.b.y(), tol));
        out.elements.push_back(iface.elements().size());
        iface.add(e.a, e.b, w);
        out.walls.push_back(w);
    }
    return out;
}

}  // namespace dfcouple::scenes

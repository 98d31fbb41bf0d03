#pragma once
// fdm::Mesh: nodes, convex quadrilateral zones over them, and named groups of
// nodes, of zone edges (for boundary conditions and interfaces) and of zones (for
// materials).
//
//   fdm::Mesh m;
//   auto a = m.add_node({0, 0}); ...                 // any positions
//   m.add_zone({a, b, c, d});                        // counter-clockwise, convex
//   m.add_node_group("base", {a, b});
//   m.add_edge_group("top", {{d, c}});
//   m.add_zone_group("column", {0, 3});
//
// A zone's nodes run counter-clockwise; an inverted (clockwise), degenerate or
// non-convex zone is an input_error that names the zone and its nodes. A group
// looked up under a name the mesh does not have is an input_error that lists the
// names it has. fdm::rectangle_grid / fdm::structured_grid build the common case.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::fdm {

/// A zone: four node indices, counter-clockwise.
using Quad = std::array<std::size_t, 4>;

/// A zone edge from node a to node b.
struct Edge {
    std::size_t a = 0, b = 0;
};

class Mesh {
public:
    /// Adds a node at x; returns its index.
    std::size_t add_node(const Vec2& x) {
        require_finite(fmt::format("fdm node {} x", x_.size()), x.x());
        require_finite(fmt::format("fdm node {} y", x_.size()), x.y());
        x_.push_back(x);
        return x_.size() - 1;
    }

    /// Adds a convex zone with counter-clockwise nodes; returns its index. Throws
    /// input_error naming the zone when it is inverted, degenerate or not convex.
    std::size_t add_zone(const Quad& q) {
        zones_.push_back(q);
        try {
            check_zone(zones_.size() - 1);
        } catch (...) {
            zones_.pop_back();
            throw;
        }
        return zones_.size() - 1;
    }

    /// Moves node i (e.g. to distort a generated grid). The zones are checked again by
    /// validate() (which the Domain calls).
    void set_node(std::size_t i, const Vec2& x) {
        require_index("fdm node", i, x_.size());
        require_finite(fmt::format("fdm node {} x", i), x.x());
        require_finite(fmt::format("fdm node {} y", i), x.y());
        x_[i] = x;
    }

    /// Names a set of nodes (replaces a group of the same name).
    void add_node_group(const std::string& name, std::vector<std::size_t> nodes) {
        for (const std::size_t n : nodes) require_index(fmt::format("fdm node group \"{}\" node", name), n, x_.size());
        node_groups_[name] = std::move(nodes);
    }

    /// Names a set of zone edges (replaces a group of the same name). Each edge must be
    /// an edge of some zone (checked by validate()).
    void add_edge_group(const std::string& name, std::vector<Edge> edges) {
        for (const Edge& e : edges) {
            require_index(fmt::format("fdm edge group \"{}\" node a", name), e.a, x_.size());
            require_index(fmt::format("fdm edge group \"{}\" node b", name), e.b, x_.size());
        }
        edge_groups_[name] = std::move(edges);
    }

    /// Names a set of zones (replaces a group of the same name); each must be a zone of
    /// the mesh already.
    void add_zone_group(const std::string& name, std::vector<std::size_t> zones) {
        for (const std::size_t z : zones) require_index(fmt::format("fdm zone group \"{}\" zone", name), z, zones_.size());
        zone_groups_[name] = std::move(zones);
    }

    [[nodiscard]] std::size_t node_count() const noexcept { return x_.size(); }
    [[nodiscard]] std::size_t zone_count() const noexcept { return zones_.size(); }
    /// Node i's position; input_error naming i and the node count when i is out of range.
    /// (Loops over the mesh use nodes() and zones(), which are not checked.)
    [[nodiscard]] const Vec2& node(std::size_t i) const {
        if (i >= x_.size()) require_index("fdm::Mesh::node index", i, x_.size());
        return x_[i];
    }
    /// Zone z's nodes; input_error naming z and the zone count when z is out of range.
    [[nodiscard]] const Quad& zone(std::size_t z) const {
        if (z >= zones_.size()) require_index("fdm::Mesh::zone index", z, zones_.size());
        return zones_[z];
    }
    [[nodiscard]] const std::vector<Vec2>& nodes() const noexcept { return x_; }
    [[nodiscard]] const std::vector<Quad>& zones() const noexcept { return zones_; }

    [[nodiscard]] bool has_node_group(std::string_view name) const { return node_groups_.find(name) != node_groups_.end(); }
    [[nodiscard]] bool has_edge_group(std::string_view name) const { return edge_groups_.find(name) != edge_groups_.end(); }
    [[nodiscard]] bool has_zone_group(std::string_view name) const { return zone_groups_.find(name) != zone_groups_.end(); }

    /// The nodes of a group; input_error naming the group (and listing those there are).
    [[nodiscard]] const std::vector<std::size_t>& node_group(std::string_view name) const {
        const auto it = node_groups_.find(name);
        if (it == node_groups_.end()) missing("fdm node group", name, node_groups_);
        return it->second;
    }

    /// The edges of a group; input_error naming the group (and listing those there are).
    [[nodiscard]] const std::vector<Edge>& edge_group(std::string_view name) const {
        const auto it = edge_groups_.find(name);
        if (it == edge_groups_.end()) missing("fdm edge group", name, edge_groups_);
        return it->second;
    }

    /// The zones of a group; input_error naming the group (and listing those there are).
    [[nodiscard]] const std::vector<std::size_t>& zone_group(std::string_view name) const {
        const auto it = zone_groups_.find(name);
        if (it == zone_groups_.end()) missing("fdm zone group", name, zone_groups_);
        return it->second;
    }

    /// Checks every zone (indices, orientation, convexity) and that every grouped edge
    /// is an edge of a zone. Throws input_error naming the first offender.
    void validate() const {
        if (zones_.empty()) throw input_error("dfcouple: fdm mesh has no zones: add at least one zone");
        for (std::size_t z = 0; z < zones_.size(); ++z) check_zone(z);
        if (edge_groups_.empty()) return;
        std::set<std::pair<std::size_t, std::size_t>> zone_edges;
        for (const Quad& q : zones_)
            for (int k = 0; k < 4; ++k) zone_edges.insert(std::minmax(q[k], q[(k + 1) % 4]));
        for (const auto& [name, edges] : edge_groups_)
            for (const Edge& e : edges)
                if (!zone_edges.contains(std::minmax(e.a, e.b)))
                    fail_input(fmt::format("fdm edge group \"{}\" edge", name), fmt::format("({}, {})", e.a, e.b),
                               "is not an edge of any zone (its two nodes must be consecutive corners of a zone)");
    }

    /// Area of zone z (m^2).
    [[nodiscard]] real zone_area(std::size_t z) const {
        const Quad& q = zones_[z];
        return 0.5 * cross(x_[q[2]] - x_[q[0]], x_[q[3]] - x_[q[1]]);
    }

private:
    using GroupMap = std::map<std::string, std::vector<std::size_t>, std::less<>>;
    using EdgeMap = std::map<std::string, std::vector<Edge>, std::less<>>;

    template <class Map>
    [[noreturn]] static void missing(std::string_view what, std::string_view name, const Map& m) {
        std::string have;
        for (const auto& kv : m) have += (have.empty() ? "" : ", ") + kv.first;
        throw input_error(fmt::format("dfcouple: {} = \"{}\": no such group (the mesh has: {})", what, name,
                                      have.empty() ? std::string("none") : have));
    }

    void check_zone(std::size_t z) const {
        const Quad& q = zones_[z];
        const auto field = [&] { return fmt::format("fdm zone {} nodes", z); };
        const auto value = [&] { return fmt::format("({}, {}, {}, {})", q[0], q[1], q[2], q[3]); };
        for (int k = 0; k < 4; ++k) {
            if (q[k] >= x_.size())
                fail_input(field(), value(), fmt::format("node index {} must be < {} (the node count)", q[k], x_.size()));
            for (int l = 0; l < k; ++l)
                if (q[k] == q[l]) fail_input(field(), value(), "degenerate: a node appears twice");
        }
        real scale = 0;
        for (int k = 0; k < 4; ++k) scale = std::max(scale, (x_[q[(k + 1) % 4]] - x_[q[k]]).norm());
        const real tol = 1e-10 * scale * scale;
        int negative = 0;
        for (int k = 0; k < 4; ++k) {
            const Vec2 e1 = x_[q[(k + 1) % 4]] - x_[q[k]];
            const Vec2 e2 = x_[q[(k + 2) % 4]] - x_[q[(k + 1) % 4]];
            if (cross(e1, e2) < -tol) ++negative;
        }
        if (negative == 4)
            fail_input(field(), value(), "inverted: its nodes run clockwise (list them counter-clockwise)");
        for (int k = 0; k < 4; ++k) {
            const Vec2 e1 = x_[q[(k + 1) % 4]] - x_[q[k]];
            const Vec2 e2 = x_[q[(k + 2) % 4]] - x_[q[(k + 1) % 4]];
            if (!(cross(e1, e2) > tol))
                fail_input(field(), value(),
                           fmt::format("degenerate, inverted or not convex at its corner node {} (at ({}, {}))",
                                       q[(k + 1) % 4], x_[q[(k + 1) % 4]].x(), x_[q[(k + 1) % 4]].y()));
        }
    }

    std::vector<Vec2> x_;
    std::vector<Quad> zones_;
    GroupMap node_groups_;
    EdgeMap edge_groups_;
    GroupMap zone_groups_;
};

}  // namespace dfcouple::fdm

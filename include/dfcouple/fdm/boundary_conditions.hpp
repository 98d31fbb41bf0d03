#pragma once
// The boundary conditions and loads of fdm::Domain: per node the fixed velocity
// components and their prescribed values, the constant external nodal forces (edge
// tractions and pressures turned into nodal forces once, node forces), and the table
// of zone edges that tells a boundary edge and its outward normal. Owns those arrays
// and the edge table; touches the domain's velocity field only to set a prescribed
// component (passed in). The vocabulary (Fix, edge_load, geostatic_stress) is in
// boundary.hpp.
#include <algorithm>
#include <cstddef>
#include <map>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/fdm/boundary.hpp"
#include "dfcouple/fdm/mesh.hpp"
#include "dfcouple/fdm/node_field.hpp"

namespace dfcouple::fdm {

template <class Geometry>
class BoundaryConditions {
public:
    std::vector<unsigned char> fixed;  // bit 0: x, bit 1: y
    NodeField vp;                      // prescribed velocities (of the fixed components)
    NodeField fext;                    // constant external nodal forces

    BoundaryConditions() = default;
    /// Free nodes, no loads (u_r = 0 on the axis in axisymmetry: a node at r <= axis_tol).
    BoundaryConditions(const Mesh& mesh, const std::vector<Vec2>& x0, real axis_tol) : axis_tol_(axis_tol) {
        const std::size_t nn = mesh.node_count();
        fixed.assign(nn, 0);
        vp.assign(nn);
        fext.assign(nn);
        if constexpr (Geometry::axisymmetric)
            for (std::size_t i = 0; i < nn; ++i)
                if (on_axis(x0, i)) fixed[i] |= 1U;
        for (std::size_t z = 0; z < mesh.zone_count(); ++z) {
            const Quad& q = mesh.zones()[z];
            for (int k = 0; k < 4; ++k) {
                const std::size_t a = q[k], b = q[(k + 1) % 4];
                BoundaryEdge& e = edges_[std::minmax(a, b)];
                e.zone = z;
                ++e.count;
                e.ccw = a < b;
            }
        }
    }

    /// Prescribes the components f of node i's velocity to v (v_ the velocity field, set
    /// to v in those components at once).
    void prescribe(std::size_t i, const Vec2& v, Fix f, NodeField& v_) {
        require_index("fdm node", i, fixed.size());
        require_finite("fdm prescribed velocity x", v.x());
        require_finite("fdm prescribed velocity y", v.y());
        for (int c = 0; c < 2; ++c)
            if ((static_cast<unsigned>(f) >> c) & 1U) {
                fixed[i] |= static_cast<unsigned char>(1U << c);
                vp.c(c)[i] = v[c];
                v_.c(c)[i] = v[c];
            }
    }
    /// Frees the components f of node i again (except u_r on the axis).
    void release(const std::vector<Vec2>& x0, std::size_t i, Fix f) {
        fixed[i] &= static_cast<unsigned char>(~static_cast<unsigned>(f));
        if (Geometry::axisymmetric && on_axis(x0, i)) fixed[i] |= 1U;
    }
    [[nodiscard]] bool is_fixed(std::size_t i, int component) const { return ((fixed[i] >> component) & 1U) != 0; }

    /// How many zones have a-b (either order) as an edge: 1 for a boundary edge, 2 for an
    /// inner one, 0 when a and b are not the two ends of a zone edge.
    [[nodiscard]] int edge_zone_count(std::size_t a, std::size_t b) const {
        const auto it = edges_.find(std::minmax(a, b));
        return it == edges_.end() ? 0 : it->second.count;
    }

    /// Adds a uniform normal pressure p (> 0 pushes into the body) on a group of boundary
    /// edges.
    void add_pressure(const Mesh& mesh, const std::vector<Vec2>& x0, std::string_view edge_group, real p) {
        require_finite("fdm pressure", p);
        for (const Edge& e : mesh.edge_group(edge_group)) {
            const Vec2 n = outward_normal(x0, edge_group, e);
            add_edge_traction(x0, e, -p * n);
        }
    }
    /// Adds a uniform traction vector t on a group of boundary edges.
    void add_traction(const Mesh& mesh, const std::vector<Vec2>& x0, std::string_view edge_group, const Vec2& t) {
        require_finite("fdm traction x", t.x());
        require_finite("fdm traction y", t.y());
        for (const Edge& e : mesh.edge_group(edge_group)) {
            (void)outward_normal(x0, edge_group, e);  // must be a boundary edge
            add_edge_traction(x0, e, t);
        }
    }
    void add_node_force(std::size_t i, const Vec2& f) {
        require_index("fdm node", i, fixed.size());
        fext.add(i, f);
    }

private:
    struct BoundaryEdge {
        std::size_t zone = 0;
        int count = 0;
        bool ccw = true;  // a -> b runs counter-clockwise around the zone
    };

    /// In axisymmetry, a node on the axis (r <= 1e-12 times the largest zone side).
    [[nodiscard]] bool on_axis(const std::vector<Vec2>& x0, std::size_t i) const { return x0[i].x() <= axis_tol_; }

    /// Outward unit normal of a boundary edge; input_error when e is not one.
    [[nodiscard]] Vec2 outward_normal(const std::vector<Vec2>& x0, std::string_view group, const Edge& e) const {
        const auto it = edges_.find(std::minmax(e.a, e.b));
        if (it == edges_.end() || it->second.count != 1)
            fail_input(fmt::format("fdm edge group \"{}\" edge", group), fmt::format("({}, {})", e.a, e.b),
                       "is not a boundary edge (a load needs an edge of exactly one zone)");
        // along the zone's counter-clockwise direction the body is on the left
        const bool ccw_ab = it->second.ccw == (e.a < e.b);
        const Vec2 d = ccw_ab ? Vec2(x0[e.b] - x0[e.a]) : Vec2(x0[e.a] - x0[e.b]);
        return Vec2(d.y(), -d.x()).normalized();
    }

    void add_edge_traction(const std::vector<Vec2>& x0, const Edge& e, const Vec2& t) {
        const EdgeLoad l = edge_load<Geometry>(x0[e.a], x0[e.b], t);
        fext.add(e.a, l.fa);
        fext.add(e.b, l.fb);
    }

    std::map<std::pair<std::size_t, std::size_t>, BoundaryEdge> edges_;
    real axis_tol_ = 0;
};

}  // namespace dfcouple::fdm

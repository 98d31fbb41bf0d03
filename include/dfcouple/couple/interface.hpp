#pragma once
// The interface elements between a discrete and a continuum domain: each pairs a
// continuum boundary edge (nodes A-B) with one wall. Kinematics go continuum ->
// discrete by a consistent map (the wall follows its nodes; the discrete domain moves
// a wall point at xi with the shape functions of seed Eqs. 5-7, couple/shape.hpp);
// loads go discrete -> continuum by a conservative map (the Split policy:
// ShapeFunctionSplit, or OmegaSplit, seed Eqs. 15-23; couple/split.hpp).
#include <algorithm>
#include <array>
#include <concepts>
#include <span>
#include <string>
#include <vector>

#include "dfcouple/core/concepts.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/couple/slice.hpp"
#include "dfcouple/couple/split.hpp"

namespace dfcouple {

/// How often each split branch was taken since the last reset (index: SplitCase).
using SplitStats = std::array<std::size_t, 6>;

template <class Split = ShapeFunctionSplit, class Slice = PlaneSlice>
class EdgeWallInterface {
    static_assert(Split::transfer == Transfer::conservative,
                  "EdgeWallInterface: a load split must be conservative (its nodal forces sum to the wall load)");

public:
    using split_type = Split;
    using slice_type = Slice;
    /// The walls follow their nodes (interpolated); the loads keep their sums (the split's).
    static constexpr Transfer kinematics_map = Transfer::consistent;
    static constexpr Transfer load_map = Split::transfer;

    explicit EdgeWallInterface(Split split = {}, Slice slice = {}) : split_(split), slice_(slice) { slice_.validate(); }

    /// Pair the continuum edge node_a -> node_b with discrete wall `wall`.
    void add(std::size_t node_a, std::size_t node_b, std::size_t wall) {
        if (node_a == node_b) fail_input("interface element node_b", node_b, "must differ from node_a");
        for (std::size_t k = 0; k < elements_.size(); ++k) {
            const InterfaceElement& e = elements_[k];
            if (e.wall == wall) fail_input("interface element wall", wall, "is already paired with an edge");
            if (std::minmax(e.node_a, e.node_b) == std::minmax(node_a, node_b))
                fail_input("interface element edge", fmt::format("({}, {})", node_a, node_b),
                           fmt::format("is already paired with wall {} (element {}): an edge takes one wall", e.wall, k));
        }
        elements_.push_back({node_a, node_b, wall});
        nodes_.push_back(node_a);
        nodes_.push_back(node_b);
        std::sort(nodes_.begin(), nodes_.end());
        nodes_.erase(std::unique(nodes_.begin(), nodes_.end()), nodes_.end());
    }

    [[nodiscard]] std::span<const InterfaceElement> elements() const noexcept { return elements_; }
    /// The distinct continuum nodes the interface touches, sorted.
    [[nodiscard]] std::span<const std::size_t> nodes() const noexcept { return nodes_; }
    [[nodiscard]] const Split& split() const noexcept { return split_; }
    [[nodiscard]] const Slice& slice() const noexcept { return slice_; }
    [[nodiscard]] const SplitStats& stats() const noexcept { return stats_; }
    void reset_stats() noexcept { stats_.fill(0); }

    /// Check every index against the domains, every edge for a non-zero length and, where
    /// the domains tell, every edge for a boundary edge of the continuum
    /// (requirement::continuum_reports_edge_zones) and every wall for lying on its edge.
    template <DiscreteDomain D, ContinuumDomain C>
    void validate(const D& d, const C& c) const {
        const std::size_t nw = discrete_traits<D>::wall_count(d);
        const std::size_t nn = continuum_traits<C>::node_count(c);
        for (std::size_t e = 0; e < elements_.size(); ++e) {
            const InterfaceElement& el = elements_[e];
            require_index(fmt::format("interface element {} wall", e), el.wall, nw);
            require_index(fmt::format("interface element {} node_a", e), el.node_a, nn);
            require_index(fmt::format("interface element {} node_b", e), el.node_b, nn);
            const real L = (continuum_traits<C>::node_position(c, el.node_b) -
                            continuum_traits<C>::node_position(c, el.node_a))
                               .norm();
            if (!(L > 0)) fail_input(fmt::format("interface element {} edge length", e), L, "must be > 0");
            // a continuum that knows its zones tells a boundary edge: the walls of an inner
            // edge or of two nodes no zone joins would load nodes the particles cannot touch
            if constexpr (requirement::continuum_reports_edge_zones<C>) {
                const int zones = c.edge_zone_count(el.node_a, el.node_b);
                if (zones != 1)
                    fail_input(fmt::format("interface element {} edge", e), fmt::format("({}, {})", el.node_a, el.node_b),
                               zones == 0 ? std::string("is not an edge of any zone of the continuum: pair a wall with "
                                                        "the two nodes of a boundary edge")
                                          : fmt::format("is not a boundary edge (an edge of {} zones): particles cannot "
                                                        "touch it; pair a wall with an edge of exactly one zone",
                                                        zones));
            }
            // a wall the discrete side can report must lie on its edge: the first step would
            // otherwise snap it there silently, moving the particles' contacts with it
            if constexpr (requires { { d.wall(el.wall) } -> std::convertible_to<const WallKinematics&>; }) {
                const WallKinematics& w = d.wall(el.wall);
                const Vec2 xa = continuum_traits<C>::node_position(c, el.node_a);
                const Vec2 xb = continuum_traits<C>::node_position(c, el.node_b);
                const real off = std::max((w.a - xa).norm(), (w.b - xb).norm());
                if (!(off <= wall_tolerance * L))
                    fail_input(fmt::format("interface element {} wall {}", e, el.wall),
                               fmt::format("({:.6g}, {:.6g}) - ({:.6g}, {:.6g})", w.a.x(), w.a.y(), w.b.x(), w.b.y()),
                               fmt::format("lies {:.3g} m off its edge from node {} ({:.6g}, {:.6g}) to node {} ({:.6g}, {:.6g}) (more "
                                           "than {} of the edge's length {:.3g} m): place the wall on its edge",
                                           off, el.node_a, xa.x(), xa.y(), el.node_b, xb.x(), xb.y(), wall_tolerance,
                                           L));
            }
        }
    }

    /// How far a wall's ends may lie from its edge's nodes when the interface is checked,
    /// as a fraction of the edge's length (a wall set one step before its nodes moved on
    /// is off by v dt, far less).
    static constexpr real wall_tolerance = 0.01;

    /// How much a wall's contact stiffness k (of the discrete slice) stiffens its nodes:
    /// the slice factor, the largest over the edge's two nodes (1/t in plane strain, r/t
    /// per radian in axisymmetry). The coupled stable step takes k x this on a node.
    template <ContinuumDomain C>
    [[nodiscard]] real stiffness_factor(const C& c, const InterfaceElement& e) const {
        using ctraits = continuum_traits<C>;
        return std::max(slice_.factor(ctraits::node_position(c, e.node_a)),
                        slice_.factor(ctraits::node_position(c, e.node_b)));
    }

    /// Continuum -> discrete: each wall takes its nodes' positions and velocities (the
    /// nodal velocities of seed Eq. 5, which the wall interpolates at its contacts).
    template <ContinuumDomain C, DiscreteDomain D>
    void apply_kinematics(const C& c, D& d) const {
        using ctraits = continuum_traits<C>;
        for (const InterfaceElement& e : elements_) {
            discrete_traits<D>::set_wall(d, e.wall,
                                         WallKinematics{ctraits::node_position(c, e.node_a), ctraits::node_position(c, e.node_b),
                                                        ctraits::node_velocity(c, e.node_a), ctraits::node_velocity(c, e.node_b)});
        }
    }

    /// Discrete -> continuum: adds weight x (nodal forces) of every wall into `nodal`
    /// (indexed by continuum node): the seed's F_XA, F_YA, F_XB, F_YB (Eqs. 20-21) for
    /// OmegaSplit. Returns weight x the sum of the scaled wall loads,
    /// which the nodal additions sum to (the conservation the Split guarantees).
    template <DiscreteDomain D, ContinuumDomain C>
    Vec2 accumulate_loads(const D& d, const C& c, std::span<Vec2> nodal, real weight) {
        using ctraits = continuum_traits<C>;
        Vec2 total = Vec2::Zero();
        for (std::size_t k = 0; k < elements_.size(); ++k) {
            const InterfaceElement& e = elements_[k];
            const std::span<const WallContact> contacts = discrete_traits<D>::wall_contacts(d, e.wall);
            const Vec2 a = ctraits::node_position(c, e.node_a);
            const Vec2 b = ctraits::node_position(c, e.node_b);
            SplitResult r;
            try {
                r = split_(a, b, contacts, slice_);
            } catch (const instability_error& err) {
                throw instability_error(fmt::format("{} (interface element {}, wall {})", err.what(), k, e.wall));
            }
            ++stats_[static_cast<std::size_t>(r.kind)];
            nodal[e.node_a] += weight * r.fa;
            nodal[e.node_b] += weight * r.fb;
            for (const WallContact& w : contacts) total += slice_.factor(w.point) * w.force;
        }
        return weight * total;
    }

private:
    Split split_;
    Slice slice_;
    std::vector<InterfaceElement> elements_;
    std::vector<std::size_t> nodes_;
    SplitStats stats_{};
};

}  // namespace dfcouple

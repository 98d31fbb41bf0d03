#pragma once
// The block on an elastic layer, the parts its coupled scenes add to the layer of
// scenes/block_on_layer.hpp (examples/block_on_layer.cpp, tests/test_block_on_layer.cpp):
//
//   - add_side_walls: two vertical DEM walls on the layer's sides (the box that holds a
//     full-width block; the DEM has one wall law, so they take the interface's);
//   - BlockMeshSpec / block_layer_mesh: a layer meshed finely under a narrow block
//     (uniform zones of size h under it and around it, graded outside), with the node
//     group "footing" (the surface nodes under the block) for fdm::RigidFooting;
//   - RigidBlockSpec / rigid_block: a rigid block as one clump: a row of pebbles along
//     its base at a pitch well under the zone size, its outer pebbles' centres B apart;
//     clump_position: where add_clump puts it to rest on a point; block_density: the
//     density that gives the block a chosen weight;
//   - the measurements the checks compare: the surface settlement (trapezoidal mean of
//     a surface chain), the nodal coupling loads of an interface, and the load-weighted
//     centres of a footing's contact pressure (per half and net).
// It owns these parts; it touches the domains only through their public API.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/dem/clump.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/fdm/mesh.hpp"
#include "dfcouple/scenes/block_on_layer.hpp"

namespace dfcouple::scenes {

/// Two vertical walls on the layer's sides, x = x0 and x = x0 + width, from the
/// surface y = 0 up to y = height (> 0). Returns their indices (left, right).
template <class Dem>
std::array<std::size_t, 2> add_side_walls(Dem& dem, const LayerSpec& spec, real height) {
    spec.validate();
    require_positive("add_side_walls height", height);
    const real x1 = spec.x0 + spec.width;
    return {dem.add_wall(Vec2(spec.x0, 0), Vec2(spec.x0, height)), dem.add_wall(Vec2(x1, 0), Vec2(x1, height))};
}

/// The layer of a LayerSpec (x0, width, depth; its zone counts are not used) meshed for
/// a block of width B centred at x = centre: zones of size h over
/// [centre - B/2 - fine_beyond, centre + B/2 + fine_beyond] and down to fine_depth,
/// growing outside by at most `growth` per zone out to the sides and the base. B must
/// be a whole number of zones h, so that the block's edges sit on node lines.
struct BlockMeshSpec {
    real centre = 1;         ///< x of the block's centre (m)
    real block = 0.4;        ///< B (m)
    real h = 0.02;           ///< fine zone size (m)
    real fine_beyond = 0.2;  ///< fine zones beyond each block edge (m), >= 0
    real fine_depth = 0.3;   ///< depth of the fine region (m), > 0
    real growth = 1.2;       ///< largest zone-to-zone size ratio outside, > 1

    void validate(const LayerSpec& layer) const {
        require_finite("BlockMeshSpec.centre", centre);
        require_positive("BlockMeshSpec.block", block);
        require_positive("BlockMeshSpec.h", h);
        require_non_negative("BlockMeshSpec.fine_beyond", fine_beyond);
        require_positive("BlockMeshSpec.fine_depth", fine_depth);
        if (!(growth > 1) || !std::isfinite(growth))
            fail_input("BlockMeshSpec.growth", growth, "must be finite and > 1");
        const real n = block / h;
        if (!(std::abs(n - std::round(n)) <= 1e-9 * n))
            fail_input("BlockMeshSpec.block", block, fmt::format("must be a whole number of zones h = {} m", h));
        const real lo = centre - block / 2 - fine_beyond, hi = centre + block / 2 + fine_beyond;
        if (!(lo >= layer.x0 + 2 * h && hi <= layer.x0 + layer.width - 2 * h))
            fail_input("BlockMeshSpec.centre", centre,
                       fmt::format("puts the fine region [{}, {}] closer than two zones to the layer's sides [{}, {}]",
                                   lo, hi, layer.x0, layer.x0 + layer.width));
        if (!(fine_depth <= layer.depth - 2 * h))
            fail_input("BlockMeshSpec.fine_depth", fine_depth,
                       fmt::format("must leave two zones h above the base (depth {} m)", layer.depth));
    }
};

/// The mesh of BlockMeshSpec (fdm::rectangle_grid: groups "top", "bottom", "left",
/// "right"), plus the node group "footing": the surface nodes with
/// |x - centre| <= B/2, left to right, the edge nodes included.
[[nodiscard]] inline fdm::Mesh block_layer_mesh(const LayerSpec& layer, const BlockMeshSpec& s) {
    layer.validate();
    s.validate(layer);
    const auto fine = [&](real from, real to) {  // whole zones of h, the last one ending at `to` exactly
        const auto n = static_cast<std::size_t>(std::llround((to - from) / s.h));
        std::vector<real> x;
        for (std::size_t k = 0; k <= n; ++k) x.push_back(from + s.h * static_cast<real>(k));
        x.back() = to;
        return x;
    };
    const real x0 = layer.x0, x1 = layer.x0 + layer.width;
    const real nb = std::round(s.fine_beyond / s.h);
    const real lo = s.centre - s.block / 2 - nb * s.h, hi = s.centre + s.block / 2 + nb * s.h;
    std::vector<real> xs;
    const auto left = fdm::graded_axis_from(x0, lo, s.h, fdm::graded_zone_count(lo - x0, s.h, s.growth));
    for (auto it = left.rbegin(); it != left.rend(); ++it) xs.push_back(lo - (*it - x0));  // finest at lo
    xs.front() = x0;
    const auto mid = fine(lo, hi);
    xs.insert(xs.end(), mid.begin() + 1, mid.end());
    const auto right = fdm::graded_axis_from(hi, x1, s.h, fdm::graded_zone_count(x1 - hi, s.h, s.growth));
    xs.insert(xs.end(), right.begin() + 1, right.end());
    const real yf = s.h * std::max(real(1), std::round(s.fine_depth / s.h));
    const auto deep =
        fdm::graded_axis_from(yf, layer.depth, s.h, fdm::graded_zone_count(layer.depth - yf, s.h, s.growth));
    std::vector<real> ys;
    for (auto it = deep.rbegin(); it != deep.rend(); ++it) ys.push_back(-*it);
    const auto shallow = fine(0, yf);
    for (auto it = shallow.rbegin() + 1; it != shallow.rend(); ++it) ys.push_back(-*it);
    ys.front() = -layer.depth;
    ys.back() = 0;
    fdm::Mesh m = fdm::rectangle_grid(xs, ys);
    const std::size_t nx = xs.size() - 1, ny = ys.size() - 1;
    std::vector<std::size_t> foot;
    for (std::size_t i = 0; i <= nx; ++i)
        if (std::abs(xs[i] - s.centre) <= s.block / 2 + 1e-9 * s.h) foot.push_back(fdm::grid_node(nx, i, ny));
    m.add_node_group("footing", std::move(foot));
    return m;
}

/// A rigid block of width B as one clump: `pebbles` equal pebbles of radius r in a row
/// along its base, centres from -B/2 to +B/2 at the pitch B / (pebbles - 1), the row at
/// height r above the block's base (y = 0 of the template). A contact point under a
/// pebble is at its centre's x, so the block loads the surface from x = -B/2 to +B/2.
struct RigidBlockSpec {
    real width = 0.4;           ///< B (m): between the outer pebbles' centres
    std::size_t pebbles = 81;   ///< >= 2
    real radius = 0.004;        ///< r (m); > pitch / 2, so the row is one overlapping strip

    [[nodiscard]] real pitch() const { return width / static_cast<real>(pebbles - 1); }
    void validate() const {
        require_positive("RigidBlockSpec.width", width);
        if (pebbles < 2) fail_input("RigidBlockSpec.pebbles", pebbles, "must be >= 2");
        require_positive("RigidBlockSpec.radius", radius);
        if (!(2 * radius > pitch()))
            fail_input(
                "RigidBlockSpec.radius", radius,
                fmt::format("must exceed half the pitch {} m (the pebbles must overlap into one strip)", pitch() / 2));
    }
};

[[nodiscard]] inline dem::ClumpTemplate rigid_block(const RigidBlockSpec& s) {
    s.validate();
    dem::ClumpTemplate t;
    for (std::size_t k = 0; k < s.pebbles; ++k)
        t.pebbles.push_back({Vec2(-s.width / 2 + s.pitch() * static_cast<real>(k), s.radius), s.radius});
    t.pebbles.back().centre.x() = s.width / 2;
    return t;
}

/// Where to add a clump of template t (dem::Domain::add_clump places the union's
/// centroid) so that its template origin sits at `origin`: for rigid_block, the middle
/// of its base on the surface point `origin`, the pebbles touching it.
[[nodiscard]] inline Vec2 clump_position(const dem::ClumpTemplate& t, const Vec2& origin) {
    return origin + dem::union_properties(t.pebbles).centroid;
}

/// The density (kg/m^3) that gives a clump of template t the weight `weight` (N per
/// slice thickness `thickness`, under gravity g): its mass is density x thickness x the
/// union's area.
[[nodiscard]] inline real block_density(const dem::ClumpTemplate& t, real weight, real g, real thickness = 1) {
    require_positive("block_density weight", weight);
    require_positive("block_density g", g);
    require_positive("block_density thickness", thickness);
    return weight / (g * thickness * dem::union_properties(t.pebbles).area);
}

/// The surface settlement of a chain of surface nodes (in order along the surface),
/// positive downwards: minus the mean vertical displacement, each node weighted by half
/// its two edges' lengths in the reference geometry (the trapezoidal mean, -int u_y dx /
/// length). By reciprocity this is, for any load on the chain, the settlement a uniform
/// pressure of the same total would cause in an oedometric layer. `base`: a
/// displacement per node to subtract (an earlier state), or empty.
template <class Soil>
[[nodiscard]] real surface_settlement(const Soil& soil, std::span<const std::size_t> chain,
                                      std::span<const real> base = {}) {
    if (chain.size() < 2) fail_input("surface_settlement chain size", chain.size(), "must be >= 2");
    real sum = 0, length = 0;
    for (std::size_t k = 0; k + 1 < chain.size(); ++k) {
        const std::size_t a = chain[k], b = chain[k + 1];
        const real L = std::abs(soil.node_reference_position(b).x() - soil.node_reference_position(a).x());
        const real ua = soil.node_displacement(a).y() - (base.empty() ? 0 : base[a]);
        const real ub = soil.node_displacement(b).y() - (base.empty() ? 0 : base[b]);
        sum += 0.5 * L * (ua + ub);
        length += L;
    }
    return -sum / length;
}

/// The mean settlement of a node group (positive downwards) relative to `base` (a
/// vertical displacement per node, or empty).
template <class Soil>
[[nodiscard]] real mean_settlement(const Soil& soil, std::span<const std::size_t> nodes,
                                   std::span<const real> base = {}) {
    if (nodes.empty()) fail_input("mean_settlement nodes size", 0, "must be >= 1");
    real sum = 0;
    for (const std::size_t i : nodes) sum += soil.node_displacement(i).y() - (base.empty() ? 0 : base[i]);
    return -sum / static_cast<real>(nodes.size());
}

/// The vertical displacement of every node (a base state for the two functions above).
template <class Soil>
[[nodiscard]] std::vector<real> vertical_displacements(const Soil& soil) {
    std::vector<real> u(soil.node_count());
    for (std::size_t i = 0; i < u.size(); ++i) u[i] = soil.node_displacement(i).y();
    return u;
}

/// The nodal loads an interface puts on its continuum for the walls' current contacts
/// (the coupling forces of the next exchange; at equilibrium those of the last), per
/// node of the continuum. The interface is copied: its split statistics stay as they are.
template <class Interface, class Dem, class Soil>
[[nodiscard]] std::vector<Vec2> coupling_loads(Interface iface, const Dem& dem, const Soil& soil) {
    std::vector<Vec2> nodal(soil.node_count(), Vec2::Zero());
    (void)iface.accumulate_loads(dem, soil, std::span<Vec2>(nodal), 1.0);
    return nodal;
}

/// Where a footing's contact pressure acts: with nodal loads F_i (compression
/// positive) at reference abscissae x_i and the footing's centre x_c,
///   half centre  = sum |x_i - x_c| F_i / sum F_i over each half (a node at x_c gives
///                  half its load to each half),
///   net centre   = sum x_i F_i / sum F_i.
/// A rigid footing's pressure peaks at its edges, so its half centres lie beyond B/4;
/// a uniform pressure's at B/4.
struct PressureCentres {
    real left = 0, right = 0;  ///< half centres, distances from x_c (m)
    real net = 0;              ///< x of the resultant (m)
    real load = 0;             ///< sum F_i
};

[[nodiscard]] inline PressureCentres pressure_centres(std::span<const real> x, std::span<const real> f, real xc,
                                                      real tol) {
    if (x.size() != f.size())
        fail_input("pressure_centres loads size", f.size(), fmt::format("must equal the {} abscissae", x.size()));
    real ml = 0, fl = 0, mr = 0, fr = 0, mx = 0, ft = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        const real d = x[i] - xc;
        const real wl = d < -tol ? 1 : (d > tol ? 0 : 0.5);
        ml += wl * std::abs(d) * f[i];
        fl += wl * f[i];
        mr += (1 - wl) * std::abs(d) * f[i];
        fr += (1 - wl) * f[i];
        mx += x[i] * f[i];
        ft += f[i];
    }
    if (!(fl > 0 && fr > 0)) fail_input("pressure_centres load on a half", fl > 0 ? fr : fl, "must be > 0");
    return {ml / fl, mr / fr, mx / ft, ft};
}

}  // namespace dfcouple::scenes

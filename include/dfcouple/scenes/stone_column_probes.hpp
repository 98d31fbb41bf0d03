#pragma once
// Measurements of a stone column cell (scenes/stone_column.hpp) for its history and
// figures (docs/stone-column.md): the state along the loading (probe), the column edge's
// lateral displacement against depth (edge_profile, the seed's Fig. 4) and the vertical
// stress in the column against depth (column_stress_at, Fig. 5). Read-only: they touch
// the cell only through its const API.
//
// Vertical stress in a band of the column: the particle (Love-Weber) stress of the bodies
// whose centres lie in the band, sigma_yy = -(1/V) sum_b w_b sum_c (x_c - x_b)_y f_y,
// f the contact force on body b at contact point x_c, x_b the body's centre: a clump
// carries load inside itself, which a section through it would miss. In axisymmetry a
// body at radius x stands for a ring of w = 2 pi x / t bodies (the platen load's rule)
// and V = pi a^2 h; in plane strain w = 1 / t and V = a h (h the band's height). The
// column's radius is the installed one (a): the bulge changes the area by 2 u_r / a.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/dem/diagnostics.hpp"
#include "dfcouple/scenes/stone_column.hpp"

namespace dfcouple::scenes {

/// The cell's state at one moment of the loading.
struct ColumnProbe {
    real settlement = 0;          ///< platen travel (m)
    real stress = 0;              ///< vertical stress on the column (Pa)
    real dem_ratio = 0;           ///< DEM unbalanced-force ratio
    real clay_ratio = 0;          ///< clay unbalanced-force ratio
    real kinetic_energy = 0;      ///< of the particles (J, per slice)
    real strain_energy = 0;       ///< in the particles' contacts (J, per slice)
    std::size_t contacts = 0;     ///< particle-particle contacts
    real max_contact_force = 0;   ///< largest particle-particle contact force |F| (N)
    real mean_overlap = 0;        ///< mean overlap / mean particle diameter
    real max_overlap = 0;         ///< largest overlap / mean particle diameter
    std::size_t above_platen = 0; ///< particles whose centre is above the platen (escaped past its edge)
    real top_bulge = 0;           ///< radial displacement of the clay's inner top node (m)
    [[nodiscard]] real kinetic_share() const noexcept {
        return strain_energy > 0 ? kinetic_energy / strain_energy : 0;
    }
};

template <class G>
[[nodiscard]] ColumnProbe probe(const StoneColumn<G>& cell) {
    const auto& d = cell.scene().dem();
    const auto& soil = cell.scene().soil();
    ColumnProbe p;
    p.settlement = cell.settlement();
    p.stress = cell.column_stress();
    p.dem_ratio = d.unbalanced_force_ratio();
    p.clay_ratio = soil.unbalanced_force_ratio();
    p.kinetic_energy = d.kinetic_energy();
    p.strain_energy = d.strain_energy();
    p.contacts = d.contact_count();
    real fmax = 0, osum = 0, omax = 0;
    std::size_t n = 0;
    d.for_each_contact([&](const dem::ContactInfo& c) {
        if (c.kind != dem::ContactKind::pebble_pebble || c.normal_force <= 0) return;
        fmax = std::max(fmax, c.force.norm());
        osum += c.overlap;
        omax = std::max(omax, c.overlap);
        ++n;
    });
    const StoneColumnSpec& s = cell.spec();
    const real dmean = (s.d_min + s.d_max) / 2;
    p.max_contact_force = fmax;
    p.mean_overlap = n ? osum / static_cast<real>(n) / dmean : 0;
    p.max_overlap = omax / dmean;
    const real top = cell.platen_level();
    for (std::size_t k = 0; k < d.pebble_count(); ++k)
        if (d.pebble_positions()[k].y() > top) ++p.above_platen;
    const auto& nodes = cell.edge_nodes();
    std::size_t up = nodes.front();
    for (std::size_t i : nodes)
        if (soil.node_position(i).y() > soil.node_position(up).y()) up = i;
    p.top_bulge = soil.node_displacement(up).x();
    return p;
}

/// One point of the column edge's profile.
struct EdgePoint {
    real depth = 0;  ///< below the clay surface (m, positive down), of the node's initial position
    real ur = 0;     ///< lateral (radial) displacement, outward positive (m)
};

/// The clay's inner boundary nodes (the column edge), top first.
template <class G>
[[nodiscard]] std::vector<EdgePoint> edge_profile(const StoneColumn<G>& cell) {
    const auto& soil = cell.scene().soil();
    std::vector<EdgePoint> out;
    for (std::size_t i : cell.edge_nodes()) {
        const Vec2 u = soil.node_displacement(i);
        out.push_back({-(soil.node_position(i).y() - u.y()), u.x()});
    }
    std::sort(out.begin(), out.end(), [](const EdgePoint& a, const EdgePoint& b) { return a.depth < b.depth; });
    return out;
}

/// Vertical stress in the column (Pa, compression positive) averaged over the band of
/// height `band` centred at `depth` below the surface: the particle stress (see the
/// file comment) of the bodies whose centres lie in the band.
template <class G>
[[nodiscard]] real column_stress_at(const StoneColumn<G>& cell, real depth, real band) {
    require_non_negative("column_stress_at depth", depth);
    require_positive("column_stress_at band", band);
    const auto& d = cell.scene().dem();
    const StoneColumnSpec& s = cell.spec();
    const real hi = -depth + band / 2, lo = -depth - band / 2;
    const auto in_band = [&](std::size_t b) {
        const real y = d.position(b).y();
        return y >= lo && y < hi;
    };
    // a body at radius x stands for 2 pi x / t bodies (axisymmetry) or 1 / t (plane strain)
    const auto weight = [&](std::size_t b) {
        return (G::axisymmetric ? 2 * std::numbers::pi * d.position(b).x() : real(1)) / s.slice_thickness;
    };
    real sum = 0;  // sum over bodies of weight x sum over its contacts of (x_c - x_b)_y f_y
    d.for_each_contact([&](const dem::ContactInfo& c) {
        // side 1 receives -force, side 2 (a pebble's body) +force
        if (in_band(c.body1))
            sum += weight(c.body1) * (c.point.y() - d.position(c.body1).y()) * -c.force.y();
        if (c.kind == dem::ContactKind::pebble_pebble && in_band(c.body2))
            sum += weight(c.body2) * (c.point.y() - d.position(c.body2).y()) * c.force.y();
    });
    const real a = s.radius();
    const real volume = (G::axisymmetric ? std::numbers::pi * a * a : a) * band;
    return -sum / volume;
}

}  // namespace dfcouple::scenes

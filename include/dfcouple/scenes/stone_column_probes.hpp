#pragma once
// Measurements of a stone column cell (scenes/stone_column.hpp) for its history and
// figures (docs/stone-column.md): the state along the loading (probe), the column edge's
// lateral displacement against depth (edge_profile, the seed's Fig. 4) and the vertical
// stress in the column against depth (column_stress_at, Fig. 5). Read-only: they touch
// the cell only through its const API.
//
// Vertical stress across a horizontal section y = s: the contacts whose two pebble
// centres lie on either side of it carry the load across it. Each carries -F_y of the
// force on its lower pebble (compression positive), and in axisymmetry a contact at
// radius x stands for a ring, weight 2 pi x / t (the platen load's rule), so
//   axisymmetric: sigma(s) = sum 2 pi x_c (-F_y) / t / (pi a^2),
//   plane strain: sigma(s) = sum (-F_y) / t / a.
// The column's radius is the installed one (a): the bulge changes the area by 2 u_r / a,
// a few per cent at most. A band average samples `sections` sections evenly over the band;
// a band that reaches above the platen counts sections there as carrying nothing.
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
/// height `band` centred at `depth` below the surface, from `sections` sections.
template <class G>
[[nodiscard]] real column_stress_at(const StoneColumn<G>& cell, real depth, real band, int sections = 5) {
    require_non_negative("column_stress_at depth", depth);
    require_non_negative("column_stress_at band", band);
    if (sections < 1) fail_input("column_stress_at sections", sections, "must be >= 1");
    const auto& d = cell.scene().dem();
    const StoneColumnSpec& s = cell.spec();
    std::vector<real> ys;
    for (int k = 0; k < sections; ++k)
        ys.push_back(-depth + (sections == 1 ? 0 : band * (static_cast<real>(k) / (sections - 1) - 0.5)));
    std::vector<real> load(ys.size(), 0);
    const auto pos = d.pebble_positions();
    d.for_each_contact([&](const dem::ContactInfo& c) {
        if (c.kind != dem::ContactKind::pebble_pebble) return;
        const real y1 = pos[c.pebble1].y(), y2 = pos[c.side2].y();
        // the force on the lower pebble: +force on side 2, -force on side 1
        const real fy = y2 < y1 ? c.force.y() : -c.force.y();
        const real w = G::axisymmetric ? 2 * std::numbers::pi * c.point.x() : 1;
        for (std::size_t k = 0; k < ys.size(); ++k)
            if ((y1 - ys[k]) * (y2 - ys[k]) < 0) load[k] += -fy * w / s.slice_thickness;
    });
    real sum = 0;
    for (real l : load) sum += l;
    const real a = s.radius();
    const real area = G::axisymmetric ? std::numbers::pi * a * a : a;
    return sum / static_cast<real>(load.size()) / area;
}

}  // namespace dfcouple::scenes

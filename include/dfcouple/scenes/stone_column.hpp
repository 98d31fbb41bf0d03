#pragma once
// The stone column unit cell (docs/stone-column.md; the study of
// ../shared/seed/000_3721af2f6bcb8cc5.txt after Sivakumar et al. 2011): a granular column
// (DEM) in soft clay (FDM, Mohr-Coulomb, undrained total stress), loaded by a rigid platen
// on the column top.
//
//   scenes::StoneColumnSpec spec;                    // D = 40 mm, the seed's materials
//   scenes::StoneColumn<fdm::Axisymmetric> cell(spec);
//   cell.install();                                  // pack, settle under gravity (coupled)
//   while (cell.settlement() < 0.015) cell.advance();   // the platen goes down at spec.rate
//
// The geometry (x the radius in axisymmetry, y up, surface at y = 0):
//   clay   a <= x <= b, -H <= y <= 0 (a = D/2, b = cell diameter / 2), zones_r x zones_z;
//          base fixed (rigid, rough), outer side fixed in x (a smooth rigid wall: the unit
//          cell), top free; gravity and a geostatic initial stress (K0);
//   column 0 <= x <= a, -H <= y <= 0: discs against a smooth axis wall at x = 0 (the slice
//          is a diametral plane; the axis is a plane of symmetry, so no shear across it),
//          a rough base wall, and the clay's left boundary through the interface walls
//          (their own wall law, friction spec.interface_friction);
//   platen a DEM wall 0 <= x <= a on the column top, moved down at spec.rate.
// The slice: the DEM is a slice of thickness t (spec.slice_thickness); its contact forces
// reach the clay per radian as F r / t (AxisymmetricSlice) or per unit length as F / t
// (PlaneSlice, the plane-strain option: the column is then a strip of half width a).
//
// Stress on the column: the platen load over the column area,
//   axisymmetric: P = 2 pi sum F_i x_i / t (each contact at radius x_i stands for a ring),
//                 sigma = P / (pi a^2);
//   plane strain: P = sum F_i / t per unit length of the strip's half, sigma = P / a.
// It owns the cell's construction, the installation and the loading step; it touches the
// domains only through their public API and the scene.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/state.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/couple/slice.hpp"
#include "dfcouple/couple/split.hpp"
#include "dfcouple/dem/damping.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/dem/grouping.hpp"
#include "dfcouple/dem/packing.hpp"
#include "dfcouple/dem/stiffness.hpp"
#include "dfcouple/fdm/boundary.hpp"
#include "dfcouple/fdm/damping.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/geometry.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/fdm/mohr_coulomb.hpp"
#include "dfcouple/scenes/scene.hpp"

namespace dfcouple::scenes {

/// The clay's outer boundary: a smooth rigid wall (the unit cell of a column in a group),
/// or a membrane: a radial pressure outer_pressure + K0 gamma z (the laboratory cell's
/// flexible membrane at its pressure, over the clay's own geostatic horizontal stress,
/// so that outer_pressure = 0 leaves the initial state in equilibrium).
enum class OuterBoundary : int { rigid_wall = 0, membrane = 1 };

/// The column's grains, made from the packing's groups of touching discs
/// (dem/grouping.hpp): rigid clumps; separate discs joined by contact bonds that do not
/// break in the run (StoneColumn::unbreakable_bond_strength, a refused run if one does);
/// or bonds of strength spec.bond_strength (a crushing study).
enum class GrainKind : int { clumps = 0, bonded = 1, breakable = 2 };

/// The grain kind's name as the command line spells it.
[[nodiscard]] constexpr std::string_view grain_kind_name(GrainKind g) noexcept {
    switch (g) {
        case GrainKind::clumps: return "clumps";
        case GrainKind::bonded: return "bonded";
        case GrainKind::breakable: return "breakable";
    }
    return "unknown";
}

struct StoneColumnSpec {
    // the cell (m)
    real column_diameter = 0.040;  ///< D
    real cell_diameter = 0.300;    ///< 2 b
    real height = 0.400;           ///< H, the clay depth and the column length
    // the clay (seed: E = 4000 kPa, nu = 0.4, c_u = 20 kPa, phi = 0, gamma = 15 kN/m^3)
    real clay_E = 4e6, clay_nu = 0.4, clay_cu = 20e3;
    real clay_unit_weight = 15e3;  ///< gamma (N/m^3); density gamma / g
    real k0 = 0.4 / 0.6;           ///< geostatic K0 (nu / (1 - nu), one-dimensional elastic loading)
    real outer_pressure = 0;       ///< membrane: the cell pressure over the geostatic one (Pa)
    real zone_size = 0.005;        ///< zone size at the column edge and down to fine_depth (m)
    real radial_growth = 1.1;      ///< ratio of successive zone widths outward from the column (1: uniform)
    real fine_depth = 0.2;         ///< depth of uniform zones below the surface (m): the bulging zone and more
    real vertical_growth = 1.1;    ///< ratio of successive zone heights below fine_depth (1: uniform)
    // the column (seed Table 1, PFC 4 per-entity stiffnesses combined in series)
    real particle_kn = 0.42e7, particle_ks = 0.21e7;  ///< per ball (N/m)
    real wall_kn = 1e7, wall_ks = 1e7;                ///< per wall (N/m)
    real friction = 0.75;                             ///< particle-particle and on the base and platen
    real interface_friction = 0.5;                    ///< particle-clay (not in the seed)
    real d_min = 2.5e-3, d_max = 3.0e-3;              ///< particle diameters (m), uniform
    real grain_density = 2650;                        ///< kg/m^3
    real porosity = 0.20;                             ///< of the disc packing the grains are made from (2D)
    real slice_thickness = 0.040;                     ///< t (m)
    real gravity = 9.81;
    // loading
    real rate = 0.02;            ///< platen speed (m/s)
    real safety = 0.5;           ///< dt = safety x the coupled stable window
    /// Breakable grains: the bonds' normal (tensile) and shear strength, a force (N) as
    /// the bond model defines it (dem/bond_model.hpp), per slice of thickness t like every
    /// contact force of the DEM; 0 for the other grain kinds (which do not use it).
    real bond_strength = 0;
    std::uint64_t seed = 1;
    /// Grains: 1, discs; 2, touching pairs of the packing's discs grouped; 3, pairs and
    /// triples (dem/grouping.hpp). The pebbles keep the discs' sizes.
    int pebbles_per_grain = 3;
    OuterBoundary outer_boundary = OuterBoundary::rigid_wall;
    GrainKind grains = GrainKind::clumps;  ///< how a group of pebbles is held together
    /// DEM steps per coupled (clay) step, the coupler's impulse splitting
    /// (couple/coupler.hpp; its stable window, couple/stable_step.hpp); 1: one common step.
    int substeps = 1;

    void validate() const {
        require_positive("StoneColumnSpec.column_diameter", column_diameter);
        require_positive("StoneColumnSpec.cell_diameter", cell_diameter);
        if (!(column_diameter < cell_diameter))
            fail_input("StoneColumnSpec.column_diameter", column_diameter,
                       fmt::format("must be below the cell diameter {}", cell_diameter));
        require_positive("StoneColumnSpec.height", height);
        require_positive("StoneColumnSpec.clay_E", clay_E);
        require_positive("StoneColumnSpec.clay_cu", clay_cu);
        require_positive("StoneColumnSpec.clay_unit_weight", clay_unit_weight);
        require_non_negative("StoneColumnSpec.k0", k0);
        require_positive("StoneColumnSpec.zone_size", zone_size);
        if (!(zone_size <= 0.5 * (cell_diameter - column_diameter) / 2))
            fail_input("StoneColumnSpec.zone_size", zone_size, "must give at least two zones across the clay");
        if (!(radial_growth >= 1 && radial_growth <= 2))
            fail_input("StoneColumnSpec.radial_growth", radial_growth, "must lie in [1, 2]");
        if (!(vertical_growth >= 1 && vertical_growth <= 2))
            fail_input("StoneColumnSpec.vertical_growth", vertical_growth, "must lie in [1, 2]");
        if (!(fine_depth >= 0 && fine_depth <= height))
            fail_input("StoneColumnSpec.fine_depth", fine_depth, fmt::format("must lie in [0, height = {}]", height));
        require_positive("StoneColumnSpec.d_min", d_min);
        if (!(d_max >= d_min)) fail_input("StoneColumnSpec.d_max", d_max, fmt::format("must be >= d_min = {}", d_min));
        if (!(d_max < column_diameter / 4))
            fail_input("StoneColumnSpec.d_max", d_max, "must be below a quarter of the column diameter");
        require_non_negative("StoneColumnSpec.friction", friction);
        require_non_negative("StoneColumnSpec.interface_friction", interface_friction);
        require_positive("StoneColumnSpec.grain_density", grain_density);
        if (!(porosity > 0.12 && porosity < 0.5))
            fail_input("StoneColumnSpec.porosity", porosity, "must lie in (0.12, 0.5) for a 2D disc packing");
        require_positive("StoneColumnSpec.slice_thickness", slice_thickness);
        require_non_negative("StoneColumnSpec.gravity", gravity);
        require_positive("StoneColumnSpec.rate", rate);
        if (!(safety > 0 && safety <= 1)) fail_input("StoneColumnSpec.safety", safety, "must lie in (0, 1]");
        require_non_negative("StoneColumnSpec.outer_pressure", outer_pressure);
        if (outer_boundary != OuterBoundary::rigid_wall && outer_boundary != OuterBoundary::membrane)
            fail_input("StoneColumnSpec.outer_boundary", static_cast<int>(outer_boundary),
                       "must be rigid_wall (0) or membrane (1)");
        if (pebbles_per_grain < 1 || pebbles_per_grain > 3)
            fail_input("StoneColumnSpec.pebbles_per_grain", pebbles_per_grain, "must be 1 (discs), 2 or 3 (clumps)");
        if (grains != GrainKind::clumps && grains != GrainKind::bonded && grains != GrainKind::breakable)
            fail_input("StoneColumnSpec.grains", static_cast<int>(grains),
                       "must be clumps (0), bonded (1) or breakable (2)");
        if (grains != GrainKind::clumps && pebbles_per_grain == 1)
            fail_input("StoneColumnSpec.pebbles_per_grain", pebbles_per_grain,
                       fmt::format("must be 2 or 3 for {} grains (single discs have nothing to bond)",
                                   grain_kind_name(grains)));
        if (substeps < 1 || substeps > 64)
            fail_input("StoneColumnSpec.substeps", substeps, "must lie in [1, 64]");
        if (grains == GrainKind::breakable)
            require_positive("StoneColumnSpec.bond_strength", bond_strength);
        else if (bond_strength != 0)
            fail_input("StoneColumnSpec.bond_strength", bond_strength,
                       fmt::format("is used by breakable grains only; must be 0 for {} grains", grain_kind_name(grains)));
    }
    /// Every real field with its name (restart checks, reports).
    [[nodiscard]] static constexpr auto real_fields() {
        using F = real StoneColumnSpec::*;
        return std::to_array<std::pair<std::string_view, F>>({
            {"column_diameter", &StoneColumnSpec::column_diameter},
            {"cell_diameter", &StoneColumnSpec::cell_diameter},
            {"height", &StoneColumnSpec::height},
            {"clay_E", &StoneColumnSpec::clay_E},
            {"clay_nu", &StoneColumnSpec::clay_nu},
            {"clay_cu", &StoneColumnSpec::clay_cu},
            {"clay_unit_weight", &StoneColumnSpec::clay_unit_weight},
            {"k0", &StoneColumnSpec::k0},
            {"outer_pressure", &StoneColumnSpec::outer_pressure},
            {"zone_size", &StoneColumnSpec::zone_size},
            {"radial_growth", &StoneColumnSpec::radial_growth},
            {"fine_depth", &StoneColumnSpec::fine_depth},
            {"vertical_growth", &StoneColumnSpec::vertical_growth},
            {"particle_kn", &StoneColumnSpec::particle_kn},
            {"particle_ks", &StoneColumnSpec::particle_ks},
            {"wall_kn", &StoneColumnSpec::wall_kn},
            {"wall_ks", &StoneColumnSpec::wall_ks},
            {"friction", &StoneColumnSpec::friction},
            {"interface_friction", &StoneColumnSpec::interface_friction},
            {"d_min", &StoneColumnSpec::d_min},
            {"d_max", &StoneColumnSpec::d_max},
            {"grain_density", &StoneColumnSpec::grain_density},
            {"porosity", &StoneColumnSpec::porosity},
            {"slice_thickness", &StoneColumnSpec::slice_thickness},
            {"gravity", &StoneColumnSpec::gravity},
            {"rate", &StoneColumnSpec::rate},
            {"safety", &StoneColumnSpec::safety},
            {"bond_strength", &StoneColumnSpec::bond_strength},
        });
    }
    [[nodiscard]] real radius() const noexcept { return column_diameter / 2; }
    [[nodiscard]] real outer_radius() const noexcept { return cell_diameter / 2; }
};

/// Coordinates from `from` to `to`: the first width about h, each next `growth` times
/// the last, scaled so that they end exactly at `to` (at least two intervals).
inline std::vector<real> graded_coordinates(real from, real to, real h, real growth) {
    const real L = std::abs(to - from);
    if (L == 0) return {from};
    const real n_real = growth == 1 ? L / h : std::log1p(L * (growth - 1) / h) / std::log(growth);
    const auto n = static_cast<int>(std::max<long>(2, std::lround(n_real)));
    std::vector<real> w(static_cast<std::size_t>(n));
    real sum = 0;
    for (int i = 0; i < n; ++i) sum += (w[static_cast<std::size_t>(i)] = std::pow(growth, i));
    std::vector<real> x{from};
    real acc = 0;
    for (int i = 0; i < n; ++i) {
        acc += w[static_cast<std::size_t>(i)];
        x.push_back(from + (to - from) * acc / sum);
    }
    x.back() = to;
    return x;
}

/// The cell's clay mesh coordinates: radially zone_size at the column edge, growing
/// outward; vertically zone_size down to fine_depth, growing below (the clay far from
/// the bulge needs no more). Returns {xs from a to b, ys from -H to 0}.
inline std::pair<std::vector<real>, std::vector<real>> clay_coordinates(const StoneColumnSpec& s) {
    const real a = s.radius(), b = s.outer_radius(), H = s.height;
    std::vector<real> xs = graded_coordinates(a, b, s.zone_size, s.radial_growth);
    std::vector<real> ys = graded_coordinates(-s.fine_depth, -H, s.zone_size, s.vertical_growth);
    std::reverse(ys.begin(), ys.end());
    if (s.fine_depth > 0) {
        const std::vector<real> top = graded_coordinates(-s.fine_depth, 0, s.zone_size, 1);
        ys.insert(ys.end(), top.begin() + 1, top.end());
    }
    return {std::move(xs), std::move(ys)};
}

// a field added to the spec must be listed in real_fields(), or a restart would not check it
// (the three int-sized fields leave 4 bytes of tail padding: rounded up to the alignment)
static_assert(sizeof(StoneColumnSpec) == (StoneColumnSpec::real_fields().size() * sizeof(real) +
                                          sizeof(std::uint64_t) + 3 * sizeof(int) + alignof(StoneColumnSpec) - 1) /
                                             alignof(StoneColumnSpec) * alignof(StoneColumnSpec),
              "StoneColumnSpec: every real field must appear in real_fields()");

/// The cell in geometry G (fdm::Axisymmetric, the unit cell; fdm::PlaneStrain, a strip).
template <class G>
class StoneColumn {
public:
    using Grains = dem::Domain<LinearContact, dem::LocalDamping>;
    using Clay = fdm::Domain<fdm::MohrCoulomb, G, fdm::LocalDamping>;
    using Slice = std::conditional_t<G::axisymmetric, AxisymmetricSlice, PlaneSlice>;
    using SceneType = Scene<Grains, Clay, ShapeFunctionSplit, Slice>;

    explicit StoneColumn(const StoneColumnSpec& spec) : spec_((spec.validate(), spec)), scene_(make_scene(spec)) {
        const dem::SeriesContactParams pc = contact_params(spec_);
        Grains& d = scene_.dem();
        const real a = spec_.radius(), H = spec_.height;
        // walls: the smooth axis, the rough base, the interface (own law), then the platen
        const std::size_t smooth = d.add_wall_law({pc.wall.kn, pc.wall.ks, 0, 0});
        axis_ = d.add_wall(Vec2(0, -H), Vec2(0, 0.5 * H), smooth);
        base_ = d.add_wall(Vec2(0, -H), Vec2(a, -H));
        LinearContact::params iface = pc.wall;
        iface.mu = spec_.interface_friction;
        EdgeWallOptions eo;
        eo.own_law = true;
        (void)scene_.couple("left", iface, ParticleSide::right_of_edges(), eo);
        platen_ = d.add_wall(Vec2(0, 0.5 * H), Vec2(a, 0.5 * H));  // placed on the column top by install()
    }

    /// Packs the column by radius expansion to spec.porosity (grouping touching discs into
    /// clumps, or bonding them, spec.grains), settles the grains alone under gravity against the clay's boundary held
    /// still, then coupled to the clay, each until the unbalanced ratios are below `ratio`
    /// (at most max_steps steps each); the platen then sits on the column's top. Returns
    /// the coupled settling's result (dem_settle_steps(): the first stage's steps).
    EquilibriumResult install(real ratio = 1e-3, std::size_t max_steps = 200000) {
        const real a = spec_.radius(), H = spec_.height;
        dem::PackingSpec ps;
        ps.polygon = {Vec2(0, -H), Vec2(a, -H), Vec2(a, 0), Vec2(0, 0)};
        const real rmin = spec_.d_min / 2, rmax = spec_.d_max / 2;
        const real mean_r2 = (rmin * rmin + rmin * rmax + rmax * rmax) / 3;
        ps.count = static_cast<std::size_t>(std::lround((1 - spec_.porosity) * a * H / (std::numbers::pi * mean_r2)));
        ps.rmin = rmin;
        ps.rmax = rmax;
        ps.seed = spec_.seed;
        packing_ = dem::pack_by_expansion(ps, spec_.porosity);
        Grains& d = scene_.dem();
        d.reserve(packing_.centres.size());
        if (spec_.grains == GrainKind::clumps)
            (void)dem::add_grouped_discs(d, packing_.centres, packing_.radii, spec_.pebbles_per_grain,
                                         spec_.grain_density);
        else
            (void)dem::add_bonded_groups(d, packing_.centres, packing_.radii, spec_.pebbles_per_grain,
                                         spec_.grain_density, bond_params(spec_));
        d.compute_forces();  // the packing's contacts into the stiffness sums before the first step is chosen
        // 1. the grains settle alone against the clay's boundary held still: the clay is in
        //    its geostatic equilibrium, and a DEM step costs less than half a coupled one
        dem_settle_steps_ = 0;
        while (dem_settle_steps_ < max_steps) {
            d.step(spec_.safety * d.critical_dt());
            if (++dem_settle_steps_ % 50 == 0 && d.unbalanced_force_ratio() <= ratio) break;
        }
        // 2. coupled: the clay takes the column's lateral push, both settle together
        keep_no_undo();
        const EquilibriumResult r = scene_.run_to_equilibrium({.ratio = ratio, .max_steps = max_steps, .check_every = 50});
        require_bonds_intact();
        platen_y_ = column_top();
        set_platen(platen_y_, 0);
        platen_y0_ = platen_y_;
        install_steps_ = scene_.step_count();
        installed_porosity_ = packing_.porosity;
        return r;
    }

    /// One coupled step with the platen moving down at spec.rate.
    void advance() {
        dt_ = scene_.default_dt();  // contacts form as the column is loaded: the window is taken afresh
        platen_y_ -= spec_.rate * dt_;
        set_platen(platen_y_, spec_.rate);
        scene_.step(dt_);
        require_bonds_intact();
    }

    /// The platen's travel since installation (m).
    [[nodiscard]] real settlement() const noexcept { return platen_y0_ - platen_y_; }
    /// The platen load (N): the whole column's in axisymmetry, per unit length of the
    /// half strip in plane strain (see the file comment).
    [[nodiscard]] real platen_load() const {
        real p = 0;
        for (const WallContact& c : scene_.dem().wall_contacts(platen_))
            p += G::axisymmetric ? 2 * std::numbers::pi * c.force.y() * c.point.x() / spec_.slice_thickness
                                 : c.force.y() / spec_.slice_thickness;
        return p;
    }
    /// The vertical stress on the column (Pa): platen load / column area.
    [[nodiscard]] real column_stress() const {
        const real a = spec_.radius();
        return G::axisymmetric ? platen_load() / (std::numbers::pi * a * a) : platen_load() / a;
    }
    /// The highest particle top (m).
    [[nodiscard]] real column_top() const {
        const Grains& d = scene_.dem();
        real top = -spec_.height;
        for (std::size_t p = 0; p < d.pebble_count(); ++p)
            top = std::max(top, d.pebble_positions()[p].y() + d.pebble_radii()[p]);
        return top;
    }

    /// The platen's height now (m).
    [[nodiscard]] real platen_level() const noexcept { return platen_y_; }
    /// The clay nodes of the column edge (the coupled group "left"), in chain order.
    [[nodiscard]] const std::vector<std::size_t>& edge_nodes() const { return scene_.couplings().front().nodes; }

    /// DEM-alone steps the installation's first stage took.
    [[nodiscard]] std::size_t dem_settle_steps() const noexcept { return dem_settle_steps_; }
    /// Coupled steps the installation took.
    [[nodiscard]] std::size_t install_steps() const noexcept { return install_steps_; }
    /// The packing's porosity before settling.
    [[nodiscard]] real installed_porosity() const noexcept { return installed_porosity_; }

    /// Writes the cell (its spec, the platen, the geometry) and the coupled scene's
    /// state (the coupler and both domains) to one state file: a restart continues
    /// bit-identically with the same thread count.
    void save(const std::filesystem::path& path) const {
        StateWriter w(path);
        w.begin_section(state_section);
        w.value(state_version);
        w.text(G::name);
        w.value(spec_);
        w.value(platen_y_);
        w.value(platen_y0_);
        w.value(dt_);
        w.value(static_cast<std::uint64_t>(install_steps_));
        w.value(installed_porosity_);
        w.end_section();
        scene_.built_coupler().save(w);
        w.close();
    }
    /// Restores what save() wrote into a cell built from the same spec: input_error
    /// naming the first spec field that differs (a file of another cell), io_error for a
    /// file of another geometry or a corrupt one. Nothing changes when it throws.
    void restore(const std::filesystem::path& path) {
        StateReader r(path);
        r.section(state_section);
        r.expect(state_version, "the format version");
        const std::string geometry = r.text();
        if (geometry != G::name)
            throw io_error(fmt::format("dfcouple: StoneColumn::restore '{}': the file holds an '{}' cell, this one is '{}'",
                                       path.string(), geometry, G::name));
        const auto spec = r.template value<StoneColumnSpec>();
        require_same_spec(spec, path);
        const real y = r.template value<real>(), y0 = r.template value<real>(), dt = r.template value<real>();
        const auto installed = r.template value<std::uint64_t>();
        const real porosity = r.template value<real>();
        r.end_section();
        if (!(std::isfinite(y) && std::isfinite(y0) && std::isfinite(dt) && dt >= 0))
            throw io_error(fmt::format("dfcouple: StoneColumn::restore '{}': platen {} m, start {} m, step {} s "
                                       "(corrupt file)",
                                       path.string(), y, y0, dt));
        scene_.coupler().restore(r, true);
        keep_no_undo();
        platen_y_ = y;
        platen_y0_ = y0;
        dt_ = dt;
        install_steps_ = static_cast<std::size_t>(installed);
        installed_porosity_ = porosity;
    }

    [[nodiscard]] SceneType& scene() noexcept { return scene_; }
    [[nodiscard]] const SceneType& scene() const noexcept { return scene_; }
    [[nodiscard]] const StoneColumnSpec& spec() const noexcept { return spec_; }
    [[nodiscard]] const dem::Packing& packing() const noexcept { return packing_; }
    [[nodiscard]] std::size_t platen_wall() const noexcept { return platen_; }
    [[nodiscard]] std::size_t axis_wall() const noexcept { return axis_; }
    [[nodiscard]] real dt() const noexcept { return dt_; }

    /// The bonded grains' bond strength (N, normal and shear): over 100 x the largest
    /// contact force of the clump column (265 N at D = 40 mm, the history's
    /// max_contact_force_N; 270 N at D = 60 mm) and 200 x the largest tension a bond
    /// takes when it is made at its pair's gap (k_n x 65 um = 136 N at installation,
    /// docs/stone-column.md): a bonded grain holds as a clump does.
    static constexpr real unbreakable_bond_strength = 3e4;

    /// The bonds of spec's grains: strength unbreakable_bond_strength (bonded) or
    /// spec.bond_strength (breakable), normal and shear alike; stiffness 0, i.e. the
    /// contact law's at zero overlap: the ball-ball series k_n, k_s (PFC's contact bond,
    /// which adds strength to the contact's springs, not stiffness).
    [[nodiscard]] static dem::BondParams bond_params(const StoneColumnSpec& s) {
        const real strength = s.grains == GrainKind::breakable ? s.bond_strength : unbreakable_bond_strength;
        return {.normal_strength = strength, .shear_strength = strength, .kn = 0, .ks = 0};
    }

    /// The contact parameters of spec (PFC 4's series rule, dem/stiffness.hpp).
    [[nodiscard]] static dem::SeriesContactParams contact_params(const StoneColumnSpec& s) {
        return dem::pfc_series_params({s.particle_kn, s.particle_ks}, {s.wall_kn, s.wall_ks}, s.friction);
    }

private:
    static constexpr std::string_view state_section = "StoneColumn";
    static constexpr std::uint32_t state_version = 3;  // 2: the spec has bond_strength and grains; 3: substeps

    /// Bonded grains are meant to hold: a broken bond stops the run (breakable ones count).
    void require_bonds_intact() const {
        const std::size_t broken = scene_.dem().broken_bond_count();
        if (spec_.grains == GrainKind::bonded && broken != 0)
            throw instability_error(fmt::format(
                "dfcouple: StoneColumn: {} bond(s) of the bonded grains broke at S = {:.4g} mm (strength {} N): "
                "the grains are meant to hold; use --grains breakable for a crushing study",
                broken, settlement() * 1e3, unbreakable_bond_strength));
    }

    /// Every field of the file's spec must equal this cell's (bitwise for the reals).
    void require_same_spec(const StoneColumnSpec& f, const std::filesystem::path& path) const {
        const auto differ = [&](std::string_view name, real in_file, real here) {
            if (std::memcmp(&in_file, &here, sizeof(real)) != 0)
                fail_input(fmt::format("StoneColumnSpec.{}", name), here,
                           fmt::format("differs from the restart file '{}', written with {}", path.string(), in_file));
        };
        for (const auto& [name, field] : StoneColumnSpec::real_fields()) differ(name, f.*field, spec_.*field);
        if (f.seed != spec_.seed)
            fail_input("StoneColumnSpec.seed", spec_.seed,
                       fmt::format("differs from the restart file '{}', written with {}", path.string(), f.seed));
        if (f.pebbles_per_grain != spec_.pebbles_per_grain)
            fail_input("StoneColumnSpec.pebbles_per_grain", spec_.pebbles_per_grain,
                       fmt::format("differs from the restart file '{}', written with {}", path.string(),
                                   f.pebbles_per_grain));
        if (f.grains != spec_.grains)
            fail_input("StoneColumnSpec.grains", grain_kind_name(spec_.grains),
                       fmt::format("differs from the restart file '{}', written with {}", path.string(),
                                   grain_kind_name(f.grains)));
        if (f.substeps != spec_.substeps)
            fail_input("StoneColumnSpec.substeps", spec_.substeps,
                       fmt::format("differs from the restart file '{}', written with {}", path.string(), f.substeps));
        if (f.outer_boundary != spec_.outer_boundary)
            fail_input("StoneColumnSpec.outer_boundary", static_cast<int>(spec_.outer_boundary),
                       fmt::format("differs from the restart file '{}', written with {}", path.string(),
                                   static_cast<int>(f.outer_boundary)));
    }

    static SceneType make_scene(const StoneColumnSpec& s) {
        auto [xs, ys] = clay_coordinates(s);
        const real rho = s.clay_unit_weight / (s.gravity > 0 ? s.gravity : 9.81);
        fdm::Mesh mesh = fdm::rectangle_grid(xs, ys);
        // the membrane: one edge group an outer edge, each with its depth's pressure
        std::vector<std::pair<std::string, real>> membrane;
        if (s.outer_boundary == OuterBoundary::membrane) {
            const std::vector<fdm::Edge> outer = mesh.edge_group("right");
            for (std::size_t k = 0; k < outer.size(); ++k) {
                const real z = -(mesh.node(outer[k].a).y() + mesh.node(outer[k].b).y()) / 2;
                membrane.emplace_back(fmt::format("membrane_{}", k), s.outer_pressure + s.k0 * rho * s.gravity * z);
                mesh.add_edge_group(membrane.back().first, {outer[k]});
            }
        }
        Clay clay(std::move(mesh), {.E = s.clay_E, .nu = s.clay_nu, .cohesion = s.clay_cu, .friction = 0, .dilation = 0},
                  rho);
        clay.fix("bottom", fdm::Fix::xy);
        if (s.outer_boundary == OuterBoundary::rigid_wall) clay.fix("right", fdm::Fix::x);
        for (const auto& [group, p] : membrane) clay.add_pressure(group, p);
        clay.set_gravity(Vec2(0, -s.gravity));
        clay.initialize_stress(fdm::geostatic_stress(rho * s.gravity, 0, s.k0));
        const dem::SeriesContactParams pc = contact_params(s);
        dem::DomainOptions o;
        o.thickness = s.slice_thickness;
        o.gravity = Vec2(0, -s.gravity);
        o.energy_accounts = false;
        // the scene's step is s.safety x the coupled window, taken before the step's force
        // pass; the DEM's own check guards the critical step itself, so that a contact
        // formed in that pass does not refuse a step that is still stable
        o.safety = 1;
        Grains grains(pc.particle, o);
        grains.set_wall_contact_params(pc.wall);
        return SceneType(std::move(clay), std::move(grains), Slice{s.slice_thickness}, ShapeFunctionSplit{},
                         SceneOptions{.coupler = {.substeps = s.substeps}, .safety = s.safety});
    }

    void set_platen(real y, real v) {
        const real a = spec_.radius();
        scene_.dem().set_wall(platen_, {Vec2(0, y), Vec2(a, y), Vec2(0, -v), Vec2(0, -v)});
    }

    StoneColumnSpec spec_;
    SceneType scene_;
    dem::Packing packing_;
    // The cell stops at the first refused step (nothing retries at a smaller dt), so the
    // coupler need not keep a copy of the DEM to undo one: that copy costs about 15 % of
    // a coupled step. The results are the same either way, bit for bit.
    void keep_no_undo() { scene_.coupler().set_undo_refused_steps(false); }

    std::size_t axis_ = 0, base_ = 0, platen_ = 0, install_steps_ = 0, dem_settle_steps_ = 0;
    real platen_y_ = 0, platen_y0_ = 0, dt_ = 0, installed_porosity_ = 0;
};

}  // namespace dfcouple::scenes

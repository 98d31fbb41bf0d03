#pragma once
// fdm::RigidFooting: a rigid footing as a node group driven at a prescribed vertical
// velocity, with the load it carries read back from the support reactions; and
// fdm::load_settlement, the displacement-controlled loading that records the
// load-settlement curve and stops on its plateau (the limit load).
//
//   fdm::Mesh m = fdm::footing_grid({.footing = 1.0, .width = 20, .depth = 10});
//   Soil soil(std::move(m), {.E = ..., .nu = ..., .cohesion = c}, 2000.0);
//   soil.fix("bottom", fdm::Fix::xy);  soil.fix("left", fdm::Fix::x);  soil.fix("right", fdm::Fix::x);
//   fdm::RigidFooting footing(soil, "footing", 1.0, fdm::FootingBase::smooth);
//   fdm::LoadSettlement r = fdm::load_settlement(footing, {.settlement_per_step = 1e-6});
//   // r.limit_pressure ~ (2 + pi) c for a strip on Tresca clay
//
// A smooth footing prescribes only the vertical velocity of its nodes (they slide
// freely sideways), a rough one also holds the horizontal velocity at zero. The load
// is the sum of the vertical nodal forces on the footing nodes (the soil pushing them
// up; the footing's support reaction with the opposite sign), positive in compression:
//   plane strain:  load per unit length (N/m), pressure = load / width;
//   axisymmetric:  total load = 2 pi x (load per radian) (N), pressure = load / (pi a^2),
// with `width` the footing's extent in the model measured from its axis (the half
// width B/2 when the model uses the symmetry plane, the radius a in axisymmetry).
//
// The published Tresca footing problem (../shared/reference/continuum.md) is here too,
// for the tests and benches that verify against it: fdm::TrescaFootingSoil (G, K, c_u,
// rho), tresca_footing_soil<Soil>(mesh, soil) (the domain with the bottom fixed and the
// sides on rollers) and the closed-form collapse pressures (prandtl_factor, ...).
//
// fdm::pressure_cycle loads a flexible footing (a pressure on an edge group) along a
// path: up to a pressure over a ramp of N steps, hold to equilibrium, down to zero
// over N steps, hold; it reports the settlement under load and the residual one (a
// plastic soil's end state depends on that path, docs/fdm-runtime.md).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/fdm/boundary.hpp"
#include "dfcouple/fdm/mesh.hpp"

namespace dfcouple::fdm {

/// The closed-form collapse pressures over c_u on weightless Tresca soil: a strip,
/// smooth or rough (Prandtl, 2 + pi), a circle, smooth (Shield 1955) and rough
/// (Eason & Shield 1960).
inline constexpr real prandtl_factor = 2 + std::numbers::pi;
inline constexpr real shield_smooth_factor = 5.69;
inline constexpr real eason_shield_rough_factor = 6.05;

/// The soil of the published footing problem: weightless Tresca clay (phi = psi = 0).
/// The density only sets the physical time scale (in steps a run is the same).
struct TrescaFootingSoil {
    real G = 0.1e9;   ///< shear modulus (Pa)
    real K = 0.2e9;   ///< bulk modulus (Pa)
    real c = 0.1e6;   ///< undrained strength c_u (Pa)
    real rho = 2000;  ///< kg/m^3
    [[nodiscard]] real nu() const noexcept { return (3 * K - 2 * G) / (2 * (3 * K + G)); }
    [[nodiscard]] real E() const noexcept { return 2 * G * (1 + nu()); }
};

/// The footing domain of a Mohr-Coulomb fdm::Domain type `Soil` on `mesh` (a
/// footing_grid: node groups "bottom", "left", "right"): the Tresca soil of `s`, the
/// bottom fixed, the sides (symmetry plane or axis, far side) on vertical rollers.
template <class Soil>
[[nodiscard]] Soil tresca_footing_soil(Mesh mesh, const TrescaFootingSoil& s = {},
                                       typename Soil::damping_type damping = {}) {
    Soil soil(std::move(mesh), {.E = s.E(), .nu = s.nu(), .cohesion = s.c, .friction = 0, .dilation = 0}, s.rho,
              damping);
    soil.fix("bottom", Fix::xy);
    soil.fix("left", Fix::x);
    soil.fix("right", Fix::x);
    return soil;
}

/// The footing-soil contact: smooth (no shear transmitted: horizontal motion free)
/// or rough (no slip: horizontal velocity held at zero).
enum class FootingBase : std::uint8_t { smooth, rough };

[[nodiscard]] constexpr const char* to_string(FootingBase b) noexcept {
    return b == FootingBase::smooth ? "smooth" : "rough";
}

/// A rigid footing on the node group `group` of a Domain (any fdm::Domain
/// instantiation). Holds a reference: the domain must outlive it.
template <class Domain>
class RigidFooting {
public:
    /// group: a node group of the domain's mesh (input_error if missing or empty);
    /// width (m) > 0: the footing's extent from its axis (see the header comment).
    /// The footing starts at rest (velocity 0 on its nodes).
    RigidFooting(Domain& domain, std::string group, real width, FootingBase base)
        : d_(&domain), group_(std::move(group)), width_(width), base_(base) {
        require_positive("fdm::RigidFooting width", width_);
        nodes_ = d_->mesh().node_group(group_);
        if (nodes_.empty())
            fail_input("fdm::RigidFooting group", group_, "has no nodes (a footing needs at least one node)");
        y0_ = 0;
        for (const std::size_t i : nodes_) y0_ += d_->node_displacement(i).y();
        y0_ /= static_cast<real>(nodes_.size());
        set_velocity(0);
    }

    /// Drives the footing at vertical velocity v (m/s, negative = downwards, into a
    /// soil surface facing +y).
    void set_velocity(real v) {
        require_finite("fdm::RigidFooting velocity", v);
        v_ = v;
        d_->prescribe_velocity(group_, Vec2(0, v), base_ == FootingBase::rough ? Fix::xy : Fix::y);
    }

    /// The load the footing carries (positive in compression): N/m in plane strain,
    /// N (the whole circle, 2 pi times the per-radian value) in axisymmetry. It is the
    /// sum over the footing nodes of the vertical nodal force of the last step.
    [[nodiscard]] real load() const {
        real f = 0;
        for (const std::size_t i : nodes_) f += d_->node_force(i).y();
        // node_force is the soil's (and loads') force on the node; the footing balances it
        if constexpr (Domain::geometry_type::axisymmetric)
            return 2 * std::numbers::pi * f;
        else
            return f;
    }

    /// Mean contact pressure (Pa): load / width, or load / (pi width^2) in axisymmetry.
    [[nodiscard]] real pressure() const { return pressure_of(load()); }

    /// The mean pressure (Pa) of a load as load() reports it: load / width, or
    /// load / (pi width^2) in axisymmetry.
    [[nodiscard]] real pressure_of(real load) const noexcept {
        if constexpr (Domain::geometry_type::axisymmetric)
            return load / (std::numbers::pi * width_ * width_);
        else
            return load / width_;
    }

    /// Settlement (m, positive downwards) since construction: minus the mean vertical
    /// displacement change of the footing nodes.
    [[nodiscard]] real settlement() const {
        real y = 0;
        for (const std::size_t i : nodes_) y += d_->node_displacement(i).y();
        return -(y / static_cast<real>(nodes_.size()) - y0_);
    }

    [[nodiscard]] Domain& domain() noexcept { return *d_; }
    [[nodiscard]] const Domain& domain() const noexcept { return *d_; }
    [[nodiscard]] const std::string& group() const noexcept { return group_; }
    [[nodiscard]] const std::vector<std::size_t>& nodes() const noexcept { return nodes_; }
    [[nodiscard]] real width() const noexcept { return width_; }
    [[nodiscard]] FootingBase base() const noexcept { return base_; }
    [[nodiscard]] real velocity() const noexcept { return v_; }

private:
    Domain* d_;
    std::string group_;
    real width_;
    FootingBase base_;
    std::vector<std::size_t> nodes_;
    real y0_ = 0, v_ = 0;
};

/// One point of a load-settlement curve: the settlement at the end of a record
/// interval and the load and pressure averaged over the steps of that interval (the
/// average removes the step-to-step ringing of an explicit run).
struct LoadPoint {
    real settlement = 0;  ///< m, positive downwards, since load_settlement started
    real load = 0;        ///< N/m (plane strain) or N (axisymmetric), compression positive
    real pressure = 0;    ///< Pa
    std::size_t step = 0; ///< steps taken by the driver so far
};

/// Options of load_settlement. The footing moves down by settlement_per_step every
/// step (velocity = settlement_per_step / dt); FLAC's quasi-static rule of thumb is
/// 1e-6 to 1e-5 m per step for metre-sized footings.
struct LoadSettlementOptions {
    real settlement_per_step = 1e-6;  ///< m per step, > 0
    real dt = 0;                      ///< s; 0: safety * critical_dt()
    real safety = 0.9;                ///< of critical_dt when dt = 0, in (0, 1]
    real max_settlement = 0.1;        ///< m: stop here without a plateau, > 0
    /// Steps over which the velocity rises linearly from 0 to its full value: a footing
    /// started abruptly sends a pressure pulse rho c_p v into the soil (large near
    /// incompressibility) that the damping must first remove.
    std::size_t ramp_steps = 0;
    std::size_t record_every = 100;   ///< steps per curve point, >= 1
    /// The plateau: every curve point over the last plateau_window of settlement (m)
    /// lies within a band of plateau_tolerance times the current pressure (max - min),
    /// and at least min_settlement was reached.
    real plateau_window = 0.01;
    real plateau_tolerance = 5e-3;
    real min_settlement = 0;          ///< m, >= 0
    bool stop_at_plateau = true;      ///< false: go on to max_settlement
    /// A guard, >= 1: when max_settlement / settlement_per_step + ramp_steps exceeds it,
    /// load_settlement refuses to start (input_error) instead of running for days.
    std::size_t max_steps = 50'000'000;
};

/// What load_settlement did.
struct LoadSettlement {
    std::vector<LoadPoint> curve;
    bool plateau = false;       ///< a plateau was detected
    real limit_load = 0;        ///< the last point's load (at the plateau if detected)
    real limit_pressure = 0;    ///< the last point's pressure
    real plateau_settlement = 0;///< settlement where the plateau was detected (0 if none)
    std::size_t steps = 0;
};

inline void validate(const LoadSettlementOptions& o) {
    require_positive("fdm::LoadSettlementOptions settlement_per_step", o.settlement_per_step);
    require_non_negative("fdm::LoadSettlementOptions dt", o.dt);
    require_in_range("fdm::LoadSettlementOptions safety", o.safety, 1e-6, 1.0);
    require_positive("fdm::LoadSettlementOptions max_settlement", o.max_settlement);
    if (o.record_every == 0) fail_input("fdm::LoadSettlementOptions record_every", o.record_every, "must be >= 1");
    require_positive("fdm::LoadSettlementOptions plateau_window", o.plateau_window);
    require_positive("fdm::LoadSettlementOptions plateau_tolerance", o.plateau_tolerance);
    require_non_negative("fdm::LoadSettlementOptions min_settlement", o.min_settlement);
    if (o.max_steps == 0) fail_input("fdm::LoadSettlementOptions max_steps", o.max_steps, "must be >= 1");
    if (!(o.plateau_window < o.max_settlement))
        fail_input("fdm::LoadSettlementOptions plateau_window", o.plateau_window,
                   fmt::format("must be < max_settlement = {} (the plateau is judged over that window)",
                               o.max_settlement));
}

/// Drives the footing down at constant velocity and records (settlement, pressure)
/// every record_every steps until the pressure plateaus or max_settlement is reached.
/// Domain::step's errors (dt above critical, instability) propagate.
template <class Domain>
LoadSettlement load_settlement(RigidFooting<Domain>& footing, const LoadSettlementOptions& o = {}) {
    validate(o);
    Domain& d = footing.domain();
    const real dt = o.dt > 0 ? o.dt : o.safety * d.critical_dt();
    const real needed = o.max_settlement / o.settlement_per_step + static_cast<real>(o.ramp_steps);
    if (needed > static_cast<real>(o.max_steps))
        fail_input("fdm::LoadSettlementOptions max_steps", o.max_steps,
                   fmt::format("is below the {:.0f} steps that max_settlement / settlement_per_step (+ ramp_steps) "
                               "may take: raise max_steps or settlement_per_step, or lower max_settlement",
                               needed));
    const real v = -o.settlement_per_step / dt;
    footing.set_velocity(o.ramp_steps > 0 ? 0.0 : v);
    LoadSettlement r;
    const real s0 = footing.settlement();
    real sum_load = 0;
    std::size_t in_interval = 0;
    while (true) {
        if (r.steps < o.ramp_steps)
            footing.set_velocity(v * static_cast<real>(r.steps + 1) / static_cast<real>(o.ramp_steps));
        else if (r.steps == o.ramp_steps && o.ramp_steps > 0)
            footing.set_velocity(v);
        d.step(dt);
        ++r.steps;
        sum_load += footing.load();
        ++in_interval;
        const real s = footing.settlement() - s0;
        const bool last = s >= o.max_settlement;
        if (in_interval == o.record_every || last) {
            LoadPoint p;
            p.settlement = s;
            p.load = sum_load / static_cast<real>(in_interval);
            p.pressure = footing.pressure_of(p.load);
            p.step = r.steps;
            r.curve.push_back(p);
            sum_load = 0;
            in_interval = 0;
            if (!r.plateau && s >= o.min_settlement && s >= o.plateau_window) {
                // every point back to the latest one at least a window back within the band
                std::size_t k = r.curve.size() - 1;
                real lo = p.pressure, hi = p.pressure;
                while (k > 0 && r.curve[k].settlement > s - o.plateau_window) {
                    --k;
                    lo = std::min(lo, r.curve[k].pressure);
                    hi = std::max(hi, r.curve[k].pressure);
                }
                if (p.pressure > 0 && hi - lo <= o.plateau_tolerance * p.pressure) {
                    r.plateau = true;
                    r.plateau_settlement = s;
                }
            }
            if ((r.plateau && o.stop_at_plateau) || last) break;
        }
    }
    footing.set_velocity(0);
    r.limit_load = r.curve.back().load;
    r.limit_pressure = r.curve.back().pressure;
    return r;
}

/// Options of pressure_cycle.
struct PressureCycleOptions {
    real pressure = 0;              ///< Pa, > 0: the peak pressure (compression positive)
    std::size_t ramp_steps = 1000;  ///< steps of the linear rise (and of the fall), >= 1
    real dt = 0;                    ///< s; 0: safety * critical_dt()
    real safety = 0.9;              ///< of critical_dt when dt = 0, in (0, 1]
    real hold_ratio = 1e-5;         ///< each hold ends at this unbalanced-force ratio, > 0
    std::size_t hold_max_steps = 200'000;  ///< or after these steps, >= 1
};

/// What pressure_cycle did: settlements (m, positive downwards, mean over the nodes).
struct PressureCycle {
    real loaded_settlement = 0;     ///< at the end of the hold under the peak pressure
    real residual_settlement = 0;   ///< at the end of the hold after unloading
    std::size_t steps = 0;          ///< all steps (ramps and holds)
    std::size_t hold_steps = 0;     ///< steps of the two holds
    bool converged = false;         ///< both holds reached hold_ratio
};

/// Loads the edge group `edge_group` of `d` with a pressure rising linearly from 0 to
/// o.pressure over o.ramp_steps steps, holds it until the unbalanced-force ratio is at
/// most o.hold_ratio (at most o.hold_max_steps), lowers it to 0 over o.ramp_steps and
/// holds again; the settlement is the mean over the node group `nodes` (usually the
/// footing's). The pressure is added to the domain's loads in increments (other loads
/// stay). Domain::step's errors propagate.
template <class Domain>
PressureCycle pressure_cycle(Domain& d, std::string_view edge_group, std::string_view nodes,
                             const PressureCycleOptions& o) {
    require_positive("fdm::PressureCycleOptions pressure", o.pressure);
    if (o.ramp_steps == 0) fail_input("fdm::PressureCycleOptions ramp_steps", o.ramp_steps, "must be >= 1");
    require_non_negative("fdm::PressureCycleOptions dt", o.dt);
    require_in_range("fdm::PressureCycleOptions safety", o.safety, 1e-6, 1.0);
    require_positive("fdm::PressureCycleOptions hold_ratio", o.hold_ratio);
    if (o.hold_max_steps == 0)
        fail_input("fdm::PressureCycleOptions hold_max_steps", o.hold_max_steps, "must be >= 1");
    const std::vector<std::size_t>& group = d.mesh().node_group(nodes);
    if (group.empty()) fail_input("fdm::pressure_cycle nodes", std::string(nodes), "has no nodes");
    const auto mean_y = [&] {
        real y = 0;
        for (const std::size_t i : group) y += d.node_displacement(i).y();
        return y / static_cast<real>(group.size());
    };
    const real y0 = mean_y();
    const real dt = o.dt > 0 ? o.dt : o.safety * d.critical_dt();
    PressureCycle r;
    r.converged = true;
    const auto ramp = [&](real from, real to) {
        const real n = static_cast<real>(o.ramp_steps);
        for (std::size_t k = 1; k <= o.ramp_steps; ++k) {
            const real p0 = from + (to - from) * static_cast<real>(k - 1) / n;
            const real p1 = from + (to - from) * static_cast<real>(k) / n;
            d.add_pressure(edge_group, p1 - p0);
            d.step(dt);
            ++r.steps;
        }
    };
    const auto hold = [&] {
        std::size_t k = 0;
        while (k < o.hold_max_steps) {
            d.step(dt);
            ++k;
            if (d.unbalanced_force_ratio() <= o.hold_ratio) break;
        }
        r.converged = r.converged && d.unbalanced_force_ratio() <= o.hold_ratio;
        r.steps += k;
        r.hold_steps += k;
    };
    ramp(0, o.pressure);
    hold();
    r.loaded_settlement = -(mean_y() - y0);
    ramp(o.pressure, 0);
    hold();
    r.residual_settlement = -(mean_y() - y0);
    return r;
}

}  // namespace dfcouple::fdm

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
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/fdm/boundary.hpp"

namespace dfcouple::fdm {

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

}  // namespace dfcouple::fdm

#pragma once
// scenes::Scene: a coupled scene as one object. It owns the DEM domain, the FDM
// domain, the edge-wall interface between them and the coupler, with every policy
// chosen by type:
//
//   using Grains = dem::Domain<LinearContact, dem::LocalDamping>;        // contact law, damping
//   using Soil   = fdm::Domain<fdm::Elastic, fdm::PlaneStrain>;         // constitutive model, geometry
//   scenes::Scene<Grains, Soil, ShapeFunctionSplit, PlaneSlice> scene(std::move(soil), std::move(grains));
//   scene.couple("top", wall_law, scenes::ParticleSide::right_of_edges(), {.friction = 0.3});
//   scene.run_to_equilibrium({.ratio = 1e-4, .max_steps = 200000});
//
// A scene names only what it uses: a law without bonds, an elastic soil, no energy
// books (dem::DomainOptions::energy_accounts) cost nothing at run time. The slice
// policy must match the soil's geometry (PlaneSlice with fdm::PlaneStrain,
// AxisymmetricSlice with fdm::Axisymmetric): a mismatch does not compile.
//
// The time step: one common physical step by default, `default_dt()` = `safety` x the
// coupler's stable window (couple/stable_step.hpp), taken afresh at every step() without
// an argument (contacts come and go). The FDM must not be mass scaled: a coupled run
// needs its physical masses (step() refuses it with a state_error).
//
// Life cycle: couple() (once per edge group) while the scene is being built; the first
// step(), coupler() or stable_step() builds the coupler, after which couple() is a
// state_error (the coupler's node list is fixed at construction). The domains live on
// the heap, so a Scene can be moved and the coupler's references stay valid.
//
// It owns the life cycle and the step loop; it touches the domains only through their
// public API and the interface only through scenes::build_edge_walls.
#include <cmath>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/couple/coupler.hpp"
#include "dfcouple/couple/interface.hpp"
#include "dfcouple/couple/slice.hpp"
#include "dfcouple/couple/split.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/geometry.hpp"
#include "dfcouple/scenes/edge_walls.hpp"

namespace dfcouple::scenes {

/// The slice policy that goes with an FDM geometry.
template <class Slice, class Geometry>
inline constexpr bool slice_matches_geometry =
    (std::is_same_v<Slice, PlaneSlice> && std::is_same_v<Geometry, fdm::PlaneStrain>) ||
    (std::is_same_v<Slice, AxisymmetricSlice> && std::is_same_v<Geometry, fdm::Axisymmetric>);

struct SceneOptions {
    CouplerOptions coupler{};
    /// default_dt() = safety x the coupled stable window, in (0, 1].
    real safety = 0.5;
};

/// When run_to_equilibrium() stops.
struct EquilibriumOptions {
    /// Both domains' unbalanced-force ratios at or below this.
    real ratio = 1e-4;
    std::size_t max_steps = 100000;
    /// The ratios are evaluated every `check_every` steps (>= 1).
    std::size_t check_every = 10;
    /// A fixed step (s); 0: default_dt() at every step.
    real dt = 0;
};

struct EquilibriumResult {
    std::size_t steps = 0;  ///< coupled steps taken
    real dem_ratio = 0;     ///< the DEM's unbalanced-force ratio at the end
    real fdm_ratio = 0;     ///< the FDM's unbalanced-force ratio at the end
    bool converged = false;
};

template <class Dem, class Soil, class Split = ShapeFunctionSplit, class Slice = PlaneSlice>
class Scene {
    static_assert(slice_matches_geometry<Slice, typename Soil::geometry_type>,
                  "scenes::Scene: the slice policy must match the soil's geometry (PlaneSlice with fdm::PlaneStrain, "
                  "AxisymmetricSlice with fdm::Axisymmetric)");

public:
    using dem_type = Dem;
    using soil_type = Soil;
    using split_type = Split;
    using slice_type = Slice;
    using interface_type = EdgeWallInterface<Split, Slice>;
    using coupler_type = Coupler<Dem, Soil, interface_type>;
    using wall_params = typename Dem::law_params;

    Scene(Soil soil, Dem dem, Slice slice = {}, Split split = {}, SceneOptions options = {})
        : parts_(std::make_unique<Parts>(std::move(soil), std::move(dem), interface_type(split, slice))), opt_(options) {
        if (!(std::isfinite(opt_.safety) && opt_.safety > 0 && opt_.safety <= 1))
            fail_input("SceneOptions.safety", opt_.safety, "must lie in (0, 1]");
        if (opt_.coupler.substeps < 1) fail_input("SceneOptions.coupler.substeps", opt_.coupler.substeps, "must be >= 1");
    }

    /// Couples edge group `group` of the soil's mesh to the DEM (scenes::build_edge_walls:
    /// one wall per edge, the wall law `law` with options.friction as its mu). Only
    /// before the coupler is built (state_error after).
    const EdgeWalls& couple(std::string_view group, const wall_params& law, const ParticleSide& side,
                            const EdgeWallOptions& options = {}) {
        if (parts_->coupler)
            throw state_error(fmt::format("dfcouple: scenes::Scene::couple(\"{}\"): the coupler is already built (after "
                                          "the first step); couple every edge group before stepping",
                                          group));
        couplings_.push_back(build_edge_walls(parts_->soil, parts_->dem, parts_->iface, group, law, side, options));
        return couplings_.back();
    }

    [[nodiscard]] Dem& dem() noexcept { return parts_->dem; }
    [[nodiscard]] const Dem& dem() const noexcept { return parts_->dem; }
    [[nodiscard]] Soil& soil() noexcept { return parts_->soil; }
    [[nodiscard]] const Soil& soil() const noexcept { return parts_->soil; }
    [[nodiscard]] interface_type& interface() noexcept { return parts_->iface; }
    [[nodiscard]] const interface_type& interface() const noexcept { return parts_->iface; }
    /// The edge groups coupled so far, in the order of couple().
    [[nodiscard]] const std::vector<EdgeWalls>& couplings() const noexcept { return couplings_; }
    [[nodiscard]] const SceneOptions& options() const noexcept { return opt_; }

    /// The coupler (built at the first call; refuses an empty interface).
    [[nodiscard]] coupler_type& coupler() {
        if (!parts_->coupler) {
            if (parts_->iface.elements().empty())
                throw state_error("dfcouple: scenes::Scene: no edge group is coupled; call couple() before stepping");
            parts_->coupler.emplace(parts_->dem, parts_->soil, parts_->iface, opt_.coupler);
            // a force pass now: the DEM's step estimate needs the stiffness sums of the contacts
            // the particles start with (before any pass it assumes one contact a body)
            parts_->dem.compute_forces();
        }
        return *parts_->coupler;
    }
    [[nodiscard]] bool coupler_built() const noexcept { return parts_->coupler.has_value(); }
    /// The coupler once built (state_error before the first step).
    [[nodiscard]] const coupler_type& built_coupler() const {
        if (!parts_->coupler) throw state_error("dfcouple: scenes::Scene: the coupler is not built yet (no step taken)");
        return *parts_->coupler;
    }

    /// The coupled stable-step estimate now.
    [[nodiscard]] CoupledStableStep stable_step() { return coupler().stable_step(); }
    /// safety x the coupled stable window now (s).
    [[nodiscard]] real default_dt() {
        const real w = stable_step().window;
        if (!(std::isfinite(w) && w > 0))
            throw state_error(fmt::format("dfcouple: scenes::Scene: the coupled stable window is {} s: the scene "
                                          "has no stiffness that bounds the step; give step(dt) a step",
                                          w));
        return opt_.safety * w;
    }

    /// One coupled step of dt (s).
    void step(real dt) {
        if (parts_->soil.mass_scaled())
            throw state_error("dfcouple: scenes::Scene::step: the soil is mass scaled; a coupled run needs its "
                              "physical masses (call disable_mass_scaling() first)");
        coupler().step(dt);
    }
    /// One coupled step of default_dt().
    void step() { step(default_dt()); }

    /// Steps until both domains' unbalanced-force ratios are at or below o.ratio (checked
    /// every o.check_every steps) or o.max_steps steps are taken.
    EquilibriumResult run_to_equilibrium(const EquilibriumOptions& o = {}) {
        require_positive("EquilibriumOptions.ratio", o.ratio);
        if (o.check_every < 1) fail_input("EquilibriumOptions.check_every", o.check_every, "must be >= 1");
        if (!(std::isfinite(o.dt) && o.dt >= 0)) fail_input("EquilibriumOptions.dt", o.dt, "must be >= 0 (0: default_dt())");
        EquilibriumResult r;
        while (r.steps < o.max_steps) {
            step(o.dt > 0 ? o.dt : default_dt());
            ++r.steps;
            if (r.steps % o.check_every == 0 || r.steps == o.max_steps) {
                r.dem_ratio = parts_->dem.unbalanced_force_ratio();
                r.fdm_ratio = parts_->soil.unbalanced_force_ratio();
                if (r.dem_ratio <= o.ratio && r.fdm_ratio <= o.ratio) {
                    r.converged = true;
                    break;
                }
            }
        }
        return r;
    }

    [[nodiscard]] real time() const noexcept { return parts_->coupler ? parts_->coupler->time() : 0; }
    [[nodiscard]] std::size_t step_count() const noexcept { return parts_->coupler ? parts_->coupler->step_count() : 0; }

private:
    struct Parts {
        Parts(Soil s, Dem d, interface_type i) : soil(std::move(s)), dem(std::move(d)), iface(std::move(i)) {}
        Soil soil;
        Dem dem;
        interface_type iface;
        std::optional<coupler_type> coupler;
    };
    std::unique_ptr<Parts> parts_;
    SceneOptions opt_;
    std::vector<EdgeWalls> couplings_;
};

}  // namespace dfcouple::scenes

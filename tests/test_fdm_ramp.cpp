// Mass scaling in a path-dependent plastic problem (fdm::pressure_cycle of
// fdm/footing.hpp, docs/fdm-runtime.md "Mass scaling and the load path"): a flexible
// strip on weightless Tresca clay loaded to 0.8 of (2 + pi) c_u and unloaded keeps a
// residual settlement that depends on how fast the load was applied. With mass
// scaling a ramp of too few steps ends elsewhere than the slow (static) path; a long
// enough ramp reaches it, and there the masses no longer matter. The numbers of
// bench/fdm_ramp.cpp, on a coarse grid that runs in about a second.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstddef>

#include <fmt/format.h>

#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/footing.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/fdm/mohr_coulomb.hpp"

using namespace dfcouple;

namespace {

fdm::PressureCycle cycle(bool mass_scaling, std::size_t ramp_steps) {
    using Soil = fdm::Domain<fdm::MohrCoulomb, fdm::PlaneStrain, fdm::LocalDamping, fdm::Mixed>;
    // 2 zones across the half width, 5 m x 3 m: 40 zones
    Soil soil = fdm::tresca_footing_soil<Soil>(fdm::footing_grid(
        {.footing = 1, .zones_footing = 2, .fine_beyond = 0.5, .fine_depth = 0.5, .width = 5, .depth = 3,
         .growth = 1.5, .edge_ratio = 2}));
    if (mass_scaling) soil.enable_mass_scaling(1.0);
    const fdm::PressureCycle c = fdm::pressure_cycle(
        soil, "footing", "footing",
        {.pressure = 0.8 * fdm::prandtl_factor * fdm::TrescaFootingSoil{}.c, .ramp_steps = ramp_steps,
         .hold_ratio = 1e-5, .hold_max_steps = 100'000});
    fmt::print("pressure cycle, {} masses, ramp {:>5} steps: settlement {:.4f} mm loaded, {:.4f} mm residual "
               "({} steps, converged {})\n",
               mass_scaling ? "scaled" : "physical", ramp_steps, 1e3 * c.loaded_settlement,
               1e3 * c.residual_settlement, c.steps, c.converged);
    return c;
}

}  // namespace

TEST_CASE("fdm mass scaling, plastic load cycle: a short ramp misses the static path's residual settlement, a long "
          "one reaches it",
          "[fdm][ramp]") {
    const fdm::PressureCycle fast = cycle(true, 1000), slow = cycle(true, 8000), slower = cycle(true, 16000);
    const fdm::PressureCycle physical = cycle(false, 8000);
    for (const fdm::PressureCycle* c : {&fast, &slow, &slower, &physical}) {
        CHECK(c->converged);
        // plastic: a residual settlement remains, below the one under load
        CHECK(c->residual_settlement > 0.1 * c->loaded_settlement);
        CHECK(c->residual_settlement < c->loaded_settlement);
    }
    const real reference = slower.residual_settlement;
    // too short: the end state is off by more than 4 % (measured 7.5 %)
    CHECK(std::abs(fast.residual_settlement / reference - 1) > 0.04);
    // long enough: doubling the ramp changes it by less than 1 % (measured 0.7 %) ...
    CHECK(std::abs(slow.residual_settlement / reference - 1) < 0.01);
    // ... and there the masses do not matter (measured 0.25 %)
    CHECK(std::abs(physical.residual_settlement / slow.residual_settlement - 1) < 0.005);
}

#pragma once
// The FDM-only twin of the stone column cell (scenes/stone_column.hpp): the same clay
// (mesh, Mohr-Coulomb, geostatic stress, supports) with the column an elastic
// continuum of a given modulus instead of particles, bonded to the clay, under a
// rigid rough platen (fdm::RigidFooting on the column's top nodes). Its initial
// stiffness is what the coupled model's should approach when the column material's
// modulus is the one the biaxial test measures (docs/results.md).
//
//   scenes::StoneColumnTwin<fdm::Axisymmetric> twin(spec, 50e6);
//   fdm::LoadSettlement r = twin.load(0.002);   // the pressure against settlement
//
// It owns the twin's domain; the cell's spec gives every clay and geometry value.
#include <cstddef>
#include <limits>
#include <numbers>
#include <vector>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/fdm/boundary.hpp"
#include "dfcouple/fdm/damping.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/footing.hpp"
#include "dfcouple/fdm/geometry.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/fdm/mohr_coulomb.hpp"
#include "dfcouple/scenes/stone_column.hpp"

namespace dfcouple::scenes {

template <class G>
class StoneColumnTwin {
public:
    using Soil = fdm::Domain<fdm::MohrCoulomb, G, fdm::LocalDamping>;

    /// The column: elastic (Mohr-Coulomb with no limit), modulus E_column (Pa), Poisson's
    /// ratio nu_column, bulk density grain_density x (1 - porosity).
    StoneColumnTwin(const StoneColumnSpec& s, real E_column, real nu_column = 0.3)
        : spec_((s.validate(), s)), soil_(make(s, E_column, nu_column)) {}

    /// Settles the twin under gravity (mass scaled, to an unbalanced ratio of 1e-5), then
    /// drives the platen down to `settlement` at `per_step` of settlement per step.
    fdm::LoadSettlement load(real settlement, real per_step = 2e-7) {
        require_positive("StoneColumnTwin settlement", settlement);
        soil_.enable_mass_scaling();
        const auto eq = soil_.solve(1e-5, 200000);
        if (!eq.converged)
            throw state_error(fmt::format("dfcouple: StoneColumnTwin: the twin did not settle under gravity "
                                          "(unbalanced ratio {} after {} steps)",
                                          eq.ratio, eq.steps));
        fdm::RigidFooting<Soil> platen(soil_, "platen", spec_.radius(), fdm::FootingBase::rough);
        fdm::LoadSettlementOptions o;
        o.settlement_per_step = per_step;
        o.max_settlement = settlement;
        o.plateau_window = settlement / 2;
        o.stop_at_plateau = false;
        o.record_every = 50;
        return fdm::load_settlement(platen, o);
    }

    [[nodiscard]] Soil& soil() noexcept { return soil_; }
    [[nodiscard]] const StoneColumnSpec& spec() const noexcept { return spec_; }

private:
    static Soil make(const StoneColumnSpec& s, real E_column, real nu_column) {
        require_positive("StoneColumnTwin E_column", E_column);
        if (!(nu_column >= 0 && nu_column < 0.5)) fail_input("StoneColumnTwin nu_column", nu_column, "must lie in [0, 0.5)");
        const real a = s.radius();
        auto [clay_x, ys] = clay_coordinates(s);
        // the column: zones of about zone_size from the axis to a, then the cell's clay
        const std::vector<real> col = graded_coordinates(0, a, s.zone_size, 1);
        std::vector<real> xs(col.begin(), col.end());
        xs.insert(xs.end(), clay_x.begin() + 1, clay_x.end());
        fdm::Mesh m = fdm::rectangle_grid(xs, ys);
        std::vector<std::size_t> top;
        for (std::size_t i : m.node_group("top"))
            if (m.node(i).x() <= a * (1 + 1e-12)) top.push_back(i);
        m.add_node_group("platen", top);
        const real g = s.gravity > 0 ? s.gravity : 9.81;
        const real rho = s.clay_unit_weight / g;
        Soil soil(std::move(m), {.E = s.clay_E, .nu = s.clay_nu, .cohesion = s.clay_cu, .friction = 0, .dilation = 0},
                  rho);
        const real rho_c = s.grain_density * (1 - s.porosity);
        const std::size_t column = soil.add_material(
            {.E = E_column, .nu = nu_column, .cohesion = std::numeric_limits<real>::max() / 4, .friction = 0,
             .dilation = 0},
            rho_c);
        (void)soil.assign_material([a](const Vec2& c) { return c.x() < a; }, column);
        soil.fix("bottom", fdm::Fix::xy);
        soil.fix("right", fdm::Fix::x);
        soil.fix("left", fdm::Fix::x);  // the axis
        soil.set_gravity(Vec2(0, -s.gravity));
        // geostatic: each material's own weight would need layers; the column's is the
        // clay's within 45 % (2 200 against 1 530 kg/m^3) and the platen load dwarfs both
        soil.initialize_stress(fdm::geostatic_stress(rho * s.gravity, 0, s.k0));
        return soil;
    }

    StoneColumnSpec spec_;
    Soil soil_;
};

}  // namespace dfcouple::scenes

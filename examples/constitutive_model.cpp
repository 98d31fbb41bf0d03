// Tour: writing a constitutive model and running it in the reference FDM.
//
// The model below is a hypoelastic soil whose moduli grow with the mean pressure,
// K = K0 (1 + p / p_ref), G = G0 (1 + p / p_ref) (constant Poisson's ratio). The
// update integrates the pressure exactly over the increment (a tangent update would
// drift on the large increments of the first, dynamic steps). In an oedometer the lateral stress is
// K0' sigma_v with K0' = nu / (1 - nu), so p = c' sigma_v with c' = (1 + 2 K0') / 3,
// and the settlement under a load q has the closed form
//   s = H p_ref / (M0 c') ln(1 + c' q / p_ref),   M0 = K0 + 4 G0 / 3.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <fmt/format.h>

#include "dfcouple/core/concepts.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/grid_generator.hpp"

// 1. The policy: separate params and per-zone state, a noexcept stress update.
struct PressureHardeningElastic {
    struct params {
        double K0 = 0, G0 = 0;  ///< moduli at zero mean pressure (Pa)
        double p_ref = 0;       ///< pressure that doubles them (Pa)
    };
    struct state {};
    static void validate(const params& p) {
        dfcouple::require_positive("PressureHardeningElastic.K0", p.K0);
        dfcouple::require_positive("PressureHardeningElastic.G0", p.G0);
        dfcouple::require_positive("PressureHardeningElastic.p_ref", p.p_ref);
    }
    /// Tension-positive stress; the mean pressure is p = -(sxx + syy + szz) / 3. Over an
    /// increment with volumetric strain ev the factor f = 1 + p / p_ref evolves as
    /// f0 exp(-K0 ev / p_ref); the moduli use its mean over the increment. Below zero
    /// pressure the moduli stay at K0, G0 (the model is meant for compression).
    static void update(const params& p, state&, dfcouple::SymTensor& s, const dfcouple::SymTensor& de) noexcept {
        const double pressure = -(s.xx + s.yy + s.zz) / 3;
        const double f0 = 1 + std::max(pressure, 0.0) / p.p_ref;
        const double x = p.K0 * (de.xx + de.yy + de.zz) / p.p_ref;
        const double f = std::abs(x) > 1e-12 ? f0 * -std::expm1(-x) / x : f0;
        const double K = p.K0 * f, G = p.G0 * f;
        const double ev = de.xx + de.yy + de.zz, lambda = K - 2 * G / 3;
        s.xx += lambda * ev + 2 * G * de.xx;
        s.yy += lambda * ev + 2 * G * de.yy;
        s.zz += lambda * ev + 2 * G * de.zz;
        s.xy += 2 * G * de.xy;
    }
    /// The stiffest the model gets in the run's range sets the p-wave speed: twice
    /// the moduli at zero pressure covers p up to p_ref.
    static double wave_modulus(const params& p) noexcept { return 2 * (p.K0 + 4 * p.G0 / 3); }
};
static_assert(dfcouple::ConstitutiveModel<PressureHardeningElastic>);

int main() try {
    namespace fdm = dfcouple::fdm;
    // 2. The scene: a 1 m x 2 m layer on a rigid base, smooth sides, load q on top.
    const double E = 4e6, nu = 0.3, W = 1, H = 2, q = 50e3, p_ref = 100e3;
    const PressureHardeningElastic::params prm{E / (3 * (1 - 2 * nu)), E / (2 * (1 + nu)), p_ref};
    fdm::Domain<PressureHardeningElastic> d(fdm::rectangle_grid(fdm::graded_axis(0, W, 2), fdm::graded_axis(0, H, 8)),
                                            prm, 1500.0);
    d.fix("bottom", fdm::Fix::xy);
    d.fix("left", fdm::Fix::x);
    d.fix("right", fdm::Fix::x);
    d.add_pressure("top", q);

    // 3. Solve to a small unbalanced-force ratio (local damping, the default).
    const fdm::SolveResult r = d.solve(1e-9, 400000);

    // 4. The report against the closed form.
    const double M0 = prm.K0 + 4 * prm.G0 / 3, c = (1 + 2 * nu / (1 - nu)) / 3;
    const double exact = H * p_ref / (M0 * c) * std::log(1 + c * q / p_ref);
    const double s = -d.node_displacement(d.mesh().node_group("top")[0]).y();
    fmt::print("pressure-hardening oedometer: {} steps (ratio {:.1e}), settlement {:.6e} m, closed form {:.6e} m, "
               "error {:.1e}\n",
               r.steps, r.ratio, s, exact, std::abs(s / exact - 1));
    return r.converged && std::abs(s / exact - 1) < 1e-2 ? 0 : 1;
} catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
}

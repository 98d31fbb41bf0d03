#pragma once
// The stable step of the coupled explicit system (docs/coupling.md derives it).
//
// With one common step the coupled system is a single central-difference
// integrator, stable for dt < 2 / omega_max. dfcouple bounds omega_max^2 by the sum
//   omega_C^2 + omega_I^2 + omega_D^2,
// omega_C = 2 / dt_C (continuum alone), omega_D = 2 / dt_D (discrete alone, walls
// rigid), omega_I^2 = max over interface nodes of K_node / M_node (the wall contact
// stiffness acting on the nodal mass, scaled as the slice scales the forces: k / t in
// plane strain, k r / t per radian in axisymmetry). For one particle on one wall this
// is the trace of the 2x2 system, an upper bound of its largest eigenvalue.
//
// With n > 1 substeps (the impulse splitting of couple/coupler.hpp) the window dt
// must also stay clear of the splitting's resonance with the fastest wall contact
// (dt omega_D near pi): dfcouple takes
//   omega^2 = omega_C^2 + 2 omega_I^2 + omega_D^2 (1/n^2 + 1/4),  dt <= 0.8 pi / omega_D,
// which the linear stability scan in docs/coupling.md shows conservative
// (first instability at 1.00 - 2.5 times the estimate over 3000 random systems).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "dfcouple/core/types.hpp"

namespace dfcouple {

struct CoupledStableStep {
    real continuum = std::numeric_limits<real>::infinity();  ///< dt_C, continuum alone (s)
    real discrete = std::numeric_limits<real>::infinity();   ///< dt_D, discrete alone with rigid walls (s)
    real interface_omega2 = 0;                               ///< omega_I^2 (1/s^2)
    int substeps = 1;
    real window = std::numeric_limits<real>::infinity();     ///< the coupled bound of the continuum step (s)
};

/// omega from a critical step: 2 / dt (0 for an unbounded step).
[[nodiscard]] inline real omega_of_critical_dt(real dt) noexcept { return std::isfinite(dt) && dt > 0 ? 2 / dt : 0; }

[[nodiscard]] inline CoupledStableStep coupled_stable_step(real dt_continuum, real dt_discrete, real omega_i2,
                                                           int substeps) noexcept {
    CoupledStableStep s{dt_continuum, dt_discrete, omega_i2, substeps, 0};
    const real wc = omega_of_critical_dt(dt_continuum);
    const real wd = omega_of_critical_dt(dt_discrete);
    real w2 = 0;
    real cap = std::numeric_limits<real>::infinity();
    if (substeps <= 1) {
        w2 = wc * wc + omega_i2 + wd * wd;
    } else {
        const real n = substeps;
        w2 = wc * wc + 2 * omega_i2 + wd * wd * (1 / (n * n) + 0.25);
        if (wd > 0) cap = 0.8 * std::numbers::pi / wd;
    }
    s.window = std::min(w2 > 0 ? 2 / std::sqrt(w2) : std::numeric_limits<real>::infinity(), cap);
    return s;
}

}  // namespace dfcouple

#pragma once
// The FDM's critical time step (the rule is documented in docs/fdm.md):
//   critical_dt = dt_constant * min over zones of A / (c_p d_max)
// (zone area over its longer diagonal, in the reference geometry; 0.566 h / c_p for a
// square of side h), with each zone's own c_p = sqrt(M / rho) of its material. Owns the
// rule and its constant; reads the mesh, the reference node positions and the
// materials, touches nothing.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "dfcouple/core/types.hpp"
#include "dfcouple/fdm/mesh.hpp"

namespace dfcouple::fdm {

/// The constant of the rule, pinned by the measured instability threshold, 1.26 to
/// 1.98 times the estimate (tests/test_fdm_stability.cpp, "[stability]").
inline constexpr real critical_dt_constant = 0.8;

/// A zone's area over its longer diagonal (reference geometry x0): its critical step is
/// critical_dt_constant times this over c_p.
[[nodiscard]] inline real zone_area_over_diagonal(const Mesh& mesh, const std::vector<Vec2>& x0, std::size_t z) {
    const Quad& q = mesh.zones()[z];
    const real dmax = std::max((x0[q[2]] - x0[q[0]]).norm(), (x0[q[3]] - x0[q[1]]).norm());
    return mesh.zone_area(z) / dmax;
}

/// The rule over all zones, each with its material's p-wave speed (materials: of_zone(z),
/// count(), wave_speed(m), as fdm::Materials). Evaluated per material first, as
/// critical_dt_constant * (min over the zones of m of A / d_max) / c_p,m, then the
/// minimum over the materials that have zones: the same value as zone by zone (the
/// rounding of * and / is monotonic), and with one material the operations of a
/// single-material domain.
template <class Materials>
[[nodiscard]] real critical_dt(const Mesh& mesh, const std::vector<Vec2>& x0, const Materials& materials) {
    std::vector<real> min_ratio(materials.count(), std::numeric_limits<real>::infinity());
    for (std::size_t z = 0; z < mesh.zone_count(); ++z) {
        real& r = min_ratio[materials.of_zone(z)];
        r = std::min(r, zone_area_over_diagonal(mesh, x0, z));
    }
    real dt = std::numeric_limits<real>::infinity();
    for (std::size_t m = 0; m < materials.count(); ++m)
        if (std::isfinite(min_ratio[m])) dt = std::min(dt, critical_dt_constant * min_ratio[m] / materials.wave_speed(m));
    return dt;
}

}  // namespace dfcouple::fdm

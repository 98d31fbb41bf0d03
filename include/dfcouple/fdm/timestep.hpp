#pragma once
// The FDM's critical time step (the rule is documented in docs/fdm.md):
//   critical_dt = dt_constant * min over zones of A / (c_p d_max)
// (zone area over its longer diagonal, in the reference geometry; 0.566 h / c_p for a
// square of side h). Owns the rule and its constant; reads the mesh and the reference
// node positions, touches nothing.
#include <algorithm>
#include <cstddef>
#include <vector>

#include "dfcouple/core/types.hpp"
#include "dfcouple/fdm/mesh.hpp"

namespace dfcouple::fdm {

/// The constant of the rule, pinned by the measured instability threshold, 1.26 to
/// 1.98 times the estimate (tests/test_fdm.cpp, "[stability]").
inline constexpr real critical_dt_constant = 0.8;

/// A zone's area over its longer diagonal (reference geometry x0): its critical step is
/// critical_dt_constant times this over c_p.
[[nodiscard]] inline real zone_area_over_diagonal(const Mesh& mesh, const std::vector<Vec2>& x0, std::size_t z) {
    const Quad& q = mesh.zone(z);
    const real dmax = std::max((x0[q[2]] - x0[q[0]]).norm(), (x0[q[3]] - x0[q[1]]).norm());
    return mesh.zone_area(z) / dmax;
}

}  // namespace dfcouple::fdm

#pragma once
// The nodal masses of fdm::Domain: the physical lumped masses (a third of each
// sub-zone triangle's mass to each of its corners, overlay weight 1/2) and FLAC's
// scaled masses for static solutions (enable_mass_scaling; the rule and its proof are
// in the comment of Domain::enable_mass_scaling and in docs/fdm-runtime.md). Owns
// nothing: free functions that read the mesh and the reference node positions and
// return the masses.
#include <cmath>
#include <cstddef>
#include <vector>

#include "dfcouple/core/types.hpp"
#include "dfcouple/fdm/force_pass.hpp"
#include "dfcouple/fdm/mesh.hpp"

namespace dfcouple::fdm {

/// Lumped nodal masses for a density per zone, rho_of_zone(z) (kg/m^3).
template <class Geometry, class RhoOfZone>
[[nodiscard]] std::vector<real> lumped_masses(const Mesh& mesh, const std::vector<Vec2>& x0, RhoOfZone&& rho_of_zone) {
    std::vector<real> m(mesh.node_count(), 0.0);
    for (std::size_t z = 0; z < mesh.zone_count(); ++z) {
        const Quad& q = mesh.zones()[z];
        const real rho = rho_of_zone(z);
        for (int t = 0; t < 4; ++t) {
            const Vec2& p0 = x0[q[zone_triangles[t][0]]];
            const Vec2& p1 = x0[q[zone_triangles[t][1]]];
            const Vec2& p2 = x0[q[zone_triangles[t][2]]];
            const real vol = 0.5 * cross(p1 - p0, p2 - p0) * Geometry::weight(p0.x() + p1.x() + p2.x());
            for (int k = 0; k < 3; ++k) m[q[zone_triangles[t][k]]] += 0.5 * rho * vol / 3;
        }
    }
    return m;
}

/// Scaled nodal masses that make steps of dt stable: per node
///   m_i = (dt^2 / 4) * amplification * sum over its triangles of (1/2) M V_t s_k S_t,
///   s_k = |b_x^k| + |b_y^k| (+ 1 / sum_x in axisymmetry), S_t = sum_k s_k,
/// with M = modulus_of_zone(z), the wave modulus of the zone's material (Pa).
template <class Geometry, class ModulusOfZone>
[[nodiscard]] std::vector<real> scaled_masses(const Mesh& mesh, const std::vector<Vec2>& x0,
                                              ModulusOfZone&& modulus_of_zone, real dt, real amplification) {
    std::vector<real> m(mesh.node_count(), 0.0);
    for (std::size_t z = 0; z < mesh.zone_count(); ++z) {
        const Quad& q = mesh.zones()[z];
        const real M = modulus_of_zone(z);
        for (int t = 0; t < 4; ++t) {
            const Vec2* p[3] = {&x0[q[zone_triangles[t][0]]], &x0[q[zone_triangles[t][1]]],
                                &x0[q[zone_triangles[t][2]]]};
            const real a2 = cross(*p[1] - *p[0], *p[2] - *p[0]);
            const real sum_x = p[0]->x() + p[1]->x() + p[2]->x();
            const real vol = 0.5 * a2 * Geometry::weight(sum_x);
            real sk[3], S = 0;
            for (int k = 0; k < 3; ++k) {
                const Vec2& pj = *p[(k + 1) % 3];
                const Vec2& pl = *p[(k + 2) % 3];
                sk[k] = (std::abs(pj.y() - pl.y()) + std::abs(pl.x() - pj.x())) / a2;
                if constexpr (Geometry::axisymmetric) sk[k] += 1 / sum_x;
                S += sk[k];
            }
            for (int k = 0; k < 3; ++k) m[q[zone_triangles[t][k]]] += 0.5 * M * vol * sk[k] * S;
        }
    }
    for (real& mi : m) mi *= 0.25 * dt * dt * amplification;
    return m;
}

}  // namespace dfcouple::fdm

#pragma once
// Diagnostics of fdm::Domain: free functions over read-only arrays of a domain (zone
// stress from its triangle stresses, zone centroid, kinetic energy, the unbalanced-
// force ratio of a step). Owns nothing and writes nothing.
#include <cstddef>
#include <utility>
#include <vector>

#include "dfcouple/core/types.hpp"
#include "dfcouple/fdm/force_pass.hpp"
#include "dfcouple/fdm/mesh.hpp"
#include "dfcouple/fdm/node_field.hpp"

namespace dfcouple::fdm {

/// Twice the signed area and the sum of the x of triangle t of zone q in the geometry
/// (gx, gy).
[[nodiscard]] inline std::pair<real, real> triangle_geometry(const Quad& q, const std::vector<real>& gx,
                                                             const std::vector<real>& gy, int t) {
    const std::size_t n0 = q[zone_triangles[t][0]], n1 = q[zone_triangles[t][1]], n2 = q[zone_triangles[t][2]];
    const real a2 = (gx[n1] - gx[n0]) * (gy[n2] - gy[n0]) - (gx[n2] - gx[n0]) * (gy[n1] - gy[n0]);
    return {a2, gx[n0] + gx[n1] + gx[n2]};
}

/// The volume (per unit thickness, or per radian) of triangle t of zone q.
template <class Geometry>
[[nodiscard]] real triangle_volume(const Quad& q, const std::vector<real>& gx, const std::vector<real>& gy, int t) {
    const auto [a2, sx] = triangle_geometry(q, gx, gy, t);
    return 0.5 * a2 * Geometry::weight(sx);
}

/// Zone stress from the four triangle stresses S[0..3]: the mean of its two overlays,
/// each the weighted mean of its triangles (weights: the triangle volumes in the
/// geometry gx, gy).
template <class Geometry>
[[nodiscard]] SymTensor zone_stress(const Quad& q, const std::vector<real>& gx, const std::vector<real>& gy,
                                    const SymTensor* S) {
    SymTensor s;
    for (int o = 0; o < 2; ++o) {
        const int t0 = 2 * o, t1 = t0 + 1;
        const real v0 = triangle_volume<Geometry>(q, gx, gy, t0), v1 = triangle_volume<Geometry>(q, gx, gy, t1);
        const real w0 = v0 / (v0 + v1), w1 = 1 - w0;
        s.xx += 0.5 * (w0 * S[t0].xx + w1 * S[t1].xx);
        s.yy += 0.5 * (w0 * S[t0].yy + w1 * S[t1].yy);
        s.zz += 0.5 * (w0 * S[t0].zz + w1 * S[t1].zz);
        s.xy += 0.5 * (w0 * S[t0].xy + w1 * S[t1].xy);
    }
    return s;
}

/// Area centroid of zone q in the geometry x.
[[nodiscard]] inline Vec2 zone_centroid(const Quad& q, const std::vector<Vec2>& x) {
    Vec2 c = Vec2::Zero();
    real a = 0;
    for (int t = 0; t < 2; ++t) {  // overlay A tiles the zone
        const Vec2& p0 = x[q[zone_triangles[t][0]]];
        const Vec2& p1 = x[q[zone_triangles[t][1]]];
        const Vec2& p2 = x[q[zone_triangles[t][2]]];
        const real at = 0.5 * cross(p1 - p0, p2 - p0);
        c += at * (p0 + p1 + p2) / 3;
        a += at;
    }
    return c / a;
}

/// Sum of m v^2 / 2 over the nodes.
[[nodiscard]] inline real kinetic_energy(const std::vector<real>& mass, const NodeField& v) {
    real e = 0;
    for (std::size_t i = 0; i < mass.size(); ++i) e += 0.5 * mass[i] * (v.x[i] * v.x[i] + v.y[i] * v.y[i]);
    return e;
}

/// The unbalanced-force ratio: the largest unbalanced force over the mean applied force
/// magnitude (sum_applied over nn nodes); 0 when nothing acts, 1 when only unbalanced
/// forces do.
[[nodiscard]] inline real unbalanced_ratio(real max_unbalanced, real sum_applied, std::size_t nn) noexcept {
    const real mean_applied = sum_applied / static_cast<real>(nn);
    return mean_applied > 0 ? max_unbalanced / mean_applied : (max_unbalanced > 0 ? 1 : 0);
}

}  // namespace dfcouple::fdm

#pragma once
// The zone force pass of fdm::Domain: per zone, the strain increments of its four
// sub-zone triangles from the nodal velocities, their stress update by the
// constitutive policy, and the zone's eight corner forces; and the node -> corner
// lists by which a node gathers its corner forces in ascending zone order (so that the
// sum does not depend on the thread count). Owns: the kernel's arithmetic (stateless;
// it writes the stresses, states and corner forces it is handed) and the corner lists.
// Touches nothing else of the domain.
//
// Each quad is two overlays of two constant-strain triangles (A: abc + acd, B: abd +
// bcd); docs/fdm.md has the equations. In plane strain the four triangles are the
// lanes of one vector (lanes.hpp: zone_lanes, the operations of the per-triangle
// zone_scalar lane by lane, so the same results; one division for the four gradients,
// and the corner forces summed per corner as vectors and stored as two, where the
// per-triangle code's eight scalar sums were read back as vectors before they had
// retired). The zone geometry (triangle gradients) is
// recomputed from the node coordinates in every step rather than stored: it costs a
// few flops per triangle but saves the memory traffic of 36 stored reals per zone, and
// it is the same code for small and large strain.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <utility>
#include <vector>

#include "dfcouple/core/constitutive_hooks.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/fdm/discretization.hpp"
#include "dfcouple/fdm/lanes.hpp"
#include "dfcouple/fdm/mesh.hpp"

namespace dfcouple::fdm {

/// The triangles of a zone by corner (a, b, c, d) = (0, 1, 2, 3): overlay A, then B.
inline constexpr std::array<std::array<int, 3>, 4> zone_triangles{{{0, 1, 2}, {0, 2, 3}, {0, 1, 3}, {1, 2, 3}}};

/// The material constants the zone loop hands to Constitutive::update: the params, or
/// the constants of the model's prepare() hook (core/constitutive_hooks.hpp).
using hooks::prepared_material;

/// The zone kernel over one constitutive, geometry and discretization policy.
template <class Constitutive, class Geometry, class Discretization>
struct ZoneKernel {
    using state = typename Constitutive::state;

    /// The kinematics of one sub-zone triangle (corners I, J, K of the zone, counter-
    /// clockwise): its edge vectors e_k = (y_j - y_l, x_l - x_j) (2A grad N_k, Gauss),
    /// twice its area, its strain increment (tensor shear) and rotation increment w dt.
    struct TriKin {
        real ex0, ex1, ex2, ey0, ey1, ey2, a2, wgt, spin;
    };
    template <int I, int J, int K>
    static TriKin kinematics(const real* px, const real* py, const real* vx, const real* vy, real dt,
                             SymTensor& de) noexcept {
        TriKin g;
        g.ex0 = py[J] - py[K];
        g.ex1 = py[K] - py[I];
        g.ex2 = py[I] - py[J];
        g.ey0 = px[K] - px[J];
        g.ey1 = px[I] - px[K];
        g.ey2 = px[J] - px[I];
        g.a2 = g.ey2 * g.ex1 - g.ey1 * g.ex2;  // (x_j - x_i)(y_k - y_i) - (x_k - x_i)(y_j - y_i)
        const real ia = dt / g.a2;
        const real lxx = (vx[I] * g.ex0 + vx[J] * g.ex1 + vx[K] * g.ex2) * ia;
        const real lxy = (vx[I] * g.ey0 + vx[J] * g.ey1 + vx[K] * g.ey2) * ia;
        const real lyx = (vy[I] * g.ex0 + vy[J] * g.ex1 + vy[K] * g.ex2) * ia;
        const real lyy = (vy[I] * g.ey0 + vy[J] * g.ey1 + vy[K] * g.ey2) * ia;
        const real sum_x = px[I] + px[J] + px[K];
        de = {lxx, lyy, Geometry::out_of_plane_rate(vx[I] + vx[J] + vx[K], sum_x) * dt, 0.5 * (lxy + lyx)};
        g.spin = 0.5 * (lyx - lxy);
        g.wgt = Geometry::weight(sum_x);
        return g;
    }

    /// The model updates a zone's four triangles in one call (update_zone), e.g. to
    /// overlap their square roots; else update() per triangle.
    template <class Material>
    static constexpr bool zone_update =
        requires(const Material& m, state* st, SymTensor* s, const SymTensor* de) {
            Constitutive::update_zone(m, st, s, de);
        };

    /// The Jaumann rotation of a stress in large strain by phi = atan(w dt).
    [[gnu::always_inline]] static void rotate(const TriKin& g, SymTensor& s) noexcept {
        // cos 2 phi and sin 2 phi, exactly orthogonal
        const real th = g.spin, d = 1 / (1 + th * th);
        const real c2 = (1 - th * th) * d, s2 = 2 * th * d;
        const real m = 0.5 * (s.xx + s.yy), h = 0.5 * (s.xx - s.yy);
        const real sxx = m + h * c2 - s.xy * s2, syy = m - h * c2 + s.xy * s2, sxy = h * s2 + s.xy * c2;
        s.xx = sxx;
        s.yy = syy;
        s.xy = sxy;
    }

    /// Stress update of one triangle (Jaumann rotation first in large strain) and its
    /// corner forces (corner_forces).
    template <bool Large, int I, int J, int K, class Material>
    static void forces(const Material& mat, const TriKin& g, const SymTensor& de, SymTensor& S, state& st, real* fx,
                       real* fy) noexcept {
        SymTensor s = S;
        if constexpr (Large) rotate(g, s);
        Constitutive::update(mat, st, s, de);
        S = s;
        corner_forces<I, J, K>(g, s, fx, fy);
    }
    /// The corner forces of a triangle of stress s: -V sigma grad N_k with overlay weight
    /// 1/2, i.e. -(w / 4) sigma e_k (w the geometry weight), added to the zone's corners
    /// I, J, K.
    template <int I, int J, int K>
    [[gnu::always_inline]] static void corner_forces(const TriKin& g, const SymTensor& s, real* fx, real* fy) noexcept {
        const real c = 0.25 * g.wgt;
        const real f0x = c * (s.xx * g.ex0 + s.xy * g.ey0), f0y = c * (s.xy * g.ex0 + s.yy * g.ey0);
        const real f1x = c * (s.xx * g.ex1 + s.xy * g.ey1), f1y = c * (s.xy * g.ex1 + s.yy * g.ey1);
        const real f2x = -(f0x + f1x), f2y = -(f0y + f1y);  // e_0 + e_1 + e_2 = 0
        fx[I] -= f0x;
        fx[J] -= f1x;
        fx[K] -= f2x;
        fy[I] -= f0y;
        fy[J] -= f1y;
        fy[K] -= f2y;
        if constexpr (Geometry::axisymmetric) {
            const real hoop = s.zz * g.a2 / 12;  // 0.5 sigma_tt A / 3 per corner
            fx[I] -= hoop;
            fx[J] -= hoop;
            fx[K] -= hoop;
        }
    }

    /// One zone: strain increments, stress updates and the 8 corner forces (into cf).
    /// Returns false when a triangle is inverted or degenerate (checked in large strain).
    /// Plane strain: the four triangles as vector lanes (zone_lanes); axisymmetry: one
    /// triangle after the other (zone_scalar). The two give the same bits.
    template <bool Large, class Material>
    static bool zone(const Material& mat, const std::array<std::uint32_t, 4>& q, const real* X, const real* Y,
                     const real* VX, const real* VY, SymTensor* S, state* ST, real* cf, real dt) noexcept {
        if constexpr (Geometry::axisymmetric)
            return zone_scalar<Large>(mat, q, X, Y, VX, VY, S, ST, cf, dt);
        else
            return zone_lanes<Large>(mat, q, X, Y, VX, VY, S, ST, cf, dt);
    }

    /// The model updates the four triangles as vector lanes (update_lanes, lanes.hpp).
    template <class Material>
    static constexpr bool lane_update = requires(const Material& m, state* st, lanes::V4& v, const lanes::V4& c) {
        Constitutive::update_lanes(m, st, v, v, v, v, c, c, c, c);
    };

    /// zone() with the four triangles as the lanes of one vector (plane strain): the
    /// operations of zone_scalar per lane, in the same order; one division for the four
    /// gradients, one for the two overlays' mean volumetric strain (and one for the four
    /// rotations in large strain). The stress update is the model's update_lanes, or
    /// else its update_zone or update per triangle on the stresses in memory.
    template <bool Large, class Material>
    [[gnu::always_inline]] static bool zone_lanes(const Material& mat, const std::array<std::uint32_t, 4>& q,
                                                  const real* X, const real* Y, const real* VX, const real* VY,
                                                  SymTensor* S, state* ST, real* cf, real dt) noexcept {
        static_assert(!Geometry::axisymmetric, "zone_lanes: plane strain only");
        using lanes::V4;
        const V4 px{X[q[0]], X[q[1]], X[q[2]], X[q[3]]}, py{Y[q[0]], Y[q[1]], Y[q[2]], Y[q[3]]};
        const V4 pu{VX[q[0]], VX[q[1]], VX[q[2]], VX[q[3]]}, pv{VY[q[0]], VY[q[1]], VY[q[2]], VY[q[3]]};
        // the corners I, J, K of the triangles abc, acd, abd, bcd
#define DFCOUPLE_FDM_IJK(v) \
    const V4 v##i = __builtin_shufflevector(p##v, p##v, 0, 0, 0, 1); \
    const V4 v##j = __builtin_shufflevector(p##v, p##v, 1, 2, 1, 2); \
    const V4 v##k = __builtin_shufflevector(p##v, p##v, 2, 3, 3, 3)
        DFCOUPLE_FDM_IJK(x);
        DFCOUPLE_FDM_IJK(y);
        DFCOUPLE_FDM_IJK(u);
        DFCOUPLE_FDM_IJK(v);
#undef DFCOUPLE_FDM_IJK
        // kinematics()
        const V4 ex0 = yj - yk, ex1 = yk - yi, ex2 = yi - yj;
        const V4 ey0 = xk - xj, ey1 = xi - xk, ey2 = xj - xi;
        const V4 a2 = ey2 * ex1 - ey1 * ex2;
        const V4 ia = dt / a2;
        const V4 lxx = (ui * ex0 + uj * ex1 + uk * ex2) * ia;
        const V4 lxy = (ui * ey0 + uj * ey1 + uk * ey2) * ia;
        const V4 lyx = (vi * ex0 + vj * ex1 + vk * ex2) * ia;
        const V4 lyy = (vi * ey0 + vj * ey1 + vk * ey2) * ia;
        V4 dxx = lxx, dyy = lyy;
        const V4 dzz = V4{} + Geometry::out_of_plane_rate(0, 0) * dt, dxy = 0.5 * (lxy + lyx);
        const real wgt = Geometry::weight(0);
        // Discretization::combine (per overlay: lanes 0, 1 and 2, 3)
        if constexpr (std::is_same_v<Discretization, Mixed>) {
            const V4 w = 0.5 * a2 * wgt;
            const V4 vol = dxx + dyy;  // PlaneStrain::volumetric
            const V4 wv = w * vol;
            // the pair's sum in both its lanes (addition commutes: the same bits in both)
            const V4 mean = (wv + __builtin_shufflevector(wv, wv, 1, 0, 3, 2)) /
                            (w + __builtin_shufflevector(w, w, 1, 0, 3, 2));
            const V4 dv = mean - vol;
            dxx += 0.5 * dv;  // PlaneStrain::add_volumetric
            dyy += 0.5 * dv;
        } else {
            static_assert(std::is_same_v<Discretization, ConstantStrain>, "zone_lanes: a discretization it knows");
        }
        V4 sxx, syy, szz, sxy;
        const auto rotate_lanes = [&] {
            const V4 th = 0.5 * (lyx - lxy);  // the spin w dt
            const V4 d = 1 / (1 + th * th);
            const V4 c2 = (1 - th * th) * d, s2 = 2 * th * d;
            const V4 m = 0.5 * (sxx + syy), h = 0.5 * (sxx - syy);
            const V4 rxx = m + h * c2 - sxy * s2, ryy = m - h * c2 + sxy * s2, rxy = h * s2 + sxy * c2;
            sxx = rxx;
            syy = ryy;
            sxy = rxy;
        };
        if constexpr (lane_update<Material>) {
            lanes::load(S, sxx, syy, szz, sxy);
            if constexpr (Large) rotate_lanes();
            Constitutive::update_lanes(mat, ST, sxx, syy, szz, sxy, dxx, dyy, dzz, dxy);
            lanes::store(S, sxx, syy, szz, sxy);
        } else {
            if constexpr (Large) {
                lanes::load(S, sxx, syy, szz, sxy);
                rotate_lanes();
                lanes::store(S, sxx, syy, szz, sxy);
            }
            std::array<SymTensor, 4> de;
            lanes::store(de.data(), dxx, dyy, dzz, dxy);
            if constexpr (zone_update<Material>) {
                Constitutive::update_zone(mat, ST, S, de.data());
            } else {
                for (int t = 0; t < 4; ++t) {
                    SymTensor s = S[t];
                    Constitutive::update(mat, ST[t], s, de[t]);
                    S[t] = s;
                }
            }
            lanes::load_scalar(S, sxx, syy, szz, sxy);
        }
        // corner_forces(): per triangle, the forces of its corners I, J, K
        const real c = 0.25 * wgt;
        const V4 f0x = c * (sxx * ex0 + sxy * ey0), f0y = c * (sxy * ex0 + syy * ey0);
        const V4 f1x = c * (sxx * ex1 + sxy * ey1), f1y = c * (sxy * ex1 + syy * ey1);
        const V4 f2x = -(f0x + f1x), f2y = -(f0y + f1y);
        // per corner a, b, c, d its triangles' forces in triangle order: a: (abc I, acd I,
        // abd I), b: (abc J, abd J, bcd I), c: (abc K, acd J, bcd J), d: (acd K, abd K, bcd K)
        const auto corners = [](const V4& f0, const V4& f1, const V4& f2, V4& out) {
            const V4 p = __builtin_shufflevector(__builtin_shufflevector(f0, f1, 0, 4, 0, 4), f2, 0, 1, 4, 5);
            const V4 r = __builtin_shufflevector(__builtin_shufflevector(f0, f1, 1, 6, 5, 5), f2, 0, 1, 2, 6);
            const V4 t = __builtin_shufflevector(__builtin_shufflevector(f0, f1, 2, 3, 7, 7), f2, 0, 1, 2, 7);
            out = V4{} - p;
            out -= r;
            out -= t;
        };
        V4 fx, fy;
        corners(f0x, f1x, f2x, fx);
        corners(f0y, f1y, f2y, fy);
        const V4 lo = __builtin_shufflevector(fx, fy, 0, 4, 1, 5), hi = __builtin_shufflevector(fx, fy, 2, 6, 3, 7);
        std::memcpy(cf, &lo, sizeof(V4));
        std::memcpy(cf + 4, &hi, sizeof(V4));
        if constexpr (Large) return a2[0] > 0 && a2[1] > 0 && a2[2] > 0 && a2[3] > 0;
        return true;
    }

    /// zone() one triangle after the other (axisymmetry; and the reference zone_lanes
    /// is tested against).
    template <bool Large, class Material>
    static bool zone_scalar(const Material& mat, const std::array<std::uint32_t, 4>& q, const real* X, const real* Y,
                            const real* VX, const real* VY, SymTensor* S, state* ST, real* cf, real dt) noexcept {
        const real px[4]{X[q[0]], X[q[1]], X[q[2]], X[q[3]]};
        const real py[4]{Y[q[0]], Y[q[1]], Y[q[2]], Y[q[3]]};
        const real vx[4]{VX[q[0]], VX[q[1]], VX[q[2]], VX[q[3]]};
        const real vy[4]{VY[q[0]], VY[q[1]], VY[q[2]], VY[q[3]]};
        std::array<SymTensor, 4> de;
        // triangles abc, acd (overlay A), abd, bcd (overlay B): = zone_triangles
        const TriKin g0 = kinematics<0, 1, 2>(px, py, vx, vy, dt, de[0]);
        const TriKin g1 = kinematics<0, 2, 3>(px, py, vx, vy, dt, de[1]);
        const TriKin g2 = kinematics<0, 1, 3>(px, py, vx, vy, dt, de[2]);
        const TriKin g3 = kinematics<1, 2, 3>(px, py, vx, vy, dt, de[3]);
        const std::array<real, 4> w{0.5 * g0.a2 * g0.wgt, 0.5 * g1.a2 * g1.wgt, 0.5 * g2.a2 * g2.wgt,
                                    0.5 * g3.a2 * g3.wgt};
        Discretization::template combine<Geometry>(de, w);
        real fx[4]{0, 0, 0, 0}, fy[4]{0, 0, 0, 0};
        if constexpr (zone_update<Material>) {
            // in place: a local copy would be written piecewise and read back whole
            // (a store-forwarding stall per triangle)
            if constexpr (Large) {
                rotate(g0, S[0]);
                rotate(g1, S[1]);
                rotate(g2, S[2]);
                rotate(g3, S[3]);
            }
            Constitutive::update_zone(mat, ST, S, de.data());
            corner_forces<0, 1, 2>(g0, S[0], fx, fy);
            corner_forces<0, 2, 3>(g1, S[1], fx, fy);
            corner_forces<0, 1, 3>(g2, S[2], fx, fy);
            corner_forces<1, 2, 3>(g3, S[3], fx, fy);
        } else {
            forces<Large, 0, 1, 2>(mat, g0, de[0], S[0], ST[0], fx, fy);
            forces<Large, 0, 2, 3>(mat, g1, de[1], S[1], ST[1], fx, fy);
            forces<Large, 0, 1, 3>(mat, g2, de[2], S[2], ST[2], fx, fy);
            forces<Large, 1, 2, 3>(mat, g3, de[3], S[3], ST[3], fx, fy);
        }
        for (int k = 0; k < 4; ++k) {
            cf[2 * k] = fx[k];
            cf[2 * k + 1] = fy[k];
        }
        if constexpr (Large) return g0.a2 > 0 && g1.a2 > 0 && g2.a2 > 0 && g3.a2 > 0;
        return true;
    }
};

/// Per node, the offsets into the corner-force array (8 reals per zone: x, y of corners
/// a, b, c, d) of its zone corners, in ascending zone order (CSR); and the zones' nodes
/// as 32-bit indices (half the traffic of the zone loop).
struct CornerLists {
    std::vector<std::uint32_t> begin, corner;
    std::vector<std::array<std::uint32_t, 4>> zone_nodes;

    CornerLists() = default;
    explicit CornerLists(const Mesh& mesh) {
        const std::size_t nn = mesh.node_count(), nz = mesh.zone_count();
        begin.assign(nn + 1, 0);
        for (std::size_t z = 0; z < nz; ++z)
            for (int k = 0; k < 4; ++k) ++begin[mesh.zones()[z][k] + 1];
        for (std::size_t i = 0; i < nn; ++i) begin[i + 1] += begin[i];
        corner.assign(4 * nz, 0);
        std::vector<std::uint32_t> next(begin.begin(), begin.end() - 1);
        for (std::size_t z = 0; z < nz; ++z)
            for (int k = 0; k < 4; ++k) corner[next[mesh.zones()[z][k]]++] = static_cast<std::uint32_t>(8 * z + 2 * k);
        zone_nodes.resize(nz);
        for (std::size_t z = 0; z < nz; ++z)
            for (int k = 0; k < 4; ++k) zone_nodes[z][k] = static_cast<std::uint32_t>(mesh.zones()[z][k]);
    }

    /// Adds node i's corner forces cf to (fx, fy) and their magnitudes per component to
    /// (ax, ay), in ascending zone order; CB, CO: begin and corner (raw, for the hot loop).
    /// The (x, y) pairs as the lanes of one vector (the same additions per lane).
    static void gather(const std::uint32_t* CB, const std::uint32_t* CO, const real* cf, std::size_t i, real& fx,
                       real& fy, real& ax, real& ay) noexcept {
        using V2 = real __attribute__((vector_size(2 * sizeof(real))));
        V2 f{fx, fy}, a{ax, ay};
        const auto add = [&](std::uint32_t o) {
            V2 p;
            std::memcpy(&p, cf + o, sizeof(V2));
            f += p;
            a += (p < 0 ? -p : p);
        };
        const std::uint32_t b = CB[i], e = CB[i + 1];
        if (e - b == 4) {  // an interior node of a quad mesh: unrolled
            add(CO[b]);
            add(CO[b + 1]);
            add(CO[b + 2]);
            add(CO[b + 3]);
        } else {
            for (std::uint32_t c = b; c < e; ++c) add(CO[c]);
        }
        fx = f[0];
        fy = f[1];
        ax = a[0];
        ay = a[1];
    }
    void gather(const real* cf, std::size_t i, real& fx, real& fy, real& ax, real& ay) const noexcept {
        gather(begin.data(), corner.data(), cf, i, fx, fy, ax, ay);
    }
};

}  // namespace dfcouple::fdm

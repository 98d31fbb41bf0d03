#pragma once
// fdm::MohrCoulomb: elastic-perfectly plastic Mohr-Coulomb with non-associated flow
// and a tension cut-off, as a ConstitutiveModel policy, returned as FLAC does it in
// principal stresses, plus the returns to the edges of the hexagonal cone.
//
// Conventions (as the project): stress tension positive, de.xy the tensor shear
// strain (half the engineering gamma_xy), de.zz the out-of-plane (plane strain: 0)
// or hoop increment. Principal stresses are ordered s1 <= s2 <= s3, so s1 is the
// MOST COMPRESSIVE one (FLAC's order; sigma_zz is one of the three). With
//   N_phi = (1 + sin phi) / (1 - sin phi),  N_psi = (1 + sin psi) / (1 - sin psi),
// the surfaces (FLAC's signs: a surface is violated when its f < 0) are
//   shear    f_s = s1 - s3 N_phi + 2 c sqrt(N_phi),   flow potential g_s = s1 - s3 N_psi
//   tension  f_t = sigma_t - s3,                      flow potential g_t = -s3
// so that in triaxial compression (s1 axial, s2 = s3 = -p) the strength is
//   s3 - s1 = 2 c sqrt(N_phi) + (N_phi - 1) p.
// The plastic strain of a shear return is proportional to (-1, 0, N_psi) in (1, 2, 3):
// its volumetric part over its maximum shear e3 - e1 is sin psi.
//
// The return: elastic trial, principal stresses of the trial (in-plane 2x2 plus zz),
// FLAC's decision between shear and tension by the sign of the bisector function
//   h = s3 - sigma_t + alpha_P (s1 - sigma_P),  alpha_P = sqrt(1 + N_phi^2) + N_phi,
//   sigma_P = sigma_t N_phi - 2 c sqrt(N_phi),
// (h > 0: tension first, else shear first), then the single-surface return. Beyond
// FLAC: when that return would break the principal order (s1 > s2, or s2 > s3), the
// return goes to the edge s1 = s2 (triaxial extension) or s2 = s3 (triaxial
// compression) with two plastic multipliers (Koiter), and a shear return that ends
// beyond the cut-off goes to the shear-tension corner. All surfaces are linear in
// the principal stresses, so each return is exact (no iteration). The principal
// directions do not change; the stress is rotated back to x-y.
//
// phi = 0 is Tresca (N_phi = 1, s3 - s1 = 2c). The tension cut-off sigma_t defaults
// to the apex of the cone c / tan phi (a larger value is an error); with phi = 0 and no
// sigma_t given there is no cut-off.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <utility>

#include "dfcouple/core/concepts.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::fdm {

struct MohrCoulomb {
    struct params {
        real E = 0;          ///< Young's modulus (Pa), > 0
        real nu = 0;         ///< Poisson's ratio, in (-1, 0.5)
        real cohesion = 0;   ///< c (Pa), >= 0
        real friction = 0;   ///< phi (degrees), in [0, 90)
        real dilation = 0;   ///< psi (degrees), in [0, phi]
        /// sigma_t (Pa, tension positive), >= 0; infinity (the default) means the apex
        /// c / tan phi. A finite value above the apex is an input error.
        real tension = std::numeric_limits<real>::infinity();
        [[nodiscard]] real bulk() const noexcept { return E / (3 * (1 - 2 * nu)); }
        [[nodiscard]] real shear() const noexcept { return E / (2 * (1 + nu)); }
        [[nodiscard]] real oedometric() const noexcept { return bulk() + 4 * shear() / 3; }
        [[nodiscard]] real n_phi() const noexcept { return n_of(friction); }
        [[nodiscard]] real n_psi() const noexcept { return n_of(dilation); }
        /// The tension cut-off in effect: min(tension, c / tan phi) (infinity if none).
        [[nodiscard]] real tension_cutoff() const noexcept {
            if (friction <= 0) return tension;
            const real apex = cohesion / std::tan(friction * std::numbers::pi / 180);
            return tension < apex ? tension : apex;
        }
        [[nodiscard]] static real n_of(real deg) noexcept {
            const real s = std::sin(deg * std::numbers::pi / 180);
            return (1 + s) / (1 - s);
        }
    };

    /// Plastic flags (bits of state::flags).
    enum flag : std::uint8_t {
        shear_now = 1,     ///< yielded in shear in the last update
        tension_now = 2,   ///< yielded in tension in the last update
        shear_past = 4,    ///< yielded in shear at some update
        tension_past = 8,  ///< yielded in tension at some update
    };

    struct state {
        std::uint8_t flags = 0;
        /// Accumulated plastic shear strain (FLAC's measure): the sum over the shear
        /// returns of sqrt(1/2 sum_i (de_i^p - de_m^p)^2), de_m^p = (sum_i de_i^p) / 3.
        real plastic_shear = 0;
        [[nodiscard]] bool shear() const noexcept { return (flags & shear_now) != 0; }
        [[nodiscard]] bool tension() const noexcept { return (flags & tension_now) != 0; }
        [[nodiscard]] bool elastic() const noexcept { return (flags & (shear_now | tension_now)) == 0; }
    };

    static void validate(const params& p) {
        require_positive("fdm::MohrCoulomb E", p.E);
        if (!std::isfinite(p.nu) || p.nu >= 0.5)
            fail_input("fdm::MohrCoulomb nu", p.nu,
                       "must be < 0.5 (nu = 0.5 is incompressible; use e.g. 0.499 with the mixed discretization)");
        if (p.nu <= -1) fail_input("fdm::MohrCoulomb nu", p.nu, "must be > -1 (the shear modulus must be positive)");
        require_non_negative("fdm::MohrCoulomb cohesion", p.cohesion);
        if (!(p.friction >= 0 && p.friction < 90))
            fail_input("fdm::MohrCoulomb friction", p.friction, "must lie in [0, 90) degrees");
        if (!(p.dilation >= 0 && p.dilation <= p.friction))
            fail_input("fdm::MohrCoulomb dilation", p.dilation,
                       "must lie in [0, friction] degrees (psi <= phi)");
        if (std::isnan(p.tension) || p.tension < 0)
            fail_input("fdm::MohrCoulomb tension", p.tension,
                       "must be >= 0 (infinity: the apex c / tan phi)");
        if (std::isfinite(p.tension) && p.friction > 0) {
            const real apex = p.cohesion / std::tan(p.friction * std::numbers::pi / 180);
            if (p.tension > apex)
                fail_input("fdm::MohrCoulomb tension", p.tension,
                           fmt::format("must not exceed the cone's apex c / tan phi = {:.6g} Pa (leave it infinite "
                                       "for the apex)",
                                       apex));
        }
    }

    [[nodiscard]] static real wave_modulus(const params& p) noexcept { return p.oedometric(); }

    /// The constants update() needs, computed once per step by fdm::Domain (its
    /// prepare() hook) instead of in every call; the same operations, so the same bits.
    struct prepared {
        real G = 0, K = 0, nphi = 1, npsi = 1, st_cut = 0, cohesion = 0;
    };
    [[nodiscard]] static prepared prepare(const params& p) noexcept {
        return {p.shear(), p.bulk(), p.n_phi(), p.n_psi(), p.tension_cutoff(), p.cohesion};
    }
    static void update(const params& p, state& st, SymTensor& s, const SymTensor& de) noexcept {
        update(prepare(p), st, s, de);
    }

    static void update(const prepared& p, state& st, SymTensor& s, const SymTensor& de) noexcept {
        const real G = p.G, K = p.K;
        const real a1 = K + 4 * G / 3, a2 = K - 2 * G / 3;
        // Elastic trial.
        {
            const real l = a2 * (de.xx + de.yy + de.zz);
            s.xx += l + 2 * G * de.xx;
            s.yy += l + 2 * G * de.yy;
            s.zz += l + 2 * G * de.zz;
            s.xy += 2 * G * de.xy;
        }
        st.flags &= static_cast<std::uint8_t>(~(shear_now | tension_now));

        // Principal stresses: slot 0 the in-plane minor, 1 the in-plane major, 2 zz.
        const real cen = (s.xx + s.yy) / 2, hd = (s.xx - s.yy) / 2;
        const real rad = std::hypot(hd, s.xy);
        const real cos2 = rad > 0 ? hd / rad : 1, sin2 = rad > 0 ? s.xy / rad : 0;
        const std::array<real, 3> slot{cen - rad, cen + rad, s.zz};
        std::array<int, 3> ix{0, 1, 2};  // ix[k]: the slot of principal k (s1 <= s2 <= s3)
        if (slot[ix[2]] < slot[ix[1]]) std::swap(ix[1], ix[2]);
        if (slot[ix[1]] < slot[ix[0]]) std::swap(ix[0], ix[1]);
        if (slot[ix[2]] < slot[ix[1]]) std::swap(ix[1], ix[2]);
        const Vec3 sig{slot[ix[0]], slot[ix[1]], slot[ix[2]]};

        const real nphi = p.nphi, npsi = p.npsi, sq = std::sqrt(nphi);
        const real kc = 2 * p.cohesion * sq;
        const real st_cut = p.st_cut;
        const bool has_t = std::isfinite(st_cut);
        const real scale = std::abs(sig[0]) + std::abs(sig[2]) + p.cohesion;
        const real tol = 1e-12 * scale;

        // Surfaces as F = n . sigma - k (positive: violated), flow m (de^p = lambda m).
        const std::array<Surface, 6> surf{{
            {{-1, 0, nphi}, {-1, 0, npsi}, kc, true},   // S13: -f_s
            {{-1, nphi, 0}, {-1, npsi, 0}, kc, true},   // S12: the s2 = s3 neighbour
            {{0, -1, nphi}, {0, -1, npsi}, kc, true},   // S23: the s1 = s2 neighbour
            {{0, 0, 1}, {0, 0, 1}, st_cut, false},      // T3: -f_t
            {{0, 1, 0}, {0, 1, 0}, st_cut, false},      // T2
            {{1, 0, 0}, {1, 0, 0}, st_cut, false},      // T1
        }};
        auto value = [&](int k, const Vec3& x) {
            const Surface& f = surf[static_cast<std::size_t>(k)];
            return f.n[0] * x[0] + f.n[1] * x[1] + f.n[2] * x[2] - f.k;
        };
        const bool viol_s = value(S13, sig) > tol;
        const bool viol_t = has_t && value(T3, sig) > tol;
        if (!viol_s && !viol_t) return;

        bool tension_first = false;
        if (viol_t) {
            if (!viol_s) {
                tension_first = true;
            } else {
                const real aP = std::sqrt(1 + nphi * nphi) + nphi, sP = st_cut * nphi - kc;
                tension_first = sig[2] - st_cut + aP * (sig[0] - sP) > 0;
            }
        }
        using Set = std::array<int, 4>;  // active surfaces, -1 terminated
        static constexpr std::array<Set, 9> shear_order{{{S13, -1, -1, -1},
                                                         {S13, S23, -1, -1},
                                                         {S13, S12, -1, -1},
                                                         {S13, T3, -1, -1},
                                                         {S13, S23, T3, -1},
                                                         {S13, T3, T2, -1},
                                                         {T3, -1, -1, -1},
                                                         {T3, T2, -1, -1},
                                                         {T3, T2, T1, -1}}};
        static constexpr std::array<Set, 9> tension_order{{{T3, -1, -1, -1},
                                                           {T3, T2, -1, -1},
                                                           {T3, T2, T1, -1},
                                                           {S13, T3, -1, -1},
                                                           {S13, T3, T2, -1},
                                                           {S13, S23, T3, -1},
                                                           {S13, -1, -1, -1},
                                                           {S13, S23, -1, -1},
                                                           {S13, S12, -1, -1}}};
        const auto& order = tension_first ? tension_order : shear_order;
        // Past FLAC's order (reached near the apex, where every surface meets): every
        // pair and triple of surfaces; the first admissible return wins, else the least
        // inadmissible one.
        static constexpr std::array<Set, 35> rest = [] {
            std::array<Set, 35> r{};
            std::size_t q = 0;
            for (int i = 0; i < 6; ++i)
                for (int j = i + 1; j < 6; ++j) r[q++] = Set{i, j, -1, -1};
            for (int i = 0; i < 6; ++i)
                for (int j = i + 1; j < 6; ++j)
                    for (int k = j + 1; k < 6; ++k) r[q++] = Set{i, j, k, -1};
            return r;
        }();

        Vec3 best = sig, best_eps{0, 0, 0};
        bool have = false, best_s = false, best_t = false;
        real best_bad = std::numeric_limits<real>::infinity();
        for (std::size_t q = 0; q < order.size() + rest.size(); ++q) {
            const Set& set = q < order.size() ? order[q] : rest[q - order.size()];
            int n = 0;
            bool usable = true;
            while (n < 4 && set[static_cast<std::size_t>(n)] >= 0) {
                if (!has_t && set[static_cast<std::size_t>(n)] >= T3) usable = false;
                ++n;
            }
            if (!usable) continue;
            // A_ij = n_i . D m_j, rhs F_i(trial); D m = a2 (sum m) 1 + (a1 - a2) m.
            std::array<Vec3, 3> dm{};
            real A[3][3] = {}, b[3] = {};
            for (int j = 0; j < n; ++j) {
                const Vec3& m = surf[static_cast<std::size_t>(set[static_cast<std::size_t>(j)])].m;
                const real sm = m[0] + m[1] + m[2];
                for (int c = 0; c < 3; ++c) dm[static_cast<std::size_t>(j)][c] = a2 * sm + (a1 - a2) * m[c];
            }
            for (int i = 0; i < n; ++i) {
                const Surface& f = surf[static_cast<std::size_t>(set[static_cast<std::size_t>(i)])];
                b[i] = value(set[static_cast<std::size_t>(i)], sig);
                for (int j = 0; j < n; ++j) {
                    const Vec3& d = dm[static_cast<std::size_t>(j)];
                    A[i][j] = f.n[0] * d[0] + f.n[1] * d[1] + f.n[2] * d[2];
                }
            }
            real lam[3] = {};
            if (!solve(A, b, lam, n, a1)) continue;
            Vec3 x = sig, eps{0, 0, 0};
            bool any_s = false, any_t = false;
            real bad = 0;  // the largest breach: negative multiplier, order, a surface
            for (int j = 0; j < n; ++j) {
                const int k = set[static_cast<std::size_t>(j)];
                const Surface& f = surf[static_cast<std::size_t>(k)];
                bad = std::max(bad, -lam[j] * a1);
                for (int c = 0; c < 3; ++c) {
                    x[c] -= lam[j] * dm[static_cast<std::size_t>(j)][c];
                    if (f.is_shear) eps[c] += lam[j] * f.m[c];
                }
                if (lam[j] > 0) (f.is_shear ? any_s : any_t) = true;
            }
            bad = std::max({bad, x[0] - x[1], x[1] - x[2]});
            for (int k = 0; k < 6; ++k)
                if (k < T3 || has_t) bad = std::max(bad, value(k, x));
            const bool ok = bad <= 1e3 * tol;
            if (bad < best_bad) {
                best_bad = bad;
                best = x;
                best_eps = eps;
                best_s = any_s;
                best_t = any_t;
                have = true;
            }
            if (ok) break;
        }
        if (!have) return;  // nothing solvable (cannot happen for valid params)

        if (best_s) {
            st.flags |= shear_now | shear_past;
            const real m = (best_eps[0] + best_eps[1] + best_eps[2]) / 3;
            const real d0 = best_eps[0] - m, d1 = best_eps[1] - m, d2 = best_eps[2] - m;
            st.plastic_shear += std::sqrt((d0 * d0 + d1 * d1 + d2 * d2) / 2);
        }
        if (best_t) st.flags |= tension_now | tension_past;

        // Back to x-y: the principal directions are kept.
        std::array<real, 3> out{};
        for (int k = 0; k < 3; ++k) out[static_cast<std::size_t>(ix[static_cast<std::size_t>(k)])] = best[k];
        const real c2 = (out[0] + out[1]) / 2, r2 = (out[1] - out[0]) / 2;
        s.xx = c2 + r2 * cos2;
        s.yy = c2 - r2 * cos2;
        s.xy = r2 * sin2;
        s.zz = out[2];
    }

private:
    using Vec3 = std::array<real, 3>;
    struct Surface {
        Vec3 n, m;
        real k;
        bool is_shear;
    };
    enum : int { S13 = 0, S12 = 1, S23 = 2, T3 = 3, T2 = 4, T1 = 5 };

    // Gaussian elimination with partial pivoting on n <= 3; false if singular.
    static bool solve(real (&A)[3][3], real (&b)[3], real (&x)[3], int n, real modulus) noexcept {
        for (int c = 0; c < n; ++c) {
            int piv = c;
            for (int r = c + 1; r < n; ++r)
                if (std::abs(A[r][c]) > std::abs(A[piv][c])) piv = r;
            if (!(std::abs(A[piv][c]) > 1e-10 * modulus)) return false;
            if (piv != c) {
                for (int k = 0; k < n; ++k) std::swap(A[c][k], A[piv][k]);
                std::swap(b[c], b[piv]);
            }
            for (int r = c + 1; r < n; ++r) {
                const real f = A[r][c] / A[c][c];
                for (int k = c; k < n; ++k) A[r][k] -= f * A[c][k];
                b[r] -= f * b[c];
            }
        }
        for (int r = n - 1; r >= 0; --r) {
            real v = b[r];
            for (int k = r + 1; k < n; ++k) v -= A[r][k] * x[k];
            x[r] = v / A[r][r];
        }
        return true;
    }
};

static_assert(ConstitutiveModel<MohrCoulomb>);

}  // namespace dfcouple::fdm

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
// Speed (the zone loop calls this for every triangle every step): the principal
// stresses in closed form, the constant systems of FLAC's nine returns inverted once
// per material (prepare()), an elastic trial leaves after one test, and a yielding
// one takes the return its trial points to (S13, else the edge or corner it breaks
// towards) when that is admissible; only what is left searches in FLAC's order
// (update_ordered() always does, the reference the fast path is tested against).
// The zone loop hands over a zone's four triangles at once: in plane strain as the
// lanes of one vector (update_lanes(), defined in mohr_coulomb_lanes.hpp on lanes.hpp:
// the trial, the test and the return onto S13 branch-free, with one vector square
// root and one vector division, the states as two vector loads and stores; a zone
// that stayed elastic and lies far below yield leaves before the square root, one
// none of whose trials violates a surface after the test), in axisymmetry in memory
// (update_zone(): a zone that yielded runs them as lanes, the others per triangle);
// the return onto S13 alone, the one most yielding trials take, is made in line,
// every other one out of line.
//
// phi = 0 is Tresca (N_phi = 1, s3 - s1 = 2c). The tension cut-off sigma_t defaults
// to the apex of the cone c / tan phi (a larger value is an error); with phi = 0 and no
// sigma_t given there is no cut-off.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <utility>

#include "dfcouple/core/concepts.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/fdm/lanes.hpp"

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
        std::uint8_t spare[7] = {};  ///< zero: the padding named, so a state file's bytes are the state's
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

private:
    using Vec3 = std::array<real, 3>;
    struct Surface {
        Vec3 n, m;
        real k;
        bool is_shear;
    };
    enum : int { S13 = 0, S12 = 1, S23 = 2, T3 = 3, T2 = 4, T1 = 5 };
    /// A return onto a set of n <= 3 surfaces with its constant system A_ij = n_i . D m_j
    /// inverted once: lambda = A^-1 F(trial), sigma = trial - sum_j lambda_j D m_j.
    struct System {
        int n = 0;
        std::array<int, 3> idx{};
        std::array<Vec3, 3> inv{}, dm{}, ms{};  // (A^-1)_ji; D m_j; m_j of a shear surface, else 0
        unsigned shear = 0;                     // bit j: surface j is a shear surface
        bool active = false;                    // solvable, and no cut-off surface without a cut-off
    };
    // FLAC's shear-first order of the returns; its tension-first order is a permutation.
    static constexpr std::array<std::array<int, 3>, 9> flac_sets{{{S13, -1, -1},
                                                                  {S13, S23, -1},
                                                                  {S13, S12, -1},
                                                                  {S13, T3, -1},
                                                                  {S13, S23, T3},
                                                                  {S13, T3, T2},
                                                                  {T3, -1, -1},
                                                                  {T3, T2, -1},
                                                                  {T3, T2, T1}}};
    static constexpr std::array<int, 9> shear_order{0, 1, 2, 3, 4, 5, 6, 7, 8};
    static constexpr std::array<int, 9> tension_order{6, 7, 8, 3, 5, 4, 0, 1, 2};

public:
    /// The constants update() needs, computed once per step by fdm::Domain (its
    /// prepare() hook) instead of in every call: the moduli, the surfaces, and the
    /// systems of FLAC's nine returns already inverted, so that a yielding zone does no
    /// elimination (only a return past those, near the apex, still does).
    struct prepared {
        real G2 = 0, lambda = 0;  ///< 2G and K - 2G/3: the elastic trial
        real a1 = 0;              ///< K + 4G/3
        real nphi = 1, kc = 0, cohesion = 0;
        real gam13 = 0;  ///< FLAC's plastic shear of a unit multiplier on S13
        real st_cut = 0;  ///< the tension cut-off in effect (infinity: none)
        bool has_t = false;
        real aP = 0, sP = 0;  ///< FLAC's bisector h between shear and tension
        real inv13 = 0;       ///< sys[0] (S13 alone): its inverted 1x1 system, D m, usable
        Vec3 dm13{};
        bool s13 = false;
        bool s13_up = false;  ///< s13 with inv13 > 0: a trial that violates S13 has lam > 0
        real far_a = 0, far_b = 0;  ///< the lanes' elastic exit: 1e-9 (1 + N_phi), kc (1 - 1e-9)
        std::array<Surface, 6> surf{};
        std::array<System, 9> sys{};  ///< the returns of flac_sets
    };
    [[nodiscard]] static prepared prepare(const params& p) noexcept {
        prepared c;
        const real G = p.shear(), K = p.bulk();
        c.G2 = 2 * G;
        c.lambda = K - 2 * G / 3;
        c.a1 = K + 4 * G / 3;
        c.nphi = p.n_phi();
        const real npsi = p.n_psi();
        c.kc = 2 * p.cohesion * std::sqrt(c.nphi);
        c.cohesion = p.cohesion;
        c.st_cut = p.tension_cutoff();
        c.has_t = std::isfinite(c.st_cut);
        c.aP = std::sqrt(1 + c.nphi * c.nphi) + c.nphi;
        c.sP = c.st_cut * c.nphi - c.kc;
        // Surfaces as F = n . sigma - k (positive: violated), flow m (de^p = lambda m).
        c.surf = {{
            {{-1, 0, c.nphi}, {-1, 0, npsi}, c.kc, true},  // S13: -f_s
            {{-1, c.nphi, 0}, {-1, npsi, 0}, c.kc, true},  // S12: the s2 = s3 neighbour
            {{0, -1, c.nphi}, {0, -1, npsi}, c.kc, true},  // S23: the s1 = s2 neighbour
            {{0, 0, 1}, {0, 0, 1}, c.st_cut, false},       // T3: -f_t
            {{0, 1, 0}, {0, 1, 0}, c.st_cut, false},       // T2
            {{1, 0, 0}, {1, 0, 0}, c.st_cut, false},       // T1
        }};
        for (std::size_t q = 0; q < flac_sets.size(); ++q) c.sys[q] = system(c, flac_sets[q]);
        c.gam13 = deviatoric_norm(c.surf[S13].m);
        c.inv13 = c.sys[0].inv[0][0];
        c.dm13 = c.sys[0].dm[0];
        c.s13 = c.sys[0].active;
        c.s13_up = c.s13 && c.inv13 > 0;
        c.far_a = 1e-9 * (1 + c.nphi);
        c.far_b = c.kc * (1 - 1e-9);
        return c;
    }
    static void update(const params& p, state& st, SymTensor& s, const SymTensor& de) noexcept {
        update(prepare(p), st, s, de);
    }

    [[gnu::always_inline]] static void update(const prepared& p, state& st, SymTensor& s, const SymTensor& de) noexcept {
        update_impl<true>(p, st, s, de);
    }
    /// update() on the four triangles of a zone (fdm::ZoneKernel calls it when a model
    /// offers it). A zone that stayed elastic in the last step takes update() per
    /// triangle (there one scalar square root each is cheaper than packing); a zone
    /// that yielded takes the four as the lanes of one vector (zone_lanes()): the
    /// trial, the principal stresses, the test and the in-line S13 return of update(),
    /// branch-free, with one vector square root and one vector division for the four;
    /// a lane that needs another return goes out of line as in update().
    [[gnu::always_inline]] static void update_zone(const prepared& p, state* st, SymTensor* s, const SymTensor* de) noexcept {
        if (((st[0].flags | st[1].flags | st[2].flags | st[3].flags) & (shear_now | tension_now)) == 0) {
            for (int k = 0; k < 4; ++k) update_impl<true>(p, st[k], s[k], de[k]);
            return;
        }
        zone_lanes(p, st, s, de);
    }
    /// The same update with FLAC's ordered search alone (every return tried in FLAC's
    /// order until one is admissible, no shortcut): the reference update() is checked against.
    static void update_ordered(const prepared& p, state& st, SymTensor& s, const SymTensor& de) noexcept {
        update_impl<false>(p, st, s, de);
    }

    /// Principal stresses of an x-y-z stress in closed form, ordered s1 <= s2 <= s3: of
    /// the in-plane pair lo, hi = cen -/+ rad and zz, with kz the rank of zz (zz >= hi: 2,
    /// lo <= zz < hi: 1, else 0); hd = (xx - yy) / 2 with rad fixes the in-plane directions.
    /// Selects, not swaps: where zz sits among the in-plane pair is not predictable.
    struct Principal {
        Vec3 sig{};
        int kz = 2;
        real hd = 0, rad = 0;
    };
    [[nodiscard]] static Principal principal(const SymTensor& s) noexcept { return principal(s, radius(s)); }
    /// The in-plane radius sqrt(((xx - yy) / 2)^2 + xy^2) (sqrt, not hypot: stresses are
    /// far from overflow, and hypot costs several times more).
    [[nodiscard]] static real radius(const SymTensor& s) noexcept { return std::sqrt(radius2(s)); }
    [[nodiscard]] static real radius2(const SymTensor& s) noexcept {
        const real hd = (s.xx - s.yy) / 2;
        return hd * hd + s.xy * s.xy;
    }
    /// principal(s) with its radius rad = radius(s) given.
    [[nodiscard]] static Principal principal(const SymTensor& s, real rad) noexcept {
        Principal r;
        const real cen = (s.xx + s.yy) / 2;
        r.hd = (s.xx - s.yy) / 2;
        r.rad = rad;
        const real lo = cen - r.rad, hi = cen + r.rad, zz = s.zz;
        r.kz = zz >= hi ? 2 : zz >= lo ? 1 : 0;
        r.sig = {r.kz == 0 ? zz : lo, r.kz == 1 ? zz : r.kz == 0 ? lo : hi, r.kz == 2 ? zz : hi};
        return r;
    }

private:
    /// The outcome of a return: the principal stresses, the plastic strain of its shear
    /// surfaces, and whether it was plastic in shear and in tension (a positive multiplier).
    struct Return {
        Vec3 x{}, eps{};
        bool have = false, shear = false, tension = false;
    };

    template <bool Shortcut>
    [[gnu::always_inline]] static void update_impl(const prepared& p, state& st, SymTensor& s, const SymTensor& de) noexcept {
        trial(p, s, de);
        const real rad = radius(s);
        lane<Shortcut>(p, st, s, rad);
    }
    // Elastic trial.
    [[gnu::always_inline]] static void trial(const prepared& p, SymTensor& s, const SymTensor& de) noexcept {
        const real l = p.lambda * (de.xx + de.yy + de.zz);
        s.xx += l + p.G2 * de.xx;
        s.yy += l + p.G2 * de.yy;
        s.zz += l + p.G2 * de.zz;
        s.xy += p.G2 * de.xy;
    }
    // The update of an elastic trial s with its in-plane radius rad given: the test, the
    // in-line S13 return, else the out-of-line one.
    template <bool Shortcut>
    [[gnu::always_inline]] static void lane(const prepared& p, state& st, SymTensor& s, real rad) noexcept {
        lane<Shortcut, false>(p, st, s, rad, 0);
    }
    // The same with 1 / rad given (GivenInverse) or found when needed.
    template <bool Shortcut, bool GivenInverse>
    [[gnu::always_inline]] static void lane(const prepared& p, state& st, SymTensor& s, real rad, real irad_given) noexcept {
        const Principal pr = principal(s, rad);
        const Vec3& sig = pr.sig;
        const real tol = 1e-12 * (std::abs(sig[0]) + std::abs(sig[2]) + p.cohesion);
        const real f13 = -sig[0] + p.nphi * sig[2] - p.kc;
        const bool viol_s = f13 > tol;
        const bool viol_t = sig[2] - p.st_cut > tol;  // st_cut = infinity: no cut-off, never
        // the flags of the last update cleared, each state written once
        const auto flags = static_cast<std::uint8_t>(st.flags & ~(shear_now | tension_now));
        if (!viol_s && !viol_t) {  // elastic: the common case of a zone below yield
            // written only when changed: most zones stay elastic (or plastic) step after step
            if (flags != st.flags) st.flags = flags;
            return;
        }
        if constexpr (Shortcut) {
            // The common yielding trial, in line: shear alone, onto S13, keeping the
            // principal order and below the cut-off (fast_shear's first return, the same
            // arithmetic).
            if (!viol_t) {
                const real irad = GivenInverse ? irad_given : rad > 0 ? 1 / rad : 0;
                const real lam = f13 * p.inv13;
                const Vec3 x{sig[0] - lam * p.dm13[0], sig[1] - lam * p.dm13[1], sig[2] - lam * p.dm13[2]};
                if (p.s13 && lam >= 0 && x[0] <= x[1] && x[1] <= x[2] && x[2] <= p.st_cut) {
                    st.flags = flags | shear_now | shear_past;
                    st.plastic_shear += lam * p.gam13;
                    to_xy(pr, x, irad, s);
                    return;
                }
            }
        }
        st.flags = flags;
        s = plastic<Shortcut>(p, st, s);
    }

    // The return of a trial s that violates a surface (but not plainly S13's: update()
    // makes that one in line), its flags, and the stress back in x-y. Kept out of line:
    // inlined into the zone loop it would make every elastic zone pay for the registers
    // it needs. It takes the trial alone and finds its principal stresses and test again:
    // the zone loop keeps nothing in memory for it (an object whose address is handed
    // here is spilled on every path, and the in-line return's scalar stores into it
    // stalled the vector copy after them: store forwarding).
    template <bool Shortcut>
    [[gnu::noinline]] static SymTensor plastic(const prepared& c, state& st, SymTensor s) noexcept {
        const Principal pr = principal(s);
        const Vec3& sig = pr.sig;
        const real nphi = c.nphi, kc = c.kc, t = c.st_cut;
        const real tol = 1e-12 * (std::abs(sig[0]) + std::abs(sig[2]) + c.cohesion);
        const bool viol_s = -sig[0] + nphi * sig[2] - kc > tol, viol_t = sig[2] - t > tol;
        const bool tension_first = viol_t && (!viol_s || sig[2] - t + c.aP * (sig[0] - c.sP) > 0);
        if constexpr (Shortcut) {
            Vec3 x;
            real gamma = 0;
            bool sh = true, te = false;
            const real f13 = -sig[0] + nphi * sig[2] - kc;
            if (tension_first ? fast_tension(c, sig, f13, 1e3 * tol, x, gamma, sh, te)
                              : fast_shear(c, sig, f13, x, gamma)) {
                if (sh) {
                    st.flags |= shear_now | shear_past;
                    st.plastic_shear += gamma;
                }
                if (te) st.flags |= tension_now | tension_past;
                to_xy(pr, x, s);
                return s;
            }
        }
        const std::array<real, 6> F{-sig[0] + nphi * sig[2] - kc, -sig[0] + nphi * sig[1] - kc,
                                    -sig[1] + nphi * sig[2] - kc, sig[2] - t, sig[1] - t, sig[0] - t};
        Return r;
        if (!(Shortcut && shortcut(c, sig, F, tol, tension_first, r))) r = ordered_return(c, sig, F, tol, tension_first);
        if (!r.have) return s;  // nothing solvable (cannot happen for valid params)
        if (r.shear) {
            st.flags |= shear_now | shear_past;
            st.plastic_shear += deviatoric_norm(r.eps);
        }
        if (r.tension) st.flags |= tension_now | tension_past;

        to_xy(pr, r.x, s);
        return s;
    }

    // The four triangles of a zone as the lanes of one vector (GCC/clang vector
    // extensions: plain SSE2 pairs without AVX), defined in mohr_coulomb_lanes.hpp.
    // (No function takes or returns a vector: without AVX that would change the ABI.)
    using V4 = lanes::V4;
    using M4 = lanes::M4;
    // The flags of the last update cleared in a zone's four states (out of line: the
    // zone loop calls it only when a zone that yielded is elastic again).
    [[gnu::noinline, gnu::cold]] static void clear_now(state* st) noexcept {
        for (int k = 0; k < 4; ++k) st[k].flags = static_cast<std::uint8_t>(st[k].flags & ~(shear_now | tension_now));
    }
    // update_lanes<false>() on a zone's four triangles in memory.
    [[gnu::always_inline]] static inline void zone_lanes(const prepared& p, state* st, SymTensor* s,
                                                         const SymTensor* de) noexcept;

public:
    /// update() on the four triangles of a zone as the lanes of one vector (lanes.hpp;
    /// the zone kernel calls it in plane strain, the stresses and strains already in
    /// lanes): zone_lanes() on them, for every zone; a zone none of whose trials
    /// violates a surface leaves after the test.
    [[gnu::always_inline]] static inline void update_lanes(const prepared& p, state* st, V4& xx, V4& yy, V4& zz,
                                                           V4& xy, const V4& dxx, const V4& dyy, const V4& dzz,
                                                           const V4& dxy) noexcept;

private:
    // The operations of update() per lane, in the same order; the selections of
    // principal() and to_xy() as masks. EarlyExit: a zone with no violation leaves
    // after the test (update_lanes()), else every zone goes through (zone_lanes()).
    template <bool EarlyExit>
    [[gnu::always_inline]] static inline void update_lanes(const prepared& p, state* st, V4& xx, V4& yy, V4& zz,
                                                           V4& xy, const V4& dxx, const V4& dyy, const V4& dzz,
                                                           const V4& dxy) noexcept;
    // plastic() on the lanes of a zone's mask (bit k: triangle k), in place in the rows
    // xx, yy, zz, xy of t.
    [[gnu::noinline, gnu::cold]] static void plastic_lanes(const prepared& p, state* st, real (&t)[4][4],
                                                           unsigned mask) noexcept {
        for (std::size_t k = 0; k < 4; ++k)
            if ((mask >> k) & 1u) {
                const SymTensor r = plastic<true>(p, st[k], SymTensor{t[0][k], t[1][k], t[2][k], t[3][k]});
                t[0][k] = r.xx;
                t[1][k] = r.yy;
                t[2][k] = r.zz;
                t[3][k] = r.xy;
            }
    }

    // Back to x-y from returned principal stresses x: the principal directions are kept.
    static void to_xy(const Principal& pr, const Vec3& x, SymTensor& s) noexcept {
        const real lo = pr.kz == 0 ? x[1] : x[0], hi = pr.kz == 2 ? x[1] : x[2];
        const real c2 = (lo + hi) / 2, r2 = (hi - lo) / 2;
        // the new radius over the trial's scales (hd, xy): one division (it shares the
        // divider with the square roots)
        const real k = pr.rad > 0 ? r2 / pr.rad : 0;
        s.xx = pr.rad > 0 ? c2 + k * pr.hd : c2 + r2;
        s.yy = pr.rad > 0 ? c2 - k * pr.hd : c2 - r2;
        s.xy = k * s.xy;
        s.zz = pr.kz == 2 ? x[2] : pr.kz == 1 ? x[1] : x[0];
    }
    // The same with 1 / rad given (0 when rad = 0).
    static void to_xy(const Principal& pr, const Vec3& x, real irad, SymTensor& s) noexcept {
        const real lo = pr.kz == 0 ? x[1] : x[0], hi = pr.kz == 2 ? x[1] : x[2];
        const real c2 = (lo + hi) / 2, r2 = (hi - lo) / 2;
        const real k = r2 * irad;
        s.xx = pr.rad > 0 ? c2 + k * pr.hd : c2 + r2;
        s.yy = pr.rad > 0 ? c2 - k * pr.hd : c2 - r2;
        s.xy = k * s.xy;
        s.zz = pr.kz == 2 ? x[2] : pr.kz == 1 ? x[1] : x[0];
    }

    // The shear returns of nearly every yielding zone, without a search: onto S13 when
    // that keeps the principal order, else onto the edge the order breaks towards (s2
    // past s3: S12, s1 past s2: S23). Taken only when plainly admissible (multipliers
    // >= 0, the order kept, below the cut-off): then every other surface lies below the
    // active ones, and the return is the one FLAC's order finds. False: the search decides.
    static bool fast_shear(const prepared& c, const Vec3& sig, real f13, Vec3& x, real& gamma) noexcept {
        const System& y = c.sys[0];
        if (!y.active) return false;
        const real lam = f13 * y.inv[0][0];
        for (std::size_t i = 0; i < 3; ++i) x[i] = sig[i] - lam * y.dm[0][i];
        if (x[0] <= x[1] && x[1] <= x[2]) {
            gamma = lam * c.gam13;
            return lam >= 0 && x[2] <= c.st_cut;
        }
        const bool up = x[1] > x[2];
        const System& e = c.sys[up ? 2 : 1];
        if (!e.active) return false;
        const real f1 = up ? -sig[0] + c.nphi * sig[1] - c.kc : -sig[1] + c.nphi * sig[2] - c.kc;
        const real l0 = e.inv[0][0] * f13 + e.inv[0][1] * f1, l1 = e.inv[1][0] * f13 + e.inv[1][1] * f1;
        for (std::size_t i = 0; i < 3; ++i) x[i] = sig[i] - l0 * e.dm[0][i] - l1 * e.dm[1][i];
        const Vec3 &m0 = e.ms[0], &m1 = e.ms[1];
        gamma = deviatoric_norm({l0 * m0[0] + l1 * m1[0], l0 * m0[1] + l1 * m1[1], l0 * m0[2] + l1 * m1[2]});
        return l0 >= 0 && l1 >= 0 && (up ? x[0] <= x[1] : x[1] <= x[2]) && std::max(x[0], x[2]) <= c.st_cut;
    }

    [[nodiscard]] static real dot(const Vec3& a, const Vec3& b) noexcept {
        return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    }
    // D m = a2 (sum m) 1 + (a1 - a2) m, the stress of a unit plastic multiplier.
    [[nodiscard]] static Vec3 flow_stress(const prepared& c, int k) noexcept {
        const Vec3& m = c.surf[static_cast<std::size_t>(k)].m;
        const real sm = m[0] + m[1] + m[2], d = c.a1 - c.lambda;
        return {c.lambda * sm + d * m[0], c.lambda * sm + d * m[1], c.lambda * sm + d * m[2]};
    }
    // FLAC's plastic shear measure of a plastic strain, sqrt(1/2 sum_i (e_i - e_m)^2),
    // as sqrt(1/6 sum_i<j (e_i - e_j)^2): the same, without the division by 3.
    [[nodiscard]] static real deviatoric_norm(const Vec3& e) noexcept {
        const real d01 = e[0] - e[1], d12 = e[1] - e[2], d20 = e[2] - e[0];
        return std::sqrt((d01 * d01 + d12 * d12 + d20 * d20) * (real(1) / 6));
    }
    // The system of a set of surfaces (-1 terminated), inverted column by column with
    // the same elimination (and the same singularity test) as a return past FLAC's order.
    [[nodiscard]] static System system(const prepared& c, const std::array<int, 3>& set) noexcept {
        System y;
        while (y.n < 3 && set[static_cast<std::size_t>(y.n)] >= 0) ++y.n;
        bool usable = true;
        for (int j = 0; j < y.n; ++j) {
            const int k = set[static_cast<std::size_t>(j)];
            y.idx[static_cast<std::size_t>(j)] = k;
            y.dm[static_cast<std::size_t>(j)] = flow_stress(c, k);
            if (c.surf[static_cast<std::size_t>(k)].is_shear) {
                y.ms[static_cast<std::size_t>(j)] = c.surf[static_cast<std::size_t>(k)].m;
                y.shear |= 1u << j;
            }
            if (!c.has_t && k >= T3) usable = false;
        }
        bool solvable = true;
        for (int col = 0; col < y.n && solvable; ++col) {
            real A[3][3] = {}, b[3] = {}, x[3] = {};
            for (int i = 0; i < y.n; ++i)
                for (int j = 0; j < y.n; ++j)
                    A[i][j] = dot(c.surf[static_cast<std::size_t>(y.idx[static_cast<std::size_t>(i)])].n,
                                  y.dm[static_cast<std::size_t>(j)]);
            b[col] = 1;
            solvable = solve(A, b, x, y.n, c.a1);
            for (int j = 0; j < y.n; ++j) y.inv[static_cast<std::size_t>(j)][static_cast<std::size_t>(col)] = x[j];
        }
        y.active = usable && solvable;
        return y;
    }

    // The largest breach of a returned stress x: of the principal order and of every surface.
    [[nodiscard]] static real breach(const prepared& c, const Vec3& x) noexcept {
        const real nphi = c.nphi, kc = c.kc;
        real bad = std::max(x[0] - x[1], x[1] - x[2]);
        bad = std::max(bad, -x[0] + nphi * x[2] - kc);  // S13
        bad = std::max(bad, -x[0] + nphi * x[1] - kc);  // S12
        bad = std::max(bad, -x[1] + nphi * x[2] - kc);  // S23
        if (c.has_t) bad = std::max(bad, std::max({x[2], x[1], x[0]}) - c.st_cut);
        return bad;
    }

    // The return of N surfaces with multipliers lam into t; returns its largest breach
    // (negative multiplier, principal order, any surface).
    template <int N>
    static real combine(const prepared& c, const Vec3& sig, const Vec3* dm, const Vec3* ms, unsigned shear,
                        const real* lam, Return& t) noexcept {
        t = Return{sig, {0, 0, 0}, true, false, false};
        real bad = 0;
        for (int j = 0; j < N; ++j) {
            bad = std::max(bad, -lam[j] * c.a1);
            for (std::size_t i = 0; i < 3; ++i) {
                t.x[i] -= lam[j] * dm[j][i];
                t.eps[i] += lam[j] * ms[j][i];
            }
            if (lam[j] > 0) (((shear >> j) & 1u) != 0 ? t.shear : t.tension) = true;
        }
        return std::max(bad, breach(c, t.x));
    }
    // The return onto a system's surfaces: lambda = A^-1 F(trial).
    template <int N>
    static real candidate(const prepared& c, const System& y, const Vec3& sig, const std::array<real, 6>& F,
                          Return& t) noexcept {
        real lam[N] = {};
        for (std::size_t j = 0; j < N; ++j)
            for (std::size_t i = 0; i < N; ++i) lam[j] += y.inv[j][i] * F[static_cast<std::size_t>(y.idx[i])];
        return combine<N>(c, sig, y.dm.data(), y.ms.data(), y.shear, lam, t);
    }

    // Where nearly every yielding zone ends, in two tries: the single surface FLAC tries
    // first (S13, or T3 when tension comes first), and if that return is not admissible,
    // the edge or corner its largest breach points to (s2 > s3: S12, s1 > s2: S23, past
    // the cut-off: S13 + T3; from T3, shear violated: S13 + T3, else T3 + T2). An
    // admissible return is unique (for psi <= phi the system is a P-matrix), so this
    // finds the one FLAC's order would; false when it is not admissible (then the
    // ordered search decides).
    static bool shortcut(const prepared& c, const Vec3& sig, const std::array<real, 6>& F, real tol,
                         bool tension_first, Return& r) noexcept {
        const real ok = 1e3 * tol;
        const System& y0 = c.sys[tension_first ? 6 : 0];
        if (!y0.active) return false;
        if (candidate<1>(c, y0, sig, F, r) <= ok) return true;
        const Vec3& x = r.x;
        const real up = x[1] - x[2], down = x[0] - x[1];
        std::size_t q = 0;
        if (tension_first) {
            q = -x[0] + c.nphi * x[2] - c.kc >= up ? 3 : 7;
        } else {
            const real ten = c.has_t ? x[2] - c.st_cut : -std::numeric_limits<real>::infinity();
            q = ten > std::max(up, down) ? 3 : up > down ? 2 : 1;
        }
        const System& y1 = c.sys[q];
        return y1.active && candidate<2>(c, y1, sig, F, r) <= ok;
    }

    // The same for a trial that goes to the cut-off first: onto T3, else (shear then
    // violated) onto the corner with S13, the end of nearly every such trial near the
    // apex. Taken only when plainly admissible; false: the search decides.
    static bool fast_tension(const prepared& c, const Vec3& sig, real f13, real ok, Vec3& x, real& gamma, bool& sh,
                             bool& te) noexcept {
        const System& y = c.sys[6];
        if (!y.active) return false;
        const real ft = sig[2] - c.st_cut;
        const real lam = ft * y.inv[0][0];
        for (std::size_t i = 0; i < 3; ++i) x[i] = sig[i] - lam * y.dm[0][i];
        if (x[0] <= x[1] && x[1] <= x[2] && -x[0] + c.nphi * x[2] - c.kc <= 0) {
            sh = false;
            te = lam > 0;
            return lam >= 0;
        }
        const System& e = c.sys[3];  // S13 + T3
        if (!e.active) return false;
        const real l0 = e.inv[0][0] * f13 + e.inv[0][1] * ft, l1 = e.inv[1][0] * f13 + e.inv[1][1] * ft;
        for (std::size_t i = 0; i < 3; ++i) x[i] = sig[i] - l0 * e.dm[0][i] - l1 * e.dm[1][i];
        gamma = l0 * c.gam13;
        sh = l0 > 0;
        te = l1 > 0;
        // judged as the search does: here s2 often equals s3 up to round-off (sigma_zz =
        // sigma_xx at rest in plane strain), which the strict order test would refuse
        return std::max({-l0 * c.a1, -l1 * c.a1, breach(c, x)}) <= ok;
    }

    // FLAC's returns in its order by their inverted systems; past them (near the apex,
    // where every surface meets) every pair and triple of surfaces by elimination. The
    // first admissible return wins, else the least inadmissible one.
    [[nodiscard]] static Return ordered_return(const prepared& c, const Vec3& sig, const std::array<real, 6>& F,
                                               real tol, bool tension_first) noexcept {
        const real ok = 1e3 * tol;
        Return r{sig, {0, 0, 0}, false, false, false}, t;
        real best_bad = std::numeric_limits<real>::infinity();
        auto keep = [&](real bad) {
            if (bad < best_bad) {
                best_bad = bad;
                r = t;
            }
            return bad <= ok;
        };
        for (const int q : tension_first ? tension_order : shear_order) {
            const System& y = c.sys[static_cast<std::size_t>(q)];
            if (!y.active) continue;
            const real bad = y.n == 1   ? candidate<1>(c, y, sig, F, t)
                             : y.n == 2 ? candidate<2>(c, y, sig, F, t)
                                        : candidate<3>(c, y, sig, F, t);
            if (keep(bad)) return r;
        }
        static constexpr std::array<std::array<int, 3>, 35> rest = [] {
            std::array<std::array<int, 3>, 35> q{};
            std::size_t n = 0;
            for (int i = 0; i < 6; ++i)
                for (int j = i + 1; j < 6; ++j) q[n++] = {i, j, -1};
            for (int i = 0; i < 6; ++i)
                for (int j = i + 1; j < 6; ++j)
                    for (int k = j + 1; k < 6; ++k) q[n++] = {i, j, k};
            return q;
        }();
        for (const auto& set : rest) {
            const int n = set[2] < 0 ? 2 : 3;
            bool usable = true;
            Vec3 dm[3]{}, ms[3]{};
            unsigned shear = 0;
            real A[3][3] = {}, b[3] = {}, lam[3] = {};
            for (int j = 0; j < n; ++j) {
                const int k = set[static_cast<std::size_t>(j)];
                if (!c.has_t && k >= T3) usable = false;
                dm[j] = flow_stress(c, k);
                if (k < T3) {
                    ms[j] = c.surf[static_cast<std::size_t>(k)].m;
                    shear |= 1u << j;
                }
            }
            if (!usable) continue;
            for (int i = 0; i < n; ++i) {
                const Vec3& ni = c.surf[static_cast<std::size_t>(set[static_cast<std::size_t>(i)])].n;
                b[i] = F[static_cast<std::size_t>(set[static_cast<std::size_t>(i)])];
                for (int j = 0; j < n; ++j) A[i][j] = dot(ni, dm[j]);
            }
            if (!solve(A, b, lam, n, c.a1)) continue;
            const real bad =
                n == 2 ? combine<2>(c, sig, dm, ms, shear, lam, t) : combine<3>(c, sig, dm, ms, shear, lam, t);
            if (keep(bad)) return r;
        }
        return r;
    }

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

#include "dfcouple/fdm/mohr_coulomb_lanes.hpp"  // MohrCoulomb's lane update

#pragma once
// fdm::MohrCoulomb's lane update: a zone's four sub-zone triangles as the lanes of one
// vector (lanes.hpp), the member functions update_lanes() and zone_lanes() that
// mohr_coulomb.hpp declares (their out-of-line helpers are defined there). The operations of update() per
// lane, in the same order, so the same bits as update() per triangle; the selections of
// principal() and to_xy() as masks. Owns these definitions only; touches nothing else.
//
// The path of a zone: the trial; a zone that stayed elastic in the last step and lies
// far below yield leaves before the square root (bounds without it); else the
// principal stresses (one vector square root for the four), the test (a zone with no
// violation leaves), the return onto S13 in line where it is plainly admissible (one
// vector division for the four 1 / rad), the states as two vector loads and stores;
// a lane that needs another return goes out of line (plastic()).
#include <cstdint>
#include <cstring>

#include "dfcouple/fdm/lanes.hpp"
#include "dfcouple/fdm/mohr_coulomb.hpp"

#if defined(__AVX__)
#include <immintrin.h>
#endif

namespace dfcouple::fdm {

template <bool EarlyExit>
inline void MohrCoulomb::update_lanes(const prepared& p, state* st, V4& xx, V4& yy, V4& zz, V4& xy, const V4& dxx,
                                      const V4& dyy, const V4& dzz, const V4& dxy) noexcept {
    // trial()
    const V4 l = p.lambda * (dxx + dyy + dzz);
    xx += l + p.G2 * dxx;
    yy += l + p.G2 * dyy;
    zz += l + p.G2 * dzz;
    xy += p.G2 * dxy;
    const V4 hd = (xx - yy) / real(2), cen = (xx + yy) / real(2);
    // the four states as lanes (two vector loads: the word of the flags with its
    // padding bytes, and plastic_shear)
    static_assert(sizeof(state) == 2 * sizeof(real) && offsetof(state, flags) == 0 &&
                  offsetof(state, plastic_shear) == sizeof(real));
    V4 a, b;
    std::memcpy(&a, static_cast<const void*>(st), sizeof(V4));
    std::memcpy(&b, static_cast<const void*>(st + 2), sizeof(V4));
    const M4 words = (M4)__builtin_shufflevector(a, b, 0, 2, 4, 6);  // vector casts: the bits as they are
    const V4 ps = __builtin_shufflevector(a, b, 1, 3, 5, 7);
    // yielded in the last update: tested on the flag bytes (integer work, where the
    // vector units are the busy ones)
    const bool was = ((st[0].flags | st[1].flags | st[2].flags | st[3].flags) & (shear_now | tension_now)) != 0;
    if constexpr (EarlyExit) {
        // A zone that stayed elastic in the last step and is far below yield leaves
        // before the square root: with ru = |hd| + |xy| >= the radius, -s1 <= max(ru -
        // cen, -zz) and s3 <= max(cen + ru, zz), so f13 and s3 - sigma_t have upper
        // bounds without it; where both are below zero by a margin (1e-9 of the
        // stresses' scale, far above the round-off of either form), the test below
        // finds no violation in any lane, and the update is the trial's (the same
        // bits; the flags are clear already). A zone that yielded goes straight on.
        if (!was) {
            V4 ahd, axy, acen, azz;
            lanes::abs(hd, ahd);
            lanes::abs(xy, axy);
            lanes::abs(cen, acen);
            lanes::abs(zz, azz);
            const V4 ru = ahd + axy, scale = acen + ru + azz;
            const V4 rc = ru - cen, nzz = -zz, cr = cen + ru;
            const V4 ms = (rc > nzz ? rc : nzz), mt = (cr > zz ? cr : zz);
            // ms + N mt - kc < -1e-9 ((1 + N) scale + kc), as ms + N mt + far_a scale < far_b
            const M4 far = (ms + p.nphi * mt + p.far_a * scale < p.far_b) & (mt + real(1e-9) * scale < p.st_cut);
            if (lanes::all(far)) [[likely]]
                return;
        }
    }
    // radius(), principal(): kz = 2 where zz >= hi, 1 where lo <= zz < hi, else 0
    const V4 q = hd * hd + xy * xy;
#if defined(__AVX__)
    const V4 rad = (V4)_mm256_sqrt_pd((__m256d)q);  // vector casts: the bits as they are
#else
    const V4 rad{std::sqrt(q[0]), std::sqrt(q[1]), std::sqrt(q[2]), std::sqrt(q[3])};
#endif
    const M4 pos = rad > real(0);
    const V4 irad = (pos ? real(1) / rad : V4{});
    const V4 lo = cen - rad, hi = cen + rad;
    const M4 k2 = zz >= hi, k0 = ~k2 & ~(zz >= lo), k1 = ~k2 & ~k0;
    const V4 s1 = (k1 ? zz : (k0 ? lo : hi));
    // s1 = k0 ? zz : lo and s3 = k2 ? zz : hi as a min and a max (zz < lo ? zz : lo, hi
    // > zz ? hi : zz: the same values, -0 included; a NaN makes a lane's tests false
    // either way, so that lane keeps its trial): one operation each on the way to the
    // test instead of a comparison and a selection
    V4 s0, s2;
    lanes::min(zz, lo, s0);
    lanes::max(hi, zz, s2);
    // lane()'s test and its in-line S13 return (|s| as std::abs: the sign bit cleared)
    V4 a0, a2;
    lanes::abs(s0, a0);
    lanes::abs(s2, a2);
    const V4 tol = 1e-12 * (a0 + a2 + p.cohesion);
    const V4 f13 = -s0 + p.nphi * s2 - p.kc;
    const M4 viol_s = f13 > tol, viol_t = s2 - p.st_cut > tol;
    if constexpr (EarlyExit) {
        if (!lanes::any(viol_s | viol_t)) {  // elastic(): the flags of the last update cleared
            if (was) clear_now(st);
            return;
        }
    }
    const V4 lam = f13 * p.inv13;
    const V4 x0 = s0 - lam * p.dm13[0], x1 = s1 - lam * p.dm13[1], x2 = s2 - lam * p.dm13[2];
    M4 ret = viol_s & ~viol_t & (x0 <= x1) & (x1 <= x2) & (x2 <= p.st_cut);
    // lam >= 0 follows from viol_s (f13 > tol >= 0) where 1 / A13 > 0 (every valid
    // material): tested only where not
    if (!p.s13_up) ret &= (p.s13 ? (lam >= real(0)) : M4{});
    // to_xy() of the returned lanes; the others keep the trial
    const V4 nlo = (k0 ? x1 : x0), nhi = (k2 ? x1 : x2);
    const V4 c2 = (nlo + nhi) / real(2), r2 = (nhi - nlo) / real(2);
    const V4 kk = r2 * irad;
    // c2 +- kk hd, or c2 +- r2 where rad = 0: the factors selected, not the sums (r2 x 1
    // is r2 exactly, fused or not)
    const V4 kf = (pos ? kk : r2), hf = (pos ? hd : V4{} + 1);
    const V4 rxx = c2 + kf * hf, ryy = c2 - kf * hf;
    const V4 rzz = (k2 ? x2 : (k1 ? x1 : x0));
    xx = (ret ? rxx : xx);
    yy = (ret ? ryy : yy);
    zz = (ret ? rzz : zz);
    xy = (ret ? kk * xy : xy);
    const M4 other = ~ret & (viol_s | viol_t);  // yielding, not onto S13 in line
    // the states: the flags of the last update cleared, the returned lanes' set and
    // their plastic shear added
    const M4 nw = (words & ~std::int64_t{shear_now | tension_now}) | (ret & std::int64_t{shear_now | shear_past});
    const V4 nps = (ret ? ps + lam * p.gam13 : ps);
    a = __builtin_shufflevector((V4)nw, nps, 0, 4, 1, 5);
    b = __builtin_shufflevector((V4)nw, nps, 2, 6, 3, 7);
    std::memcpy(static_cast<void*>(st), &a, sizeof(V4));
    std::memcpy(static_cast<void*>(st + 2), &b, sizeof(V4));
    const unsigned rest = lanes::bits(other);
    if (rest == 0) return;
    // the other returns out of line, through memory (the components as rows): the
    // lanes stay registers on every other path, and the zone kernel small enough for
    // the compiler to inline it into the zone loop
    real t[4][4];
    std::memcpy(t[0], &xx, sizeof(V4));
    std::memcpy(t[1], &yy, sizeof(V4));
    std::memcpy(t[2], &zz, sizeof(V4));
    std::memcpy(t[3], &xy, sizeof(V4));
    plastic_lanes(p, st, t, rest);
    std::memcpy(&xx, t[0], sizeof(V4));
    std::memcpy(&yy, t[1], sizeof(V4));
    std::memcpy(&zz, t[2], sizeof(V4));
    std::memcpy(&xy, t[3], sizeof(V4));
}

inline void MohrCoulomb::zone_lanes(const prepared& p, state* st, SymTensor* s, const SymTensor* de) noexcept {
    const V4 dxx{de[0].xx, de[1].xx, de[2].xx, de[3].xx}, dyy{de[0].yy, de[1].yy, de[2].yy, de[3].yy};
    const V4 dzz{de[0].zz, de[1].zz, de[2].zz, de[3].zz}, dxy{de[0].xy, de[1].xy, de[2].xy, de[3].xy};
    V4 xx{s[0].xx, s[1].xx, s[2].xx, s[3].xx}, yy{s[0].yy, s[1].yy, s[2].yy, s[3].yy};
    V4 zz{s[0].zz, s[1].zz, s[2].zz, s[3].zz}, xy{s[0].xy, s[1].xy, s[2].xy, s[3].xy};
    update_lanes<false>(p, st, xx, yy, zz, xy, dxx, dyy, dzz, dxy);
    for (int k = 0; k < 4; ++k) s[k] = {xx[k], yy[k], zz[k], xy[k]};
}

inline void MohrCoulomb::update_lanes(const prepared& p, state* st, V4& xx, V4& yy, V4& zz, V4& xy, const V4& dxx,
                                      const V4& dyy, const V4& dzz, const V4& dxy) noexcept {
    update_lanes<true>(p, st, xx, yy, zz, xy, dxx, dyy, dzz, dxy);
}

}  // namespace dfcouple::fdm

#pragma once
// fdm::lanes: the four sub-zone triangles of a zone as the lanes of one vector (GCC/
// clang vector extensions; AVX registers where the target has them, SSE2 pairs
// without), for the zone kernel (force_pass.hpp) and the constitutive models that
// offer a lane update (fdm::Elastic::update_lanes). Lane t is triangle t (abc, acd,
// abd, bcd). Owns the vector type and the moves between a zone's four SymTensors and
// four component vectors, and the lane masks (a comparison's all-ones or all-zeros per
// lane) with the two tests on them a branch needs; touches nothing else.
//
// Every operation on a lane is the operation the scalar code does on that triangle,
// in the same order, so a lane's result has the scalar result's bits (where the
// compiler contracts a * b + c into one fused multiply-add it may do so differently
// in the two forms). No function here takes or returns a vector by value: without
// AVX that would change the ABI (-Wpsabi); they are always inlined.
#include <cstdint>
#include <cstring>

#if defined(__AVX__)
#include <immintrin.h>
#elif defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "dfcouple/core/types.hpp"

namespace dfcouple::fdm::lanes {

using V4 = real __attribute__((vector_size(4 * sizeof(real))));
/// A lane mask: what a comparison of two V4 gives (all ones where true, zeros where false).
using M4 = std::int64_t __attribute__((vector_size(4 * sizeof(real))));

/// The lanes of a mask as the bits 0-3 of a word: one sign-bit gather (movemask), where
/// a test of the four lanes one by one takes four extractions and three ors.
[[gnu::always_inline]] inline unsigned bits(const M4& m) noexcept {
#if defined(__AVX__)
    return static_cast<unsigned>(_mm256_movemask_pd((__m256d)m));  // vector casts: the bits as they are
#elif defined(__SSE2__)
    const auto lo = __builtin_shufflevector(m, m, 0, 1), hi = __builtin_shufflevector(m, m, 2, 3);
    return static_cast<unsigned>(_mm_movemask_pd((__m128d)lo) | (_mm_movemask_pd((__m128d)hi) << 2));
#else
    return (m[0] ? 1u : 0u) | (m[1] ? 2u : 0u) | (m[2] ? 4u : 0u) | (m[3] ? 8u : 0u);
#endif
}
/// Whether a mask holds any lane.
[[gnu::always_inline]] inline bool any(const M4& m) noexcept {
#if defined(__SSE2__) && !defined(__AVX__)
    const auto lo = __builtin_shufflevector(m, m, 0, 1), hi = __builtin_shufflevector(m, m, 2, 3);
    return _mm_movemask_pd((__m128d)(lo | hi)) != 0;
#else
    return bits(m) != 0;
#endif
}
/// Whether a mask holds every lane.
[[gnu::always_inline]] inline bool all(const M4& m) noexcept {
#if defined(__SSE2__) && !defined(__AVX__)
    const auto lo = __builtin_shufflevector(m, m, 0, 1), hi = __builtin_shufflevector(m, m, 2, 3);
    return _mm_movemask_pd((__m128d)(lo & hi)) == 0x3;
#else
    return bits(m) == 0xf;
#endif
}
/// a < b ? a : b per lane (x86's minpd: b where either is a NaN).
[[gnu::always_inline]] inline void min(const V4& a, const V4& b, V4& out) noexcept { out = (a < b ? a : b); }
/// a > b ? a : b per lane (x86's maxpd: b where either is a NaN).
[[gnu::always_inline]] inline void max(const V4& a, const V4& b, V4& out) noexcept { out = (a > b ? a : b); }
/// |v| per lane (the sign bit cleared: std::abs's bits, +0 for -0).
[[gnu::always_inline]] inline void abs(const V4& v, V4& out) noexcept {
    out = (V4)((M4)v & std::int64_t{0x7fffffffffffffff});
}

/// The four triangles' stresses (or strains) as component vectors xx, yy, zz, xy:
/// four row loads and a 4 x 4 transpose.
[[gnu::always_inline]] inline void load(const SymTensor* s, V4& xx, V4& yy, V4& zz, V4& xy) noexcept {
    static_assert(sizeof(SymTensor) == sizeof(V4));
    V4 r0, r1, r2, r3;
    std::memcpy(&r0, s + 0, sizeof(V4));
    std::memcpy(&r1, s + 1, sizeof(V4));
    std::memcpy(&r2, s + 2, sizeof(V4));
    std::memcpy(&r3, s + 3, sizeof(V4));
    const V4 t0 = __builtin_shufflevector(r0, r1, 0, 4, 2, 6);  // xx0 xx1 zz0 zz1
    const V4 t1 = __builtin_shufflevector(r0, r1, 1, 5, 3, 7);  // yy0 yy1 xy0 xy1
    const V4 t2 = __builtin_shufflevector(r2, r3, 0, 4, 2, 6);
    const V4 t3 = __builtin_shufflevector(r2, r3, 1, 5, 3, 7);
    xx = __builtin_shufflevector(t0, t2, 0, 1, 4, 5);
    zz = __builtin_shufflevector(t0, t2, 2, 3, 6, 7);
    yy = __builtin_shufflevector(t1, t3, 0, 1, 4, 5);
    xy = __builtin_shufflevector(t1, t3, 2, 3, 6, 7);
}
/// The same from memory that was just written one real at a time (a constitutive
/// update per triangle): scalar loads, which the stores forward to (a vector load
/// over several scalar stores would wait for them to retire).
[[gnu::always_inline]] inline void load_scalar(const SymTensor* s, V4& xx, V4& yy, V4& zz, V4& xy) noexcept {
    xx = V4{s[0].xx, s[1].xx, s[2].xx, s[3].xx};
    yy = V4{s[0].yy, s[1].yy, s[2].yy, s[3].yy};
    zz = V4{s[0].zz, s[1].zz, s[2].zz, s[3].zz};
    xy = V4{s[0].xy, s[1].xy, s[2].xy, s[3].xy};
}
/// The component vectors back into the four SymTensors (the transpose, four row stores).
[[gnu::always_inline]] inline void store(SymTensor* s, const V4& xx, const V4& yy, const V4& zz,
                                         const V4& xy) noexcept {
    const V4 t0 = __builtin_shufflevector(xx, yy, 0, 4, 1, 5);  // xx0 yy0 xx1 yy1
    const V4 t1 = __builtin_shufflevector(zz, xy, 0, 4, 1, 5);  // zz0 xy0 zz1 xy1
    const V4 t2 = __builtin_shufflevector(xx, yy, 2, 6, 3, 7);
    const V4 t3 = __builtin_shufflevector(zz, xy, 2, 6, 3, 7);
    const V4 r0 = __builtin_shufflevector(t0, t1, 0, 1, 4, 5);
    const V4 r1 = __builtin_shufflevector(t0, t1, 2, 3, 6, 7);
    const V4 r2 = __builtin_shufflevector(t2, t3, 0, 1, 4, 5);
    const V4 r3 = __builtin_shufflevector(t2, t3, 2, 3, 6, 7);
    std::memcpy(static_cast<void*>(s + 0), &r0, sizeof(V4));
    std::memcpy(static_cast<void*>(s + 1), &r1, sizeof(V4));
    std::memcpy(static_cast<void*>(s + 2), &r2, sizeof(V4));
    std::memcpy(static_cast<void*>(s + 3), &r3, sizeof(V4));
}

}  // namespace dfcouple::fdm::lanes

#pragma once
// dem::LaneBlock: how the vectorized disc pass (ForcePass::lanes, force_pass.hpp) stages
// a block of candidate pairs before their frames: the sift of the candidates into the
// touching ones' arrays (one field each), the gather of their bodies' velocities, kicks,
// spins and masses into more such arrays, and the square roots of the distances. Each
// in a scalar form and, where the compiler targets AVX-512, one that takes eight
// candidates or lanes at a time with the same operations per lane (the same bits).
// Reads the pair list, its flags and the bodies' arrays; writes the block's arrays, and
// clears the records of the pairs that stopped touching.
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#if defined(__AVX__)
#include <immintrin.h>
#endif

#include "dfcouple/core/types.hpp"
#include "dfcouple/dem/contact_list.hpp"
#include "dfcouple/dem/law_traits.hpp"
#include "dfcouple/dem/particles.hpp"

namespace dfcouple::dem {

template <class Law>
struct LaneBlock {
    using Pair = PairContact<Law>;

#if defined(__AVX512F__)
    /// The two bodies (i then j) at p, as one 8-byte scalar load: the empty asm keeps the
    /// compiler from loading eight pairs as vectors and extracting each index (two
    /// instructions each; 0.98-0.99 of the step with clang++ 14 against that).
    [[gnu::always_inline]] static inline void bodies(const void* p, index_t& i, index_t& j) noexcept {
        std::uint64_t u;
        std::memcpy(&u, p, sizeof u);
        asm("" : "+r"(u));
        i = static_cast<index_t>(u);
        j = static_cast<index_t>(u >> 32);
    }
    /// Two halves into one vector. (Here and below the maskz forms of the intrinsics with a
    /// full mask: g++ 12 warns, as an error, of the plain ones' undefined pass-through at
    /// -O2; the same instructions.)
    [[gnu::always_inline]] static inline __m512d join(__m256d lo, __m256d hi) noexcept {
        return _mm512_maskz_insertf64x4(__mmask8(0xff), _mm512_castpd256_pd512(lo), hi, 1);
    }
    static inline __m512i even_lanes() noexcept { return _mm512_setr_epi64(0, 2, 4, 6, 8, 10, 12, 14); }
    static inline __m512i odd_lanes() noexcept { return _mm512_setr_epi64(1, 3, 5, 7, 9, 11, 13, 15); }
    /// The values A[b[0]], ..., A[b[7]] as the eight lanes of a vector.
    [[gnu::always_inline]] static inline __m512d singles(const real* A, const index_t* b) noexcept {
        const __m128d a01 = _mm_loadh_pd(_mm_load_sd(A + b[0]), A + b[1]);
        const __m128d a23 = _mm_loadh_pd(_mm_load_sd(A + b[2]), A + b[3]);
        const __m128d a45 = _mm_loadh_pd(_mm_load_sd(A + b[4]), A + b[5]);
        const __m128d a67 = _mm_loadh_pd(_mm_load_sd(A + b[6]), A + b[7]);
        const __m256d lo = _mm256_insertf128_pd(_mm256_castpd128_pd256(a01), a23, 1);
        const __m256d hi = _mm256_insertf128_pd(_mm256_castpd128_pd256(a45), a67, 1);
        return join(lo, hi);
    }
    /// The pairs (A[2 b[k]], A[2 b[k] + 1]) of an array of Vec2 (a centre, a velocity), each
    /// one 16-byte load, regrouped into the lanes' first and second components.
    [[gnu::always_inline]] static inline void pairs(const real* A, const index_t* b, __m512d& x, __m512d& y) noexcept {
        const auto two = [A](index_t u, index_t v) {
            return _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(A + 2 * std::size_t(u))),
                                        _mm_loadu_pd(A + 2 * std::size_t(v)), 1);
        };
        const __m512d lo = join(two(b[0], b[1]), two(b[2], b[3]));
        const __m512d hi = join(two(b[4], b[5]), two(b[6], b[7]));
        x = _mm512_permutex2var_pd(lo, even_lanes(), hi);
        y = _mm512_permutex2var_pd(lo, odd_lanes(), hi);
    }
#endif

    /// sqrt of v[0, n) in place, correctly rounded as std::sqrt (which the vectorizer does
    /// not take, since it may set errno): eight at a time with AVX-512, four with AVX. The
    /// frame's distance is the square root itself, as in discs(), and the normal d / |d|.
    /// (A distance and normal from a refined reciprocal square root, a few units in the
    /// last place off, were no faster with clang++ and parted the paths: bench/minimal_set
    /// found them 1e-4 apart on a block packed just touching, where they agree to 1e-14.)
    static void sqrt_lanes(real* v, std::size_t n) noexcept {
        std::size_t k = 0;
#if defined(__AVX512F__)
        // (the maskz form: g++ 12 warns of the plain one's undefined pass-through at -O2)
        for (; k + 8 <= n; k += 8) _mm512_storeu_pd(v + k, _mm512_maskz_sqrt_pd(__mmask8(0xff), _mm512_loadu_pd(v + k)));
#elif defined(__AVX__)
        for (; k + 4 <= n; k += 4) _mm256_storeu_pd(v + k, _mm256_sqrt_pd(_mm256_loadu_pd(v + k)));
#endif
        for (; k < n; ++k) v[k] = std::sqrt(v[k]);
    }

    /// Candidates in a block (a byte holds a place in it). 128: about 75 touching
    /// ones, whose arrays (30 kB) stay in the first-level cache; 0.99 of the step against 64
    /// with clang++ 14, 1.02 for 32.
    static constexpr std::size_t lane_block = 128;
    static_assert(lane_block <= 256 && lane_block % 8 == 0);
    /// What the sift of a lanes() block keeps of each touching candidate, at the next
    /// free place: d = x_j - x_i, |d|^2, the radii, the bodies, the place in the block (and
    /// for a lane law the shear force, read with the bodies while the pair is in cache).
    struct Sifted {
        alignas(64) real dx[lane_block], dy[lane_block], d2[lane_block], ri[lane_block], rj[lane_block];
        alignas(64) real shear[lane_block];  ///< a lane law's shear force at the last pass
        index_t ij[2 * lane_block];  ///< the pair's bodies (i, j) of lane h at 2h, 2h + 1: one 8-byte copy
        std::uint8_t hit[lane_block];
    };

    /// The sift of lanes(): candidates [q0, q1) (at most lane_block) into `o` without a
    /// branch on the (unpredictable) outcome, every candidate written at the next free
    /// place, which only a touching one advances; the touching count. A pair that
    /// touched at the last pass and does not now is cleared (this path has no timing
    /// correction). Its own function, so that its pointers stay in registers (in the
    /// long body of lanes() they were reloaded from the stack for every candidate). With
    /// AVX-512 and a lane law, whole groups of eight go through sift8() first (0.85-0.87
    /// of the step with clang++ 14 and g++ 12, the same bits), the rest through this loop.
    [[gnu::noinline]] static std::size_t sift(Pair* PC, std::uint8_t* FL, const Vec2* X, const real* R, std::size_t q0,
                                              std::size_t q1, Sifted& o) noexcept {
        std::size_t nh = 0, q = q0;
#if defined(__AVX512F__)
        if constexpr (vector_sift) nh = sift8(PC, FL, X, R, q0, q1, o, q);
#endif
        // unrolled twice by clang++ (0.98 of the step; g++ 12 gains nothing from it)
#if defined(__clang__)
#pragma clang loop unroll_count(2)
#endif
        for (; q < q1; ++q) {
            static_assert(offsetof(Pair, i) == 0 && offsetof(Pair, j) == sizeof(index_t));
            // the pair's bodies in one 8-byte copy (i then j, as PairContact lays them out)
            std::uint64_t both;
            std::memcpy(&both, &PC[q], sizeof both);
            const index_t i = PC[q].i, j = PC[q].j;
            const Vec2 d = X[j] - X[i];
            const real a = R[i], b = R[j];
            const real reach = a + b;
            const real d2 = d.squaredNorm();
            const std::uint8_t flags = FL[q];
            const unsigned touch = unsigned(d2 < reach * reach) & unsigned(!(flags & bonded_bit));
            o.hit[nh] = static_cast<std::uint8_t>(q - q0);
            std::memcpy(o.ij + 2 * nh, &both, sizeof both);
            o.dx[nh] = d.x();
            o.dy[nh] = d.y();
            o.d2[nh] = d2;
            o.ri[nh] = a;
            o.rj[nh] = b;
            if constexpr (lane_law<Law>) o.shear[nh] = PC[q].s.shear;
            nh += touch;
            if (unsigned(flags & touching_bit) > touch) [[unlikely]]
                clear_contact<Law>(PC[q], FL[q]);
        }
        return nh;
    }

    /// Whether sift8() and gather8() apply: a lane law whose records are a pair's bodies and
    /// its shear force (16 bytes).
    static constexpr bool vector_sift = lane_law<Law> && sizeof(Pair) == 16 && sizeof(index_t) == 4;
#if defined(__AVX512F__)
    /// The sift eight candidates at a time (AVX-512): the records read as two vectors, the
    /// bodies' centres loaded as (x, y) pairs and regrouped by lane (no gather
    /// instructions: on this processor one costs about its eight loads), the same
    /// operations per candidate as the scalar sift (|d|^2 from two rounded products: the
    /// same bits), the touching ones compressed in registers to the next free places.
    /// Candidates [q0, q) in whole groups of eight; q is left at the first of the rest.
    [[gnu::always_inline]] static inline std::size_t sift8(Pair* PC, std::uint8_t* FL, const Vec2* X, const real* R,
                                                           std::size_t q0, std::size_t q1, Sifted& o,
                                                           std::size_t& q) noexcept {
        std::size_t nh = 0;
        const __m512i even = even_lanes(), odd = odd_lanes();
        const __m512i iota = _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7);
        for (; q + 8 <= q1; q += 8) {
            // the eight records: (i j, shear) as qword pairs
            const __m512i r0 = _mm512_loadu_si512(PC + q), r1 = _mm512_loadu_si512(PC + q + 4);
            const __m512i ij = _mm512_permutex2var_epi64(r0, even, r1);
            const __m512d shear = _mm512_castsi512_pd(_mm512_permutex2var_epi64(r0, odd, r1));
            index_t bi[8], bj[8];
            for (int k = 0; k < 8; ++k) bodies(&PC[q + k], bi[k], bj[k]);
            __m512d xi, yi, xj, yj;
            pairs(reinterpret_cast<const real*>(X), bi, xi, yi);
            pairs(reinterpret_cast<const real*>(X), bj, xj, yj);
            const __m512d ri = singles(R, bi), rj = singles(R, bj);
            const __m512d dx = _mm512_sub_pd(xj, xi), dy = _mm512_sub_pd(yj, yi);
            // |d|^2 with both products rounded, as the scalar sift's (g++ would fuse one into
            // a multiply-add: the empty asm statements hide them from it)
            __m512d dx2 = _mm512_mul_pd(dx, dx), dy2 = _mm512_mul_pd(dy, dy);
            asm("" : "+v"(dx2), "+v"(dy2));
            const __m512d d2 = _mm512_add_pd(dx2, dy2);
            const __m512d reach = _mm512_add_pd(ri, rj);
            const __m512i flags =
                _mm512_maskz_cvtepu8_epi64(__mmask8(0xff), _mm_loadl_epi64(reinterpret_cast<const __m128i*>(FL + q)));
            const __mmask8 bonded = _mm512_test_epi64_mask(flags, _mm512_set1_epi64(bonded_bit));
            const __mmask8 before = _mm512_test_epi64_mask(flags, _mm512_set1_epi64(touching_bit));
            const __mmask8 touch = _mm512_cmp_pd_mask(d2, _mm512_mul_pd(reach, reach), _CMP_LT_OQ) & ~bonded;
            // eight lanes stored at the next free place: nh <= q - q0, so they stay in the block
            _mm512_storeu_pd(o.dx + nh, _mm512_maskz_compress_pd(touch, dx));
            _mm512_storeu_pd(o.dy + nh, _mm512_maskz_compress_pd(touch, dy));
            _mm512_storeu_pd(o.d2 + nh, _mm512_maskz_compress_pd(touch, d2));
            _mm512_storeu_pd(o.ri + nh, _mm512_maskz_compress_pd(touch, ri));
            _mm512_storeu_pd(o.rj + nh, _mm512_maskz_compress_pd(touch, rj));
            _mm512_storeu_pd(o.shear + nh, _mm512_maskz_compress_pd(touch, shear));
            _mm512_storeu_si512(o.ij + 2 * nh, _mm512_maskz_compress_epi64(touch, ij));
            const __m512i place = _mm512_add_epi64(iota, _mm512_set1_epi64(static_cast<long long>(q - q0)));
            _mm_storel_epi64(reinterpret_cast<__m128i*>(o.hit + nh),
                             _mm512_maskz_cvtepi64_epi8(__mmask8(0xff), _mm512_maskz_compress_epi64(touch, place)));
            nh += static_cast<std::size_t>(std::popcount(unsigned(touch)));
            // touching at the last pass, not now: cleared (rare)
            if (const unsigned released = before & ~unsigned(touch)) [[unlikely]]
                for (int k = 0; k < 8; ++k)
                    if (released >> k & 1) clear_contact<Law>(PC[q + k], FL[q + k]);
        }
        return nh;
    }

    /// The gather of lanes() eight lanes at a time (AVX-512), one step after the pass (the
    /// displacements are the velocities): each body's velocity and kick loaded as pairs and
    /// regrouped by lane, spin and mass as single values; the same operations per lane as
    /// the scalar gather (the kick's spin, which no lane law reads, left out). Lanes [0, nv):
    /// the padding lanes' bodies are those the arrays hold, valid indices all.
    static void gather8(const Vec2* V, const Kick* K, const real* W, const real* M, const index_t* ij, std::size_t nv,
                        real* dvx, real* dvy, real* ux, real* uy, real* ti, real* tj, real* mi, real* mj) noexcept {
        const __m512i even = even_lanes(), odd = odd_lanes();
        const auto kicks = [&](const index_t* b, __m512d& x, __m512d& y) {
            // the kicks' (vx, vy) as float pairs, widened to doubles
            const auto two = [&](index_t u, index_t v) {
                __m128 f = _mm_castpd_ps(_mm_load_sd(reinterpret_cast<const double*>(&K[u].vx)));
                return _mm_loadh_pi(f, reinterpret_cast<const __m64*>(&K[v].vx));
            };
            const __m256 lo = _mm256_insertf128_ps(_mm256_castps128_ps256(two(b[0], b[1])), two(b[2], b[3]), 1);
            const __m256 hi = _mm256_insertf128_ps(_mm256_castps128_ps256(two(b[4], b[5])), two(b[6], b[7]), 1);
            const __m512d l = _mm512_maskz_cvtps_pd(__mmask8(0xff), lo), h = _mm512_maskz_cvtps_pd(__mmask8(0xff), hi);
            x = _mm512_permutex2var_pd(l, even, h);
            y = _mm512_permutex2var_pd(l, odd, h);
        };
        for (std::size_t h = 0; h < nv; h += 8) {
            index_t bi[8], bj[8];
            for (int k = 0; k < 8; ++k) bodies(ij + 2 * (h + k), bi[k], bj[k]);
            __m512d vxi, vyi, vxj, vyj, kxi, kyi, kxj, kyj;
            pairs(reinterpret_cast<const real*>(V), bi, vxi, vyi);
            pairs(reinterpret_cast<const real*>(V), bj, vxj, vyj);
            kicks(bi, kxi, kyi);
            kicks(bj, kxj, kyj);
            const __m512d dVx = _mm512_sub_pd(vxj, vxi), dVy = _mm512_sub_pd(vyj, vyi);
            _mm512_store_pd(dvx + h, _mm512_add_pd(dVx, _mm512_sub_pd(kxj, kxi)));
            _mm512_store_pd(dvy + h, _mm512_add_pd(dVy, _mm512_sub_pd(kyj, kyi)));
            _mm512_store_pd(ux + h, dVx);
            _mm512_store_pd(uy + h, dVy);
            _mm512_store_pd(ti + h, singles(W, bi));
            _mm512_store_pd(tj + h, singles(W, bj));
            _mm512_store_pd(mi + h, singles(M, bi));
            _mm512_store_pd(mj + h, singles(M, bj));
        }
    }
#endif
};

}  // namespace dfcouple::dem

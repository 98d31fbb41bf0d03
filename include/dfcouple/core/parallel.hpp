#pragma once
// dfcouple::parallel: the one OpenMP idiom of both domains (dem:: and fdm::). Owns
//   - whether OpenMP is compiled in (parallel::openmp),
//   - the thread count a loop gets (parallel::threads) and the rule whether a loop is
//     big enough to fork: at least min_items items (or the caller's threshold), more
//     than one OpenMP thread, and not already inside a parallel region,
//   - the static chunk of [0, n) a thread takes (static_chunk, the split of OpenMP's
//     schedule(static): the first n % m threads one item more),
//   - and the ways a parallel loop is written: team() runs one region whose threads get
//     a Team (thread, size, chunk(), barrier()); for_chunks() gives each thread its
//     static chunk; team_reduce() and reduce_chunks() do the same with a per-thread
//     partial that is combined into the caller's total in thread order.
// It touches nothing but the OpenMP runtime and the partials it holds for one call: the
// data are the callers'. Serially (one thread, a small loop, no OpenMP) the function is
// called once on the calling thread with thread 0 of 1 and the caller's total itself as
// the accumulator, so a serial run sums exactly as a plain loop. A parallel run is
// deterministic for a given thread count (fixed chunks, partials in thread order); it
// equals the serial one wherever the combination is exact (min, max, per-item writes).
//
// The callables are templates, inlined into the region: no std::function, no virtual
// call. Inside f, keep hot sums in locals (the partial) rather than in slots next to
// another thread's, and copy what the hot loop reads into locals.
#include <algorithm>
#include <cstddef>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace dfcouple::parallel {

/// Whether dfcouple is compiled with OpenMP (the CMake option DFCOUPLE_OPENMP).
#ifdef _OPENMP
inline constexpr bool openmp = true;
#else
inline constexpr bool openmp = false;
#endif

/// Items (pairs, bodies, zones) below which a loop runs serially: a region's fork and
/// join cost more than the loop would save.
inline constexpr std::size_t min_items = 2048;

/// The threads a region would get (omp_get_max_threads(); 1 without OpenMP).
[[nodiscard]] inline int max_threads() noexcept {
#ifdef _OPENMP
    return omp_get_max_threads();
#else
    return 1;
#endif
}

/// Whether the caller runs inside a parallel region already (then it runs serially).
[[nodiscard]] inline bool in_parallel() noexcept {
#ifdef _OPENMP
    return omp_in_parallel() != 0;
#else
    return false;
#endif
}

/// The thread count a loop over n items gets: max_threads(), or 1 below min_n items or
/// inside a parallel region.
[[nodiscard]] inline int threads(std::size_t n, std::size_t min_n = min_items) noexcept {
    return n >= min_n && !in_parallel() ? max_threads() : 1;
}

/// An index range [begin, end).
struct Range {
    std::size_t begin = 0, end = 0;
};

/// Thread t's chunk of [0, n) among m threads, in order: n / m items each, the first
/// n % m threads one more (the split of schedule(static) in libgomp and libomp).
[[nodiscard]] constexpr Range static_chunk(std::size_t n, std::size_t t, std::size_t m) noexcept {
    const std::size_t q = n / m, r = n % m;
    const std::size_t b = t * q + std::min(t, r);
    return {b, b + q + (t < r ? 1 : 0)};
}

/// A thread of a region: its number, the team size, its static chunk of a range and the
/// team's barrier (every thread of the team must reach it).
struct Team {
    std::size_t thread = 0, size = 1;
    [[nodiscard]] constexpr Range chunk(std::size_t n) const noexcept { return static_chunk(n, thread, size); }
    void barrier() const noexcept {
#ifdef _OPENMP
        if (size > 1) {
#pragma omp barrier
        }
#endif
    }
};

/// Runs f(const Team&) on nt threads: one OpenMP region when nt > 1 (the team may be
/// smaller than nt), else once here as thread 0 of 1. Returns the team size.
template <class F>
int team(int nt, F&& f) {
#ifdef _OPENMP
    if (nt > 1) {
        int size = 1;
#pragma omp parallel num_threads(nt)
        {
            const Team t{.thread = static_cast<std::size_t>(omp_get_thread_num()),
                         .size = static_cast<std::size_t>(omp_get_num_threads())};
            if (t.thread == 0) size = static_cast<int>(t.size);
            f(t);
        }
        return size;
    }
#else
    (void)nt;
#endif
    f(Team{});
    return 1;
}

/// team() with a partial per thread: f(const Team&, T& acc). Serially acc is total
/// itself; in a region each thread's acc starts at identity, and combine(total, acc)
/// adds the threads' partials into total in thread order. Returns the team size.
template <class T, class F, class Combine>
int team_reduce(int nt, T& total, const T& identity, F&& f, Combine&& combine) {
    if (nt <= 1) {
        f(Team{}, total);
        return 1;
    }
    std::vector<T> parts(static_cast<std::size_t>(nt), identity);
    const int size = team(nt, [&](const Team& t) {
        T acc = identity;
        f(t, acc);
        parts[t.thread] = acc;
    });
    for (std::size_t t = 0; t < static_cast<std::size_t>(size); ++t) combine(total, parts[t]);
    return size;
}

/// The loop over [0, n): f(begin, end, thread) on each thread's static chunk, on
/// threads(n, min_n) threads. Returns the team size.
template <class F>
int for_chunks(std::size_t n, std::size_t min_n, F&& f) {
    return team(threads(n, min_n), [&](const Team& t) {
        const Range r = t.chunk(n);
        f(r.begin, r.end, t.thread);
    });
}

/// for_chunks() with a partial per thread: f(begin, end, thread, T& acc), combined as in
/// team_reduce(). Returns the team size.
template <class T, class F, class Combine>
int reduce_chunks(std::size_t n, std::size_t min_n, T& total, const T& identity, F&& f, Combine&& combine) {
    return team_reduce(
        threads(n, min_n), total, identity,
        [&](const Team& t, T& acc) {
            const Range r = t.chunk(n);
            f(r.begin, r.end, t.thread, acc);
        },
        combine);
}

}  // namespace dfcouple::parallel

#pragma once
// dem::ContactList: the Verlet lists of a dem::Domain and the contact history they
// carry. Owns the candidate pebble pairs (with the law's per-contact state and the
// touching / bonded flags), the pebble-wall candidates, the pebble and wall positions
// at the last build and the skin. It reads the particles and the walls; the force
// pass writes the contacts' state and flags, the integrator the largest displacement
// since the build (max_moved2).
//
// The lists are rebuilt by the cell grid (neighbours.hpp) when a pebble may have moved
// more than half the skin since the build, or a pebble and a wall together more than
// the skin. Only touching pairs carry history: the rebuild keeps those, builds the new
// list, and each old pair finds itself in it (both in key order) and hands over its state.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "dfcouple/core/types.hpp"
#include "dfcouple/dem/bodies.hpp"
#include "dfcouple/dem/law_traits.hpp"
#include "dfcouple/dem/neighbours.hpp"
#include "dfcouple/dem/particles.hpp"
#include "dfcouple/dem/walls.hpp"

namespace dfcouple::dem {

inline constexpr index_t no_pair = std::numeric_limits<index_t>::max();
inline constexpr std::uint8_t touching_bit = 1;  ///< in contact at the last pass
inline constexpr std::uint8_t bonded_bit = 2;    ///< an intact bond holds the pair: the bond pass evaluates it

/// A candidate pebble pair: no padding for the common laws (16 bytes with a shear
/// state); its flags are in ContactList::flags; its overlap and normal force are
/// recomputed where they are reported.
template <class Law>
struct PairContact {
    index_t i = 0, j = 0;  ///< pebbles, i < j
    typename Law::state s{};
    [[no_unique_address]] shear_slot<Law> fs{};  ///< F^[C] . perp(n), for laws without state.shear
};

/// A pebble-wall candidate with the last pass's contact.
template <class Law>
struct WallPair {
    index_t pebble = 0, wall = 0;
    typename Law::state s{};
    real overlap = 0;
    real fn = 0;
    [[no_unique_address]] shear_slot<Law> fs{};
    bool touching = false;
    signed char side = 0;  ///< side of the wall's line the pebble centre was on at the last pass (0: unknown)
    std::uint8_t spare[sizeof(real) - 2] = {};  ///< zero: the padding named, so a state file's bytes are the state's
};

template <class Law>
struct ContactList {
    using law_state = typename Law::state;
    using Pair = PairContact<Law>;
    using Wall = WallPair<Law>;

    std::vector<Pair> pairs;             ///< candidate pebble pairs, in key order
    std::vector<std::uint8_t> flags;     ///< of pairs (touching_bit, bonded_bit)
    std::vector<Wall> walls;             ///< pebble-wall candidates, in key order
    std::vector<BuildPoint> at_build;    ///< pebble positions at the build (single precision)
    real build_rounding = 0;             ///< the largest rounding of at_build (m), added to the skin test
    /// max |pebble x - x at the build|^2 after the last integrate(); +inf: not known (recompute)
    real max_moved2 = std::numeric_limits<real>::infinity();
    real skin = 0;
    std::size_t builds = 0;
    std::size_t candidates = 0;  ///< pebble pairs of the last build

    /// Whether a pebble or a wall may have come within reach of a pair the lists miss.
    [[nodiscard]] bool needs_rebuild(const Particles& P, const WallArrays& W) const noexcept {
        const real half = 0.5 * skin;
        // integrate() found the largest displacement since the build while moving the pebbles
        real dp = max_moved2;
        if (!(dp < std::numeric_limits<real>::infinity())) {
            dp = 0;
            const std::span<const Vec2> x = P.positions();
            for (std::size_t p = 0; p < x.size(); ++p) dp = std::max(dp, (x[p] - widen(at_build[p])).squaredNorm());
        }
        // the build positions are kept in single precision: their rounding is added
        dp = std::sqrt(dp) + build_rounding;
        if (dp > half) return true;
        real dw = 0;
        for (std::size_t w = 0; w < W.size(); ++w)
            dw = std::max({dw, (W.now[w].a - W.at_build[w].a).norm(), (W.now[w].b - W.at_build[w].b).norm()});
        return dp + dw > skin;
    }

    /// New lists at the present positions with a skin of `skin_option` (0: half the
    /// smallest pebble radius); touching contacts keep their state.
    void rebuild(Particles& P, WallArrays& W, real skin_option) {
        if (skin_option > 0) {
            skin = skin_option;
        } else {
            real rmin = std::numeric_limits<real>::infinity();
            for (real r : P.radii()) rmin = std::min(rmin, r);
            skin = std::isfinite(rmin) ? 0.5 * rmin : 0;
        }
        P.update_discs();
        // only touching pairs carry history: keep those alone (in place) before the new list is
        // built, so the whole old list and the new one are not both held
        std::size_t kept = 0;
        for (std::size_t q = 0; q < pairs.size(); ++q)
            if (flags[q] & touching_bit) {
                pairs[kept] = pairs[q];
                flags[kept++] = flags[q];
            }
        pairs.resize(kept);
        flags.resize(kept);
        pairs.shrink_to_fit();
        flags.shrink_to_fit();
        // the new list is built to the last build's count and a margin (it grows by doubling
        // beyond), all fresh; then each old pair finds itself in it (both in key order, and a
        // pair that touched is still a candidate but for a move beyond the skin) and hands
        // over its history; the old list is released after
        std::vector<Pair> fresh;
        fresh.reserve(candidates + candidates / 16);
        grid_.build(
            P.positions(), P.radii(), P.pebble_bodies(), W, skin,
            [&fresh](index_t i, const index_t* js, std::size_t n) {
                for (std::size_t k = 0; k < n; ++k) fresh.push_back(Pair{i, js[k], law_state{}, shear_slot<Law>{}});
            },
            cand_walls_);
        std::vector<std::uint8_t> fresh_flags(fresh.size(), 0);
        for (std::size_t o = 0, f = 0; o < pairs.size(); ++o) {
            const std::uint64_t key = pair_key(pairs[o].i, pairs[o].j);
            while (f < fresh.size() && pair_key(fresh[f].i, fresh[f].j) < key) ++f;
            if (f == fresh.size()) break;
            if (pair_key(fresh[f].i, fresh[f].j) == key) {
                fresh[f] = pairs[o];
                fresh_flags[f] = flags[o];
            }
        }
        candidates = fresh.size();
        fresh.shrink_to_fit();  // the reserve's margin (or the first build's doubling) is not kept
        pairs.swap(fresh);
        span_build_ = no_span;
        flags.swap(fresh_flags);
        release(fresh);
        release(fresh_flags);
        new_walls_.clear();
        new_walls_.reserve(cand_walls_.size());
        std::size_t o = 0;
        for (const WallCandidate& c : cand_walls_) {
            const std::uint64_t key = pair_key(c.pebble, c.wall);
            while (o < walls.size() && pair_key(walls[o].pebble, walls[o].wall) < key) ++o;
            if (o < walls.size() && pair_key(walls[o].pebble, walls[o].wall) == key)
                new_walls_.push_back(walls[o]);
            else
                new_walls_.push_back(Wall{c.pebble, c.wall, law_state{}, 0, 0, shear_slot<Law>{}, false, 0});
        }
        walls.swap(new_walls_);
        release(new_walls_);
        release(cand_walls_);
        {
            const std::span<const Vec2> x = P.positions();
            at_build.resize(x.size());
            build_rounding = 0;
            for (std::size_t p = 0; p < x.size(); ++p) {
                at_build[p] = BuildPoint(static_cast<float>(x[p].x()), static_cast<float>(x[p].y()));
                build_rounding = std::max(build_rounding, (x[p] - widen(at_build[p])).norm());
            }
            at_build.shrink_to_fit();
        }
        max_moved2 = 0;
        W.at_build = W.now;
        ++builds;
    }

    /// Index of pair (i, j), i < j (in key order), or no_pair.
    [[nodiscard]] index_t find(index_t i, index_t j) const noexcept {
        const std::uint64_t key = pair_key(i, j);
        const auto it = std::lower_bound(pairs.begin(), pairs.end(), key,
                                         [](const Pair& c, std::uint64_t k) { return pair_key(c.i, c.j) < k; });
        if (it == pairs.end() || pair_key(it->i, it->j) != key) return no_pair;
        return static_cast<index_t>(it - pairs.begin());
    }

    /// The largest body(j) - body(i) of the pair list (pebbles are numbered in body order,
    /// so it is >= 0), kept per build: how far beyond its bodies a thread's chunk reaches.
    [[nodiscard]] std::size_t pair_span(const Particles& P) noexcept {
        if (span_build_ != builds) {
            max_span_ = 0;
            for (const Pair& c : pairs) max_span_ = std::max<std::size_t>(max_span_, P.pbody(c.j) - P.pbody(c.i));
            span_build_ = builds;
        }
        return max_span_;
    }
    /// The pair list was changed outside a build (a restore, a renumbering).
    void forget_span() noexcept { span_build_ = no_span; }

    /// Pebble-pebble contacts of the last pass.
    [[nodiscard]] std::size_t touching_pairs() const noexcept {
        std::size_t n = 0;
        for (const std::uint8_t f : flags) n += f == touching_bit ? 1 : 0;
        return n;
    }
    /// Pebble-wall contacts of the last pass.
    [[nodiscard]] std::size_t touching_walls() const noexcept {
        std::size_t n = 0;
        for (const Wall& c : walls) n += c.touching ? 1 : 0;
        return n;
    }

    [[nodiscard]] std::size_t memory_bytes() const noexcept {
        std::size_t n = 0;
        const auto add = [&n](const auto& v) { n += v.capacity() * sizeof(v[0]); };
        add(pairs); add(flags); add(walls); add(new_walls_); add(cand_walls_); add(at_build);
        return n;
    }

    template <class IO, class L>
    static void io(IO& s, L& l) {
        s.vector(l.at_build);
        s.value(l.build_rounding);
        s.vector(l.pairs);
        s.vector(l.flags);
        s.vector(l.walls);
        s.value(l.skin);
        s.value(l.builds);
        s.value(l.max_moved2);
    }

private:
    static constexpr std::size_t no_span = std::numeric_limits<std::size_t>::max();
    CellGrid grid_;
    std::vector<Wall> new_walls_;
    std::vector<WallCandidate> cand_walls_;
    std::size_t max_span_ = 0;          ///< pair_span() of the build span_build_
    std::size_t span_build_ = no_span;  ///< no_span: pair_span() is to be recomputed
};

}  // namespace dfcouple::dem

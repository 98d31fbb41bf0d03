#pragma once
// Neighbour search in O(N): a uniform cell grid over the pebbles, rebuilt into
// Verlet candidate lists with a skin. A pair of pebbles (of different bodies) is a
// candidate when its gap is below the skin; a pebble-wall pair when the pebble's
// distance to the segment is below its radius plus the skin. The lists stay valid
// until some pebble has moved more than skin/2 (pebble-pebble) or a pebble and a wall
// together more than the skin (pebble-wall) since the build; the Domain checks that
// before each force pass. The cell size is 2 r_max + skin, so candidates lie in the
// 3 x 3 cells around a pebble. Output is sorted by (first, second) index: deterministic,
// and ready for merging the contact history of the previous lists.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/geometry.hpp"
#include "dfcouple/dem/bodies.hpp"
#include "dfcouple/dem/walls.hpp"

namespace dfcouple::dem {

/// A candidate pebble pair, i < j, of two different bodies.
struct PairCandidate {
    index_t i = 0, j = 0;
};
/// A candidate pebble-wall pair.
struct WallCandidate {
    index_t pebble = 0, wall = 0;
};

[[nodiscard]] inline std::uint64_t pair_key(index_t a, index_t b) noexcept {
    return (static_cast<std::uint64_t>(a) << 32) | b;
}

class CellGrid {
public:
    /// Build the candidate lists for the pebbles (centres x, radii r, owning bodies; body
    /// null: every pebble is a body of its own) and walls with the given skin (m). The
    /// pebble pairs go to emit(i, js, n) once per pebble i with candidates: its n partners
    /// js[0..n), each > i and in ascending order, for i ascending.
    template <class Emit>
    void build(std::span<const Vec2> x, std::span<const real> r, const index_t* body, const WallArrays& w, real skin,
               Emit&& emit, std::vector<WallCandidate>& walls) {
        walls.clear();
        const std::size_t n = x.size();
        if (n == 0) return;
        Vec2 lo = x[0], hi = x[0];
        real rmax = 0;
        for (std::size_t i = 0; i < n; ++i) {
            if (!x[i].allFinite())
                throw instability_error(fmt::format("dfcouple: dem neighbour search: pebble {} (body {}) has a "
                                                    "non-finite position ({}, {})",
                                                    i, body ? body[i] : i, x[i].x(), x[i].y()));
            lo = lo.cwiseMin(x[i]);
            hi = hi.cwiseMax(x[i]);
            rmax = std::max(rmax, r[i]);
        }
        const Vec2 span = hi - lo;
        if (!span.allFinite())
            throw instability_error(fmt::format("dfcouple: dem neighbour search: the pebbles span ({}, {}) m, from ({}, {}) "
                                                "to ({}, {}), beyond the range of a double: a body has run away",
                                                span.x(), span.y(), lo.x(), lo.y(), hi.x(), hi.y()));
        h_ = 2 * rmax + skin;
        // keep the cell count near the pebble count when the cloud is sparse; counted in
        // doubles, since a pebble far off (a run-away body, a restored state) can make the
        // span more cells than an index holds, and only then cast
        const double cap = 4.0 * static_cast<double>(n) + 64;
        while ((std::floor(span.x() / h_) + 1) * (std::floor(span.y() / h_) + 1) > cap) h_ *= 2;
        nx_ = static_cast<std::size_t>(span.x() / h_) + 1;
        ny_ = static_cast<std::size_t>(span.y() / h_) + 1;
        lo_ = lo;
        const std::size_t nc = nx_ * ny_;
        start_.assign(nc + 1, 0);
        cx_.resize(n);
        cy_.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            const auto [ix, iy] = cell_of(x[i]);
            cx_[i] = static_cast<std::uint32_t>(ix);
            cy_[i] = static_cast<std::uint32_t>(iy);
            ++start_[iy * nx_ + ix + 1];
        }
        for (std::size_t c = 0; c < nc; ++c) start_[c + 1] += start_[c];
        // the pebbles copied in cell order (ascending index within a cell), one array per
        // field: the cells of a row next to each other are then one stretch of memory,
        // scanned without a gather
        px_.resize(n);
        py_.resize(n);
        pr_.resize(n);
        pi_.resize(n);
        pb_.resize(body ? n : 0);
        {
            std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
            for (std::size_t i = 0; i < n; ++i) {
                const std::size_t k = fill[cy_[i] * nx_ + cx_[i]]++;
                px_[k] = x[i].x();
                py_[k] = x[i].y();
                pr_[k] = r[i];
                pi_[k] = static_cast<index_t>(i);
                if (body) pb_[k] = body[i];
            }
        }
        if (body)
            pebble_pairs<true>(x, r, body, skin, emit);
        else
            pebble_pairs<false>(x, r, body, skin, emit);

        // pebble-wall pairs: the cells under each wall's bounding box, grown by r_max + skin
        for (std::size_t wi = 0; wi < w.size(); ++wi) {
            const WallKinematics& k = w.now[wi];
            const real grow = rmax + skin;
            const Vec2 bmin = k.a.cwiseMin(k.b) - Vec2::Constant(grow), bmax = k.a.cwiseMax(k.b) + Vec2::Constant(grow);
            long x0 = 0, x1 = 0, y0 = 0, y1 = 0;
            if (!cell_range(bmin.x(), bmax.x(), lo_.x(), nx_, x0, x1) ||
                !cell_range(bmin.y(), bmax.y(), lo_.y(), ny_, y0, y1))
                continue;
            for (long yy = y0; yy <= y1; ++yy)
                for (long xx = x0; xx <= x1; ++xx) {
                    const std::size_t c = static_cast<std::size_t>(yy) * nx_ + static_cast<std::size_t>(xx);
                    for (std::size_t q = start_[c]; q < start_[c + 1]; ++q) {
                        const index_t i = pi_[q];
                        const Vec2 cp = closest_on_segment(k.a, k.b, x[i]).point;
                        const real reach = r[i] + skin;
                        if ((cp - x[i]).squaredNorm() < reach * reach)
                            walls.push_back({i, static_cast<index_t>(wi)});
                    }
                }
        }
        std::sort(walls.begin(), walls.end(), [](const WallCandidate& a, const WallCandidate& b) {
            return pair_key(a.pebble, a.wall) < pair_key(b.pebble, b.wall);
        });
        // the cell index is scratch between builds: released, not kept
        release(start_);
        release(cx_);
        release(cy_);
        release(px_);
        release(py_);
        release(pr_);
        release(pi_);
        release(pb_);
        release(partners_);
    }

    /// The same, the pebble pairs into a list sorted by (i, j).
    void build(std::span<const Vec2> x, std::span<const real> r, const index_t* body, const WallArrays& w, real skin,
               std::vector<PairCandidate>& pairs, std::vector<WallCandidate>& walls) {
        pairs.clear();
        build(
            x, r, body, w, skin,
            [&pairs](index_t i, const index_t* js, std::size_t n) {
                for (std::size_t k = 0; k < n; ++k) pairs.push_back({i, js[k]});
            },
            walls);
    }

    [[nodiscard]] real cell_size() const noexcept { return h_; }
    [[nodiscard]] std::size_t cells_x() const noexcept { return nx_; }
    [[nodiscard]] std::size_t cells_y() const noexcept { return ny_; }

private:
    /// The cell (column, row) of a point in the grid (clamped to the last cell: the
    /// bounding box's far edge).
    [[nodiscard]] std::pair<std::size_t, std::size_t> cell_of(const Vec2& x) const noexcept {
        return {std::min(static_cast<std::size_t>((x.x() - lo_.x()) / h_), nx_ - 1),
                std::min(static_cast<std::size_t>((x.y() - lo_.y()) / h_), ny_ - 1)};
    }

    /// For each pebble, the three rows of three cells around it, each one stretch; a
    /// candidate is kept without a branch on the (unpredictable) outcome. Bodies: pebbles
    /// of one body are no pair.
    template <bool Bodies, class Emit>
    void pebble_pairs(std::span<const Vec2> x, std::span<const real> r, const index_t* body, real skin, Emit& emit) {
        for (std::size_t i = 0; i < x.size(); ++i) {
            const std::size_t cx = cx_[i], cy = cy_[i];
            const std::size_t x0 = cx > 0 ? cx - 1 : 0, x1 = std::min(cx + 1, nx_ - 1);
            const std::size_t y0 = cy > 0 ? cy - 1 : 0, y1 = std::min(cy + 1, ny_ - 1);
            const real xi = x[i].x(), yi = x[i].y(), ri = r[i] + skin;
            const auto self = static_cast<index_t>(i);
            [[maybe_unused]] const index_t bi = Bodies ? body[i] : self;
            std::size_t found = 0;
            for (std::size_t yy = y0; yy <= y1; ++yy) {
                const std::size_t k0 = start_[yy * nx_ + x0], k1 = start_[yy * nx_ + x1 + 1];
                if (found + (k1 - k0) > partners_.size()) partners_.resize(2 * (found + (k1 - k0)));
                index_t* out = partners_.data();
                for (std::size_t k = k0; k < k1; ++k) {
                    const real dx = px_[k] - xi, dy = py_[k] - yi, reach = ri + pr_[k];
                    out[found] = pi_[k];
                    unsigned keep = unsigned(pi_[k] > self) & unsigned(dx * dx + dy * dy < reach * reach);
                    if constexpr (Bodies) keep &= unsigned(pb_[k] != bi);
                    found += keep;
                }
            }
            if (found == 0) continue;
            // i's few partners in ascending order (a handful: std::sort's insertion sort)
            index_t* js = partners_.data();
            std::sort(js, js + found);
            emit(self, static_cast<const index_t*>(js), found);
        }
    }

    /// Cells [c0, c1] covering [a, b] along one axis; false when outside the grid.
    [[nodiscard]] bool cell_range(real a, real b, real origin, std::size_t count, long& c0, long& c1) const noexcept {
        const real fa = std::floor((a - origin) / h_), fb = std::floor((b - origin) / h_);
        if (!(fb >= 0) || !(fa < static_cast<real>(count))) return false;
        c0 = fa < 0 ? 0 : static_cast<long>(fa);
        c1 = fb >= static_cast<real>(count) ? static_cast<long>(count) - 1 : static_cast<long>(fb);
        return true;
    }

    real h_ = 1;
    Vec2 lo_ = Vec2::Zero();
    std::size_t nx_ = 1, ny_ = 1;
    std::vector<std::size_t> start_;    ///< first pebble of each cell in the copy
    std::vector<std::uint32_t> cx_, cy_;  ///< each pebble's cell column and row
    std::vector<real> px_, py_, pr_;      ///< the copy in cell order: centre, radius,
    std::vector<index_t> pi_, pb_;        ///< index and body (bodies given only)
    std::vector<index_t> partners_;  ///< one pebble's candidates, before sorting
};

}  // namespace dfcouple::dem

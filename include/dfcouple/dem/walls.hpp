#pragma once
// Segment walls of the DEM. Each wall is a straight segment a-b whose end points
// have their own velocities (the interface moves them; a point at parameter xi moves
// with (1 - xi) va + xi vb, seed Eq. 5). A disc touches a wall on its face or at an end
// point (the closest point of the segment). Walls that share an end point (a chain,
// a polygon) would each report the end-point contact of a disc at that vertex: the
// rule below keeps ONE contact per vertex.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "dfcouple/core/concepts.hpp"
#include "dfcouple/core/geometry.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::dem {

/// The walls: current and last-pass kinematics, and what the last force pass left on them.
struct WallArrays {
    std::vector<WallKinematics> now;       ///< as set by set_wall (or fixed since add_wall)
    std::vector<WallKinematics> last;      ///< at the previous force pass (shear increments)
    std::vector<WallKinematics> at_build;  ///< at the last neighbour-list build (skin check)
    std::vector<std::vector<WallContact>> contacts;  ///< after a pass: point on the face, F^[C]
    std::vector<real> stiffness;           ///< after a pass: sum of normal contact stiffnesses (N/m)
    std::vector<std::uint32_t> law;        ///< each wall's contact law, an index into the domain's wall laws

    [[nodiscard]] std::size_t size() const noexcept { return now.size(); }

    void push(const Vec2& a, const Vec2& b, std::uint32_t law_index = 0) {
        const WallKinematics k{a, b, Vec2::Zero(), Vec2::Zero()};
        now.push_back(k);
        last.push_back(k);
        at_build.push_back(k);
        contacts.emplace_back();
        stiffness.push_back(0);
        law.push_back(law_index);
    }
};

/// One disc-wall candidate of a pebble in a force pass.
struct WallHit {
    std::size_t wall = 0;
    DiscSegmentContact geometry;
    bool keep = true;
};

namespace detail {
/// True when wall k has an end point within tol of p.
inline bool wall_has_vertex(const WallKinematics& k, const Vec2& p, real tol) noexcept {
    return (k.a - p).squaredNorm() <= tol * tol || (k.b - p).squaredNorm() <= tol * tol;
}
}  // namespace detail

/// The one-contact-per-vertex rule, applied to the touching wall candidates of one
/// pebble. An end-point contact (xi = 0 or 1) at vertex P is dropped when another
/// touching wall has P as an end point and either touches the pebble on its face (the
/// face contact is the right one: P is inside that wall's face region) or touches it at
/// the same vertex P with a lower wall index (two identical vertex contacts: the first
/// stays). Walls share a vertex when their end points lie within `tol` (m).
inline void keep_one_contact_per_vertex(std::span<WallHit> hits, std::span<const WallKinematics> walls,
                                        real tol) noexcept {
    for (WallHit& h : hits) {
        const real xi = h.geometry.xi;
        if (!h.geometry.touching || (xi > 0 && xi < 1)) continue;
        const Vec2 p = h.geometry.point;
        for (const WallHit& o : hits) {
            if (&o == &h || !o.geometry.touching) continue;
            if (!detail::wall_has_vertex(walls[o.wall], p, tol)) continue;
            const bool o_face = o.geometry.xi > 0 && o.geometry.xi < 1;
            const bool o_same_vertex = !o_face && (o.geometry.point - p).squaredNorm() <= tol * tol;
            if (o_face || (o_same_vertex && o.wall < h.wall)) {
                h.keep = false;
                break;
            }
        }
    }
}

}  // namespace dfcouple::dem

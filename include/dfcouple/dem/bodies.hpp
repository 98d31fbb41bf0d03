#pragma once
// Structure-of-arrays storage of the DEM's rigid bodies and of the discs
// ("pebbles") they are made of. A plain disc is a body with one pebble at its
// centre; a clump is a body with several overlapping pebbles at fixed offsets in
// the body frame. Contacts are found between pebbles (never two of one body) and
// act on their bodies, so discs and clumps share one force pass and one
// integrator. Plane problems: masses and inertias are per `thickness` of the slice.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "dfcouple/core/types.hpp"

namespace dfcouple::dem {

/// Index type of bodies and pebbles in the hot arrays.
using index_t = std::uint32_t;

/// The rigid bodies (discs and clumps). Every array has body_count() entries, but see
/// first_pebble.
struct BodyArrays {
    std::vector<Vec2> x;        ///< centre of mass (m)
    std::vector<Vec2> v;        ///< velocity of the centre of mass (m/s)
    std::vector<real> omega;    ///< rotation rate about +z (rad/s)
    std::vector<real> theta;    ///< rotation angle about +z since creation (rad)
    std::vector<real> radius;   ///< bounding radius about x (m): the disc radius for a disc
    std::vector<real> mass;     ///< mass of the slice (kg)
    std::vector<real> inertia;  ///< polar moment of inertia about x (kg m^2)
    std::vector<Vec2> force;    ///< force of the last pass, contacts + gravity (N)
    std::vector<real> torque;   ///< torque of the last pass about x (N m)
    /// The body's pebbles: [first, first + count). Both empty while every body is a disc
    /// whose pebble is itself (dem::Domain before its first clump: pebble b is body b).
    std::vector<index_t> first_pebble, pebble_count;

    [[nodiscard]] std::size_t size() const noexcept { return x.size(); }

    /// A body without a pebble record (first_pebble, pebble_count are not touched).
    void push(const Vec2& centre, const Vec2& velocity, real spin, real angle, real bound, real m, real j) {
        x.push_back(centre);
        v.push_back(velocity);
        omega.push_back(spin);
        theta.push_back(angle);
        radius.push_back(bound);
        mass.push_back(m);
        inertia.push_back(j);
        force.push_back(Vec2::Zero());
        torque.push_back(0);
    }
};

/// The discs contacts are detected on. Every array has pebble_count() entries.
struct PebbleArrays {
    std::vector<Vec2> x;        ///< world position of the centre (m), kept in step with the body
    std::vector<Vec2> offset;   ///< centre in the body frame, relative to the body's centre of mass (m)
    std::vector<real> radius;   ///< (m)
    std::vector<index_t> body;  ///< owning body

    [[nodiscard]] std::size_t size() const noexcept { return x.size(); }

    void push(const Vec2& world, const Vec2& local, real r, index_t b) {
        x.push_back(world);
        offset.push_back(local);
        radius.push_back(r);
        body.push_back(b);
    }
};

/// Frees a vector's storage (`v = {}` would keep it: that assigns an empty initializer list).
template <class T, class A>
void release(std::vector<T, A>& v) noexcept {
    std::vector<T, A>().swap(v);
}

/// A body-frame offset turned by the body's angle.
[[nodiscard]] inline Vec2 rotate(const Vec2& local, real angle) noexcept {
    const real c = std::cos(angle), s = std::sin(angle);
    return Vec2(c * local.x() - s * local.y(), s * local.x() + c * local.y());
}

}  // namespace dfcouple::dem

#pragma once
// Renumbering of a dem::Domain's bodies in bin order (Domain::sort_bodies), and their
// pebbles with them (a body's pebbles stay consecutive). Free function over the
// domain's parts: it permutes the particles' arrays and the per-body stiffness sums,
// renumbers the contact list's pairs and the bonds, and puts both back in key order.
// Contacts keep their history, bonds and walls their state; the physics is unchanged,
// the forces are summed in another order.
//
// Square bins of the largest body diameter, taken row by row along the longer side of
// the bodies' bounding box, each row in the same direction. The pair pass walks the
// bodies in index order, so a contact's two bodies are then near in memory and the
// bodies it needs at a time (about three rows) stay in cache, as when LAMMPS sorts its
// atoms into bins; the partners in the next row then also come in ascending order (with
// every other row backwards, they would run against the sweep: 3 % slower at 160 000
// discs). Ties keep the old order, so the result is deterministic, and sorting a sorted
// domain changes nothing.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>
#include <vector>

#include "dfcouple/core/types.hpp"
#include "dfcouple/dem/bond_list.hpp"
#include "dfcouple/dem/contact_list.hpp"
#include "dfcouple/dem/particles.hpp"
#include "dfcouple/dem/timestep.hpp"

namespace dfcouple::dem {

/// The new index of every old body and pebble.
struct Renumbering {
    std::vector<std::size_t> body;    ///< new index of old body b
    std::vector<std::size_t> pebble;  ///< new index of old pebble p
};

template <class Law>
Renumbering renumber_bodies(Particles& P, std::vector<BodyStiffness>& stiff, ContactList<Law>& C, BondList<Law>& B) {
    const BodyArrays& bodies = P.bodies;
    const std::size_t nb = bodies.size(), np = P.pebble_count();
    Renumbering out;
    out.body.resize(nb);
    out.pebble.resize(np);
    if (nb == 0) return out;
    Vec2 lo = bodies.x[0], hi = bodies.x[0];
    real bin = 0;
    for (std::size_t b = 0; b < nb; ++b) {
        lo = lo.cwiseMin(bodies.x[b]);
        hi = hi.cwiseMax(bodies.x[b]);
        bin = std::max(bin, 2 * bodies.radius[b]);
    }
    const int along = hi.x() - lo.x() >= hi.y() - lo.y() ? 0 : 1;  // rows along the longer side
    const auto cell = [&](const Vec2& x, int axis) {  // >= 0, finite: positions are checked
        return static_cast<std::uint64_t>(std::min((x[axis] - lo[axis]) / bin, 1.0e9));
    };
    const std::uint64_t per_row = cell(hi, along) + 1;
    std::vector<std::pair<std::uint64_t, index_t>> key(nb);
    for (std::size_t b = 0; b < nb; ++b) {
        const std::uint64_t row = cell(bodies.x[b], 1 - along), c = cell(bodies.x[b], along);
        key[b] = {row * per_row + c, static_cast<index_t>(b)};
    }
    std::sort(key.begin(), key.end());
    std::vector<index_t> order(nb), porder;  // old index of new body k, of new pebble k
    porder.reserve(np);
    for (std::size_t k = 0; k < nb; ++k) {
        const index_t b = key[k].second;
        order[k] = b;
        out.body[b] = k;
        const index_t p0 = P.implicit ? b : bodies.first_pebble[b];
        const index_t p1 = P.implicit ? b + 1 : p0 + bodies.pebble_count[b];
        for (index_t p = p0; p < p1; ++p) {
            out.pebble[p] = porder.size();
            porder.push_back(p);
        }
    }
    release(key);
    const auto by = [](const std::vector<index_t>& o) {
        return [&o](auto& v) {
            if (v.size() != o.size()) return;  // not held now (du, dth, at_build)
            std::remove_reference_t<decltype(v)> t(v.size());
            for (std::size_t k = 0; k < o.size(); ++k) t[k] = v[o[k]];
            v.swap(t);
        };
    };
    BodyArrays& bw = P.bodies;
    const auto body_perm = by(order);
    body_perm(bw.x); body_perm(bw.v); body_perm(bw.omega); body_perm(bw.theta);
    body_perm(bw.radius); body_perm(bw.mass); body_perm(bw.inertia); body_perm(bw.force);
    body_perm(bw.torque); body_perm(bw.pebble_count);
    body_perm(P.du); body_perm(P.dth); body_perm(stiff); body_perm(P.inverse); body_perm(P.kick);
    index_t first = 0;
    for (std::size_t k = 0; k < bw.first_pebble.size(); ++k) {
        bw.first_pebble[k] = first;
        first += bw.pebble_count[k];
    }
    const auto pebble_perm = by(porder);  // empty pebble arrays (implicit) stay empty
    pebble_perm(P.pebbles.x); pebble_perm(P.pebbles.offset); pebble_perm(P.pebbles.radius);
    pebble_perm(P.pebbles.body); pebble_perm(C.at_build);
    for (index_t& b : P.pebbles.body) b = static_cast<index_t>(out.body[b]);
    // pairs keep i < j: exchanging the sides leaves a contact-frame state as it is
    // (n and perp(n) turn over with the force on side 2), so the state moves unchanged
    const auto renumber = [&out](index_t& i, index_t& j) {
        i = static_cast<index_t>(out.pebble[i]);
        j = static_cast<index_t>(out.pebble[j]);
        if (i > j) std::swap(i, j);
    };
    std::vector<index_t> q(C.pairs.size());
    for (std::size_t c = 0; c < C.pairs.size(); ++c) {
        renumber(C.pairs[c].i, C.pairs[c].j);
        q[c] = static_cast<index_t>(c);
    }
    std::sort(q.begin(), q.end(), [&C](index_t a, index_t b) {
        return pair_key(C.pairs[a].i, C.pairs[a].j) < pair_key(C.pairs[b].i, C.pairs[b].j);
    });
    const auto pair_perm = by(q);
    pair_perm(C.pairs);
    pair_perm(C.flags);
    release(q);
    C.forget_span();
    for (auto& c : C.walls) c.pebble = static_cast<index_t>(out.pebble[c.pebble]);
    std::sort(C.walls.begin(), C.walls.end(),
              [](const auto& a, const auto& b) { return pair_key(a.pebble, a.wall) < pair_key(b.pebble, b.wall); });
    for (Bond& b : B.bonds) renumber(b.i, b.j);
    B.sort();
    return out;
}

}  // namespace dfcouple::dem

#pragma once
// Grouping the discs of a packing into grains of 2 or 3 pebbles, in place, so that an
// installed packing of discs turns into a packing of angular grains at the same
// porosity and with no new overlap: either rigid clumps (PFC's "clumps from balls",
// add_grouped_discs) or clusters of separate discs joined by contact bonds (PFC's
// bonded clusters, add_bonded_groups). It owns the choice of groups and adding them to
// a domain as bodies and bonds; it touches the domain only through its building API.
//
// Two discs touch when their gap is at most `touch` x the smaller radius. Discs are
// taken in index order (so the groups are deterministic for a given packing); each
// free disc takes its nearest free touching neighbour; with max_pebbles = 3 every
// second such pair takes a third free disc touching either of the two (the nearest),
// so the grains are a mix of pairs and triples. A disc with no free touching
// neighbour stays a single disc.
#include <algorithm>
#include <cstddef>
#include <numeric>
#include <span>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/dem/bond_list.hpp"
#include "dfcouple/dem/clump.hpp"

namespace dfcouple::dem {

/// Groups of disc indices: one group a body (a single disc or a clump's pebbles).
[[nodiscard]] inline std::vector<std::vector<std::size_t>> group_touching_discs(std::span<const Vec2> centres,
                                                                                 std::span<const real> radii,
                                                                                 int max_pebbles, real touch = 0.05) {
    if (centres.size() != radii.size())
        fail_input("group_touching_discs radii", radii.size(), fmt::format("must match the {} centres", centres.size()));
    if (max_pebbles < 1 || max_pebbles > 3) fail_input("group_touching_discs max_pebbles", max_pebbles, "must be 1, 2 or 3");
    require_non_negative("group_touching_discs touch", touch);
    const std::size_t n = centres.size();
    std::vector<std::vector<std::size_t>> groups;
    if (max_pebbles == 1) {
        for (std::size_t i = 0; i < n; ++i) groups.push_back({i});
        return groups;
    }
    // touching pairs through a sweep along x (the discs' radii bound the search window)
    const real rmax = n ? *std::max_element(radii.begin(), radii.end()) : 0;
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return centres[a].x() < centres[b].x() || (centres[a].x() == centres[b].x() && a < b);
    });
    struct Near {
        std::size_t j;
        real gap;
    };
    std::vector<std::vector<Near>> near(n);
    for (std::size_t s = 0; s < n; ++s) {
        const std::size_t i = order[s];
        for (std::size_t t = s + 1; t < n; ++t) {
            const std::size_t j = order[t];
            if (centres[j].x() - centres[i].x() > 2 * rmax * (1 + touch)) break;
            const real gap = (centres[j] - centres[i]).norm() - radii[i] - radii[j];
            if (gap <= touch * std::min(radii[i], radii[j])) {
                near[i].push_back({j, gap});
                near[j].push_back({i, gap});
            }
        }
    }
    for (auto& v : near)
        std::sort(v.begin(), v.end(), [](const Near& a, const Near& b) { return a.gap < b.gap || (a.gap == b.gap && a.j < b.j); });
    std::vector<char> used(n, 0);
    const auto nearest_free = [&](std::size_t i) -> std::size_t {
        for (const Near& c : near[i])
            if (!used[c.j]) return c.j;
        return n;
    };
    std::size_t pairs = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (used[i]) continue;
        used[i] = 1;
        const std::size_t j = nearest_free(i);
        if (j == n) {
            groups.push_back({i});
            continue;
        }
        used[j] = 1;
        std::vector<std::size_t> g{i, j};
        if (max_pebbles == 3 && pairs++ % 2 == 1) {
            const std::size_t ki = nearest_free(i), kj = nearest_free(j);
            const auto gap_of = [&](std::size_t a, std::size_t k) {
                return (centres[k] - centres[a]).norm() - radii[a] - radii[k];
            };
            std::size_t k = ki;
            if (k == n || (kj != n && gap_of(j, kj) < gap_of(i, ki))) k = kj;
            if (k != n) {
                used[k] = 1;
                g.push_back(k);
            }
        }
        groups.push_back(std::move(g));
    }
    return groups;
}

/// Adds the packing's discs to domain d (a dem::Domain) as the groups of
/// group_touching_discs: a single disc as a disc, a group as a rigid clump in place (its
/// template in the world frame, its centroid where it is), each of density rho.
/// Returns the number of bodies added.
template <class Domain>
std::size_t add_grouped_discs(Domain& d, std::span<const Vec2> centres, std::span<const real> radii, int max_pebbles,
                              real rho, real touch = 0.05) {
    const auto groups = group_touching_discs(centres, radii, max_pebbles, touch);
    for (const auto& g : groups) {
        if (g.size() == 1) {
            d.add_disc(centres[g[0]], radii[g[0]], rho);
            continue;
        }
        ClumpTemplate shape;
        for (std::size_t k : g) shape.pebbles.push_back({centres[k], radii[k]});
        d.add_clump(shape, union_properties(shape.pebbles).centroid, 0, rho);
    }
    return groups.size();
}

/// What add_bonded_groups added.
struct BondedGroups {
    std::size_t bodies = 0;  ///< disc bodies, one per disc of the packing
    std::size_t groups = 0;  ///< the groups of group_touching_discs (a single disc one too)
    std::size_t bonds = 0;   ///< contact bonds made
};

/// Adds the packing's discs to domain d (a dem::Domain) each as its own disc body of
/// density rho, in the packing's order, and joins the touching pairs inside each group
/// of group_touching_discs (gap <= touch x the smaller radius, the grouping's own test:
/// every pair of a 2-group, and those of a 3-group that touch, at least two) by a
/// contact bond of params p made at the pair's present gap (Domain::bond). The groups
/// are the ones add_grouped_discs makes into rigid clumps: same discs, same order.
template <class Domain>
BondedGroups add_bonded_groups(Domain& d, std::span<const Vec2> centres, std::span<const real> radii, int max_pebbles,
                               real rho, const BondParams& p, real touch = 0.05) {
    // refused here too: a packing without touching pairs would make no bond to check them
    require_positive("add_bonded_groups BondParams.normal_strength", p.normal_strength);
    require_positive("add_bonded_groups BondParams.shear_strength", p.shear_strength);
    const auto groups = group_touching_discs(centres, radii, max_pebbles, touch);
    BondedGroups out;
    out.groups = groups.size();
    const std::size_t first = d.pebble_count();  // disc k is pebble first + k
    for (std::size_t k = 0; k < centres.size(); ++k) d.add_disc(centres[k], radii[k], rho);
    out.bodies = centres.size();
    for (const auto& g : groups)
        for (std::size_t a = 0; a < g.size(); ++a)
            for (std::size_t b = a + 1; b < g.size(); ++b) {
                const std::size_t i = g[a], j = g[b];
                const real gap = (centres[j] - centres[i]).norm() - radii[i] - radii[j];
                if (gap > touch * std::min(radii[i], radii[j])) continue;
                (void)d.bond(first + i, first + j, p);
                ++out.bonds;
            }
    return out;
}

}  // namespace dfcouple::dem

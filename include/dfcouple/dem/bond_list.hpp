#pragma once
// dem::BondList: the contact bonds of a dem::Domain (Domain::bond, bond_touching), each
// evaluated by the bond model of bond_model.hpp (the one BondedContact uses too).
// Owns the bonded pebble pairs with their stiffnesses, strengths and last forces, and
// the counts of broken bonds. A bond is evaluated at any gap, in tension too, until it
// breaks at its normal (tensile) or shear strength; the pair then continues as an
// ordinary contact of the law, whose entry in the contact list the bond hands its state.
// It reads the particles and the law; it writes the bodies' sums through a ForceSink,
// the contact list's entry of a bonded pair, and the energy books.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/geometry.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/dem/bond_model.hpp"
#include "dfcouple/dem/contact_list.hpp"
#include "dfcouple/dem/energy_accounts.hpp"
#include "dfcouple/dem/force_sink.hpp"
#include "dfcouple/dem/law_traits.hpp"
#include "dfcouple/dem/particles.hpp"
#include "dfcouple/dem/timestep.hpp"

namespace dfcouple::dem {

/// Strength and stiffness of a bond between two pebbles.
struct BondParams {
    real normal_strength = 0;  ///< tensile force at which it breaks (N), > 0
    real shear_strength = 0;   ///< shear force at which it breaks (N), > 0
    real kn = 0;  ///< normal stiffness in tension (N/m); 0: the law's normal stiffness at zero overlap
    real ks = 0;  ///< shear stiffness (N/m); 0: the law's shear stiffness at zero overlap
};

/// One intact bond as Domain::bonds() reports it.
struct BondInfo {
    std::size_t pebble1 = 0, pebble2 = 0;
    real normal_force = 0, shear_force = 0;  ///< of the last pass (N), normal > 0 in compression
    real gap = 0;                            ///< centre distance - radii (m), < 0 when overlapping
};

/// One bonded pair.
struct Bond {
    index_t i = 0, j = 0;     ///< pebbles, i < j
    index_t pair = no_pair;   ///< its entry in the contact list, or no_pair when not a candidate
    std::uint32_t spare = 0;  ///< zero: the padding named, so a state file's bytes are the state's
    real kn = 0, ks = 0;      ///< resolved stiffnesses (N/m)
    real normal_strength = 0, shear_strength = 0;
    real fn = 0, fs = 0;      ///< forces of the last pass
    real overlap = 0;         ///< of the last pass (< 0: gap)
};

template <class Law>
struct BondList {
    using law_params = typename Law::params;
    using law_state = typename Law::state;

    std::vector<Bond> bonds;  ///< sorted by pebble pair
    std::size_t broken_tension = 0, broken_shear = 0;

    [[nodiscard]] bool empty() const noexcept { return bonds.empty(); }
    [[nodiscard]] std::size_t size() const noexcept { return bonds.size(); }

    /// A bond of pebbles i < j at their present gap; `lists_current`: the contact list is
    /// of the present positions (a touching pair then hands the bond its shear force).
    [[nodiscard]] Bond make(const Particles& P, const ContactList<Law>& C, bool lists_current, const law_params& law,
                            index_t i, index_t j, const BondParams& p) const {
        require_positive("BondParams.normal_strength", p.normal_strength);
        require_positive("BondParams.shear_strength", p.shear_strength);
        require_non_negative("BondParams.kn", p.kn);
        require_non_negative("BondParams.ks", p.ks);
        ContactKinematics k0;
        k0.overlap = 0;
        k0.radius = P.pr(i) * P.pr(j) / (P.pr(i) + P.pr(j));
        Bond b;
        b.i = i;
        b.j = j;
        b.kn = p.kn > 0 ? p.kn : static_cast<real>(Law::normal_stiffness(law, k0));
        b.ks = p.ks > 0 ? p.ks : shear_stiffness_of<Law>(law, k0);
        if (!(b.kn > 0)) fail_input("BondParams.kn", p.kn, "must be > 0: the contact law has no stiffness at zero overlap");
        if (!(b.ks > 0)) fail_input("BondParams.ks", p.ks, "must be > 0: the contact law has no shear stiffness at zero overlap");
        b.normal_strength = p.normal_strength;
        b.shear_strength = p.shear_strength;
        const real dist = (P.px(j) - P.px(i)).norm();
        b.overlap = P.pr(i) + P.pr(j) - dist;
        if (lists_current) {
            const index_t k = C.find(i, j);
            if (k != no_pair && (C.flags[k] & touching_bit)) b.fs = shear_force_of<Law>(C.pairs[k]);
        }
        return b;
    }

    /// Inserts one bond in order; input_error when the pair is bonded already.
    void insert(const Bond& b) {
        const std::uint64_t key = pair_key(b.i, b.j);
        const auto it = std::lower_bound(bonds.begin(), bonds.end(), key,
                                         [](const Bond& x, std::uint64_t k) { return pair_key(x.i, x.j) < k; });
        if (it != bonds.end() && pair_key(it->i, it->j) == key)
            throw input_error(fmt::format("dfcouple: dem::Domain bond: pebbles {} and {} are already bonded", b.i, b.j));
        bonds.insert(it, b);
    }
    /// Merges bonds of pairs not bonded yet (in pair order).
    void merge(std::vector<Bond>& fresh) {
        std::vector<Bond> merged;
        merged.reserve(bonds.size() + fresh.size());
        std::merge(bonds.begin(), bonds.end(), fresh.begin(), fresh.end(), std::back_inserter(merged), by_pair);
        bonds.swap(merged);
    }
    /// Back in pair order (after a renumbering).
    void sort() { std::sort(bonds.begin(), bonds.end(), by_pair); }

    /// After a rebuild: every intact bond finds its candidate pair, which the pair pass skips.
    void map(ContactList<Law>& C) noexcept {
        for (std::uint8_t& f : C.flags) f = static_cast<std::uint8_t>(f & ~bonded_bit);
        for (Bond& b : bonds) {
            b.pair = C.find(b.i, b.j);
            if (b.pair == no_pair) continue;
            auto& c = C.pairs[b.pair];
            C.flags[b.pair] = bonded_bit;
            c.s = law_state{};
            set_shear_force<Law>(c, 0);
        }
    }

    /// Strain energy of a bond at overlap (J): the law's normal energy in compression,
    /// kn overlap^2 / 2 in tension, fs^2 / (2 ks) in shear.
    [[nodiscard]] static real energy(const law_params& law, const Bond& b, real overlap, real fs) noexcept {
        real e = b.ks > 0 ? 0.5 * fs * fs / b.ks : 0;
        if (overlap > 0) {
            if constexpr (has_energy<Law>) e += Law::energy(law, law_state{}, overlap);
        } else {
            e += 0.5 * b.kn * overlap * overlap;
        }
        return e;
    }
    [[nodiscard]] real energy(const law_params& law) const noexcept {
        real e = 0;
        for (const Bond& b : bonds) e += energy(law, b, b.overlap, b.fs);
        return e;
    }

    /// The bonded pairs, at any gap: the law's normal force in compression (shear
    /// ignored), kn overlap in tension, an incremental shear spring ks without a
    /// Coulomb limit. A bond whose tension exceeds its normal strength or whose |shear|
    /// exceeds its shear strength breaks: this evaluation is then the law's, from the
    /// bond's shear force, and the pair stays an ordinary contact. Stiffness sums into
    /// out.S when it is not null; breakage into E when `books`.
    void pass(const Particles& P, ContactList<Law>& C, const law_params& law, const ForceSink& out, bool books,
              EnergyAccounts& E) {
        bool any_broken = false;
        for (Bond& b : bonds) {
            const Vec2 d = P.px(b.j) - P.px(b.i);
            const real dist = d.norm();
            const Vec2 n = dist > 0 ? Vec2(d / dist) : Vec2(Vec2::UnitX());  // coincident: +x, as the pass
            const real overlap = P.pr(b.i) + P.pr(b.j) - dist;
            const index_t bi = P.pbody(b.i), bj = P.pbody(b.j);
            Vec2 ai, aj;
            const ContactKinematics k = P.pair_kinematics(b.i, b.j, n, overlap, ai, aj);
            const BondForces bf =
                bond_forces<Law>(law, law_state{}, k, b.kn, b.ks, b.fs, b.normal_strength, b.shear_strength);
            const real fn = bf.normal, fs = bf.shear;
            if (!bf.breaks()) {
                const Vec2 f = fn * n + fs * perp(n);
                out.contact<false>(bi, ai, bj, aj, f);
                if (out.S) {
                    out.S[bi].add(b.kn, b.ks, n, ai, 2);
                    out.S[bj].add(b.kn, b.ks, n, aj, 2);
                }
                b.fn = fn;
                b.fs = fs;
                b.overlap = overlap;
                continue;
            }
            // broken: the law's evaluation, continuing from the bond's shear force
            any_broken = true;
            if (bf.breaks_tension)
                ++broken_tension;
            else
                ++broken_shear;
            const real e_bond = energy(law, b, overlap, fs);
            real e_after = 0;
            law_state s{};
            if constexpr (has_shear_state<Law>) s.shear = b.fs;
            ContactForce cf{};
            if (overlap > 0) {
                cf = Law::force(law, s, k);
                out.contact<false>(bi, ai, bj, aj, cf.force);
                if (out.S) {
                    out.S[bi].add(Law::normal_stiffness(law, k), shear_stiffness_of<Law>(law, k), n, ai, 2);
                    out.S[bj].add(Law::normal_stiffness(law, k), shear_stiffness_of<Law>(law, k), n, aj, 2);
                }
                if constexpr (has_energy<Law>) e_after = Law::energy(law, s, overlap);
            } else {
                s = law_state{};
            }
            if (books) E.bond_breakage += std::max(real(0), e_bond - e_after);
            if (b.pair != no_pair) {
                auto& c = C.pairs[b.pair];
                C.flags[b.pair] = overlap > 0 ? touching_bit : 0;
                c.s = s;
                set_shear_force<Law>(c, cf.shear);
            }
            b.i = b.j = no_pair;  // removed below
        }
        if (any_broken)
            bonds.erase(std::remove_if(bonds.begin(), bonds.end(), [](const Bond& b) { return b.i == no_pair; }),
                        bonds.end());
    }

    [[nodiscard]] std::vector<BondInfo> infos() const {
        std::vector<BondInfo> out;
        out.reserve(bonds.size());
        for (const Bond& b : bonds) out.push_back({b.i, b.j, b.fn, b.fs, -b.overlap});
        return out;
    }

    template <class IO, class L>
    static void io(IO& s, L& l) {
        s.vector(l.bonds);
        s.value(l.broken_tension);
        s.value(l.broken_shear);
    }

private:
    static bool by_pair(const Bond& a, const Bond& b) noexcept { return pair_key(a.i, a.j) < pair_key(b.i, b.j); }
};

}  // namespace dfcouple::dem

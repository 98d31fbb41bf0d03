#pragma once
// Loads discrete -> continuum: turning the contacts on a wall into nodal forces on
// the edge nodes A and B. Both policies are conservative (the nodal forces sum to the
// wall load); they differ in what else they keep:
//  - ShapeFunctionSplit shares each contact force as N_A(xi) F, N_B(xi) F, the
//    transpose of the velocity interpolation of seed Eq. 5 (the shape functions of
//    Eqs. 6-7, taken at the projection xi): force, moment (contact points on the edge)
//    and power are kept exactly, contact by contact.
//  - OmegaSplit is the seed's moment-preserving split (Eqs. 15-23) of the wall's
//    resultant force and moment about the edge centroid: the force sums (Eqs. 15-16),
//    the moment about the centroid C (Eq. 17), the shares F_A = Omega F,
//    F_B = (1 - Omega) F (Eqs. 18-21), Eqs. 20-21 put into Eq. 17 (Eq. 22; the seed's
//    "Eq. 23, 24 into Eq. 20" is a misprint) and solved for Omega (Eq. 23). It keeps
//    force and moment; it keeps power only when the edge does not stretch or every
//    contact force is parallel (docs/coupling.md derives the power error).
// Each contact force is first scaled by the slice policy (plane or axisymmetric).
// A split declares what it keeps: `transfer` (Transfer::conservative for both) and
// keeps_moment / keeps_power; the interface refuses a split that is not conservative.
#include <algorithm>
#include <cmath>
#include <span>

#include "dfcouple/core/concepts.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/couple/shape.hpp"

namespace dfcouple {

/// Which branch a split took; the interface counts them.
enum class SplitCase {
    empty,     ///< no load on the wall
    regular,   ///< the generic case (Omega in [0, 1] for OmegaSplit)
    clamped,   ///< Omega left [0, 1]; clamped, the moment kept by a normal couple
    outside,   ///< Omega left [0, 1] and was kept as is (OmegaSplit::outside::keep)
    parallel,  ///< resultant parallel to the edge: F/2 each plus the couple
    couple,    ///< pure couple (F = 0, M != 0)
};

struct SplitResult {
    Vec2 fa = Vec2::Zero(), fb = Vec2::Zero();
    SplitCase kind = SplitCase::empty;
    real omega = 0.5;  ///< share of node A (OmegaSplit); 0.5 for degenerate cases
};

/// Resultant force and moment of the scaled contact forces about point o: the F_X, F_Y
/// and M of seed Eqs. 15-17 when o is the edge centroid C.
struct WallResultant {
    Vec2 force = Vec2::Zero();
    real moment = 0;
};

template <class Slice>
[[nodiscard]] WallResultant wall_resultant(std::span<const WallContact> contacts, const Vec2& o, const Slice& slice) {
    WallResultant r;
    for (const WallContact& c : contacts) {
        const Vec2 f = slice.factor(c.point) * c.force;
        r.force += f;
        r.moment += cross(c.point - o, f);
    }
    return r;
}

/// Each contact force shared by the edge's shape functions at its projection xi.
struct ShapeFunctionSplit {
    static constexpr Transfer transfer = Transfer::conservative;
    static constexpr bool keeps_moment = true;  ///< contact by contact (points on the edge)
    static constexpr bool keeps_power = true;   ///< the transpose of the velocity interpolation
    template <class Slice>
    [[nodiscard]] SplitResult operator()(const Vec2& a, const Vec2& b, std::span<const WallContact> contacts,
                                         const Slice& slice) const {
        SplitResult r;
        if (contacts.empty()) return r;
        r.kind = SplitCase::regular;
        for (const WallContact& c : contacts) {
            const Vec2 f = slice.factor(c.point) * c.force;
            const EdgeWeights n = edge_shape(edge_projection(a, b, c.point));
            r.fa += n.na * f;
            r.fb += n.nb * f;
        }
        return r;
    }
};

/// The seed's moment-preserving split, F_A = Omega F, F_B = (1 - Omega) F (Eqs. 20-21)
/// with Omega from Eq. 23, plus defined answers where Eq. 23 fails:
///  - resultant parallel to the edge (|e x F| <= parallel_tol |e| |F|, which includes
///    F = 0, the pure couple): Omega cannot carry the moment, so each node gets F/2 and
///    the moment goes to a couple of nodal forces normal to the edge, -/+ (M/L) n;
///  - Omega outside [0, 1] (the line of action crosses the edge's line off the
///    segment): by `outside`, either clamp Omega and carry the remaining moment by the
///    normal couple (default: force and moment kept, no node pulls against the load
///    beyond the couple), keep Eq. 23 as printed, or throw.
struct OmegaSplit {
    static constexpr Transfer transfer = Transfer::conservative;
    static constexpr bool keeps_moment = true;   ///< of the resultant about the edge centroid
    static constexpr bool keeps_power = false;   ///< only for a rigid edge or parallel contact forces
    enum class outside { clamp_with_couple, keep, error };
    outside on_outside = outside::clamp_with_couple;
    real parallel_tol = 1e-9;

    template <class Slice>
    [[nodiscard]] SplitResult operator()(const Vec2& a, const Vec2& b, std::span<const WallContact> contacts,
                                         const Slice& slice) const {
        if (contacts.empty()) return {};
        const Vec2 c = 0.5 * (a + b);
        const WallResultant w = wall_resultant(contacts, c, slice);
        return split_resultant(a, b, w.force, w.moment);
    }

    /// Split resultant F and moment M (about the edge centroid) onto A and B.
    [[nodiscard]] SplitResult split_resultant(const Vec2& a, const Vec2& b, const Vec2& F, real M) const {
        const Vec2 e = b - a;
        const real L = e.norm();
        const Vec2 n = perp(e) / L;  // unit normal; a couple (+s n at A, -s n at B) has moment -s L
        const Vec2 c = 0.5 * (a + b);
        const real den = cross(e, F);  // Eq. 23's denominator up to sign
        SplitResult r;
        if (std::abs(den) <= parallel_tol * L * F.norm()) {
            r.kind = F.squaredNorm() > 0 ? SplitCase::parallel : (M != 0 ? SplitCase::couple : SplitCase::empty);
            r.omega = 0.5;
            r.fa = 0.5 * F - (M / L) * n;
            r.fb = 0.5 * F + (M / L) * n;
            return r;
        }
        // Eq. 23 with e = B - A: Omega = ((B - C) x F - M) / (e x F). The seed's numerator
        // M - F_Y (X_B - X_C) + F_X (Y_B - Y_C) is M - (B - C) x F and its denominator
        // F_Y (X_A - X_B) - F_X (Y_A - Y_B) is (A - B) x F = -(e x F): the same ratio.
        const real omega = (cross(b - c, F) - M) / den;
        r.omega = omega;
        if (omega >= 0 && omega <= 1) {
            r.kind = SplitCase::regular;
        } else if (on_outside == outside::keep) {
            r.kind = SplitCase::outside;
        } else if (on_outside == outside::error) {
            throw instability_error(fmt::format(
                "dfcouple: OmegaSplit Omega = {:.6g} outside [0, 1] (F = ({:.6g}, {:.6g}) N, M = {:.6g} N m): the "
                "line of action misses the edge; use outside::clamp_with_couple or ShapeFunctionSplit",
                omega, F.x(), F.y(), M));
        } else {
            r.kind = SplitCase::clamped;
            r.omega = std::clamp(omega, real(0), real(1));
        }
        r.fa = r.omega * F;
        r.fb = (1 - r.omega) * F;
        if (r.kind == SplitCase::clamped) {
            const real m_split = cross(a - c, r.fa) + cross(b - c, r.fb);
            const real s = (m_split - M) / L;  // couple +s n at A, -s n at B adds -s L
            r.fa += s * n;
            r.fb -= s * n;
        }
        return r;
    }
};

}  // namespace dfcouple

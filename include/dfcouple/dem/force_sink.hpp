#pragma once
// dem::ForceSink: where a force pass's sums go, and the one routine through which a
// contact force acts on bodies. Owns nothing: it points into the bodies' force and
// torque arrays (and the stiffness sums of the critical step), or, for a thread's
// chunk of the pair list, into a band buffer for the bodies beyond the chunk's own.
//
// Every contact, pebble-pebble or pebble-wall, acts through contact() or on_particle():
// side 1 receives -F^[C] and the moment -(x^[C] - x^[B]) x F^[C] (seed Eqs. 13-14), side 2
// +F^[C] at the same point, so action-reaction and moment balance hold by construction
// (a wall, side 2, records +F^[C] itself).
#include <cstddef>
#include <limits>

#include "dfcouple/core/geometry.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/dem/timestep.hpp"

namespace dfcouple::dem {

/// F, T (and S, when not null) by body. With a band (threads), the bodies from `band` on
/// go to BF, BT (BS) at (body - band): a thread's chunk owns the bodies below `band` and
/// reaches at most a band beyond.
struct ForceSink {
    Vec2* F;
    real* T;
    BodyStiffness* S;
    std::size_t band = std::numeric_limits<std::size_t>::max();
    Vec2* BF = nullptr;
    real* BT = nullptr;
    BodyStiffness* BS = nullptr;
    [[nodiscard]] Vec2& f(std::size_t k) const noexcept { return k < band ? F[k] : BF[k - band]; }
    [[nodiscard]] real& t(std::size_t k) const noexcept { return k < band ? T[k] : BT[k - band]; }
    [[nodiscard]] BodyStiffness& s(std::size_t k) const noexcept { return k < band ? S[k] : BS[k - band]; }

    /// F^[C] = fc at a contact point at arms ai, aj from the centres of body bi (side 1:
    /// -fc and -ai x fc) and body bj (side 2: +fc and +aj x fc). Side 1 is always a body
    /// the sink owns (a chunk of the pair list is cut where its first body changes);
    /// side 2 may lie in the band (Banded).
    template <bool Banded = true>
    void contact(std::size_t bi, const Vec2& ai, std::size_t bj, const Vec2& aj, const Vec2& fc) const noexcept {
        F[bi] -= fc;
        T[bi] -= cross(ai, fc);
        side2<Banded>(bj, fc) += cross(aj, fc);
    }
    /// The same for arms along the normal n, si n and -sj n (two discs at their centres):
    /// both moments come from cn = n x fc, side 1 receiving -si cn and side 2 -sj cn.
    template <bool Banded = true>
    void contact_on_normal(std::size_t bi, real si, std::size_t bj, real sj, real cn, const Vec2& fc) const noexcept {
        F[bi] -= fc;
        T[bi] -= si * cn;
        side2<Banded>(bj, fc) -= sj * cn;
    }
    /// F^[C] = f of a wall contact at `arm` from body b's centre: b is side 1 (-f).
    void on_particle(std::size_t b, const Vec2& arm, const Vec2& fc) const noexcept {
        F[b] -= fc;
        T[b] -= cross(arm, fc);
    }

    /// Adds fc to side 2's force; returns its torque sum.
    template <bool Banded>
    real& side2(std::size_t bj, const Vec2& fc) const noexcept {
        if constexpr (Banded) {
            f(bj) += fc;
            return t(bj);
        } else {
            F[bj] += fc;
            return T[bj];
        }
    }
};

}  // namespace dfcouple::dem

#pragma once
// Damping policies of the FDM domain, applied per node and per free component to the
// out-of-balance force F before it accelerates the node.
//
// LocalDamping (FLAC's local non-viscous damping): F_d = F - alpha |F| sgn(v), with v
// the node's current (half-step) velocity component; alpha = 0.8 by default. It
// removes energy at every velocity reversal, is frequency independent, and vanishes
// at equilibrium, so a static solution does not depend on it. NoDamping: F_d = F
// (dynamic runs, waves).
#include <concepts>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::fdm {

struct LocalDamping {
    real alpha = 0.8;
    void validate() const {
        if (!(alpha >= 0 && alpha < 1)) fail_input("fdm::LocalDamping alpha", alpha, "must lie in [0, 1) (FLAC's default 0.8)");
    }
    [[nodiscard]] real operator()(real f, real v) const noexcept {
        const real s = static_cast<real>(static_cast<int>(v > 0) - static_cast<int>(v < 0));  // sgn, branch-free
        return f - alpha * (f < 0 ? -f : f) * s;
    }
};

struct NoDamping {
    void validate() const {}
    [[nodiscard]] real operator()(real f, real) const noexcept { return f; }
};

/// A damping policy: a copyable value whose noexcept call maps a force component and
/// the velocity component to the damped force, with a parameter check.
template <class D>
concept DampingPolicy = std::copy_constructible<D> && requires(const D& d, real f, real v) {
    { d(f, v) } noexcept -> std::convertible_to<real>;
    d.validate();
};

static_assert(DampingPolicy<LocalDamping> && DampingPolicy<NoDamping>);

}  // namespace dfcouple::fdm

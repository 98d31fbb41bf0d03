#pragma once
// Discretization policies: how the four sub-zone triangles of a quad (two overlays,
// A = {abc, acd}, B = {abd, bcd}) share their strain increments.
//
// Mixed (FLAC's): in each overlay the volumetric part is replaced by the overlay's
// weighted mean (weight = triangle area, times the centroid radius in axisymmetry),
// the deviatoric part stays per triangle. This removes volumetric locking near
// nu = 0.5. ConstantStrain: every triangle keeps its own strain (plain constant-strain
// triangles), for comparison.
#include <array>

#include "dfcouple/core/types.hpp"
#include "dfcouple/fdm/geometry.hpp"

namespace dfcouple::fdm {

struct Mixed {
    static constexpr const char* name = "mixed";
    template <class Geometry>
    static void combine(std::array<SymTensor, 4>& de, const std::array<real, 4>& w) noexcept {
        for (int o = 0; o < 2; ++o) {
            SymTensor& e0 = de[2 * o];
            SymTensor& e1 = de[2 * o + 1];
            const real v0 = Geometry::volumetric(e0), v1 = Geometry::volumetric(e1);
            const real mean = (w[2 * o] * v0 + w[2 * o + 1] * v1) / (w[2 * o] + w[2 * o + 1]);
            Geometry::add_volumetric(e0, mean - v0);
            Geometry::add_volumetric(e1, mean - v1);
        }
    }
};

struct ConstantStrain {
    static constexpr const char* name = "constant strain";
    template <class Geometry>
    static void combine(std::array<SymTensor, 4>&, const std::array<real, 4>&) noexcept {}
};

/// A discretization policy: combines the four triangle strain increments of a zone
/// (weights w: the triangles' areas, times the centroid radius in axisymmetry).
template <class P, class Geometry>
concept DiscretizationPolicy = requires(std::array<SymTensor, 4>& de, const std::array<real, 4>& w) {
    { P::template combine<Geometry>(de, w) } noexcept;
};

static_assert(DiscretizationPolicy<Mixed, PlaneStrain> && DiscretizationPolicy<ConstantStrain, Axisymmetric>);

}  // namespace dfcouple::fdm

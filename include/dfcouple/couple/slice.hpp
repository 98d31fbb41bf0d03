#pragma once
// How a 2D DEM slice's contact forces become the continuum's nodal forces.
//
// A 2D DEM computes forces for a slice of thickness t (out of plane). The continuum
// is either plane strain (forces per unit thickness) or axisymmetric (forces per
// radian about the axis x = 0). Each policy gives the factor applied to a contact
// force at point p before it is split onto the edge nodes.
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple {

/// Plane strain: a slice of thickness t carries F; per unit thickness that is F / t.
/// With t = 1 (the default) the DEM is already per unit thickness.
struct PlaneSlice {
    real thickness = 1;
    void validate() const { require_positive("PlaneSlice.thickness", thickness); }
    [[nodiscard]] real factor(const Vec2& /*point*/) const noexcept { return 1 / thickness; }
};

/// Axisymmetric continuum (axis x = 0, radius r = x) coupled to a 2D DEM slice of
/// thickness t: the slice at radius r stands for a ring, whose load per unit
/// circumferential length is F / t, so per radian F r / t.
/// Assumptions: the load is axially symmetric (the slice is representative of every
/// azimuth), the slice is thin against r (t << r, so the ring's curvature across the
/// slice is neglected), and the DEM forces are those of the whole slice thickness t.
/// A contact at r < 0 lies across the axis and is an error.
struct AxisymmetricSlice {
    real thickness = 1;
    void validate() const { require_positive("AxisymmetricSlice.thickness", thickness); }
    [[nodiscard]] real factor(const Vec2& point) const {
        if (point.x() < 0) fail_input("AxisymmetricSlice contact radius (x)", point.x(), "must be >= 0 (axis at x = 0)");
        return point.x() / thickness;
    }
};

}  // namespace dfcouple

#pragma once
// fdm::Elastic: isotropic linear elasticity as a ConstitutiveModel policy.
//
//   sigma += lambda tr(de) I + 2 G de   (tension positive; de.xy the tensor shear
//                                        strain, half the engineering gamma_xy)
// with all three normal components (de.zz = 0 in plane strain, so sigma_zz follows
// from nu; de.zz the hoop increment in axisymmetry).
#include <cmath>

#include "dfcouple/core/concepts.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/fdm/lanes.hpp"

namespace dfcouple::fdm {

struct Elastic {
    struct params {
        real E = 0;   ///< Young's modulus (Pa), > 0
        real nu = 0;  ///< Poisson's ratio, in (-1, 0.5)
        [[nodiscard]] real bulk() const noexcept { return E / (3 * (1 - 2 * nu)); }
        [[nodiscard]] real shear() const noexcept { return E / (2 * (1 + nu)); }
        /// Oedometric (constrained, p-wave) modulus K + 4G/3.
        [[nodiscard]] real oedometric() const noexcept { return bulk() + 4 * shear() / 3; }
    };
    struct state {};

    static void validate(const params& p) {
        require_positive("fdm::Elastic E", p.E);
        if (!std::isfinite(p.nu) || p.nu >= 0.5)
            fail_input("fdm::Elastic nu", p.nu,
                       "must be < 0.5 (nu = 0.5 is incompressible: the bulk modulus E / (3 (1 - 2 nu)) is infinite; "
                       "use e.g. 0.499 with the mixed discretization)");
        if (p.nu <= -1) fail_input("fdm::Elastic nu", p.nu, "must be > -1 (the shear modulus must be positive)");
    }

    /// The moduli update() needs, computed once per step by fdm::Domain (prepare()
    /// hook) instead of once per triangle; the same operations, so the same bits.
    struct prepared {
        real G = 0, lambda = 0;
    };
    [[nodiscard]] static prepared prepare(const params& p) noexcept {
        const real G = p.shear();
        return {G, p.bulk() - 2 * G / 3};
    }

    static void update(const prepared& c, state&, SymTensor& s, const SymTensor& de) noexcept {
        const real G = c.G;
        const real l = c.lambda * (de.xx + de.yy + de.zz);
        s.xx += l + 2 * G * de.xx;
        s.yy += l + 2 * G * de.yy;
        s.zz += l + 2 * G * de.zz;
        s.xy += 2 * G * de.xy;
    }
    static void update(const params& p, state& st, SymTensor& s, const SymTensor& de) noexcept {
        update(prepare(p), st, s, de);
    }
    /// update() on the four triangles of a zone as the lanes of one vector (lanes.hpp;
    /// the zone kernel calls it when a model offers it): the same operations per lane.
    [[gnu::always_inline]] static void update_lanes(const prepared& c, state*, lanes::V4& xx, lanes::V4& yy,
                                                    lanes::V4& zz, lanes::V4& xy, const lanes::V4& dxx,
                                                    const lanes::V4& dyy, const lanes::V4& dzz,
                                                    const lanes::V4& dxy) noexcept {
        const real G = c.G;
        const lanes::V4 l = c.lambda * (dxx + dyy + dzz);
        xx += l + 2 * G * dxx;
        yy += l + 2 * G * dyy;
        zz += l + 2 * G * dzz;
        xy += 2 * G * dxy;
    }

    [[nodiscard]] static real wave_modulus(const params& p) noexcept { return p.oedometric(); }
};

static_assert(ConstitutiveModel<Elastic>);

}  // namespace dfcouple::fdm

#pragma once
// The regular hexagonal (triangular) packing of discs in a box of four walls, and what
// measures its plane moduli: the closed form of the perfect lattice, the settling loop,
// the interior's Love-Weber stress and least-squares strain, and (lambda, mu) from their
// increments (HexModuliProbe). tests/test_dem_verify.cpp (moduli, energy of a dense assembly) and
// bench/dem_lattice.cpp (the moduli against the loading speed) share it. It touches a
// DEM domain (dem::Domain or anything with its API) only through its public members:
// add_wall/add_disc, wall/set_wall, compute_forces/integrate, force, position,
// for_each_contact, options().thickness, critical_dt.
//
// Closed form (../shared/reference/dem.md; exact for the perfect lattice of equal discs,
// where the deformation is affine and every disc spins with the mean rotation): with
// contact spacing s, cell area A = (sqrt 3 / 2) s^2 per disc, three contacts per disc at
// 0, 60, 120 degrees, C_ijkl = (s^2 / A t) sum_c [k_n n_i n_j n_k n_l + k_s (shear part)],
// and sum_c n_i n_j n_k n_l = (3/8)(d_ij d_kl + d_ik d_jl + d_il d_jk) give
//   lambda = (sqrt 3 / 4)(k_n - k_s) / t,   mu = (sqrt 3 / 4)(k_n + k_s) / t,
//   E_2D = 4 mu (lambda + mu) / (lambda + 2 mu) = 2 sqrt 3 k_n (k_n + k_s) / (t (3 k_n + k_s)),
//   nu_2D = lambda / (lambda + 2 mu) = (k_n - k_s) / (3 k_n + k_s),
// independent of the disc size (k_s = 0: nu = 1/3; k_s = k_n: nu = 0, E = sqrt 3 k_n / t).
// A random packing does not follow it (non-affine fluctuations).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>  // inverse() of the fixed 2 x 2 and 3 x 3 normal equations

#include "dfcouple/core/concepts.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/dem/diagnostics.hpp"

namespace dfcouple::testing {

/// The plane (2D, per unit area of a slice of thickness t) moduli of the perfect lattice.
struct HexLatticeModuli {
    real lambda = 0, mu = 0;  ///< Lame constants (Pa)
    real E = 0, nu = 0;       ///< 2D Young's modulus (Pa) and Poisson's ratio
};

/// The closed form above for contact stiffnesses k_n, k_s (N/m) and thickness t (m).
[[nodiscard]] inline HexLatticeModuli hex_lattice_moduli(real kn, real ks, real t) {
    require_positive("hex_lattice_moduli k_n", kn);
    require_non_negative("hex_lattice_moduli k_s", ks);
    require_positive("hex_lattice_moduli thickness", t);
    const real a = std::sqrt(real(3)) / 4 / t;
    HexLatticeModuli m;
    m.lambda = a * (kn - ks);
    m.mu = a * (kn + ks);
    m.E = 4 * m.mu * (m.lambda + m.mu) / (m.lambda + 2 * m.mu);
    m.nu = m.lambda / (m.lambda + 2 * m.mu);
    return m;
}

/// A lattice in a box: nx discs a row, ny rows.
struct HexBoxSpec {
    int nx = 24, ny = 24;
    real radius = 0.01;      ///< R (m): the largest radius
    real density = 2650;     ///< kg/m^3
    real squeeze = 0.001;    ///< every contact overlaps by 2 R squeeze
    real rmin = 1;           ///< radii drawn from [rmin, 1] R (1: equal discs)
    real speed = 0;          ///< random velocities up to speed (m/s), spins up to speed / R
    unsigned seed = 1;
};

/// The box hex_box() built: spacing s, row height h, overlap delta0, the wall lines and indices.
struct HexBox {
    real s = 0, h = 0, delta0 = 0;
    real left = 0, right = 0, bottom = 0, top = 0;
    std::size_t w_bottom = 0, w_right = 1, w_top = 2, w_left = 3;
};

/// Rows of nx discs along x (odd rows shifted by half a spacing), spacing
/// s = 2 R (1 - squeeze), so that every lattice contact overlaps by delta0 = 2 R squeeze.
/// Four walls close the box (added first: bottom, right, top, left); each is placed where
/// its contacts carry the lattice's own pre-stress (a wall touching an even-row end disc
/// takes 2 f0, a row on the floor or roof sqrt(3) f0, with f0 = k_n delta0), so that only
/// the corners and the odd-row ends (which cannot touch the side walls) relax.
template <class D>
HexBox hex_box(D& d, const HexBoxSpec& spec) {
    if (spec.nx < 2) fail_input("hex_box nx", spec.nx, "must be >= 2");
    if (spec.ny < 2) fail_input("hex_box ny", spec.ny, "must be >= 2");
    require_positive("hex_box radius", spec.radius);
    require_positive("hex_box density", spec.density);
    require_in_range("hex_box squeeze", spec.squeeze, 0, 0.5);
    if (!(spec.rmin > 0 && spec.rmin <= 1)) fail_input("hex_box rmin", spec.rmin, "must be in (0, 1]");
    require_non_negative("hex_box speed", spec.speed);
    const real R = spec.radius, r3 = std::sqrt(real(3));
    HexBox b;
    b.s = 2 * R * (1 - spec.squeeze);
    b.h = b.s * r3 / 2;
    b.delta0 = 2 * R * spec.squeeze;
    const real x0 = R - 2 * b.delta0, y0 = R - r3 * b.delta0;
    b.right = x0 + (spec.nx - 1) * b.s + 0.5 * b.s + R - 2 * b.delta0;
    b.top = y0 + (spec.ny - 1) * b.h + R - r3 * b.delta0;
    d.add_wall(Vec2(b.left, b.bottom), Vec2(b.right, b.bottom));
    d.add_wall(Vec2(b.right, b.bottom), Vec2(b.right, b.top));
    d.add_wall(Vec2(b.right, b.top), Vec2(b.left, b.top));
    d.add_wall(Vec2(b.left, b.top), Vec2(b.left, b.bottom));
    std::mt19937 rng(spec.seed);
    std::uniform_real_distribution<real> u(-1, 1), ur(spec.rmin, 1);
    for (int j = 0; j < spec.ny; ++j)
        for (int i = 0; i < spec.nx; ++i) {
            const Vec2 x(x0 + (i + 0.5 * (j % 2)) * b.s, y0 + j * b.h);
            const real r = spec.rmin < 1 ? ur(rng) * R : R;
            d.add_disc(x, r, spec.density, spec.speed * Vec2(u(rng), u(rng)), spec.speed / R * u(rng));
        }
    return b;
}

/// The lattice's area per disc (m^2).
[[nodiscard]] inline real hex_cell_area(const HexBox& b) { return std::sqrt(real(3)) / 2 * b.s * b.s; }

/// Moves the roof down by dy from where hex_box() put it, with the side walls' upper end
/// points along (the side walls end at the roof); every moved point gets the velocity
/// (0, -v) (m/s), which the contacts' shear increments read.
template <class D>
void lower_roof(D& d, const HexBox& b, real dy, real v = 0) {
    const Vec2 vel(0, -v);
    d.set_wall(b.w_top, WallKinematics{Vec2(b.right, b.top - dy), Vec2(b.left, b.top - dy), vel, vel});
    d.set_wall(b.w_right, WallKinematics{Vec2(b.right, b.bottom), Vec2(b.right, b.top - dy), Vec2::Zero(), vel});
    d.set_wall(b.w_left, WallKinematics{Vec2(b.left, b.top - dy), Vec2(b.left, b.bottom), vel, Vec2::Zero()});
}

/// 1 for the bodies more than `margin` (m) inside every wall of the box, else 0.
template <class D>
[[nodiscard]] std::vector<char> hex_box_interior(const D& d, const HexBox& b, real margin) {
    std::vector<char> inner(d.body_count(), 0);
    for (std::size_t k = 0; k < d.body_count(); ++k) {
        const Vec2 x = d.position(k);
        inner[k] = x.x() > b.left + margin && x.x() < b.right - margin && x.y() > b.bottom + margin &&
                   x.y() < b.top - margin;
    }
    return inner;
}

/// The smallest critical_dt() over a probe run of `steps` steps from the current state at
/// a quarter of the initial estimate (the contacts change little in a pre-compressed
/// lattice); d itself does not move.
template <class D>
[[nodiscard]] real probe_critical_dt(const D& d0, int steps) {
    D d = d0;
    d.compute_forces();
    real crit = d.critical_dt();
    const real dt = real(0.25) * crit;
    for (int k = 0; k < steps; ++k) {
        d.integrate(dt);
        d.compute_forces();
        crit = std::min(crit, d.critical_dt());
    }
    return crit;
}

/// The largest unbalanced force of the last pass (N).
template <class D>
[[nodiscard]] real largest_force(const D& d) {
    real worst = 0;
    for (std::size_t b = 0; b < d.body_count(); ++b) worst = std::max(worst, d.force(b).norm());
    return worst;
}

/// Steps until the largest unbalanced force is below tol x f_ref (or max_steps); returns
/// the steps taken. The forces of the last pass stay in d.
template <class D>
long settle(D& d, real dt, real f_ref, real tol, long max_steps) {
    for (long k = 0; k < max_steps; ++k) {
        d.compute_forces();
        if (largest_force(d) < tol * f_ref) return k;
        d.integrate(dt);
    }
    d.compute_forces();
    return max_steps;
}

/// Mean Love-Weber stress (tension positive) of the bodies in `inner` after the last pass:
/// sigma_p = 1 / (A_cell t) sum_c (x_c - x_p) (x) f_c, with f_c the contact force on p and
/// A_cell the lattice's area per disc.
template <class D>
[[nodiscard]] Eigen::Matrix2d inner_stress(const D& d, const std::vector<char>& inner, real cell_area) {
    Eigen::Matrix2d s = Eigen::Matrix2d::Zero();
    std::size_t n = 0;
    for (char c : inner) n += c ? 1 : 0;
    if (n == 0) fail_input("inner_stress bodies", n, "must not be empty (no body inside the margin)");
    d.for_each_contact([&](const dem::ContactInfo& c) {
        // side 1 receives -force, side 2 receives +force
        if (inner[c.body1]) s -= (c.point - d.position(c.body1)) * c.force.transpose();
        if (c.body2 != dem::ContactInfo::no_body && inner[c.body2])
            s += (c.point - d.position(c.body2)) * c.force.transpose();
    });
    return s / (static_cast<real>(n) * cell_area * d.options().thickness);
}

/// Least-squares displacement gradient of the bodies in `inner` between the positions x0
/// and x1 (normal equations of u = F x + c, fixed-size).
[[nodiscard]] inline Eigen::Matrix2d displacement_gradient(const std::vector<Vec2>& x0, const std::vector<Vec2>& x1,
                                                           const std::vector<char>& inner) {
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Matrix<double, 3, 2> atb = Eigen::Matrix<double, 3, 2>::Zero();
    for (std::size_t b = 0; b < x0.size(); ++b)
        if (inner[b]) {
            const Eigen::Vector3d row(x0[b].x(), x0[b].y(), 1.0);
            ata += row * row.transpose();
            atb += row * (x1[b] - x0[b]).transpose();
        }
    const Eigen::Matrix<double, 3, 2> sol = ata.inverse() * atb;  // [F^T; c] (3 x 3: the closed-form inverse)
    return sol.topRows<2>().transpose();
}

/// (lambda, mu) of an isotropic plane medium from a stress increment ds and the strain
/// increment e (symmetric): the two normal equations
/// ds_xx = (lambda + 2 mu) e_xx + lambda e_yy, ds_yy = lambda e_xx + (lambda + 2 mu) e_yy.
[[nodiscard]] inline Eigen::Vector2d lame_from_increments(const Eigen::Matrix2d& ds, const Eigen::Matrix2d& e) {
    Eigen::Matrix2d a;
    a << e(0, 0) + e(1, 1), 2 * e(0, 0), e(0, 0) + e(1, 1), 2 * e(1, 1);
    return a.inverse() * Eigen::Vector2d(ds(0, 0), ds(1, 1));  // 2 x 2: the closed-form inverse
}

/// The interior of a lattice at the start of a loading (its bodies more than `margin`
/// inside the walls, their positions and mean stress after the last pass), and the
/// moduli of what came since: the stress increment ds, the strain increment e (the
/// symmetric part of the displacement gradient) and (lambda, mu) from them.
class HexModuliProbe {
public:
    struct Result {
        Eigen::Matrix2d ds = Eigen::Matrix2d::Zero(), e = Eigen::Matrix2d::Zero();
        real lambda = 0, mu = 0;
    };

    template <class D>
    HexModuliProbe(const D& d, const HexBox& b, real margin)
        : inner_(hex_box_interior(d, b, margin)), cell_(hex_cell_area(b)), x0_(positions(d)),
          s0_(inner_stress(d, inner_, cell_)) {}

    /// The increments since construction; d's last pass must be at its current positions.
    template <class D>
    [[nodiscard]] Result measure(const D& d) const {
        Result r;
        r.ds = inner_stress(d, inner_, cell_) - s0_;
        const Eigen::Matrix2d grad = displacement_gradient(x0_, positions(d), inner_);
        r.e = 0.5 * (grad + grad.transpose());
        const Eigen::Vector2d lm = lame_from_increments(r.ds, r.e);
        r.lambda = lm(0);
        r.mu = lm(1);
        return r;
    }

    [[nodiscard]] std::size_t interior_count() const noexcept {
        return static_cast<std::size_t>(std::count(inner_.begin(), inner_.end(), char(1)));
    }

private:
    template <class D>
    static std::vector<Vec2> positions(const D& d) {
        std::vector<Vec2> x(d.body_count());
        for (std::size_t b = 0; b < d.body_count(); ++b) x[b] = d.position(b);
        return x;
    }

    std::vector<char> inner_;
    real cell_ = 0;
    std::vector<Vec2> x0_;
    Eigen::Matrix2d s0_;
};

}  // namespace dfcouple::testing

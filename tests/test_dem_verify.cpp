// The reference DEM on a regular hexagonal packing (../shared/reference/dem.md):
// energy conservation of a dense, pre-compressed elastic assembly at the default
// safety factor, and the effective moduli of the lattice under a uniaxial strain
// applied by moving walls, against the affine closed form.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "dfcouple/dem/domain.hpp"

#include "fixtures.hpp"

using namespace dfcouple;
using dem::Domain;
using dem::DomainOptions;
using dem::LocalDamping;

namespace {

constexpr double rho = 2650;  // kg/m^3
constexpr double R = 0.01;    // m

// Rows of nx discs along x (odd rows shifted by half a spacing), spacing
// s = 2 R (1 - squeeze), so that every lattice contact overlaps by
// delta0 = 2 R squeeze. Four walls close the box; each is placed where its
// contacts carry the lattice's own pre-stress (a wall touching an even-row end
// disc takes 2 f0, a row on the floor or roof sqrt(3) f0, with f0 = kn delta0), so
// that only the corners and the odd-row ends (which cannot touch the side walls)
// relax. Radii are drawn from [rmin, 1] R (rmin = 1: equal discs).
struct HexBox {
    double s = 0, h = 0, delta0 = 0;
    double left = 0, right = 0, bottom = 0, top = 0;
    std::size_t w_bottom = 0, w_right = 1, w_top = 2, w_left = 3;
};

template <class D>
HexBox hex_box(D& d, int nx, int ny, double squeeze, double rmin = 1.0, double speed = 0, unsigned seed = 1) {
    HexBox b;
    b.s = 2 * R * (1 - squeeze);
    b.h = b.s * std::sqrt(3.0) / 2;
    b.delta0 = 2 * R * squeeze;
    const double x0 = R - 2 * b.delta0, y0 = R - std::sqrt(3.0) * b.delta0;
    b.left = 0;
    b.bottom = 0;
    b.right = x0 + (nx - 1) * b.s + 0.5 * b.s + R - 2 * b.delta0;
    b.top = y0 + (ny - 1) * b.h + R - std::sqrt(3.0) * b.delta0;
    d.add_wall(Vec2(b.left, b.bottom), Vec2(b.right, b.bottom));
    d.add_wall(Vec2(b.right, b.bottom), Vec2(b.right, b.top));
    d.add_wall(Vec2(b.right, b.top), Vec2(b.left, b.top));
    d.add_wall(Vec2(b.left, b.top), Vec2(b.left, b.bottom));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1), ur(rmin, 1.0);
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            const Vec2 x(x0 + (i + 0.5 * (j % 2)) * b.s, y0 + j * b.h);
            const double r = rmin < 1 ? ur(rng) * R : R;
            d.add_disc(x, r, rho, speed * Vec2(u(rng), u(rng)), speed / R * u(rng));
        }
    return b;
}

// The smallest critical_dt() over a probe run from the current state at a quarter of the
// initial estimate (the contacts change little in a pre-compressed lattice).
template <class D>
double probe_critical_dt(const D& d0, int steps) {
    D d = d0;
    d.compute_forces();
    double crit = d.critical_dt();
    const double dt = 0.25 * crit;
    for (int k = 0; k < steps; ++k) {
        d.integrate(dt);
        d.compute_forces();
        crit = std::min(crit, d.critical_dt());
    }
    return crit;
}

struct EnergyRun {
    double dt = 0, crit = 0, max_dev = 0, drift = 0;
    std::size_t contacts_min = 0, contacts_max = 0;
};

// A dense elastic assembly, mu = 0, no damping: 20 x 12 discs with radii in
// [0.98, 1] R, pre-compressed by 3 % of the radius, random velocities whose
// amplitude (v / omega ~ 1e-4 R) keeps nearly every contact closed. The step is the
// default safety factor times the smallest critical_dt() of a probe run (less 2 %,
// for the contacts the longer run visits). Energy: kinetic at the
// force pass (centred velocities) + contact strain energy.
EnergyRun dense_energy_run(long steps) {
    const DomainOptions defaults;
    Domain<> d(LinearContact::params{1e5, 5e4, 0, 0});
    (void)hex_box(d, 20, 12, 0.03, 0.98, 0.002, 7);
    EnergyRun r;
    r.crit = probe_critical_dt(d, 5000);
    r.dt = 0.98 * defaults.safety * r.crit;
    d.compute_forces();
    r.contacts_min = r.contacts_max = d.contact_count() + d.wall_contact_count();
    const test::EnergyTrace t = test::energy_trace(d, r.dt, steps, [&] {
        const std::size_t c = d.contact_count() + d.wall_contact_count();
        r.contacts_min = std::min(r.contacts_min, c);
        r.contacts_max = std::max(r.contacts_max, c);
    });
    r.max_dev = t.max_dev;
    r.drift = t.drift;
    return r;
}

void report(const char* what, long steps, const EnergyRun& r) {
    std::printf("[dem] %s: %ld steps at dt = %.4g s (safety %.2f x critical_dt %.4g s), contacts %zu..%zu: "
                "max |E/E0 - 1| = %.2e, drift (last tenth - first tenth) %.2e\n",
                what, steps, r.dt, DomainOptions{}.safety, r.crit, r.contacts_min, r.contacts_max, r.max_dev,
                r.drift);
}

}  // namespace

TEST_CASE("dense elastic assembly conserves energy at the default safety factor", "[dem][dense]") {
    const long steps = 10000;
    const EnergyRun r = dense_energy_run(steps);
    report("dense elastic lattice, 240 discs", steps, r);
    CHECK(r.contacts_min > 650);  // a dense assembly: ~2.9 contacts per disc, nearly all kept
    CHECK(r.max_dev < 1e-3);
    CHECK(std::abs(r.drift) < 2e-4);
}

TEST_CASE("dense elastic assembly conserves energy over 1e5 steps at the default safety factor",
          "[dem][dense][slow]") {
    const long steps = 100000;
    const EnergyRun r = dense_energy_run(steps);
    report("dense elastic lattice, 240 discs", steps, r);
    CHECK(r.contacts_min > 650);
    CHECK(r.max_dev < 1e-3);
    CHECK(std::abs(r.drift) < 2e-4);
}

namespace {

// Steps until the largest unbalanced force is below tol x f_ref (or max_steps);
// returns the steps taken.
template <class D>
long settle(D& d, double dt, double f_ref, double tol, long max_steps) {
    for (long k = 0; k < max_steps; ++k) {
        d.compute_forces();
        double worst = 0;
        for (std::size_t b = 0; b < d.body_count(); ++b) worst = std::max(worst, d.force(b).norm());
        if (worst < tol * f_ref) return k;
        d.integrate(dt);
    }
    return max_steps;
}

// Mean Love-Weber stress (tension positive) of the bodies in `inner`:
// sigma_p = 1 / (A_cell t) sum_c (x_c - x_p) (x) f_c, with f_c the contact force on p
// and A_cell the lattice's area per disc.
template <class D>
Eigen::Matrix2d inner_stress(const D& d, const std::vector<char>& inner, double cell_area) {
    Eigen::Matrix2d s = Eigen::Matrix2d::Zero();
    std::size_t n = 0;
    for (char c : inner) n += c ? 1 : 0;
    d.for_each_contact([&](const dem::ContactInfo& c) {
        // side 1 receives -force, side 2 receives +force
        if (inner[c.body1]) s -= (c.point - d.position(c.body1)) * c.force.transpose();
        if (c.body2 != dem::ContactInfo::no_body && inner[c.body2])
            s += (c.point - d.position(c.body2)) * c.force.transpose();
    });
    return s / (static_cast<double>(n) * cell_area * d.options().thickness);
}

// Least-squares displacement gradient of the bodies in `inner` between two states
// (normal equations of u = F x + c, fixed-size).
Eigen::Matrix2d displacement_gradient(const std::vector<Vec2>& x0, const std::vector<Vec2>& x1,
                                      const std::vector<char>& inner) {
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Matrix<double, 3, 2> atb = Eigen::Matrix<double, 3, 2>::Zero();
    for (std::size_t b = 0; b < x0.size(); ++b)
        if (inner[b]) {
            const Eigen::Vector3d row(x0[b].x(), x0[b].y(), 1.0);
            ata += row * row.transpose();
            atb += row * (x1[b] - x0[b]).transpose();
        }
    const Eigen::Matrix<double, 3, 2> sol = ata.ldlt().solve(atb);  // [F^T; c]
    return sol.topRows<2>().transpose();
}

}  // namespace

// reference/dem.md: 2D Lame constants of the perfect lattice (affine deformation),
// lambda = sqrt(3)/4 (kn - ks) / t, mu = sqrt(3)/4 (kn + ks) / t. The lattice is
// pre-compressed so that every contact stays closed, settled with local damping,
// then the roof is moved down by eps H and the lattice settled again. In the interior
// (bodies more than five spacings from every wall) the stress increment from the
// contact forces and the strain increment from the body displacements give lambda
// and mu through sigma_xx = (lambda + 2 mu) eps_xx + lambda eps_yy,
// sigma_yy = lambda eps_xx + (lambda + 2 mu) eps_yy.
namespace {

void hexagonal_moduli(double kn, double ks) {
    Domain<LinearContact, LocalDamping> d(LinearContact::params{kn, ks, 10.0, 0});
    const int nx = 24, ny = 24;
    const HexBox box = hex_box(d, nx, ny, 0.001);
    const double dt = 0.3 * probe_critical_dt(d, 10);
    const double f0 = kn * box.delta0;
    const long n1 = settle(d, dt, f0, 1e-9, 400000);
    std::vector<char> inner(d.body_count(), 0);
    const double margin = 5 * box.s;
    for (std::size_t b = 0; b < d.body_count(); ++b) {
        const Vec2 x = d.position(b);
        inner[b] = x.x() > box.left + margin && x.x() < box.right - margin && x.y() > box.bottom + margin &&
                   x.y() < box.top - margin;
    }
    const double cell = std::sqrt(3.0) / 2 * box.s * box.s;
    const Eigen::Matrix2d s0 = inner_stress(d, inner, cell);
    std::vector<Vec2> x0(d.body_count()), x1(d.body_count());
    for (std::size_t b = 0; b < d.body_count(); ++b) x0[b] = d.position(b);

    const double eps = 2e-4, H = box.top - box.bottom, dy = eps * H;
    WallKinematics roof = d.wall(box.w_top);
    roof.a.y() -= dy;
    roof.b.y() -= dy;
    d.set_wall(box.w_top, roof);
    WallKinematics side = d.wall(box.w_right);  // the side walls end at the roof
    side.b.y() -= dy;
    d.set_wall(box.w_right, side);
    side = d.wall(box.w_left);
    side.a.y() -= dy;
    d.set_wall(box.w_left, side);
    const long n2 = settle(d, dt, f0, 1e-9, 400000);
    const Eigen::Matrix2d ds = inner_stress(d, inner, cell) - s0;
    for (std::size_t b = 0; b < d.body_count(); ++b) x1[b] = d.position(b);
    const Eigen::Matrix2d grad = displacement_gradient(x0, x1, inner);
    const Eigen::Matrix2d e = 0.5 * (grad + grad.transpose());

    // two normal equations in (lambda, mu)
    Eigen::Matrix2d a;
    a << e(0, 0) + e(1, 1), 2 * e(0, 0), e(0, 0) + e(1, 1), 2 * e(1, 1);
    const Eigen::Vector2d lm = a.partialPivLu().solve(Eigen::Vector2d(ds(0, 0), ds(1, 1)));
    const double t = d.options().thickness;
    const double lambda = std::sqrt(3.0) / 4 * (kn - ks) / t, mu = std::sqrt(3.0) / 4 * (kn + ks) / t;
    const double scale = lambda + 2 * mu;  // lambda vanishes at ks = kn: compare on the p-wave modulus
    std::printf("[dem] hexagonal packing %dx%d, ks/kn = %.2f: settled in %ld + %ld steps; interior strain "
                "(%.3e, %.3e, %.3e); lambda %.5g vs %.5g, mu %.5g vs %.5g (errors %.2e, %.2e of lambda + 2 mu); "
                "shear stress %.2e of sigma_yy\n",
                nx, ny, ks / kn, n1, n2, e(0, 0), e(1, 1), e(0, 1), lm(0), lambda, lm(1), mu,
                std::abs(lm(0) - lambda) / scale, std::abs(lm(1) - mu) / mu, std::abs(ds(0, 1) / ds(1, 1)));
    CHECK(n1 < 400000);
    CHECK(n2 < 400000);
    CHECK(std::abs(lm(0) - lambda) / scale < 0.01);
    CHECK(std::abs(lm(1) - mu) / mu < 0.01);
    CHECK(-e(1, 1) > 0.8 * eps);  // the interior carries the applied strain
}

}  // namespace

// The seed's ratio k_s / k_n = 0.5 by default; the bounds of the range (k_s = 0: nu = 1/3;
// k_s = k_n: lambda = 0) with the slow tests.
TEST_CASE("hexagonal packing: effective moduli against the affine closed form", "[dem][hexagonal]") {
    hexagonal_moduli(4.2e6, 2.1e6);
}

TEST_CASE("hexagonal packing: effective moduli at k_s = 0 and k_s = k_n", "[dem][hexagonal][slow]") {
    hexagonal_moduli(4.2e6, 0.0);
    hexagonal_moduli(4.2e6, 4.2e6);
}

// The reference DEM on a regular hexagonal packing (../shared/reference/dem.md):
// energy conservation of a dense, pre-compressed elastic assembly at the default
// safety factor, and the effective moduli of the lattice under a uniaxial strain
// applied by moving walls, against the affine closed form.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Dense>

#include "dfcouple/dem/domain.hpp"
#include "dfcouple/testing/hex_lattice.hpp"

#include "fixtures.hpp"

using namespace dfcouple;
using dem::Domain;
using dem::DomainOptions;
using dem::LocalDamping;

namespace {

constexpr double rho = 2650;  // kg/m^3
constexpr double R = 0.01;    // m

// The lattice of equal discs (radii in [rmin, 1] R) in its box of four walls, each
// carrying the lattice's pre-stress (testing/hex_lattice.hpp).
template <class D>
testing::HexBox hex_box(D& d, int nx, int ny, double squeeze, double rmin = 1.0, double speed = 0, unsigned seed = 1) {
    return testing::hex_box(d, testing::HexBoxSpec{.nx = nx, .ny = ny, .radius = R, .density = rho, .squeeze = squeeze,
                                                   .rmin = rmin, .speed = speed, .seed = seed});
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
    r.crit = testing::probe_critical_dt(d, 5000);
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
    const testing::HexBox box = hex_box(d, nx, ny, 0.001);
    const double dt = 0.3 * testing::probe_critical_dt(d, 10);
    const double f0 = kn * box.delta0;
    const long n1 = testing::settle(d, dt, f0, 1e-9, 400000);
    const testing::HexModuliProbe probe(d, box, 5 * box.s);
    const double eps = 2e-4, dy = eps * (box.top - box.bottom);
    testing::lower_roof(d, box, dy);
    const long n2 = testing::settle(d, dt, f0, 1e-9, 400000);
    const testing::HexModuliProbe::Result m = probe.measure(d);
    const Eigen::Matrix2d& ds = m.ds;
    const Eigen::Matrix2d& e = m.e;
    const Eigen::Vector2d lm(m.lambda, m.mu);
    const double t = d.options().thickness;
    const testing::HexLatticeModuli exact = testing::hex_lattice_moduli(kn, ks, t);
    const double lambda = exact.lambda, mu = exact.mu;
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

// The closed form's checks of reference/dem.md: k_s = 0 gives nu = 1/3, E = (2 / sqrt 3) k_n / t;
// k_s = k_n gives nu = 0, E = sqrt 3 k_n / t; the seed stiffnesses (4.2e6, 2.1e6 N/m, t = 1 m)
// E = 6.24 MPa, nu = 1/7; E and nu agree with lambda and mu; bad stiffnesses are refused.
TEST_CASE("hexagonal packing: the closed form of the moduli", "[dem][hexagonal]") {
    const double kn = 4.2e6, r3 = std::sqrt(3.0);
    const testing::HexLatticeModuli m0 = testing::hex_lattice_moduli(kn, 0, 1);
    CHECK(m0.nu == Approx(1.0 / 3).epsilon(1e-14));
    CHECK(m0.E == Approx(2 / r3 * kn).epsilon(1e-14));
    const testing::HexLatticeModuli m1 = testing::hex_lattice_moduli(kn, kn, 2);
    CHECK(std::abs(m1.nu) < 1e-15);
    CHECK(m1.E == Approx(r3 * kn / 2).epsilon(1e-14));
    const testing::HexLatticeModuli s = testing::hex_lattice_moduli(kn, 0.5 * kn, 1);
    CHECK(s.E == Approx(6.2354e6).epsilon(1e-4));
    CHECK(s.nu == Approx(1.0 / 7).epsilon(1e-14));
    // isotropic plane (2D) elasticity: E = 2 mu (1 + nu), lambda = E nu / (1 - nu^2)
    CHECK(s.E == Approx(2 * s.mu * (1 + s.nu)).epsilon(1e-14));
    CHECK(s.lambda == Approx(s.E * s.nu / (1 - s.nu * s.nu)).epsilon(1e-14));
    CHECK_THROWS_AS(testing::hex_lattice_moduli(0, 1, 1), input_error);
    CHECK_THROWS_AS(testing::hex_lattice_moduli(1, -1, 1), input_error);
    CHECK_THROWS_AS(testing::hex_lattice_moduli(1, 1, 0), input_error);
}

// Helpers shared by several test files (tests/test_*.cpp): relative errors, the folder
// for files a test writes, small DEM scenes and the measurements several tests make.
// Every test file compiles into the one dfcouple_tests executable, so everything here
// is a template or inline (one definition however many files include it). The name
// does not match tests/test_*.cpp: it is not a translation unit of its own.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include <catch2/catch.hpp>

#include "dfcouple/core/types.hpp"

namespace dfcouple::test {

// ---------------------------------------------------------------------------------
// Numbers and files
// ---------------------------------------------------------------------------------

// |a / b - 1|: the relative error of a against the reference b.
inline double rel(double a, double b) { return std::abs(a / b - 1); }

/// The message of the E that f() throws; fails the test if it throws nothing or something else.
template <class E, class F>
std::string message_of(F&& f) {
    try {
        f();
    } catch (const E& e) {
        return e.what();
    } catch (const std::exception& e) {
        FAIL("expected another exception type, got: " << e.what());
    }
    FAIL("expected an exception, none was thrown");
    return {};
}

// $DFCOUPLE_TEST_OUT/<sub> (ctest sets DFCOUPLE_TEST_OUT to <build>/tests/out), created
// if needed; under the system's temporary folder when the variable is unset or empty.
inline std::filesystem::path out_dir(const std::string& sub) {
    const char* env = std::getenv("DFCOUPLE_TEST_OUT");
    const std::filesystem::path base = env != nullptr && *env != '\0'
                                           ? std::filesystem::path(env)
                                           : std::filesystem::temp_directory_path() / "dfcouple_test_out";
    const std::filesystem::path dir = base / sub;
    std::filesystem::create_directories(dir);
    return dir;
}

// ---------------------------------------------------------------------------------
// DEM: a walled box
// ---------------------------------------------------------------------------------

// A box [0, w] x [0, h] of four walls (bottom 0, right 1, top 2, left 3).
template <class D>
void add_box(D& d, double w, double h) {
    d.add_wall(Vec2(0, 0), Vec2(w, 0));
    d.add_wall(Vec2(w, 0), Vec2(w, h));
    d.add_wall(Vec2(w, h), Vec2(0, h));
    d.add_wall(Vec2(0, h), Vec2(0, 0));
}

// A jittered square lattice of nx x ny discs of radii in [0.8, 1] r0 in the box
// [0, nx 2 r0] x [0, ny 2 r0 + headroom], deterministic for the seed.
template <class D>
void add_lattice(D& d, int nx, int ny, double r0, double rho, unsigned seed) {
    std::mt19937_64 gen(seed);
    std::uniform_real_distribution<double> u(0, 1);
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            const double r = r0 * (0.8 + 0.2 * u(gen));
            const double jx = (r0 - r) * (2 * u(gen) - 1), jy = (r0 - r) * (2 * u(gen) - 1);
            d.add_disc(Vec2((2 * i + 1) * r0 + jx, (2 * j + 1) * r0 + jy), r, rho);
        }
}

// ---------------------------------------------------------------------------------
// FDM: Lame's thick cylinder (../shared/reference/continuum.md)
// ---------------------------------------------------------------------------------

// Inner radius a, outer radius b, internal pressure p; stresses tension positive.
struct LameCylinder {
    real a, b, p;
    [[nodiscard]] constexpr real sigma_r(real r) const { return p * a * a / (b * b - a * a) * (1 - b * b / (r * r)); }
    [[nodiscard]] constexpr real sigma_t(real r) const { return p * a * a / (b * b - a * a) * (1 + b * b / (r * r)); }
};

struct LameErrors {
    real sigma_r;  // max |sigma_r - Lame| / p
    real sigma_t;  // max |sigma_theta - Lame| / Lame's sigma_theta
};

// The largest zone errors of a plane ring centred on the origin: each zone's stress
// turned into polar components at its centroid and compared there with Lame.
template <class D>
LameErrors lame_stress_errors(const D& d, const LameCylinder& c) {
    LameErrors e{0, 0};
    for (std::size_t z = 0; z < d.zone_count(); ++z) {
        const Vec2 x = d.zone_centroid(z);
        const real rc = x.norm(), cs = x.x() / rc, sn = x.y() / rc;
        const SymTensor s = d.zone_stress(z);
        const real sr = s.xx * cs * cs + s.yy * sn * sn + 2 * s.xy * cs * sn;
        const real st = s.xx * sn * sn + s.yy * cs * cs - 2 * s.xy * cs * sn;
        e.sigma_r = std::max(e.sigma_r, std::abs(sr - c.sigma_r(rc)) / c.p);
        e.sigma_t = std::max(e.sigma_t, std::abs(st - c.sigma_t(rc)) / c.sigma_t(rc));
    }
    return e;
}

// ---------------------------------------------------------------------------------
// DEM: a body on an incline
// ---------------------------------------------------------------------------------

// The acceleration of body 0 along `down` once the contact has settled: steps of a
// quarter of the safe step, 0.25 s of start-up transient, then the mean acceleration
// over the next 0.25 s. The domain is left at the end of the run for further checks.
template <class D>
double incline_acceleration(D& d, const Vec2& down) {
    d.compute_forces();
    const double dt = 0.25 * d.options().safety * d.critical_dt();
    const long n = static_cast<long>(0.25 / dt);
    for (long k = 0; k < n; ++k) d.step(dt);  // the start-up transient
    const double v1 = d.velocity(0).dot(down);
    for (long k = 0; k < n; ++k) d.step(dt);
    return (d.velocity(0).dot(down) - v1) / (static_cast<double>(n) * dt);
}

// ---------------------------------------------------------------------------------
// DEM: energy of an elastic assembly
// ---------------------------------------------------------------------------------

struct EnergyTrace {
    double max_dev = 0;  // max |E / E0 - 1| over the steps
    double drift = 0;    // mean of E / E0 - 1 over the last tenth minus over the first tenth
};

// `steps` leapfrog steps of dt (integrate, then the force pass) with E = kinetic
// energy at the force pass (centred velocities) + contact strain energy. The forces
// must be computed at the start state (E0 needs its strain energy); after_step() runs
// after each force pass, for what a test follows besides the energy.
template <class D, class AfterStep>
EnergyTrace energy_trace(D& d, double dt, long steps, AfterStep&& after_step) {
    EnergyTrace r;
    const double e0 = d.kinetic_energy_at_pass(dt) + d.strain_energy();
    const long tenth = std::max(1L, steps / 10);
    double first = 0, last = 0;
    for (long k = 0; k < steps; ++k) {
        d.integrate(dt);
        d.compute_forces();
        const double e = (d.kinetic_energy_at_pass(dt) + d.strain_energy()) / e0 - 1;
        r.max_dev = std::max(r.max_dev, std::abs(e));
        if (k < tenth) first += e / static_cast<double>(tenth);
        if (k >= steps - tenth) last += e / static_cast<double>(tenth);
        after_step();
    }
    r.drift = last - first;
    return r;
}

// ---------------------------------------------------------------------------------
// DEM: a pair sheared kinematically
// ---------------------------------------------------------------------------------

// One step of two discs driven by their velocities: disc 0 held, disc 1 moving at vt
// along +y, neither turning (the velocities are reset before every step, so that the
// imposed relative motion is nearly exact).
template <class D>
void shear_step(D& d, double vt, double dt) {
    d.set_velocity(0, Vec2::Zero());
    d.set_velocity(1, Vec2(0, vt));
    d.set_spin(0, 0);
    d.set_spin(1, 0);
    d.step(dt);
}

// A file's bytes, whole (state-file tests compare and mutate them).
inline std::string read_bytes(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
inline void write_bytes(const std::filesystem::path& p, const std::string& s) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(s.data(), static_cast<std::streamsize>(s.size()));
}

}  // namespace dfcouple::test

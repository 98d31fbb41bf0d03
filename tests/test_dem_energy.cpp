// The DEM's energy books against the energy balance
//   kinetic (at the pass) + strain + gravity potential + dissipated - wall work = const
// for contact laws whose dashpots differ: LinearContact (c = 2 zeta sqrt(kn m_eff)) and
// ViscousHooke (the peers' law, c = gamma_n m_eff), each law booking its own dashpot
// work through its dissipation() hook (core/contact_hooks.hpp). Tag [dem][balance].
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "dfcouple/dem/domain.hpp"
#include "dfcouple/dem/viscous_hooke.hpp"
#include "fixtures.hpp"

using namespace dfcouple;
using dem::DomainOptions;
using dem::LocalDamping;

namespace {

constexpr double R0 = 0.01, RHO = 2600;

struct Balance {
    double worst = 0;  ///< largest |E - E0| over the run (J)
    double scale = 0;  ///< dissipated + |wall work| at the end (J)
    dem::EnergyAccounts books;
};

/// An 8 x 8 lattice settling under gravity in a box whose right wall moves in at
/// 2 cm/s, for 8000 x 0.2 / safety steps of safety x the critical step; the balance
/// checked at every pass.
template <class D>
Balance moving_wall_run(const char* name, D& d, double safety = 0.2) {
    test::add_lattice(d, 8, 8, R0, RHO, 3);
    const double w = 8 * 2 * R0, h = 8 * 2 * R0 + 2 * R0;
    test::add_box(d, w, h);
    d.compute_forces();
    const double dt = safety * d.critical_dt();
    const auto total = [&] {
        const auto& e = d.energy_accounts();
        return d.kinetic_energy_at_pass(dt) + d.strain_energy() + d.gravity_potential_energy() + e.dissipated() -
               e.wall_work;
    };
    const double e0 = total();
    Balance out;
    const double vw = -0.02;
    double xr = w;
    const int steps = static_cast<int>(8000 * 0.2 / safety);
    for (int k = 0; k < steps; ++k) {
        if (k > 0) {
            d.compute_forces();
            out.worst = std::max(out.worst, std::abs(total() - e0));
        }
        xr += vw * dt;
        d.set_wall(1, {Vec2(xr, 0), Vec2(xr, h), Vec2(vw, 0), Vec2(vw, 0)});
        d.integrate(dt);
    }
    out.books = d.energy_accounts();
    out.scale = out.books.dissipated() + std::abs(out.books.wall_work);
    std::printf("[dem][balance] %s: friction %.5e J, dashpot %.5e J, local damping %.5e J, wall work %.5e J; "
                "worst |E - E0| = %.3e J = %.2e of (dissipated + |wall work|)\n",
                name, out.books.friction, out.books.dashpot, out.books.local_damping,
                out.books.wall_work, out.worst, out.worst / out.scale);
    return out;
}

}  // namespace

TEST_CASE("energy balance of a damped frictional run with a moving wall", "[dem][balance]") {
    DomainOptions o;
    o.gravity = Vec2(0, -9.81);
    dem::Domain<LinearContact, LocalDamping> d(LinearContact::params{1e6, 5e5, 0.5, 0.05}, o, {0.3});
    const Balance b = moving_wall_run("LinearContact", d);
    CHECK(b.books.friction > 0);
    CHECK(b.books.dashpot > 0);
    CHECK(b.books.local_damping > 0);
    CHECK(b.books.wall_work > 0);
    CHECK(b.worst / b.scale < 2e-3);
}

TEST_CASE("energy balance closes for the peers' viscous law (its dashpot booked by the law)", "[dem][balance]") {
    DomainOptions o;
    o.gravity = Vec2(0, -9.81);
    // gamma_n for a restitution of 0.5 between two lattice discs; no local damping, so
    // the dashpot and friction are all that dissipates
    const double m = RHO * 3.14159265358979 * R0 * R0 * 0.81;
    const double gamma = dem::ViscousHooke::gamma_for_restitution(1e6, 0.5 * m, 0.5);
    dem::Domain<dem::ViscousHooke> d(dem::ViscousHooke::params{1e6, 5e5, gamma, 0.5}, o);
    // a quarter of the step of the damped run: the bodies bounce, and the balance's
    // residual is the integrator's error, falling with dt (3.2e-3 at 0.2 x critical_dt,
    // 2.4e-3 at 0.1, 5.5e-4 at 0.05), while an unbooked dashpot would leave about 0.27
    const Balance b = moving_wall_run("ViscousHooke", d, 0.05);
    CHECK(b.books.friction > 0);
    CHECK(b.books.dashpot > 0);
    CHECK(b.books.local_damping == 0);
    // the dashpot is most of what is dissipated: left unbooked, the balance would be off
    // by about that much
    CHECK(b.books.dashpot > 0.1 * b.scale);
    CHECK(b.worst / b.scale < 1e-3);
}

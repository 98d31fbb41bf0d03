// Tour: writing a contact law and running it in the reference DEM.
//
// The law below is the viscous "hooke" form that LAMMPS uses: a linear normal spring
// and a dashpot F = m_eff gamma_n v_n whose coefficient is per unit mass, so the
// damping ratio zeta = gamma_n / (2 omega_n) depends on the pair's masses (the
// library's LinearContact takes zeta itself). Two equal discs collide head on; the
// printed restitution is checked against e = exp(-pi zeta / sqrt(1 - zeta^2)).
#include <cmath>
#include <cstdio>
#include <numbers>

#include <fmt/format.h>

#include "dfcouple/core/concepts.hpp"
#include "dfcouple/dem/domain.hpp"

// 1. The policy: separate params and per-contact state, a noexcept hot function.
struct ViscousHooke {
    struct params {
        double kn = 0;       ///< normal stiffness (N/m)
        double gamma_n = 0;  ///< dashpot coefficient per unit effective mass (1/s)
    };
    struct state {};  // no history: frictionless
    static void validate(const params& p) {
        dfcouple::require_positive("ViscousHooke.kn", p.kn);
        dfcouple::require_non_negative("ViscousHooke.gamma_n", p.gamma_n);
    }
    static double normal_stiffness(const params& p, const dfcouple::ContactKinematics&) noexcept { return p.kn; }
    static double shear_stiffness(const params&, const dfcouple::ContactKinematics&) noexcept { return 0; }
    /// F^[C] on the other body; the particle gets -F^[C]. V.n < 0 is closing.
    static dfcouple::ContactForce force(const params& p, state&, const dfcouple::ContactKinematics& k) noexcept {
        dfcouple::ContactForce f;
        f.normal = p.kn * k.overlap - k.mass * p.gamma_n * k.velocity.dot(k.normal);
        f.force = f.normal * k.normal;
        return f;
    }
};
static_assert(dfcouple::ContactModel<ViscousHooke>);  // a readable error here if a piece is missing

int main() try {
    using dfcouple::Vec2;
    // 2. The scene: two discs of 2 mm radius, grain density 2650 kg/m^3, 1 m thick.
    const double r = 2e-3, rho = 2650, v = 0.5;
    const ViscousHooke::params law{4.2e6, 5973.74};
    dfcouple::dem::Domain<ViscousHooke> dem(law);
    dem.add_disc(Vec2(-r - 1e-5, 0), r, rho, Vec2(v, 0));
    dem.add_disc(Vec2(r + 1e-5, 0), r, rho, Vec2(-v, 0));

    // 3. The loop: a step well below the stable one, until the discs separate.
    const double m_eff = dem.mass(0) / 2, wn = std::sqrt(law.kn / m_eff);
    const double dt = 0.005 / wn;
    bool touched = false;
    for (int k = 0; k < 1000000; ++k) {
        dem.step(dt);
        const bool touching = dem.contact_count() > 0;
        touched = touched || touching;
        if (touched && !touching) break;
    }

    // 4. The report.
    const double zeta = law.gamma_n / (2 * wn);
    const double e_exact = std::exp(-std::numbers::pi * zeta / std::sqrt(1 - zeta * zeta));
    const double e = (dem.velocity(1).x() - dem.velocity(0).x()) / (2 * v);
    fmt::print("viscous hooke: zeta {:.4f}, restitution {:.5f} (closed form {:.5f}, error {:.1e})\n", zeta, e,
               e_exact, std::abs(e / e_exact - 1));
    return std::abs(e / e_exact - 1) < 5e-3 ? 0 : 1;
} catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
}

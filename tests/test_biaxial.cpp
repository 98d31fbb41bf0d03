// The biaxial test of the stone column's material (scenes/biaxial.hpp), small and short:
// a 30 mm x 60 mm sample of the column's discs (about 250), consolidated to 50 kPa and
// sheared to 5 % axial strain at 1/s (about 13000 steps). Checks: the four wall stresses
// reach sigma3 within 2 % in the consolidation; the forces on the sample balance (walls
// on the particles against the particles' unbalanced forces, 1e-9; opposite walls equal
// and opposite within 2 %); the side walls hold sigma3 in the shear; the mobilised
// friction angle stays below a Mohr-Coulomb bound and its peak lies in the band of dense
// frictional discs; the analysis gives back the moduli and angle of a known curve; a bad
// spec is refused naming the field.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "dfcouple/scenes/biaxial.hpp"

using namespace dfcouple;

namespace {

scenes::BiaxialSpec small() {
    scenes::BiaxialSpec s = scenes::biaxial_spec_from(scenes::StoneColumnSpec{});
    s.pebbles_per_grain = 1;  // a sample of discs: the bounds below are those of frictional discs
    s.width = 0.030;
    s.height = 0.060;
    s.porosity = 0.18;  // quick to pack (0.17 jams some seeds of so few discs)
    s.sigma3 = 50e3;
    s.strain_rate = 1.0;
    s.target_strain = 0.05;
    return s;
}

struct Run {
    scenes::ConsolidationResult consolidation;
    std::vector<real> wall_stress;       // after the consolidation, from the last pass
    std::vector<Vec2> wall_force;        // on the walls, same pass
    Vec2 walls_on_particles = Vec2::Zero(), particles_unbalanced = Vec2::Zero();
    real force_scale = 0;
    std::size_t discs = 0;
    std::vector<scenes::BiaxialRecord> records;
    scenes::BiaxialResult result;
};

// one run, shared by the checks
const Run& run() {
    static const Run r = [] {
        Run out;
        scenes::Biaxial b(small());
        out.discs = b.domain().body_count();
        out.consolidation = b.consolidate();
        for (std::size_t w = 0; w < 4; ++w) {
            out.wall_stress.push_back(b.wall_stress(w));
            out.wall_force.push_back(b.wall_force(w));
            for (const WallContact& c : b.domain().wall_contacts(w)) out.force_scale += c.force.norm();
        }
        out.walls_on_particles = b.wall_force_on_particles();
        for (std::size_t i = 0; i < b.domain().body_count(); ++i) out.particles_unbalanced += b.domain().force(i);
        b.shear();
        out.records = b.records();
        out.result = b.result();
        std::printf("biaxial test run: %zu discs, consolidated in %zu steps (unbalanced %.2e), %zu records; E50 %.3g "
                    "MPa, E_i %.3g MPa, phi_peak %.2f deg (one record %.2f) at eps_a %.4f, KE/SE mean %.2e max %.2e\n",
                    out.discs, out.consolidation.steps, out.consolidation.unbalanced_ratio, out.records.size(),
                    out.result.E50 / 1e6, out.result.E_initial / 1e6, out.result.phi_peak, out.result.phi_peak_raw,
                    out.result.eps_peak, out.result.kinetic_ratio_mean, out.result.kinetic_ratio_max);
        return out;
    }();
    return r;
}

bool message_names(const std::function<void()>& f, const std::string& field) {
    try {
        f();
    } catch (const input_error& e) {
        return std::string(e.what()).find(field) != std::string::npos;
    }
    return false;
}

}  // namespace

TEST_CASE("biaxial: isotropic consolidation brings all four walls to sigma3", "[scene][biaxial]") {
    const Run& r = run();
    CHECK(r.discs > 200);
    CHECK(r.discs < 400);
    REQUIRE(r.consolidation.converged);
    for (std::size_t w = 0; w < 4; ++w) {
        INFO("wall " << w);
        CHECK(std::abs(r.consolidation.stress[w] / 50e3 - 1) < 0.02);  // the mean of the last check interval
        CHECK(std::abs(r.wall_stress[w] / 50e3 - 1) < 0.02);           // the last pass alone
    }
    CHECK(r.consolidation.porosity > 0.15);
    CHECK(r.consolidation.porosity < 0.19);
}

TEST_CASE("biaxial: the forces on the consolidated sample balance", "[scene][biaxial]") {
    const Run& r = run();
    // no gravity: the walls' forces on the particles are the particles' unbalanced forces
    // (the pair forces cancel), to round-off
    CHECK((r.walls_on_particles - r.particles_unbalanced).norm() <= 1e-9 * r.force_scale);
    // and near equilibrium they nearly cancel: opposite walls carry equal and opposite loads
    const Vec2 fb = r.wall_force[scenes::Biaxial::bottom], ft = r.wall_force[scenes::Biaxial::top];
    const Vec2 fl = r.wall_force[scenes::Biaxial::left], fr = r.wall_force[scenes::Biaxial::right];
    CHECK((fb + ft).norm() <= 0.02 * ft.norm());
    CHECK((fl + fr).norm() <= 0.02 * fr.norm());
    CHECK(r.walls_on_particles.norm() <= 0.02 * ft.norm());
    // smooth walls: no tangential force on any of them
    CHECK(std::abs(fb.x()) <= 1e-12 * ft.norm());
    CHECK(std::abs(ft.x()) <= 1e-12 * ft.norm());
    CHECK(std::abs(fl.y()) <= 1e-12 * ft.norm());
    CHECK(std::abs(fr.y()) <= 1e-12 * ft.norm());
}

TEST_CASE("biaxial: the shear holds sigma3 and mobilises a Mohr-Coulomb angle of frictional discs", "[scene][biaxial]") {
    const Run& r = run();
    REQUIRE(r.records.size() > 400);
    CHECK(r.records.back().eps_a >= 0.05 - 2e-4);
    real s3_mean = 0;
    for (std::size_t i = 1; i < r.records.size(); ++i) s3_mean += r.records[i].s3 / static_cast<real>(r.records.size() - 1);
    CHECK(std::abs(s3_mean / 50e3 - 1) < 0.02);
    for (const scenes::BiaxialRecord& x : r.records) {
        INFO("eps_a " << x.eps_a);
        CHECK(std::abs(x.s3 / 50e3 - 1) < 0.10);  // every record near sigma3 (the servo's integral part)
        CHECK(x.phi_deg() < 45);                  // no 2D disc packing of mu = 0.75 carries more
        CHECK(x.s1 > 0);
    }
    // the peak of dense frictional discs (mu = 0.75: 36.9 deg between grains); frictionless
    // discs would give well under 15 deg, a stress on the wrong area far from the band
    CHECK(r.result.phi_peak > 25);
    CHECK(r.result.phi_peak < 40);
    CHECK(r.result.eps_peak > 0.005);
    // the moduli: the contacts' kn / t = 5e7 Pa sets their scale
    CHECK(r.result.E50 > 5e6);
    CHECK(r.result.E50 < 6e7);
    CHECK(r.result.E_initial > 5e6);
    CHECK(r.result.E_initial < 6e7);
    // dense: it dilates by the end
    CHECK(r.records.back().eps_v < 0);
    // quasi-static: the particles' kinetic energy a small part of their strain energy
    CHECK(r.result.kinetic_ratio_mean < 1e-2);
}

TEST_CASE("biaxial: the analysis gives back a known curve", "[scene][biaxial]") {
    // elastic-perfectly plastic: s3 = 50 kPa, s1 - s3 = E eps_a up to 150 kPa (phi = asin(75 / 125))
    std::vector<scenes::BiaxialRecord> rec;
    const real E = 20e6;
    for (int i = 0; i <= 1000; ++i) {
        scenes::BiaxialRecord x;
        x.eps_a = 1e-4 * i;
        x.s3 = 50e3;
        x.s1 = 50e3 + std::min(E * x.eps_a, 150e3);
        x.eps_l = -0.3 * x.eps_a;
        x.eps_v = x.eps_a < 0.05 ? -0.2 * x.eps_a : -0.01;  // steady volume over the last 20 %
        rec.push_back(x);
    }
    const scenes::BiaxialResult a = scenes::analyse_biaxial(rec);
    CHECK(a.E50 == Approx(E).epsilon(1e-9));
    CHECK(a.E_initial == Approx(E).epsilon(1e-9));
    CHECK(a.nu_lateral == Approx(0.3).epsilon(1e-9));
    CHECK(a.deviator_peak == Approx(150e3).epsilon(1e-9));
    CHECK(a.phi_peak == Approx(std::asin(0.6) * 180 / std::numbers::pi).epsilon(1e-9));
    CHECK(a.phi_c == Approx(std::asin(0.6) * 180 / std::numbers::pi).epsilon(1e-9));
    CHECK(std::abs(a.dilatancy_end) < 1e-12);
}

TEST_CASE("biaxial: a bad spec is refused naming the field", "[scene][biaxial]") {
    const auto bad = [](auto edit, const std::string& field) {
        scenes::BiaxialSpec s = small();
        edit(s);
        INFO(field);
        CHECK(message_names([&] { s.validate(); }, field));
        CHECK(message_names([&] { scenes::Biaxial b(s); }, field));  // before any packing
    };
    bad([](scenes::BiaxialSpec& s) { s.width = -0.01; }, "BiaxialSpec.width");
    bad([](scenes::BiaxialSpec& s) { s.height = 0; }, "BiaxialSpec.height");
    bad([](scenes::BiaxialSpec& s) { s.d_max = 0.02; }, "BiaxialSpec.d_max");
    bad([](scenes::BiaxialSpec& s) { s.d_max = 0.002; }, "BiaxialSpec.d_max");  // below d_min
    bad([](scenes::BiaxialSpec& s) { s.sigma3 = 0; }, "BiaxialSpec.sigma3");
    bad([](scenes::BiaxialSpec& s) { s.strain_rate = -1; }, "BiaxialSpec.strain_rate");
    bad([](scenes::BiaxialSpec& s) { s.target_strain = 0.6; }, "BiaxialSpec.target_strain");
    bad([](scenes::BiaxialSpec& s) { s.record_strain = 0.01; }, "BiaxialSpec.record_strain");
    bad([](scenes::BiaxialSpec& s) { s.porosity = 0.05; }, "BiaxialSpec.porosity");
    bad([](scenes::BiaxialSpec& s) { s.friction = -0.1; }, "BiaxialSpec.friction");
    bad([](scenes::BiaxialSpec& s) { s.servo_gain = 2; }, "BiaxialSpec.servo_gain");
    bad([](scenes::BiaxialSpec& s) { s.local_damping = 1; }, "BiaxialSpec.local_damping");
    bad([](scenes::BiaxialSpec& s) { s.slice_thickness = std::nan(""); }, "BiaxialSpec.slice_thickness");
    CHECK(message_names([] { (void)scenes::analyse_biaxial({}); }, "analyse_biaxial record count"));
}

TEST_CASE("biaxial: the spec of the stone column's material", "[scene][biaxial]") {
    scenes::StoneColumnSpec c;
    c.d_min = 2e-3;
    c.friction = 0.6;
    c.porosity = 0.2;
    c.slice_thickness = 0.03;
    c.seed = 7;
    const scenes::BiaxialSpec s = scenes::biaxial_spec_from(c);
    CHECK(s.d_min == c.d_min);
    CHECK(s.d_max == c.d_max);
    CHECK(s.particle_kn == c.particle_kn);
    CHECK(s.particle_ks == c.particle_ks);
    CHECK(s.wall_kn == c.wall_kn);
    CHECK(s.wall_ks == c.wall_ks);
    CHECK(s.friction == c.friction);
    CHECK(s.grain_density == c.grain_density);
    CHECK(s.porosity == c.porosity);
    CHECK(s.slice_thickness == c.slice_thickness);
    CHECK(s.seed == c.seed);
    CHECK_NOTHROW(s.validate());
    CHECK(scenes::Biaxial::contact_params(s).particle.mu == 0.6);
}

TEST_CASE("biaxial: shear before consolidation is a state error", "[scene][biaxial]") {
    scenes::BiaxialSpec s = small();
    s.width = 0.015;
    s.height = 0.015;
    s.porosity = 0.25;
    scenes::Biaxial b(s);
    CHECK_THROWS_AS(b.shear(), state_error);
    // the walls' own law: smooth, the series stiffness of a particle and a wall
    const std::size_t law = b.domain().wall_law(scenes::Biaxial::top);
    CHECK(b.domain().wall_contact_params(law).mu == 0);
    CHECK(b.domain().wall_contact_params(law).kn == Approx(dem::series_stiffness(s.particle_kn, s.wall_kn)));
}

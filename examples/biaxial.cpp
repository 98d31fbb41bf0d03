// The biaxial test of the stone column's material (scenes/biaxial.hpp, docs/biaxial.md):
// one packing of the column's discs (StoneColumnSpec's sizes, stiffnesses, friction,
// density, porosity, slice thickness) in an 80 mm x 160 mm rectangle of smooth walls,
// consolidated isotropically to each confining stress and sheared at a constant axial
// strain rate with the side walls at sigma3. For each sigma3 it writes
// <out>/biaxial_s3_<kPa>.csv (eps_a, eps_v, s1, s3, q, p, phi_deg, eps_l, ke_ratio;
// compression positive, stresses in Pa) and prints one summary line: E50 and E_initial
// (slopes of s1 - s3 against eps_a), the peak and critical-state friction angles, the
// volumetric strain rate over the last 20 % of the strain, the particles' kinetic /
// strain energy (quasi-static check) and the wall time.
//
//   dfcouple_biaxial                          # sigma3 = 50 kPa, about 50-70 s on one core
//   dfcouple_biaxial --sigma3 25 50 100       # the calibration, about 3.3 min
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/os.h>

#include "dfcouple/scenes/biaxial.hpp"

using namespace dfcouple;
namespace fs = std::filesystem;

namespace {

struct Options {
    scenes::BiaxialSpec spec = scenes::biaxial_spec_from(scenes::StoneColumnSpec{});
    std::vector<double> sigma3_kpa{50};  // 25 50 100: about 3.3 min on one core
    std::string out = "biaxial";
    bool quiet = false;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int run(const Options& opt, const dem::Packing& packing, std::uint64_t seed, double kpa) {
    const auto t0 = std::chrono::steady_clock::now();
    scenes::BiaxialSpec s = opt.spec;
    s.sigma3 = kpa * 1e3;
    scenes::Biaxial test(s, packing, seed);
    const scenes::ConsolidationResult c = test.consolidate();
    if (!c.converged)
        throw instability_error(fmt::format("dfcouple_biaxial: sigma3 = {} kPa: consolidation did not converge in {} "
                                            "steps (wall stresses {:.1f}, {:.1f}, {:.1f}, {:.1f} Pa)",
                                            kpa, c.steps, c.stress[0], c.stress[1], c.stress[2], c.stress[3]));
    const std::size_t consolidation_steps = test.steps();
    std::size_t shown = 0;
    test.shear([&](const scenes::BiaxialRecord& r) {
        if (!opt.quiet && r.eps_a >= 0.02 * static_cast<double>(shown + 1)) {
            ++shown;
            std::fprintf(stderr, "  s3 %g kPa: eps_a %.3f eps_v %+.4f s1 %.1f kPa s3 %.1f kPa phi %.2f deg KE/SE %.1e\n",
                         kpa, r.eps_a, r.eps_v, r.s1 / 1e3, r.s3 / 1e3, r.phi_deg(), r.kinetic_ratio);
        }
        return false;
    });
    const double wall = seconds_since(t0);
    const scenes::BiaxialResult r = test.result();
    const fs::path csv = fs::path(opt.out) / fmt::format("biaxial_s3_{:g}.csv", kpa);
    {
        auto f = fmt::output_file(csv.string());
        f.print("eps_a,eps_v,s1,s3,q,p,phi_deg,eps_l,ke_ratio\n");
        for (const scenes::BiaxialRecord& x : test.records())
            f.print("{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.4f},{:.6e},{:.3e}\n", x.eps_a, x.eps_v, x.s1, x.s3,
                    x.q(), x.p(), x.phi_deg(), x.eps_l, x.kinetic_ratio);
        f.close();
    }
    fmt::print("sigma3 {:g} kPa: E50 {:.2f} MPa, E_initial {:.2f} MPa (slopes of s1-s3 vs eps_a), nu_lat {:.3f}; "
               "peak (s1-s3) {:.1f} kPa at eps_a {:.2f} %, phi_peak {:.2f} deg (one record {:.2f}), phi_c {:.2f} +- {:.2f} deg "
               "(last 20 %: d eps_v/d eps_a {:+.3f}); KE/SE mean {:.1e} max {:.1e}, I {:.1e}; {} discs, n {:.4f} "
               "(seed {}), {} + {} steps of {:.3g} s; wall {:.1f} s; {}\n",
               kpa, r.E50 / 1e6, r.E_initial / 1e6, r.nu_lateral, r.deviator_peak / 1e3, 100 * r.eps_peak, r.phi_peak, r.phi_peak_raw,
               r.phi_c, r.phi_c_spread, r.dilatancy_end, r.kinetic_ratio_mean, r.kinetic_ratio_max,
               s.inertial_number(), test.domain().body_count(), c.porosity, seed, consolidation_steps,
               test.steps() - consolidation_steps, test.dt(), wall, csv.string());
    std::fflush(stdout);
    return 0;
}

}  // namespace

int main(int argc, char** argv) try {
    Options opt;
    scenes::BiaxialSpec& s = opt.spec;
    CLI::App app{"dfcouple biaxial test of the stone column's material: a DEM sample between smooth walls, "
                 "consolidated to sigma3 and sheared at a constant axial strain rate"};
    app.add_option("--sigma3", opt.sigma3_kpa, "confining stresses (kPa); a list runs each")->capture_default_str();
    app.add_option("--strain", s.target_strain, "axial strain at the end of the shear")->capture_default_str();
    app.add_option("--rate", s.strain_rate, "axial strain rate (1/s)")->capture_default_str();
    app.add_option("--ramp", s.ramp_strain, "axial strain within which the platens reach their speed")
        ->capture_default_str();
    app.add_option("--record", s.record_strain, "axial strain per record")->capture_default_str();
    app.add_option("--width", s.width, "sample width (m)")->capture_default_str();
    app.add_option("--height", s.height, "sample height (m)")->capture_default_str();
    app.add_option("--d-min", s.d_min, "smallest particle diameter (m)")->capture_default_str();
    app.add_option("--d-max", s.d_max, "largest particle diameter (m)")->capture_default_str();
    app.add_option("--porosity", s.porosity, "packing porosity (2D)")->capture_default_str();
    app.add_option("--pebbles-per-grain", s.pebbles_per_grain,
                   "grains: 1 discs, 2 or 3 touching discs grouped into clumps (as the stone column's)")
        ->capture_default_str();
    app.add_option("--friction", s.friction, "particle-particle friction coefficient")->capture_default_str();
    app.add_option("--grain-density", s.grain_density, "grain density (kg/m^3)")->capture_default_str();
    app.add_option("--thickness", s.slice_thickness, "DEM slice thickness t (m)")->capture_default_str();
    app.add_option("--servo-gain", s.servo_gain, "relaxation factor of the wall servos")->capture_default_str();
    app.add_option("--servo-integral", s.servo_integral, "integral gain per step of the side-wall servos in the shear")
        ->capture_default_str();
    app.add_option("--safety", s.safety, "time step as a fraction of the critical step")->capture_default_str();
    app.add_option("--seed", s.seed, "packing seed (the next ones are tried when it jams)")->capture_default_str();
    app.add_option("--out", opt.out, "output folder")->capture_default_str();
    app.add_flag("--quiet", opt.quiet, "no progress lines on stderr");
    CLI11_PARSE(app, argc, argv);

    if (opt.sigma3_kpa.empty()) throw input_error("dfcouple: --sigma3: give at least one confining stress");
    for (const double k : opt.sigma3_kpa) {  // every stress checked before any run starts
        scenes::BiaxialSpec c = s;
        c.sigma3 = k * 1e3;
        try {
            c.validate();
        } catch (const input_error&) {
            fail_input("--sigma3", k, "must be finite and > 0 (kPa)");
        }
    }
    {  // the output folder must be writable before any step
        std::error_code ec;
        fs::create_directories(opt.out, ec);
        const fs::path probe = fs::path(opt.out) / ".write_test";
        std::ofstream f(probe);
        if (ec || !f) fail_input("--out", opt.out, "cannot be created or written");
        f.close();
        fs::remove(probe, ec);
    }
    const auto t0 = std::chrono::steady_clock::now();
    std::uint64_t seed = 0;
    const dem::Packing packing = scenes::Biaxial::pack_biaxial(s, &seed);
    fmt::print("dfcouple biaxial: {} discs of {:g}-{:g} mm in {:g} x {:g} mm, n = {:.4f} (seed {}), mu {:g}, t {:g} m, "
               "rate {:g}/s to eps_a {:g}; packed in {:.1f} s\n",
               packing.centres.size(), 1e3 * s.d_min, 1e3 * s.d_max, 1e3 * s.width, 1e3 * s.height, packing.porosity,
               seed, s.friction, s.slice_thickness, s.strain_rate, s.target_strain, seconds_since(t0));
    std::fflush(stdout);
    int rc = 0;
    for (const double k : opt.sigma3_kpa) rc |= run(opt, packing, seed, k);
    fmt::print("total wall {:.1f} s\n", seconds_since(t0));
    return rc;
} catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
}

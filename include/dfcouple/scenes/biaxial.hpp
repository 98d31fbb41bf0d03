#pragma once
// The biaxial test of the stone column's material (docs/biaxial.md): a 2D DEM sample of
// the column's discs (same sizes, stiffnesses, friction, density, porosity and slice
// thickness as scenes::StoneColumnSpec) in a rectangle of four smooth rigid walls,
// consolidated isotropically to sigma3 and sheared at a constant axial strain rate with
// the side walls held at sigma3. It measures the material's moduli at the column's stress
// level and its peak and critical-state friction angles.
//
//   scenes::BiaxialSpec spec = scenes::biaxial_spec_from(scenes::StoneColumnSpec{});
//   spec.sigma3 = 50e3;
//   scenes::Biaxial test(spec);
//   test.consolidate();                   // pack, then four wall servos to sigma3
//   test.shear();                         // platens together at spec.strain_rate
//   scenes::BiaxialResult r = test.result();
//
// The sample (x across, y along the axis): walls bottom, right, top, left form a closed
// rectangle [xl, xr] x [yb, yt]; after every step their end points are set to the four
// corners, so the platens always span the sample's width and the side walls its height
// (a servo's area is its wall's length x t). The walls have their own law: the series
// stiffnesses of the particle and wall entities (dem::pfc_series_params) with mu = 0.
//   consolidation: each wall is a dem::WallServo with target sigma3 (toward the sample);
//   shear: the platens move toward each other at v = strain_rate x H0 in all (H0 the
//          consolidated height: the axial strain grows linearly in time), reaching that
//          speed smoothly (1 - cos) within spec.ramp_strain / strain_rate; the side walls
//          stay servos at sigma3 (proportional plus integral, see SideServo).
// Measured (compression positive, stresses per unit area of the slice t):
//   eps_a = (H0 - H) / H0, eps_l = (W0 - W) / W0, eps_v = (A0 - A) / A0 with A = W H
//           (2D: the area change; dilation is negative);
//   s1 = the mean of the two platens' stresses (sum of contact forces / (W t)),
//   s3 = the mean of the two side walls' stresses (sum / (H t)),
//   q = (s1 - s3) / 2, p = (s1 + s3) / 2, phi = asin(q / p) (the mobilised angle).
// Records are means over axial strain intervals of spec.record_strain.
// From the record (analyse_biaxial):
//   E50      secant modulus of the deviator (s1 - s3) against eps_a from the consolidated
//            state to half the peak deviator; E_initial the least-squares slope of the
//            first records, up to a fifth of the peak deviator. Both are the slope of
//            (s1 - s3) vs eps_a at constant s3: in plane strain that is E / (1 - nu^2),
//            for a 2D medium it is the 2D Young's modulus (docs/biaxial.md);
//   nu_lat   -d eps_lateral / d eps_a over the same first records (plane strain:
//            nu / (1 - nu));
//   phi_peak the largest mobilised angle of the running mean over 0.5 % axial strain
//            (the peak deviator likewise); phi_c the mean angle over the last 20 % of the
//            axial strain, with the volumetric strain rate d eps_v / d eps_a there (~0 at
//            critical state).
// It owns the sample's construction, its consolidation, the shear and the analysis; it
// touches the DEM only through dem::Domain's public API and dem::WallServo.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/contact/linear_contact.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/dem/damping.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/dem/grouping.hpp"
#include "dfcouple/dem/packing.hpp"
#include "dfcouple/dem/servo.hpp"
#include "dfcouple/dem/stiffness.hpp"
#include "dfcouple/scenes/stone_column.hpp"

namespace dfcouple::scenes {

struct BiaxialSpec {
    // the sample (m)
    real width = 0.080, height = 0.160;  ///< about 1800 of the column's discs (40 x 80 mm: 450)
    // the material (the stone column's, StoneColumnSpec's defaults)
    real particle_kn = 0.42e7, particle_ks = 0.21e7;  ///< per ball (N/m), combined in series
    real wall_kn = 1e7, wall_ks = 1e7;                ///< per wall (N/m); the walls are smooth (mu = 0)
    real friction = 0.75;                             ///< particle-particle
    real d_min = 2.5e-3, d_max = 3.0e-3;              ///< particle diameters (m), uniform
    real grain_density = 2650;                        ///< kg/m^3
    real porosity = 0.17;                             ///< of the packing (2D), by radius expansion
    real slice_thickness = 0.040;                     ///< t (m)
    real local_damping = 0.7;                         ///< alpha of dem::LocalDamping
    // the test
    real sigma3 = 50e3;                 ///< confining stress (Pa)
    real strain_rate = 0.125;           ///< axial strain rate (1/s); I = 8e-5 at 50 kPa (docs/biaxial.md: 0.5 and 0.25 raise phi)
    real target_strain = 0.20;          ///< axial strain at the end of the shear
    real ramp_strain = 0.001;           ///< the platens reach their speed smoothly within rate x ramp time = this strain
    real record_strain = 1e-4;          ///< axial strain per record
    real consolidation_tolerance = 0.005;  ///< |sigma_wall / sigma3 - 1| of every wall at the end of consolidation
    real consolidation_speed = 0.02;    ///< servo speed limit during consolidation (m/s)
    real servo_gain = 0.5;              ///< alpha of the wall servos
    real servo_integral = 0.01;         ///< side walls in the shear: integral gain per step (0: proportional only)
    real safety = 0.5;                  ///< dt = safety x the DEM's critical step
    std::uint64_t seed = 1;
    int pebbles_per_grain = 1;  ///< 1 discs; 2, 3: touching discs grouped into clumps (dem/grouping.hpp)
    std::uint64_t packing_attempts = 4;  ///< seeds seed, seed + 1, ... tried when radius expansion jams

    void validate() const {
        require_positive("BiaxialSpec.width", width);
        require_positive("BiaxialSpec.height", height);
        require_positive("BiaxialSpec.particle_kn", particle_kn);
        require_non_negative("BiaxialSpec.particle_ks", particle_ks);
        require_positive("BiaxialSpec.wall_kn", wall_kn);
        require_non_negative("BiaxialSpec.wall_ks", wall_ks);
        require_non_negative("BiaxialSpec.friction", friction);
        require_positive("BiaxialSpec.d_min", d_min);
        if (!(d_max >= d_min)) fail_input("BiaxialSpec.d_max", d_max, fmt::format("must be >= d_min = {}", d_min));
        if (!(4 * d_max <= std::min(width, height)))
            fail_input("BiaxialSpec.d_max", d_max,
                       fmt::format("must be at most a quarter of the sample's smaller side {}", std::min(width, height)));
        require_positive("BiaxialSpec.grain_density", grain_density);
        if (!(porosity > 0.12 && porosity < 0.5))
            fail_input("BiaxialSpec.porosity", porosity, "must lie in (0.12, 0.5) for a 2D disc packing");
        require_positive("BiaxialSpec.slice_thickness", slice_thickness);
        if (pebbles_per_grain < 1 || pebbles_per_grain > 3)
            fail_input("BiaxialSpec.pebbles_per_grain", pebbles_per_grain, "must be 1 (discs), 2 or 3 (clumps)");
        if (!(local_damping >= 0 && local_damping < 1))
            fail_input("BiaxialSpec.local_damping", local_damping, "must lie in [0, 1)");
        require_positive("BiaxialSpec.sigma3", sigma3);
        require_positive("BiaxialSpec.strain_rate", strain_rate);
        if (!(target_strain > 0 && target_strain < 0.5))
            fail_input("BiaxialSpec.target_strain", target_strain, "must lie in (0, 0.5)");
        if (!(ramp_strain >= 0 && ramp_strain <= target_strain / 10))
            fail_input("BiaxialSpec.ramp_strain", ramp_strain,
                       fmt::format("must lie in [0, target_strain / 10 = {}]", target_strain / 10));
        if (!(record_strain > 0 && record_strain <= target_strain / 10))
            fail_input("BiaxialSpec.record_strain", record_strain,
                       fmt::format("must lie in (0, target_strain / 10 = {}]", target_strain / 10));
        if (!(consolidation_tolerance > 0 && consolidation_tolerance < 0.1))
            fail_input("BiaxialSpec.consolidation_tolerance", consolidation_tolerance, "must lie in (0, 0.1)");
        require_positive("BiaxialSpec.consolidation_speed", consolidation_speed);
        if (!(servo_gain > 0 && servo_gain <= 1)) fail_input("BiaxialSpec.servo_gain", servo_gain, "must lie in (0, 1]");
        if (!(servo_integral >= 0 && servo_integral <= 0.1))
            fail_input("BiaxialSpec.servo_integral", servo_integral, "must lie in [0, 0.1]");
        if (!(safety > 0 && safety <= 1)) fail_input("BiaxialSpec.safety", safety, "must lie in (0, 1]");
        if (packing_attempts < 1) fail_input("BiaxialSpec.packing_attempts", packing_attempts, "must be >= 1");
    }
    [[nodiscard]] real mean_diameter() const noexcept { return 0.5 * (d_min + d_max); }
    /// The inertial number of the shear at sigma3: strain_rate d sqrt(rho / sigma3)
    /// (quasi-static below about 1e-3).
    [[nodiscard]] real inertial_number() const noexcept {
        return strain_rate * mean_diameter() * std::sqrt(grain_density / sigma3);
    }
};

/// The biaxial sample of the stone column's material: the same particles, stiffnesses,
/// friction, density, porosity, slice thickness and seed; the sample's size and the test's
/// settings keep BiaxialSpec's defaults.
[[nodiscard]] inline BiaxialSpec biaxial_spec_from(const StoneColumnSpec& c) {
    BiaxialSpec s;
    s.particle_kn = c.particle_kn;
    s.particle_ks = c.particle_ks;
    s.wall_kn = c.wall_kn;
    s.wall_ks = c.wall_ks;
    s.friction = c.friction;
    s.d_min = c.d_min;
    s.d_max = c.d_max;
    s.grain_density = c.grain_density;
    s.porosity = c.porosity;
    s.slice_thickness = c.slice_thickness;
    s.seed = c.seed;
    s.pebbles_per_grain = c.pebbles_per_grain;
    return s;
}

/// One record: means over an interval of spec.record_strain (compression positive).
struct BiaxialRecord {
    real eps_a = 0, eps_l = 0, eps_v = 0;  ///< axial, lateral, volumetric (area) strain
    real s1 = 0, s3 = 0;                   ///< platen and side-wall stresses (Pa)
    real kinetic_ratio = 0;                ///< particles' kinetic / strain energy at the record's end
    [[nodiscard]] real q() const noexcept { return 0.5 * (s1 - s3); }
    [[nodiscard]] real p() const noexcept { return 0.5 * (s1 + s3); }
    [[nodiscard]] real phi_deg() const noexcept {
        return p() > 0 ? std::asin(std::clamp(q() / p(), real(-1), real(1))) * 180 / std::numbers::pi : 0;
    }
};

/// What the record gives (see the file comment).
struct BiaxialResult {
    real E50 = 0, E_initial = 0;     ///< slopes of (s1 - s3) vs eps_a (Pa)
    real nu_lateral = 0;             ///< -d eps_l / d eps_a of the initial records
    real deviator_peak = 0;          ///< max (s1 - s3), running mean over the window (Pa)
    real eps_peak = 0;               ///< eps_a at the peak deviator
    real phi_peak = 0;               ///< max mobilised angle, running mean over the window (deg)
    real phi_peak_raw = 0;           ///< max mobilised angle of one record (deg)
    real phi_c = 0, phi_c_spread = 0;  ///< mean and standard deviation over the last 20 % (deg)
    real dilatancy_end = 0;          ///< d eps_v / d eps_a over the last 20 % (compression positive)
    real kinetic_ratio_max = 0, kinetic_ratio_mean = 0;  ///< over the shear's records
    std::size_t records = 0;
};

namespace biaxial_detail {
/// Least-squares slope of y against x over [first, last).
template <class X, class Y>
real slope(const std::vector<BiaxialRecord>& r, std::size_t first, std::size_t last, X x, Y y) {
    const real n = static_cast<real>(last - first);
    if (last <= first + 1) return 0;
    real sx = 0, sy = 0;
    for (std::size_t i = first; i < last; ++i) sx += x(r[i]), sy += y(r[i]);
    const real mx = sx / n, my = sy / n;
    real sxy = 0, sxx = 0;
    for (std::size_t i = first; i < last; ++i) {
        sxy += (x(r[i]) - mx) * (y(r[i]) - my);
        sxx += (x(r[i]) - mx) * (x(r[i]) - mx);
    }
    return sxx > 0 ? sxy / sxx : 0;
}
}  // namespace biaxial_detail

/// The moduli and angles of a shear record (the first record: the consolidated state).
/// The peaks are those of running means over `window` of axial strain (a small sample's
/// stress drops when force chains buckle: the largest single record is biased upward);
/// phi_peak_raw is the largest record.
[[nodiscard]] inline BiaxialResult analyse_biaxial(const std::vector<BiaxialRecord>& r, real window = 0.005) {
    using biaxial_detail::slope;
    if (r.size() < 10) fail_input("analyse_biaxial record count", r.size(), "must be >= 10");
    require_non_negative("analyse_biaxial window", window);
    BiaxialResult out;
    out.records = r.size();
    const auto dev = [](const BiaxialRecord& x) { return x.s1 - x.s3; };
    const auto ea = [](const BiaxialRecord& x) { return x.eps_a; };
    std::size_t ip = 0;
    real dev_peak = -std::numeric_limits<real>::infinity();
    for (std::size_t i = 0, lo = 0, hi = 0; i < r.size(); ++i) {
        while (r[lo].eps_a < r[i].eps_a - window / 2) ++lo;
        while (hi + 1 < r.size() && r[hi + 1].eps_a <= r[i].eps_a + window / 2) ++hi;
        real d = 0, phi = 0;
        for (std::size_t k = lo; k <= hi; ++k) d += dev(r[k]), phi += r[k].phi_deg();
        const real n = static_cast<real>(hi - lo + 1);
        if (d / n > dev_peak) dev_peak = d / n, ip = i;
        out.phi_peak = std::max(out.phi_peak, phi / n);
        out.phi_peak_raw = std::max(out.phi_peak_raw, r[i].phi_deg());
        out.kinetic_ratio_max = std::max(out.kinetic_ratio_max, r[i].kinetic_ratio);
        out.kinetic_ratio_mean += r[i].kinetic_ratio / static_cast<real>(r.size() - 1);  // the first is at rest
    }
    out.deviator_peak = dev_peak;
    out.eps_peak = r[ip].eps_a;
    const real d0 = dev(r[0]), rise = out.deviator_peak - d0;
    // E50: the secant to the first crossing of half the rise, interpolated
    for (std::size_t i = 1; i < r.size(); ++i)
        if (dev(r[i]) - d0 >= 0.5 * rise) {
            const real f = (d0 + 0.5 * rise - dev(r[i - 1])) / (dev(r[i]) - dev(r[i - 1]));
            const real e50 = r[i - 1].eps_a + f * (r[i].eps_a - r[i - 1].eps_a) - r[0].eps_a;
            out.E50 = e50 > 0 ? 0.5 * rise / e50 : 0;
            break;
        }
    // the initial records: up to a fifth of the rise, at least three
    std::size_t last = 1;
    while (last <= ip && dev(r[last]) - d0 < 0.2 * rise) ++last;
    last = std::max<std::size_t>(last, 3);
    out.E_initial = slope(r, 0, last, ea, dev);
    out.nu_lateral = -slope(r, 0, last, ea, [](const BiaxialRecord& x) { return x.eps_l; });
    // the last 20 % of the axial strain
    const real e_end = r.back().eps_a, e_from = r[0].eps_a + 0.8 * (e_end - r[0].eps_a);
    std::size_t first = r.size() - 1;
    while (first > 0 && r[first - 1].eps_a >= e_from) --first;
    real sum = 0, sum2 = 0;
    const real n = static_cast<real>(r.size() - first);
    for (std::size_t i = first; i < r.size(); ++i) sum += r[i].phi_deg(), sum2 += r[i].phi_deg() * r[i].phi_deg();
    out.phi_c = sum / n;
    out.phi_c_spread = std::sqrt(std::max(real(0), sum2 / n - out.phi_c * out.phi_c));
    out.dilatancy_end = slope(r, first, r.size(), ea, [](const BiaxialRecord& x) { return x.eps_v; });
    return out;
}

/// How the consolidation ended.
struct ConsolidationResult {
    bool converged = false;
    std::size_t steps = 0;
    std::array<real, 4> stress{};  ///< bottom, right, top, left walls (Pa), mean of the last check interval
    real unbalanced_ratio = 0;
    real porosity = 0;             ///< of the consolidated rectangle (overlaps not subtracted)
};

class Biaxial {
public:
    using Grains = dem::Domain<LinearContact, dem::LocalDamping>;
    enum Wall : std::size_t { bottom = 0, right = 1, top = 2, left = 3 };

    explicit Biaxial(const BiaxialSpec& spec) : spec_((spec.validate(), spec)), d_(make_domain(spec_)) {
        add_walls();
        packing_ = pack_biaxial(spec_, &packing_seed_);
        add_discs();
    }
    /// The sample of a packing made before (pack_biaxial of a spec with the same sample,
    /// particles and porosity): one sample for several confining stresses.
    Biaxial(const BiaxialSpec& spec, dem::Packing packing, std::uint64_t packing_seed)
        : spec_((spec.validate(), spec)), d_(make_domain(spec_)), packing_(std::move(packing)), packing_seed_(packing_seed) {
        add_walls();
        if (packing_.polygon.size() != 4 || packing_.polygon[2] != Vec2(spec_.width, spec_.height))
            throw input_error(fmt::format("dfcouple: Biaxial: the packing is not of the spec's {} x {} m rectangle",
                                          spec_.width, spec_.height));
        add_discs();
    }

    /// Radius expansion to spec.porosity in the spec's rectangle [0, W] x [0, H]. A random
    /// packing of a few hundred discs jams near n = 0.17 for some seeds (the walls loosen
    /// it): the next seeds are tried (spec.packing_attempts in all), each final relaxation
    /// cut at 60000 steps; *seed_used (if given) gets the seed of the packing.
    [[nodiscard]] static dem::Packing pack_biaxial(const BiaxialSpec& spec, std::uint64_t* seed_used = nullptr) {
        spec.validate();
        dem::PackingSpec ps;
        ps.polygon = {Vec2(0, 0), Vec2(spec.width, 0), Vec2(spec.width, spec.height), Vec2(0, spec.height)};
        const real rmin = spec.d_min / 2, rmax = spec.d_max / 2;
        const real mean_r2 = (rmin * rmin + rmin * rmax + rmax * rmax) / 3;
        ps.count = static_cast<std::size_t>(
            std::lround((1 - spec.porosity) * spec.width * spec.height / (std::numbers::pi * mean_r2)));
        ps.rmin = rmin;
        ps.rmax = rmax;
        dem::PackingOptions po;
        po.max_steps = 60000;
        for (std::uint64_t k = 0;; ++k) {
            ps.seed = spec.seed + k;
            try {
                dem::Packing p = dem::pack_by_expansion(ps, spec.porosity, po);
                if (seed_used) *seed_used = ps.seed;
                return p;
            } catch (const input_error& e) {
                if (k + 1 >= spec.packing_attempts)
                    throw input_error(fmt::format("dfcouple: Biaxial: the packings of seeds {} to {} all jam: {}",
                                                  spec.seed, ps.seed, e.what()));
            }
        }
    }

    /// The four wall servos at sigma3 until every wall's stress (the mean over a check
    /// interval of 200 steps) is within spec.consolidation_tolerance of sigma3 and the
    /// unbalanced-force ratio below `ratio`.
    ConsolidationResult consolidate(real ratio = 1e-2, std::size_t max_steps = 400000) {
        std::vector<dem::WallServo> servos;
        for (std::size_t w = 0; w < 4; ++w) servos.push_back(servo(w, spec_.consolidation_speed));
        ConsolidationResult c;
        std::array<real, 4> sum{};
        std::size_t n = 0;
        const std::size_t every = 200;
        for (std::size_t k = 0; k < max_steps; ++k) {
            step([&](real dt, std::array<real, 4>& v) {
                for (std::size_t w = 0; w < 4; ++w) {
                    v[w] = servos[w].update(d_, dt);
                    sum[w] += servos[w].stress(d_);
                }
            });
            ++n;
            if (n == every) {
                real worst = 0;
                for (std::size_t w = 0; w < 4; ++w) {
                    c.stress[w] = sum[w] / static_cast<real>(n);
                    worst = std::max(worst, std::abs(c.stress[w] / spec_.sigma3 - 1));
                    sum[w] = 0;
                }
                n = 0;
                c.steps = k + 1;
                c.unbalanced_ratio = d_.unbalanced_force_ratio();
                if (worst <= spec_.consolidation_tolerance && c.unbalanced_ratio < ratio) {
                    c.converged = true;
                    break;
                }
            }
        }
        c.porosity = porosity();
        consolidated_ = c;
        H0_ = pass_H_;  // the sample as the last pass saw it
        W0_ = pass_W_;
        eps_a_ = 0;
        t_shear_ = d_.time();
        records_.clear();
        records_.push_back(snapshot());
        return c;
    }

    /// Shears to spec.target_strain (or until stop(record) returns true), recording every
    /// spec.record_strain of axial strain. The platens close at strain_rate x H0 in all;
    /// the side walls are servos at sigma3 with a speed limit of that closing speed.
    template <class Stop>
    void shear(Stop&& stop) {
        if (H0_ <= 0) throw state_error("dfcouple: Biaxial::shear before consolidate()");
        const real v = spec_.strain_rate * H0_;
        // the platens start smoothly over ramp_time (a sudden start sends a stress wave of
        // rho c v through the sample: a plateau at the start of the curve)
        const real ramp_time = spec_.ramp_strain / spec_.strain_rate;
        std::array<SideServo, 2> sides{SideServo{servo(right, v), 0, spec_.servo_integral},
                                       SideServo{servo(left, v), 0, spec_.servo_integral}};
        Accumulator acc;
        real next = records_.back().eps_a + spec_.record_strain;
        while (eps_a_ < spec_.target_strain) {
            step([&](real dt, std::array<real, 4>& u) {
                const real s = ramp_time > 0 ? (d_.time() - t_shear_) / ramp_time : 1;
                u[bottom] = u[top] = 0.5 * v * (s < 1 ? 0.5 * (1 - std::cos(std::numbers::pi * s)) : 1);
                u[right] = sides[0].update(d_, dt);
                u[left] = sides[1].update(d_, dt);
                acc.add(*this);
            });
            eps_a_ = (H0_ - (yt_ - yb_)) / H0_;
            if (eps_a_ >= next) {
                BiaxialRecord r = acc.mean();
                r.kinetic_ratio = kinetic_ratio();
                records_.push_back(r);
                acc = {};
                next += spec_.record_strain;
                if (stop(r)) break;
            }
        }
    }
    void shear() {
        shear([](const BiaxialRecord&) { return false; });
    }

    [[nodiscard]] BiaxialResult result() const { return analyse_biaxial(records_); }
    [[nodiscard]] const std::vector<BiaxialRecord>& records() const noexcept { return records_; }
    [[nodiscard]] const ConsolidationResult& consolidation() const noexcept { return consolidated_; }

    /// Compressive stress on wall w from the last force pass (Pa): its contact forces
    /// along its inward normal over its length x t.
    [[nodiscard]] real wall_stress(std::size_t w) const {
        const Vec2 n = inward(w);
        real f = 0;
        for (const WallContact& c : d_.wall_contacts(w)) f -= c.force.dot(n);
        return f / (wall_length(w) * spec_.slice_thickness);
    }
    /// The sum of the forces the walls exert on the particles in the last pass (N).
    [[nodiscard]] Vec2 wall_force_on_particles() const {
        Vec2 f = Vec2::Zero();
        for (std::size_t w = 0; w < 4; ++w)
            for (const WallContact& c : d_.wall_contacts(w)) f -= c.force;
        return f;
    }
    /// The total force on wall w from the particles in the last pass (N).
    [[nodiscard]] Vec2 wall_force(std::size_t w) const {
        Vec2 f = Vec2::Zero();
        for (const WallContact& c : d_.wall_contacts(w)) f += c.force;
        return f;
    }
    [[nodiscard]] real axial_strain() const noexcept { return eps_a_; }
    [[nodiscard]] real sample_width() const noexcept { return xr_ - xl_; }
    [[nodiscard]] real sample_height() const noexcept { return yt_ - yb_; }
    /// 1 - (particle area) / (W H).
    [[nodiscard]] real porosity() const noexcept { return 1 - solid_ / (sample_width() * sample_height()); }
    /// Particles' kinetic over strain energy (0 without strain energy).
    [[nodiscard]] real kinetic_ratio() const {
        const real se = d_.strain_energy();
        return se > 0 ? d_.kinetic_energy() / se : 0;
    }
    [[nodiscard]] const Grains& domain() const noexcept { return d_; }
    [[nodiscard]] Grains& domain() noexcept { return d_; }
    [[nodiscard]] const BiaxialSpec& spec() const noexcept { return spec_; }
    [[nodiscard]] const dem::Packing& packing() const noexcept { return packing_; }
    /// The seed of the packing (spec.seed, or a later one when that one jammed).
    [[nodiscard]] std::uint64_t packing_seed() const noexcept { return packing_seed_; }
    [[nodiscard]] real dt() const noexcept { return dt_; }
    [[nodiscard]] std::size_t steps() const noexcept { return d_.step_count(); }

    [[nodiscard]] static dem::SeriesContactParams contact_params(const BiaxialSpec& s) {
        return dem::pfc_series_params({s.particle_kn, s.particle_ks}, {s.wall_kn, s.wall_ks}, s.friction);
    }

private:
    /// The side walls' servo in the shear: dem::WallServo's proportional speed
    /// G (sigma3 - sigma) plus an integral part. A proportional servo whose wall must keep
    /// moving (the sample dilates) lags by v / G = v K dt / (alpha A): about 2 kPa at the
    /// default rate, 8 % of sigma3 = 25 kPa. The integral part (it grows by
    /// spec.servo_integral x the proportional speed each step) takes over that speed.
    struct SideServo {
        dem::WallServo p;
        real integral = 0;  ///< m/s toward the sample
        real lambda = 0;
        real update(Grains& d, real dt) {
            const real vp = p.update(d, dt);  // moves the wall by vp dt; step() then sets the rectangle
            const real v = integral + vp;
            const real vmax = p.params().max_speed;
            integral = std::clamp(integral + lambda * vp, -vmax, vmax);
            return v;
        }
    };

    /// Means of the measured quantities over the steps of one record.
    struct Accumulator {
        real ea = 0, el = 0, ev = 0, s1 = 0, s3 = 0;
        std::size_t n = 0;
        void add(const Biaxial& b) {
            const BiaxialRecord r = b.snapshot();
            ea += r.eps_a, el += r.eps_l, ev += r.eps_v, s1 += r.s1, s3 += r.s3;
            ++n;
        }
        [[nodiscard]] BiaxialRecord mean() const {
            const real k = n > 0 ? 1 / static_cast<real>(n) : 0;
            BiaxialRecord r;
            r.eps_a = ea * k, r.eps_l = el * k, r.eps_v = ev * k, r.s1 = s1 * k, r.s3 = s3 * k;
            return r;
        }
    };

    /// The state of the last force pass with the walls where that pass saw them.
    [[nodiscard]] BiaxialRecord snapshot() const {
        BiaxialRecord r;
        const real H = pass_H_, W = pass_W_;
        r.eps_a = (H0_ - H) / H0_;
        r.eps_l = (W0_ - W) / W0_;
        r.eps_v = 1 - (W * H) / (W0_ * H0_);
        r.s1 = 0.5 * (wall_stress(bottom) + wall_stress(top));
        r.s3 = 0.5 * (wall_stress(left) + wall_stress(right));
        return r;
    }

    /// One step: a force pass, the walls' speeds (m/s toward the sample) from `control`,
    /// the rectangle moved by them and the walls set to its corners, the integration.
    /// The servos move their own walls in update(); the rectangle then overrides them.
    template <class Control>
    void step(Control&& control) {
        d_.compute_forces();
        pass_H_ = yt_ - yb_;
        pass_W_ = xr_ - xl_;
        dt_ = spec_.safety * d_.critical_dt();
        std::array<real, 4> v{};
        control(dt_, v);
        yb_ += v[bottom] * dt_;
        xr_ -= v[right] * dt_;
        yt_ -= v[top] * dt_;
        xl_ += v[left] * dt_;
        const std::array<Vec2, 4> cv{Vec2(v[left], v[bottom]), Vec2(-v[right], v[bottom]), Vec2(-v[right], -v[top]),
                                     Vec2(v[left], -v[top])};
        for (std::size_t w = 0; w < 4; ++w) d_.set_wall(w, {corner(w), corner(w + 1), cv[w], cv[(w + 1) % 4]});
        d_.integrate(dt_);
    }

    /// Corner k (mod 4) of the rectangle: (xl, yb), (xr, yb), (xr, yt), (xl, yt); wall w
    /// runs from corner w to corner w + 1.
    [[nodiscard]] Vec2 corner(std::size_t k) const {
        switch (k % 4) {
            case 0: return {xl_, yb_};
            case 1: return {xr_, yb_};
            case 2: return {xr_, yt_};
            default: return {xl_, yt_};
        }
    }
    [[nodiscard]] static Vec2 inward(std::size_t w) {
        switch (w) {
            case bottom: return {0, 1};
            case right: return {-1, 0};
            case top: return {0, -1};
            default: return {1, 0};
        }
    }
    [[nodiscard]] real wall_length(std::size_t w) const { return (d_.wall(w).b - d_.wall(w).a).norm(); }

    [[nodiscard]] dem::WallServo servo(std::size_t w, real max_speed) const {
        return dem::WallServo({w}, {.target_stress = spec_.sigma3,
                                    .direction = inward(w),
                                    .max_speed = max_speed,
                                    .gain_factor = spec_.servo_gain,
                                    .area = 0});
    }

    /// The four smooth walls on the spec's rectangle, with their own law: the series
    /// stiffnesses of a particle and a wall, mu = 0.
    void add_walls() {
        LinearContact::params smooth = contact_params(spec_).wall;
        smooth.mu = 0;
        d_.set_wall_contact_params(smooth);
        const std::size_t law = d_.add_wall_law(smooth);
        xl_ = 0, xr_ = spec_.width, yb_ = 0, yt_ = spec_.height;
        for (std::size_t w = 0; w < 4; ++w) (void)d_.add_wall(corner(w), corner(w + 1), law);
    }

    /// The packing's discs at rest, grouped into clumps as the column's are.
    void add_discs() {
        d_.reserve(packing_.centres.size());
        solid_ = 0;
        (void)dem::add_grouped_discs(d_, packing_.centres, packing_.radii, spec_.pebbles_per_grain, spec_.grain_density);
        for (std::size_t k = 0; k < packing_.centres.size(); ++k)
            solid_ += std::numbers::pi * packing_.radii[k] * packing_.radii[k];
        d_.compute_forces();  // the packing's contacts into the stiffness sums of the first step
    }

    static Grains make_domain(const BiaxialSpec& s) {
        dem::DomainOptions o;
        o.thickness = s.slice_thickness;
        o.gravity = Vec2::Zero();  // a biaxial test: the confinement alone
        o.energy_accounts = false;
        o.safety = 1;  // the step is s.safety x critical_dt(), taken before the pass's contacts change it
        return Grains(contact_params(s).particle, o, dem::LocalDamping{s.local_damping});
    }

    BiaxialSpec spec_;
    Grains d_;
    dem::Packing packing_;
    ConsolidationResult consolidated_;
    std::vector<BiaxialRecord> records_;
    real xl_ = 0, xr_ = 0, yb_ = 0, yt_ = 0;
    real pass_H_ = 0, pass_W_ = 0;
    real H0_ = 0, W0_ = 0, eps_a_ = 0, dt_ = 0, solid_ = 0, t_shear_ = 0;
    std::uint64_t packing_seed_ = 0;
};

}  // namespace dfcouple::scenes

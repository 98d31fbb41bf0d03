#pragma once
// Seeded random polydisperse disc packings in a simple polygon (a box is a polygon of
// four vertices), relaxed with the reference DEM (dem::Domain, the polygon's edges as
// walls):
//
//   pack_by_expansion(spec, porosity)  radius expansion (PFC's method): the centres are
//       placed at random without overlap at a fraction of their final radii, then the
//       radii grow in stages to the values whose total area gives the target porosity
//       n = 1 - sum(pi r^2) / A_polygon, each stage relaxed by a frictionless, locally
//       damped DEM run, the last one until the largest overlap is below
//       `overlap_tolerance` x the smaller radius of the pair.
//   pack_by_deposition(spec)  gravity deposition: the discs start on a jittered
//       lattice inside the polygon (spacing 2.2 r_max), fall under gravity and settle
//       with local damping (alpha = 0.7) and friction until the unbalanced-force ratio
//       sum |F_b| / sum m_b g is below `unbalanced_tolerance`.
//
// Radii are uniform in [rmin, rmax] (or given). The same spec and seed give the same
// packing bit for bit (own integer-to-double conversion of a 64-bit Mersenne twister,
// no std:: distribution whose algorithm is left to the library). Impossible requests
// are input_errors: a porosity below the hexagonal limit 1 - pi/(2 sqrt 3) = 0.0931 or
// not in (0, 1), a porosity that relaxation cannot reach (residual overlap above the
// tolerance: dense random disc packings stop near n = 0.16), a polygon that cannot hold
// the discs, a self-intersecting polygon.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/geometry.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/contact/linear_contact.hpp"
#include "dfcouple/dem/damping.hpp"
#include "dfcouple/dem/domain.hpp"

namespace dfcouple::dem {

/// What to pack and where.
struct PackingSpec {
    std::vector<Vec2> polygon;  ///< simple polygon, either orientation, >= 3 vertices (no repeat of the first)
    std::size_t count = 0;      ///< number of discs (when `radii` is empty)
    real rmin = 0, rmax = 0;    ///< radii uniform in [rmin, rmax] (when `radii` is empty)
    std::vector<real> radii;    ///< given radii (final sizes); overrides count, rmin, rmax
    std::uint64_t seed = 1;
};

/// Relaxation settings (dimensionless; the DEM's material is internal to the packer).
struct PackingOptions {
    real overlap_tolerance = 0.005;    ///< largest accepted overlap / smaller radius of the pair
    real unbalanced_tolerance = 1e-3;  ///< deposition: sum |F_b| / sum m_b g at rest
    real friction = 0.5;               ///< deposition: Coulomb mu between discs and on walls
    int stages = 8;                    ///< expansion: radius growth stages
    long stage_steps = 3000;           ///< expansion: relaxation steps per stage (at most)
    long max_steps = 200000;           ///< the final relaxation / the deposition, at most
};

/// The result: centres and radii (the final ones) and what the relaxation reached.
struct Packing {
    std::vector<Vec2> polygon;
    std::vector<Vec2> centres;
    std::vector<real> radii;
    real porosity = 0;            ///< 1 - sum(pi r^2) / polygon area (overlaps not subtracted)
    real max_overlap_ratio = 0;   ///< largest disc-disc overlap / smaller radius of the pair
    real max_outside_ratio = 0;   ///< largest penetration of a disc into the polygon's edges / its radius
    real unbalanced_ratio = 0;    ///< deposition: sum |F_b| / sum m_b g at the end
    long steps = 0;               ///< DEM steps of the relaxation
};

namespace packing_detail {

/// A double in [0, 1) from 53 random bits: the same on every platform.
inline real uniform01(std::mt19937_64& g) { return static_cast<real>(g() >> 11) * 0x1.0p-53; }

inline real signed_area(const std::vector<Vec2>& p) {
    real a = 0;
    for (std::size_t i = 0; i < p.size(); ++i) a += cross(p[i], p[(i + 1) % p.size()]);
    return 0.5 * a;
}

inline bool segments_cross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
    const real d1 = cross(b - a, c - a), d2 = cross(b - a, d - a), d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
    return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

inline void validate_polygon(const std::vector<Vec2>& p) {
    if (p.size() < 3) fail_input("PackingSpec.polygon vertex count", p.size(), "must be >= 3");
    for (std::size_t i = 0; i < p.size(); ++i) {
        require_finite(fmt::format("PackingSpec.polygon[{}] x", i), p[i].x());
        require_finite(fmt::format("PackingSpec.polygon[{}] y", i), p[i].y());
        if (!((p[(i + 1) % p.size()] - p[i]).norm() > 0))
            fail_input(fmt::format("PackingSpec.polygon edge {} length", i), 0, "must be > 0 (repeated vertex)");
    }
    const std::size_t n = p.size();
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 2; j < n; ++j) {
            if (i == 0 && j == n - 1) continue;  // adjacent through the closing edge
            if (segments_cross(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n]))
                throw input_error(fmt::format(
                    "dfcouple: PackingSpec.polygon is not simple: edge {} crosses edge {}", i, j));
        }
    if (!(std::abs(signed_area(p)) > 0)) fail_input("PackingSpec.polygon area", signed_area(p), "must be non-zero");
}

/// Even-odd rule.
inline bool inside(const std::vector<Vec2>& p, const Vec2& x) {
    bool in = false;
    for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++) {
        if ((p[i].y() > x.y()) != (p[j].y() > x.y())) {
            const real xc = p[j].x() + (x.y() - p[j].y()) * (p[i].x() - p[j].x()) / (p[i].y() - p[j].y());
            if (x.x() < xc) in = !in;
        }
    }
    return in;
}

inline real edge_distance(const std::vector<Vec2>& p, const Vec2& x) {
    real d = std::numeric_limits<real>::infinity();
    for (std::size_t i = 0; i < p.size(); ++i)
        d = std::min(d, (closest_on_segment(p[i], p[(i + 1) % p.size()], x).point - x).norm());
    return d;
}

/// A uniform bucket grid over a box for disc overlap queries.
class Buckets {
public:
    Buckets(const Vec2& lo, const Vec2& hi, real h) : lo_(lo), h_(h) {
        nx_ = static_cast<std::size_t>((hi.x() - lo.x()) / h) + 1;
        ny_ = static_cast<std::size_t>((hi.y() - lo.y()) / h) + 1;
        cells_.resize(nx_ * ny_);
    }
    void insert(const Vec2& x, std::size_t i) { cells_[cell(x)].push_back(i); }
    template <class F>
    void near(const Vec2& x, F&& f) const {
        const auto [cx, cy] = coords(x);
        for (std::size_t yy = cy > 0 ? cy - 1 : 0; yy <= std::min(cy + 1, ny_ - 1); ++yy)
            for (std::size_t xx = cx > 0 ? cx - 1 : 0; xx <= std::min(cx + 1, nx_ - 1); ++xx)
                for (std::size_t i : cells_[yy * nx_ + xx]) f(i);
    }

private:
    [[nodiscard]] std::pair<std::size_t, std::size_t> coords(const Vec2& x) const {
        const real fx = std::max(real(0), (x.x() - lo_.x()) / h_), fy = std::max(real(0), (x.y() - lo_.y()) / h_);
        return {std::min(static_cast<std::size_t>(fx), nx_ - 1), std::min(static_cast<std::size_t>(fy), ny_ - 1)};
    }
    [[nodiscard]] std::size_t cell(const Vec2& x) const {
        const auto [cx, cy] = coords(x);
        return cy * nx_ + cx;
    }
    Vec2 lo_;
    real h_;
    std::size_t nx_ = 1, ny_ = 1;
    std::vector<std::vector<std::size_t>> cells_;
};

inline void bounds(const std::vector<Vec2>& p, Vec2& lo, Vec2& hi) {
    lo = hi = p[0];
    for (const Vec2& v : p) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
    }
}

/// The radii of a spec, validated.
inline std::vector<real> radii_of(const PackingSpec& s, std::mt19937_64& g) {
    std::vector<real> r = s.radii;
    if (r.empty()) {
        if (s.count == 0) fail_input("PackingSpec.count", s.count, "must be > 0 (or give radii)");
        require_positive("PackingSpec.rmin", s.rmin);
        require_positive("PackingSpec.rmax", s.rmax);
        if (s.rmax < s.rmin) fail_input("PackingSpec.rmax", s.rmax, fmt::format("must be >= rmin = {}", s.rmin));
        r.resize(s.count);
        for (real& x : r) x = s.rmin + (s.rmax - s.rmin) * uniform01(g);
    } else {
        for (std::size_t i = 0; i < r.size(); ++i) require_positive(fmt::format("PackingSpec.radii[{}]", i), r[i]);
    }
    return r;
}

/// Largest disc-disc overlap / smaller radius.
inline real max_overlap_ratio(const std::vector<Vec2>& x, const std::vector<real>& r) {
    if (x.empty()) return 0;
    Vec2 lo = x[0], hi = x[0];
    real rmax = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        lo = lo.cwiseMin(x[i]);
        hi = hi.cwiseMax(x[i]);
        rmax = std::max(rmax, r[i]);
    }
    Buckets b(lo, hi, 2 * rmax);
    for (std::size_t i = 0; i < x.size(); ++i) b.insert(x[i], i);
    real worst = 0;
    for (std::size_t i = 0; i < x.size(); ++i)
        b.near(x[i], [&](std::size_t j) {
            if (j <= i) return;
            const real ov = r[i] + r[j] - (x[j] - x[i]).norm();
            if (ov > 0) worst = std::max(worst, ov / std::min(r[i], r[j]));
        });
    return worst;
}

/// Largest penetration of a disc into the polygon's edges (or a centre outside) / radius.
inline real max_outside_ratio(const std::vector<Vec2>& poly, const std::vector<Vec2>& x, const std::vector<real>& r) {
    real worst = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        if (!inside(poly, x[i])) return std::numeric_limits<real>::infinity();
        worst = std::max(worst, (r[i] - edge_distance(poly, x[i])) / r[i]);
    }
    return worst;
}

/// The relaxing DEM: discs of density 1000 with the polygon's edges as walls.
struct Relaxer {
    using D = Domain<LinearContact, LocalDamping>;
    D d;
    real dt;
    Relaxer(const std::vector<Vec2>& poly, const std::vector<Vec2>& x, const std::vector<real>& r,
            const std::vector<Vec2>& v, real kn, real mu, const Vec2& gravity)
        : d(LinearContact::params{kn, 0.5 * kn, mu, 0.3}, make_options(gravity), LocalDamping{0.7}) {
        for (std::size_t i = 0; i < poly.size(); ++i) d.add_wall(poly[i], poly[(i + 1) % poly.size()]);
        real mmin = std::numeric_limits<real>::infinity();
        for (std::size_t i = 0; i < x.size(); ++i) {
            d.add_disc(x[i], r[i], density, v.empty() ? Vec2::Zero() : v[i]);
            mmin = std::min(mmin, d.mass(i));
        }
        dt = 0.2 * std::sqrt(mmin / kn);
    }
    static constexpr real density = 1000;
    static DomainOptions make_options(const Vec2& gravity) {
        DomainOptions o;
        o.gravity = gravity;
        return o;
    }
    /// One step; dt shrinks (and stays smaller) when the Domain's stable-step estimate
    /// of this pass falls below it, so dense stages never trip the Domain's guard.
    void step() {
        d.compute_forces();
        const real limit = d.options().safety * d.critical_dt();
        if (dt > limit) dt = 0.9 * limit;
        d.integrate(dt);
    }
    [[nodiscard]] std::vector<Vec2> positions() const {
        std::vector<Vec2> x(d.body_count());
        for (std::size_t i = 0; i < x.size(); ++i) x[i] = d.position(i);
        return x;
    }
    /// sum |F_b| (the unbalanced forces of the last pass).
    [[nodiscard]] real unbalanced() const {
        real s = 0;
        for (std::size_t i = 0; i < d.body_count(); ++i) s += d.force(i).norm();
        return s;
    }
};

}  // namespace packing_detail

/// Radius expansion to a target porosity in the spec's polygon (see the file comment).
[[nodiscard]] inline Packing pack_by_expansion(const PackingSpec& spec, real porosity, const PackingOptions& opt = {}) {
    using namespace packing_detail;
    validate_polygon(spec.polygon);
    const real n_hex = 1 - std::numbers::pi / (2 * std::sqrt(3.0));
    if (!(porosity > 0 && porosity < 1)) fail_input("pack_by_expansion porosity", porosity, "must lie in (0, 1)");
    if (porosity <= n_hex)
        fail_input("pack_by_expansion porosity", porosity,
                   fmt::format("is impossible for discs: below the hexagonal packing's {:.4f}", n_hex));
    require_positive("PackingOptions.overlap_tolerance", opt.overlap_tolerance);
    if (opt.stages < 1) fail_input("PackingOptions.stages", opt.stages, "must be >= 1");
    std::mt19937_64 g(spec.seed);
    std::vector<real> r = radii_of(spec, g);
    const real area = std::abs(signed_area(spec.polygon));
    real solid = 0;
    for (real x : r) solid += std::numbers::pi * x * x;
    // scale the radii so that their area is (1 - n) A
    const real scale = std::sqrt((1 - porosity) * area / solid);
    real rmax = 0, rmin = std::numeric_limits<real>::infinity();
    for (real& x : r) {
        x *= scale;
        rmax = std::max(rmax, x);
        rmin = std::min(rmin, x);
    }
    // random sequential placement at the start size s0 r (area fraction 1/4 of the final)
    const real s0 = opt.stages > 1 ? 0.5 : 1.0;
    Vec2 lo, hi;
    bounds(spec.polygon, lo, hi);
    Buckets b(lo, hi, 2 * s0 * rmax);
    std::vector<Vec2> x(r.size());
    for (std::size_t i = 0; i < r.size(); ++i) {
        const real ri = s0 * r[i];
        bool placed = false;
        for (int attempt = 0; attempt < 10000 && !placed; ++attempt) {
            const Vec2 c(lo.x() + (hi.x() - lo.x()) * uniform01(g), lo.y() + (hi.y() - lo.y()) * uniform01(g));
            if (!inside(spec.polygon, c) || edge_distance(spec.polygon, c) < ri) continue;
            bool free = true;
            b.near(c, [&](std::size_t j) { free = free && (x[j] - c).norm() >= ri + s0 * r[j]; });
            if (!free) continue;
            x[i] = c;
            b.insert(c, i);
            placed = true;
        }
        if (!placed)
            throw input_error(fmt::format(
                "dfcouple: pack_by_expansion: disc {} of {} (radius {:.4g} at half size) found no free place in the "
                "polygon after 10000 tries: the polygon is too narrow for discs of this size",
                i, r.size(), ri));
    }
    // grow in stages: s_k = s0^(1 - k/K), relaxing frictionless with local damping
    const real kn = 1e6 * rmax;  // overlaps scale with F/kn; the geometry does not depend on it
    Packing out;
    std::vector<real> rs(r.size());
    for (int k = 1; k <= opt.stages; ++k) {
        const real s = std::pow(s0, 1 - static_cast<real>(k) / opt.stages);
        for (std::size_t i = 0; i < r.size(); ++i) rs[i] = s * r[i];
        Relaxer rel(spec.polygon, x, rs, {}, kn, 0, Vec2::Zero());
        const bool last = k == opt.stages;
        const long limit = last ? opt.max_steps : opt.stage_steps;
        long steps = 0;
        for (; steps < limit; ++steps) {
            rel.step();
            if ((steps + 1) % 200 == 0) {
                x = rel.positions();
                if (max_overlap_ratio(x, rs) <= (last ? 0.5 : 1.0) * opt.overlap_tolerance &&
                    rel.d.kinetic_energy() < 1e-8 * kn * rmin * rmin * static_cast<real>(r.size()))
                    break;
            }
        }
        out.steps += steps;
        x = rel.positions();
    }
    out.polygon = spec.polygon;
    out.centres = x;
    out.radii = r;
    real solid_final = 0;
    for (real v : r) solid_final += std::numbers::pi * v * v;
    out.porosity = 1 - solid_final / area;
    out.max_overlap_ratio = max_overlap_ratio(x, r);
    out.max_outside_ratio = max_outside_ratio(spec.polygon, x, r);
    if (out.max_overlap_ratio > opt.overlap_tolerance || out.max_outside_ratio > opt.overlap_tolerance)
        throw input_error(fmt::format(
            "dfcouple: pack_by_expansion: porosity {} is not reachable with these discs: after {} relaxation steps "
            "the largest overlap is {:.3g} of a radius between discs and {:.3g} on the polygon's edges (tolerance "
            "{:.3g}); random disc packings jam near porosity 0.16 (equal discs: hexagonal 0.0931 at best)",
            porosity, out.steps, out.max_overlap_ratio, out.max_outside_ratio, opt.overlap_tolerance));
    return out;
}

/// Gravity deposition into the spec's polygon (see the file comment); gravity -y.
[[nodiscard]] inline Packing pack_by_deposition(const PackingSpec& spec, const PackingOptions& opt = {}) {
    using namespace packing_detail;
    validate_polygon(spec.polygon);
    require_non_negative("PackingOptions.friction", opt.friction);
    require_positive("PackingOptions.unbalanced_tolerance", opt.unbalanced_tolerance);
    std::mt19937_64 g(spec.seed);
    const std::vector<real> r = radii_of(spec, g);
    real rmax = 0;
    for (real x : r) rmax = std::max(rmax, x);
    // lattice sites inside the polygon with a clearance, bottom row first
    Vec2 lo, hi;
    bounds(spec.polygon, lo, hi);
    const real h = 2.2 * rmax;
    std::vector<Vec2> sites;
    for (real y = lo.y() + 1.1 * rmax; y < hi.y() && sites.size() < r.size(); y += h)
        for (real xx = lo.x() + 1.1 * rmax; xx < hi.x() && sites.size() < r.size(); xx += h)
            if (inside(spec.polygon, Vec2(xx, y)) && edge_distance(spec.polygon, Vec2(xx, y)) > 1.1 * rmax)
                sites.emplace_back(xx, y);
    if (sites.size() < r.size())
        throw input_error(fmt::format(
            "dfcouple: pack_by_deposition: the polygon holds {} starting sites at spacing 2.2 r_max = {:.4g}, fewer "
            "than the {} discs: make it taller (the discs start apart and fall)",
            sites.size(), h, r.size()));
    std::vector<Vec2> x(r.size());
    for (std::size_t i = 0; i < r.size(); ++i)
        x[i] = sites[i] + 0.05 * rmax * Vec2(2 * uniform01(g) - 1, 2 * uniform01(g) - 1);
    // stiffness: the weight of the full column on one disc, rho g H 2r, makes an overlap
    // of about 2e-3 r
    const real gmag = 9.81, column = hi.y() - lo.y();
    const real kn = 1000 * Relaxer::density * gmag * column;
    Relaxer rel(spec.polygon, x, r, {}, kn, opt.friction, Vec2(0, -gmag));
    real weight = 0;
    for (std::size_t i = 0; i < r.size(); ++i) weight += rel.d.mass(i) * gmag;
    const long fall = static_cast<long>(std::sqrt(2 * column / gmag) / rel.dt);
    Packing out;
    long steps = 0;
    for (; steps < opt.max_steps; ++steps) {
        rel.step();
        if (steps > fall && (steps + 1) % 200 == 0) {
            rel.d.compute_forces();
            out.unbalanced_ratio = rel.unbalanced() / weight;
            if (out.unbalanced_ratio < opt.unbalanced_tolerance) break;
        }
    }
    rel.d.compute_forces();
    out.unbalanced_ratio = rel.unbalanced() / weight;
    out.steps = steps;
    out.polygon = spec.polygon;
    out.centres = rel.positions();
    out.radii = r;
    real solid = 0;
    for (real v : r) solid += std::numbers::pi * v * v;
    out.porosity = 1 - solid / std::abs(signed_area(spec.polygon));
    out.max_overlap_ratio = max_overlap_ratio(out.centres, r);
    out.max_outside_ratio = max_outside_ratio(spec.polygon, out.centres, r);
    if (out.unbalanced_ratio >= opt.unbalanced_tolerance)
        throw instability_error(fmt::format(
            "dfcouple: pack_by_deposition: the deposit did not settle within {} steps (unbalanced-force ratio {:.3g}, "
            "tolerance {:.3g}); raise PackingOptions.max_steps",
            steps, out.unbalanced_ratio, opt.unbalanced_tolerance));
    return out;
}

/// Adds a packing's discs (at rest) to a domain with the given density.
template <class DomainT>
void add_packing(DomainT& d, const Packing& p, real density) {
    for (std::size_t i = 0; i < p.centres.size(); ++i) d.add_disc(p.centres[i], p.radii[i], density);
}

}  // namespace dfcouple::dem

#pragma once
// fdm::Domain: the explicit Lagrangian finite-difference continuum (FLAC's scheme) over
// convex quadrilateral zones; a dfcouple::ContinuumDomain.
//
//   using Soil = fdm::Domain<fdm::Elastic, fdm::PlaneStrain, fdm::LocalDamping>;
//   Soil soil(fdm::rectangle_grid(xs, ys), {.E = 4e6, .nu = 0.4}, 1529.0);
//   soil.fix("bottom", fdm::Fix::xy);
//   soil.fix("left", fdm::Fix::x);
//   soil.add_pressure("top", 10e3);
//   auto r = soil.solve(1e-5, 100000);              // to an unbalanced-force ratio
//
// Each quad is two overlays of two constant-strain triangles (A: abc + acd, B: abd +
// bcd). A step (docs/fdm.md has the equations):
//   1. per triangle, the strain increment from the nodal velocities (Gauss theorem on
//      the triangle; hoop rate v_r / r in axisymmetry), mixed by the Discretization
//      policy (volumetric part averaged over each overlay);
//   2. the stress update by the Constitutive policy (one stress and state per triangle),
//      after the Jaumann rotation in large strain;
//   3. corner forces from the triangle stresses, each overlay weighted 1/2, stored per
//      zone;
//   4. per node: the sum of its zones' corner forces (gathered in ascending zone order,
//      so the result does not depend on the thread count) + external loads, gravity,
//      coupling force; damping (Damping policy); v += dt F / m (lumped mass, or the
//      scaled mass of a static run); fixed and prescribed components; u += dt v.
// Small strain (default): the geometry is the initial one (node_position reports
// x0 + u). Large strain (set_large_strain): the geometry moves with the nodes. So
// after step n the stresses belong to the displacement before the step's position
// update (the usual staggering of the explicit scheme).
//
// Runtime features (docs/fdm-runtime.md): mass scaling for static solutions
// (enable_mass_scaling), large strain, OpenMP over zones and nodes (when compiled
// with OpenMP; bit-identical results for every thread count), save()/restore().
//
// The zone geometry (triangle gradients) is recomputed from the node coordinates in
// every step rather than stored: it costs a few flops per triangle but saves the
// memory traffic of 36 stored reals per zone, and it is the same code for small and
// large strain.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/concepts.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/fdm/boundary.hpp"
#include "dfcouple/fdm/damping.hpp"
#include "dfcouple/fdm/discretization.hpp"
#include "dfcouple/fdm/elastic.hpp"
#include "dfcouple/fdm/geometry.hpp"
#include "dfcouple/fdm/mesh.hpp"

#ifdef _OPENMP
#include <omp.h>
#define DFCOUPLE_FDM_OMP(x) _Pragma(#x)
#else
#define DFCOUPLE_FDM_OMP(x)
#endif

namespace dfcouple::fdm {

/// What solve() did: the steps it took, the unbalanced-force ratio it reached, and
/// whether that is at or below the target.
struct SolveResult {
    std::size_t steps = 0;
    real ratio = 0;
    bool converged = false;
};

/// The material constants the zone loop hands to Constitutive::update: the params
/// themselves, or, when the policy has a `prepare(params)` hook (fdm::Elastic does), the
/// constants it derives from them once per step (so that no triangle recomputes them).
template <class C>
struct prepared_material {
    using type = typename C::params;
    [[nodiscard]] static const type& get(const typename C::params& p) noexcept { return p; }
};
template <class C>
    requires requires(const typename C::params& p) { C::prepare(p); }
struct prepared_material<C> {
    using type = decltype(C::prepare(std::declval<const typename C::params&>()));
    [[nodiscard]] static type get(const typename C::params& p) noexcept { return C::prepare(p); }
};

template <class Constitutive = Elastic, class Geometry = PlaneStrain, class Damping = LocalDamping,
          class Discretization = Mixed>
    requires ConstitutiveModel<Constitutive> && GeometryPolicy<Geometry> && DampingPolicy<Damping> &&
             DiscretizationPolicy<Discretization, Geometry>
class Domain {
public:
    using constitutive_type = Constitutive;
    using geometry_type = Geometry;
    using damping_type = Damping;
    using discretization_type = Discretization;
    using params = typename Constitutive::params;
    using state = typename Constitutive::state;

    /// The triangles of a zone by corner (a, b, c, d) = (0, 1, 2, 3): overlay A, then B.
    static constexpr std::array<std::array<int, 3>, 4> triangles{{{0, 1, 2}, {0, 2, 3}, {0, 1, 3}, {1, 2, 3}}};

    /// The time-step rule (docs/fdm.md): critical_dt = dt_constant * min over zones of
    /// A / (c_p d_max) (zone area over its longer diagonal; 0.566 h / c_p for a square of
    /// side h). The constant is pinned by the measured instability threshold, 1.26 to
    /// 1.98 times the estimate (tests/test_fdm.cpp, "[stability]").
    static constexpr real dt_constant = 0.8;

    /// Zones at or above which a step runs its loops on OpenMP threads (below it the
    /// fork costs more than it saves; the results are the same either way).
    static constexpr std::size_t parallel_zones = 2048;

    /// mesh: checked (Mesh::validate); material: checked (Constitutive::validate);
    /// density rho (kg/m^3) > 0.
    Domain(Mesh mesh, const params& material, real density, Damping damping = Damping{})
        : mesh_(std::move(mesh)), mat_(material), rho_(density), damping_(damping) {
        mesh_.validate();
        Constitutive::validate(mat_);
        require_positive("fdm::Domain density", rho_);
        damping_.validate();
        const std::size_t nn = mesh_.node_count(), nz = mesh_.zone_count();
        if (nz > (std::size_t{1} << 28))
            fail_input("fdm mesh zone count", nz, "must be <= 2^28 (corner indices are 32-bit)");
        if (nn > (std::size_t{1} << 31))
            fail_input("fdm mesh node count", nn, "must be <= 2^31 (node indices are 32-bit in the zone loop)");
        for (std::size_t i = 0; i < nn; ++i) Geometry::check_node(i, mesh_.node(i));
        x0_ = mesh_.nodes();
        for (NodeField* f : {&u_, &v_, &vp_, &fext_, &fc_}) f->assign(nn);
        gx_.resize(nn);
        gy_.resize(nn);
        for (std::size_t i = 0; i < nn; ++i) {
            gx_[i] = x0_[i].x();
            gy_[i] = x0_[i].y();
        }
        fixed_.assign(nn, 0);
        stress_.assign(4 * nz, SymTensor{});
        state_.assign(4 * nz, state{});
        cf_.assign(8 * nz, 0.0);
        cp_ = std::sqrt(Constitutive::wave_modulus(mat_) / rho_);
        require_positive("fdm::Domain p-wave speed sqrt(wave_modulus / density)", cp_);
        velocity_limit_ = cp_;
        real scale = 0;
        for (std::size_t z = 0; z < nz; ++z) {
            const Quad& q = mesh_.zone(z);
            for (int k = 0; k < 4; ++k) scale = std::max(scale, (x0_[q[(k + 1) % 4]] - x0_[q[k]]).norm());
            scale = std::max({scale, (x0_[q[2]] - x0_[q[0]]).norm(), (x0_[q[3]] - x0_[q[1]]).norm()});
        }
        mass_ = lumped_masses([this](std::size_t) { return rho_; });
        for (std::size_t i = 0; i < nn; ++i)
            if (!(mass_[i] > 0))
                fail_input(fmt::format("fdm node {} mass", i), mass_[i],
                           "must be > 0: the node belongs to no zone (remove it or attach it to a zone)");
        real min_ratio = std::numeric_limits<real>::infinity();
        for (std::size_t z = 0; z < nz; ++z) min_ratio = std::min(min_ratio, zone_area_over_diagonal(z));
        physical_critical_dt_ = critical_dt_ = dt_constant * min_ratio / cp_;
        set_inverse_masses(mass_);
        axis_tol_ = 1e-12 * scale;
        if constexpr (Geometry::axisymmetric)  // u_r = 0 on the axis
            for (std::size_t i = 0; i < nn; ++i)
                if (on_axis(i)) fixed_[i] |= 1U;
        build_boundary_edges();
        build_corner_lists();
    }

    // --- boundary conditions and loads -------------------------------------------
    /// Fixes the given velocity components (to zero) on a node group.
    void fix(std::string_view group, Fix f) { prescribe_velocity(group, Vec2::Zero(), f); }
    void fix_node(std::size_t i, Fix f) { prescribe_node_velocity(i, Vec2::Zero(), f); }

    /// Prescribes the given velocity components on a node group (the others stay free).
    void prescribe_velocity(std::string_view group, const Vec2& v, Fix f) {
        for (const std::size_t i : mesh_.node_group(group)) prescribe_node_velocity(i, v, f);
    }
    void prescribe_node_velocity(std::size_t i, const Vec2& v, Fix f) {
        require_index("fdm node", i, node_count());
        require_finite("fdm prescribed velocity x", v.x());
        require_finite("fdm prescribed velocity y", v.y());
        for (int c = 0; c < 2; ++c)
            if ((static_cast<unsigned>(f) >> c) & 1U) {
                fixed_[i] |= static_cast<unsigned char>(1U << c);
                vp_.c(c)[i] = v[c];
                v_.c(c)[i] = v[c];
            }
    }
    /// Frees the given components of a node group again (except u_r on the axis).
    void release(std::string_view group, Fix f) {
        for (const std::size_t i : mesh_.node_group(group)) {
            fixed_[i] &= static_cast<unsigned char>(~static_cast<unsigned>(f));
            if (Geometry::axisymmetric && on_axis(i)) fixed_[i] |= 1U;
        }
    }

    /// Adds a uniform normal pressure p (Pa, > 0 pushes into the body) on a group of
    /// boundary edges; its nodal forces are computed once (small strain).
    void add_pressure(std::string_view edge_group, real p) {
        require_finite("fdm pressure", p);
        for (const Edge& e : mesh_.edge_group(edge_group)) {
            const Vec2 n = outward_normal(edge_group, e);
            add_edge_traction(e, -p * n);
        }
    }
    /// Adds a uniform traction vector t (Pa) on a group of boundary edges.
    void add_traction(std::string_view edge_group, const Vec2& t) {
        require_finite("fdm traction x", t.x());
        require_finite("fdm traction y", t.y());
        for (const Edge& e : mesh_.edge_group(edge_group)) {
            (void)outward_normal(edge_group, e);  // must be a boundary edge
            add_edge_traction(e, t);
        }
    }
    /// Adds a constant force (N, or N/rad) to node i.
    void add_node_force(std::size_t i, const Vec2& f) {
        require_index("fdm node", i, node_count());
        fext_.add(i, f);
    }
    /// Removes all edge and node loads (not gravity, not coupling forces).
    void clear_loads() { fext_.assign(node_count()); }

    /// Gravitational acceleration (m/s^2), e.g. (0, -9.81).
    void set_gravity(const Vec2& g) {
        require_finite("fdm gravity x", g.x());
        require_finite("fdm gravity y", g.y());
        g_ = g;
    }

    /// Sets every zone's stress (all four triangles) to f(zone centroid), e.g.
    /// fdm::geostatic_stress(rho g, surface, K0).
    template <class F>
    void initialize_stress(F&& f) {
        for (std::size_t z = 0; z < zone_count(); ++z) {
            const SymTensor s = f(zone_centroid(z));
            for (const real c : {s.xx, s.yy, s.zz, s.xy})
                require_finite(fmt::format("fdm initial stress of zone {}", z), c);
            for (int t = 0; t < 4; ++t) stress_[4 * z + t] = s;
        }
    }

    /// Runaway limit on nodal speed (m/s; default the p-wave speed): step() throws an
    /// instability_error naming the node when a speed exceeds it or is not finite.
    void set_velocity_limit(real v) {
        require_positive("fdm velocity limit", v);
        velocity_limit_ = v;
    }
    /// true: step() accepts any dt > 0 (for stability studies); false (default): a dt
    /// above critical_dt() is an input_error.
    void allow_unstable_steps(bool allow) noexcept { allow_unstable_ = allow; }

    // --- mass scaling (static solutions of the continuum alone) ------------------
    /// Replaces the inertial nodal masses by scaled ones so that steps of `dt` (s, default
    /// 1) are stable, FLAC's mass scaling for static solutions. Each node gets
    ///   m_i = (dt^2 / 4) * sum over its triangles of (1/2) M V_t s_k S_t,
    ///   s_k = |b_x^k| + |b_y^k| (+ 1 / sum_x, the hoop gradient, in axisymmetry), S_t = sum_k s_k,
    /// (M = Constitutive::wave_modulus, V_t the triangle volume, b^k the shape-function
    /// gradients of its corner k, 1/2 the overlay weight): an upper bound on the row sums
    /// of the constant-strain stiffness, so by Gershgorin's theorem the highest frequency
    /// satisfies omega dt <= 2 (the mixed discretization is softer, so it holds there too),
    /// on any mesh, whatever the zone shapes; times 1 + alpha with local damping (which can
    /// amplify a force by that much). Then critical_dt() == dt. On a graded mesh,
    /// where the smallest zone limits the physical step, a static solution takes far fewer
    /// steps; the static answer does not depend on the masses. Gravity and node_mass()
    /// keep the physical mass; time and velocities become pseudo-quantities (a prescribed
    /// velocity v moves a node by v dt per step), and the runaway limit
    /// (set_velocity_limit) is then a limit on that pseudo-velocity. A coupled run must
    /// keep it off: it needs one physical time step, so set_coupling_force() is a
    /// state_error while mass scaling is on, and so is enabling it with a coupling force.
    void enable_mass_scaling(real dt = 1.0) {
        require_positive("fdm::Domain::enable_mass_scaling dt", dt);
        for (std::size_t i = 0; i < node_count(); ++i)
            if (fc_.x[i] != 0 || fc_.y[i] != 0)
                throw state_error(fmt::format(
                    "dfcouple: fdm::Domain::enable_mass_scaling: node {} carries a coupling force; a coupled run "
                    "needs the physical masses and time step (mass scaling is for the continuum alone)",
                    i));
        const real M = Constitutive::wave_modulus(mat_);
        std::vector<real> m(node_count(), 0.0);
        for (std::size_t z = 0; z < zone_count(); ++z) {
            const Quad& q = mesh_.zone(z);
            for (int t = 0; t < 4; ++t) {
                const Vec2* p[3] = {&x0_[q[tri_nodes[t][0]]], &x0_[q[tri_nodes[t][1]]], &x0_[q[tri_nodes[t][2]]]};
                const real a2 = cross(*p[1] - *p[0], *p[2] - *p[0]);
                const real sum_x = p[0]->x() + p[1]->x() + p[2]->x();
                const real vol = 0.5 * a2 * Geometry::weight(sum_x);
                real sk[3], S = 0;
                for (int k = 0; k < 3; ++k) {
                    const Vec2& pj = *p[(k + 1) % 3];
                    const Vec2& pl = *p[(k + 2) % 3];
                    sk[k] = (std::abs(pj.y() - pl.y()) + std::abs(pl.x() - pj.x())) / a2;
                    if constexpr (Geometry::axisymmetric) sk[k] += 1 / sum_x;
                    S += sk[k];
                }
                for (int k = 0; k < 3; ++k) m[q[tri_nodes[t][k]]] += 0.5 * M * vol * sk[k] * S;
            }
        }
        // local damping scales a force by up to 1 + alpha (when it opposes the velocity),
        // which raises the effective stiffness by as much (measured: without this margin
        // a graded mesh runs away at dt)
        real amplification = 1;
        if constexpr (requires { real(damping_.alpha); }) amplification += damping_.alpha;
        for (real& mi : m) mi *= 0.25 * dt * dt * amplification;
        set_inverse_masses(m);
        mass_scaling_dt_ = dt;
        critical_dt_ = dt;
    }
    /// Back to the physical masses and critical_dt(); the free velocity components are
    /// zeroed (they were pseudo-velocities).
    void disable_mass_scaling() {
        if (mass_scaling_dt_ == 0) return;
        set_inverse_masses(mass_);
        mass_scaling_dt_ = 0;
        critical_dt_ = physical_critical_dt_;
        for (std::size_t i = 0; i < node_count(); ++i) set_node_velocity(i, Vec2::Zero());
    }
    [[nodiscard]] bool mass_scaled() const noexcept { return mass_scaling_dt_ > 0; }
    /// The mass that accelerates node i (v += dt F / m): the scaled mass with mass
    /// scaling, else node_mass(i).
    [[nodiscard]] real node_inertial_mass(std::size_t i) const { return 1 / inv_mass_[i]; }

    // --- large strain ------------------------------------------------------------
    /// Large strain (off by default): the zone geometry follows the nodes (x += dt v each
    /// step, gradients from the current positions) and the triangle stresses rotate with
    /// the material spin (Jaumann, integrated as an exactly orthogonal rotation by
    /// atan(w dt), the angle by which the explicit position update turns a rigid body, so
    /// the invariants are kept to round-off). A triangle whose area reaches zero stops the
    /// run with an instability_error naming the zone. Edge loads keep the nodal forces
    /// computed when they were added (not follower loads); critical_dt() stays that of
    /// the initial geometry. Choose the mode before the first step (state_error after).
    void set_large_strain(bool on) {
        if (on == large_strain_) return;
        if (steps_ > 0)
            throw state_error(fmt::format(
                "dfcouple: fdm::Domain::set_large_strain({}) after {} steps: choose the strain mode before the "
                "first step",
                on, steps_));
        large_strain_ = on;
    }
    [[nodiscard]] bool large_strain() const noexcept { return large_strain_; }

    // --- ContinuumDomain -------------------------------------------------------
    [[nodiscard]] std::size_t node_count() const noexcept { return x0_.size(); }
    /// Current position x0 + u (m).
    [[nodiscard]] Vec2 node_position(std::size_t i) const { return x0_[i] + u_[i]; }
    /// Half-step (leapfrog) velocity of the last step (m/s).
    [[nodiscard]] Vec2 node_velocity(std::size_t i) const { return v_[i]; }
    /// Lumped physical mass (kg per unit thickness, or per radian when axisymmetric).
    [[nodiscard]] real node_mass(std::size_t i) const { return mass_[i]; }
    /// Replaces node i's coupling force for the following steps (N, or N/rad). A non-zero
    /// force while mass scaling is on is a state_error (a coupled run needs real masses).
    void set_coupling_force(std::size_t i, const Vec2& f) {
        require_index("fdm coupling force node", i, node_count());
        if (mass_scaled() && (f.x() != 0 || f.y() != 0))
            throw state_error(fmt::format(
                "dfcouple: fdm::Domain::set_coupling_force(node {}): mass scaling is on; a coupled run needs the "
                "physical masses and time step (call disable_mass_scaling() first)",
                i));
        fc_.x[i] = f.x();
        fc_.y[i] = f.y();
    }
    /// Conservative estimate of the stability limit (s): see dt_constant (with mass
    /// scaling: the scaling dt).
    [[nodiscard]] real critical_dt() const noexcept { return critical_dt_; }

    /// One explicit step of dt (s). dt above critical_dt() is refused (input_error
    /// naming dt) unless allow_unstable_steps(true); a runaway or non-finite nodal
    /// velocity throws instability_error naming the node; in large strain an inverted
    /// zone throws instability_error naming the zone.
    void step(real dt) {
        if (!(std::isfinite(dt) && dt > 0)) fail_input("fdm::Domain::step dt", dt, "must be finite and > 0");
        if (!allow_unstable_ && dt > critical_dt_ * (1 + 1e-12))
            fail_input("fdm::Domain::step dt", dt,
                       fmt::format("exceeds the critical time step {} s (zone geometry and p-wave speed {} m/s{}); "
                                   "use a smaller dt, or allow_unstable_steps(true) to bypass the check",
                                   critical_dt_, cp_, mass_scaled() ? ", mass scaled" : ""));
        if (large_strain_)
            step_impl<true>(dt);
        else
            step_impl<false>(dt);
    }

    /// Steps with dt = safety * critical_dt() until the unbalanced-force ratio is at or
    /// below `ratio` (checked after every step) or max_steps have been taken.
    [[nodiscard]] SolveResult solve(real ratio, std::size_t max_steps, real safety = 0.9) {
        require_positive("fdm::Domain::solve ratio", ratio);
        require_in_range("fdm::Domain::solve safety", safety, 1e-6, 1.0);
        SolveResult r;
        const real dt = safety * critical_dt_;
        while (r.steps < max_steps) {
            step(dt);
            ++r.steps;
            if (ratio_ <= ratio) break;
        }
        r.ratio = ratio_;
        r.converged = ratio_ <= ratio;
        return r;
    }

    // --- state -------------------------------------------------------------------
    /// Writes the whole evolving state (displacements, velocities, geometry, stresses,
    /// constitutive states, corner forces, loads, fixities, masses, material, clock and
    /// modes) to a binary file; io_error naming the path on failure.
    void save(const std::filesystem::path& path) const {
        static_assert(std::is_trivially_copyable_v<state> && std::is_trivially_copyable_v<params> &&
                          std::is_trivially_copyable_v<Damping>,
                      "fdm::Domain::save needs trivially copyable params, state and damping");
        std::ofstream f(path, std::ios::binary | std::ios::trunc);
        if (!f) throw io_error(fmt::format("dfcouple: fdm::Domain::save: cannot open '{}' for writing", path.string()));
        Writer w{f};
        w.header(signature());
        w.pod(node_count());
        w.pod(zone_count());
        w.vec(x0_);
        w.zones(mesh_.zones());
        w.pod(mat_);
        w.pod(rho_);
        w.pod(damping_);
        for (const NodeField* nf : {&u_, &v_, &vp_, &fext_, &fc_}) {
            w.vec(nf->x);
            w.vec(nf->y);
        }
        w.vec(gx_);
        w.vec(gy_);
        w.vec(mass_);
        w.vec(inv_mass_);
        w.vec(fixed_);
        w.vec(stress_);
        w.vec(state_);
        w.vec(cf_);
        w.pod(g_);
        for (const real r : {cp_, critical_dt_, physical_critical_dt_, velocity_limit_, ratio_, max_unbalanced_,
                             time_, mass_scaling_dt_})
            w.pod(r);
        w.pod(steps_);
        w.pod(static_cast<std::uint8_t>(allow_unstable_));
        w.pod(static_cast<std::uint8_t>(large_strain_));
        f.flush();
        if (!f) throw io_error(fmt::format("dfcouple: fdm::Domain::save: writing '{}' failed", path.string()));
    }

    /// Reads a state written by save() into this domain, which must be of the same type
    /// and built on the same mesh (state_error otherwise); the material, damping and all
    /// the evolving state come from the file, so the run continues bit-identically.
    /// io_error naming the path when the file cannot be read or is truncated. The
    /// domain is unchanged when it throws.
    void restore(const std::filesystem::path& path) {
        std::ifstream f(path, std::ios::binary);
        if (!f) throw io_error(fmt::format("dfcouple: fdm::Domain::restore: cannot open '{}'", path.string()));
        Reader r{f, path};
        r.header(signature());
        const auto nn = r.template pod<std::size_t>();
        const auto nz = r.template pod<std::size_t>();
        if (nn != node_count() || nz != zone_count())
            throw state_error(fmt::format("dfcouple: fdm::Domain::restore '{}': the file holds {} nodes and {} zones, "
                                          "this domain has {} and {} (restore onto the same mesh)",
                                          path.string(), nn, nz, node_count(), zone_count()));
        if (r.template vec<Vec2>(nn) != x0_ || r.zones(nz) != mesh_.zones())
            throw state_error(fmt::format("dfcouple: fdm::Domain::restore '{}': the node positions or zones differ "
                                          "from this domain's mesh (restore onto the same mesh)",
                                          path.string()));
        Domain d = *this;  // read into a copy: *this stays as it was if the file is bad
        d.mat_ = r.template pod<params>();
        d.rho_ = r.template pod<real>();
        d.damping_ = r.template pod<Damping>();
        for (NodeField* nf : {&d.u_, &d.v_, &d.vp_, &d.fext_, &d.fc_}) {
            nf->x = r.template vec<real>(nn);
            nf->y = r.template vec<real>(nn);
        }
        d.gx_ = r.template vec<real>(nn);
        d.gy_ = r.template vec<real>(nn);
        d.mass_ = r.template vec<real>(nn);
        d.inv_mass_ = r.template vec<real>(nn);
        d.fixed_ = r.template vec<unsigned char>(nn);
        d.stress_ = r.template vec<SymTensor>(4 * nz);
        d.state_ = r.template vec<state>(4 * nz);
        d.cf_ = r.template vec<real>(8 * nz);
        d.g_ = r.template pod<Vec2>();
        for (real* x : {&d.cp_, &d.critical_dt_, &d.physical_critical_dt_, &d.velocity_limit_, &d.ratio_,
                        &d.max_unbalanced_, &d.time_, &d.mass_scaling_dt_})
            *x = r.template pod<real>();
        d.steps_ = r.template pod<std::size_t>();
        d.allow_unstable_ = r.template pod<std::uint8_t>() != 0;
        d.large_strain_ = r.template pod<std::uint8_t>() != 0;
        r.end();
        *this = std::move(d);
    }

    // --- results and diagnostics -------------------------------------------------
    /// The unbalanced-force ratio of the last step (docs/fdm.md): the largest
    /// unbalanced force over the free components of all nodes, divided by the mean over
    /// all nodes of the applied force magnitude (the norm of the per-component sums of
    /// |f| over every force acting on the node: zone corners, loads, gravity, coupling).
    /// 0 when nothing acts at all.
    [[nodiscard]] real unbalanced_ratio() const noexcept { return ratio_; }
    /// The largest unbalanced force of the last step (N, or N/rad).
    [[nodiscard]] real max_unbalanced_force() const noexcept { return max_unbalanced_; }
    /// Total force on node i in the last step, fixed components included (at a support
    /// it is minus the reaction): zones + loads + gravity + coupling (before damping).
    [[nodiscard]] Vec2 node_force(std::size_t i) const {
        real fx = 0, fy = 0, ax = 0, ay = 0;
        gather(i, fx, fy, ax, ay);
        return Vec2(fx, fy) + fext_[i] + fc_[i] + mass_[i] * g_;
    }
    /// The applied force magnitude of node i in the last step (see unbalanced_ratio).
    [[nodiscard]] real node_applied_force(std::size_t i) const { return applied(i).norm(); }
    /// Sum of the support reactions over the fixed components of a node group.
    [[nodiscard]] Vec2 reaction(std::string_view group) const {
        Vec2 r = Vec2::Zero();
        for (const std::size_t i : mesh_.node_group(group)) {
            const Vec2 f = node_force(i);
            for (int c = 0; c < 2; ++c)
                if ((fixed_[i] >> c) & 1U) r[c] -= f[c];
        }
        return r;
    }
    [[nodiscard]] Vec2 node_displacement(std::size_t i) const { return u_[i]; }
    [[nodiscard]] Vec2 node_reference_position(std::size_t i) const { return x0_[i]; }
    [[nodiscard]] bool is_fixed(std::size_t i, int component) const { return ((fixed_[i] >> component) & 1U) != 0; }
    [[nodiscard]] std::size_t zone_count() const noexcept { return mesh_.zone_count(); }
    /// Zone stress: the mean of its two overlays, each the weighted mean of its triangles
    /// (weights: the triangle volumes in the current geometry).
    [[nodiscard]] SymTensor zone_stress(std::size_t z) const {
        SymTensor s;
        for (int o = 0; o < 2; ++o) {
            const std::size_t t0 = 4 * z + 2 * o, t1 = t0 + 1;
            const real v0 = triangle_volume(z, 2 * o), v1 = triangle_volume(z, 2 * o + 1);
            const real w0 = v0 / (v0 + v1), w1 = 1 - w0;
            s.xx += 0.5 * (w0 * stress_[t0].xx + w1 * stress_[t1].xx);
            s.yy += 0.5 * (w0 * stress_[t0].yy + w1 * stress_[t1].yy);
            s.zz += 0.5 * (w0 * stress_[t0].zz + w1 * stress_[t1].zz);
            s.xy += 0.5 * (w0 * stress_[t0].xy + w1 * stress_[t1].xy);
        }
        return s;
    }
    /// Stress of sub-zone triangle t (0..3: abc, acd, abd, bcd) of zone z.
    [[nodiscard]] const SymTensor& triangle_stress(std::size_t z, int t) const { return stress_[4 * z + t]; }
    [[nodiscard]] const state& triangle_state(std::size_t z, int t) const { return state_[4 * z + t]; }
    /// Area centroid of zone z in the reference geometry.
    [[nodiscard]] Vec2 zone_centroid(std::size_t z) const {
        Vec2 c = Vec2::Zero();
        real a = 0;
        const Quad& q = mesh_.zone(z);
        for (int t = 0; t < 2; ++t) {  // overlay A tiles the zone
            const Vec2& p0 = x0_[q[triangles[t][0]]];
            const Vec2& p1 = x0_[q[triangles[t][1]]];
            const Vec2& p2 = x0_[q[triangles[t][2]]];
            const real at = 0.5 * cross(p1 - p0, p2 - p0);
            c += at * (p0 + p1 + p2) / 3;
            a += at;
        }
        return c / a;
    }
    [[nodiscard]] const Mesh& mesh() const noexcept { return mesh_; }
    [[nodiscard]] const params& material() const noexcept { return mat_; }
    [[nodiscard]] real density() const noexcept { return rho_; }
    [[nodiscard]] real p_wave_speed() const noexcept { return cp_; }
    [[nodiscard]] std::size_t steps_taken() const noexcept { return steps_; }
    [[nodiscard]] real time() const noexcept { return time_; }
    /// Kinetic energy with the half-step velocities and the physical masses (J, or
    /// J/rad; with mass scaling a pseudo-quantity).
    [[nodiscard]] real kinetic_energy() const {
        real e = 0;
        for (std::size_t i = 0; i < node_count(); ++i) e += 0.5 * mass_[i] * (v_.x[i] * v_.x[i] + v_.y[i] * v_.y[i]);
        return e;
    }
    /// Sets node i's velocity (e.g. an initial condition); prescribed components keep
    /// their prescribed value.
    void set_node_velocity(std::size_t i, const Vec2& v) {
        require_index("fdm node", i, node_count());
        for (int c = 0; c < 2; ++c) v_.c(c)[i] = ((fixed_[i] >> c) & 1U) ? vp_.c(c)[i] : v[c];
    }
    /// The thread count a step uses (1 without OpenMP or below parallel_zones zones).
    [[nodiscard]] int threads() const noexcept {
#ifdef _OPENMP
        return zone_count() >= parallel_zones ? omp_get_max_threads() : 1;
#else
        return 1;
#endif
    }

private:
    static constexpr int tri_nodes[4][3] = {{0, 1, 2}, {0, 2, 3}, {0, 1, 3}, {1, 2, 3}};  // = triangles
    static constexpr std::size_t sum_block = 1024;  // nodes per partial sum of the ratio's mean
    struct BoundaryEdge {
        std::size_t zone = 0;
        int count = 0;
        bool ccw = true;  // a -> b runs counter-clockwise around the zone
    };

    /// In axisymmetry, a node on the axis (r <= 1e-12 times the largest triangle side).
    [[nodiscard]] bool on_axis(std::size_t i) const { return x0_[i].x() <= axis_tol_; }

    /// Sum of node i's zone corner forces of the last step (fx, fy) and of their
    /// magnitudes per component (ax, ay), in ascending zone order.
    void gather(std::size_t i, real& fx, real& fy, real& ax, real& ay) const noexcept {
        const real* cf = cf_.data();
        for (std::uint32_t c = corner_begin_[i]; c < corner_begin_[i + 1]; ++c) {
            const real x = cf[corner_[c]], y = cf[corner_[c] + 1];
            fx += x;
            fy += y;
            ax += std::abs(x);
            ay += std::abs(y);
        }
    }

    [[nodiscard]] Vec2 applied(std::size_t i) const {
        real fx = 0, fy = 0, ax = 0, ay = 0;
        gather(i, fx, fy, ax, ay);
        return {ax + std::abs(fext_.x[i]) + std::abs(fc_.x[i]) + std::abs(mass_[i] * g_.x()),
                ay + std::abs(fext_.y[i]) + std::abs(fc_.y[i]) + std::abs(mass_[i] * g_.y())};
    }

    /// Twice the signed area and the sum of the x of triangle t of zone z in the current
    /// geometry.
    [[nodiscard]] std::pair<real, real> triangle_geometry(std::size_t z, int t) const {
        const Quad& q = mesh_.zone(z);
        const std::size_t n0 = q[tri_nodes[t][0]], n1 = q[tri_nodes[t][1]], n2 = q[tri_nodes[t][2]];
        const real a2 = (gx_[n1] - gx_[n0]) * (gy_[n2] - gy_[n0]) - (gx_[n2] - gx_[n0]) * (gy_[n1] - gy_[n0]);
        return {a2, gx_[n0] + gx_[n1] + gx_[n2]};
    }
    [[nodiscard]] real triangle_volume(std::size_t z, int t) const {
        const auto [a2, sx] = triangle_geometry(z, t);
        return 0.5 * a2 * Geometry::weight(sx);
    }

    /// A zone's area over its longer diagonal (reference geometry): its critical step is
    /// dt_constant times this over c_p.
    [[nodiscard]] real zone_area_over_diagonal(std::size_t z) const {
        const Quad& q = mesh_.zone(z);
        const real dmax = std::max((x0_[q[2]] - x0_[q[0]]).norm(), (x0_[q[3]] - x0_[q[1]]).norm());
        return mesh_.zone_area(z) / dmax;
    }

    /// Lumped nodal masses for a density per zone: a third of each triangle's volume,
    /// overlay weight 1/2 (reference geometry).
    template <class RhoOfZone>
    [[nodiscard]] std::vector<real> lumped_masses(RhoOfZone&& rho_of_zone) const {
        std::vector<real> m(node_count(), 0.0);
        for (std::size_t z = 0; z < zone_count(); ++z) {
            const Quad& q = mesh_.zone(z);
            const real rho = rho_of_zone(z);
            for (int t = 0; t < 4; ++t) {
                const Vec2& p0 = x0_[q[tri_nodes[t][0]]];
                const Vec2& p1 = x0_[q[tri_nodes[t][1]]];
                const Vec2& p2 = x0_[q[tri_nodes[t][2]]];
                const real vol = 0.5 * cross(p1 - p0, p2 - p0) * Geometry::weight(p0.x() + p1.x() + p2.x());
                for (int k = 0; k < 3; ++k) m[q[tri_nodes[t][k]]] += 0.5 * rho * vol / 3;
            }
        }
        return m;
    }
    void set_inverse_masses(const std::vector<real>& m) {
        inv_mass_.resize(m.size());
        for (std::size_t i = 0; i < m.size(); ++i) inv_mass_[i] = 1 / m[i];
    }

    void build_boundary_edges() {
        for (std::size_t z = 0; z < zone_count(); ++z) {
            const Quad& q = mesh_.zone(z);
            for (int k = 0; k < 4; ++k) {
                const std::size_t a = q[k], b = q[(k + 1) % 4];
                BoundaryEdge& e = edges_[std::minmax(a, b)];
                e.zone = z;
                ++e.count;
                e.ccw = a < b;
            }
        }
    }

    /// Per node, the offsets into cf_ of its zone corners, in ascending zone order (CSR).
    void build_corner_lists() {
        const std::size_t nn = node_count(), nz = zone_count();
        corner_begin_.assign(nn + 1, 0);
        for (std::size_t z = 0; z < nz; ++z)
            for (int k = 0; k < 4; ++k) ++corner_begin_[mesh_.zone(z)[k] + 1];
        for (std::size_t i = 0; i < nn; ++i) corner_begin_[i + 1] += corner_begin_[i];
        corner_.assign(4 * nz, 0);
        std::vector<std::uint32_t> next(corner_begin_.begin(), corner_begin_.end() - 1);
        for (std::size_t z = 0; z < nz; ++z)
            for (int k = 0; k < 4; ++k) corner_[next[mesh_.zone(z)[k]]++] = static_cast<std::uint32_t>(8 * z + 2 * k);
        partial_.assign((nn + sum_block - 1) / sum_block, 0.0);
        zone_nodes_.resize(nz);
        for (std::size_t z = 0; z < nz; ++z)
            for (int k = 0; k < 4; ++k) zone_nodes_[z][k] = static_cast<std::uint32_t>(mesh_.zone(z)[k]);
    }

    /// Outward unit normal of a boundary edge; input_error when e is not one.
    [[nodiscard]] Vec2 outward_normal(std::string_view group, const Edge& e) const {
        const auto it = edges_.find(std::minmax(e.a, e.b));
        if (it == edges_.end() || it->second.count != 1)
            fail_input(fmt::format("fdm edge group \"{}\" edge", group), fmt::format("({}, {})", e.a, e.b),
                       "is not a boundary edge (a load needs an edge of exactly one zone)");
        // along the zone's counter-clockwise direction the body is on the left
        const bool ccw_ab = it->second.ccw == (e.a < e.b);
        const Vec2 d = ccw_ab ? Vec2(x0_[e.b] - x0_[e.a]) : Vec2(x0_[e.a] - x0_[e.b]);
        return Vec2(d.y(), -d.x()).normalized();
    }

    void add_edge_traction(const Edge& e, const Vec2& t) {
        const EdgeLoad l = edge_load<Geometry>(x0_[e.a], x0_[e.b], t);
        fext_.add(e.a, l.fa);
        fext_.add(e.b, l.fb);
    }

    /// The kinematics of one sub-zone triangle (corners I, J, K of the zone, counter-
    /// clockwise): its edge vectors e_k = (y_j - y_l, x_l - x_j) (2A grad N_k, Gauss), twice
    /// its area, its strain increment (tensor shear) and rotation increment w dt.
    struct TriKin {
        real ex0, ex1, ex2, ey0, ey1, ey2, a2, wgt, spin;
    };
    template <int I, int J, int K>
    static TriKin kinematics(const real* px, const real* py, const real* vx, const real* vy, real dt,
                             SymTensor& de) noexcept {
        TriKin g;
        g.ex0 = py[J] - py[K];
        g.ex1 = py[K] - py[I];
        g.ex2 = py[I] - py[J];
        g.ey0 = px[K] - px[J];
        g.ey1 = px[I] - px[K];
        g.ey2 = px[J] - px[I];
        g.a2 = g.ey2 * g.ex1 - g.ey1 * g.ex2;  // (x_j - x_i)(y_k - y_i) - (x_k - x_i)(y_j - y_i)
        const real ia = dt / g.a2;
        const real lxx = (vx[I] * g.ex0 + vx[J] * g.ex1 + vx[K] * g.ex2) * ia;
        const real lxy = (vx[I] * g.ey0 + vx[J] * g.ey1 + vx[K] * g.ey2) * ia;
        const real lyx = (vy[I] * g.ex0 + vy[J] * g.ex1 + vy[K] * g.ex2) * ia;
        const real lyy = (vy[I] * g.ey0 + vy[J] * g.ey1 + vy[K] * g.ey2) * ia;
        const real sum_x = px[I] + px[J] + px[K];
        de = {lxx, lyy, Geometry::out_of_plane_rate(vx[I] + vx[J] + vx[K], sum_x) * dt, 0.5 * (lxy + lyx)};
        g.spin = 0.5 * (lyx - lxy);
        g.wgt = Geometry::weight(sum_x);
        return g;
    }

    /// Stress update of one triangle (Jaumann rotation first in large strain) and its
    /// corner forces -V sigma grad N_k with overlay weight 1/2, i.e. -(w / 4) sigma e_k
    /// (w the geometry weight), added to the zone's corners I, J, K.
    template <bool Large, int I, int J, int K, class Material>
    static void forces(const Material& mat, const TriKin& g, const SymTensor& de, SymTensor& S, state& st, real* fx,
                       real* fy) noexcept {
        SymTensor s = S;
        if constexpr (Large) {
            // rotation by phi = atan(w dt): cos 2 phi and sin 2 phi, exactly orthogonal
            const real th = g.spin, d = 1 / (1 + th * th);
            const real c2 = (1 - th * th) * d, s2 = 2 * th * d;
            const real m = 0.5 * (s.xx + s.yy), h = 0.5 * (s.xx - s.yy);
            const real sxx = m + h * c2 - s.xy * s2, syy = m - h * c2 + s.xy * s2, sxy = h * s2 + s.xy * c2;
            s.xx = sxx;
            s.yy = syy;
            s.xy = sxy;
        }
        Constitutive::update(mat, st, s, de);
        S = s;
        const real c = 0.25 * g.wgt;
        const real f0x = c * (s.xx * g.ex0 + s.xy * g.ey0), f0y = c * (s.xy * g.ex0 + s.yy * g.ey0);
        const real f1x = c * (s.xx * g.ex1 + s.xy * g.ey1), f1y = c * (s.xy * g.ex1 + s.yy * g.ey1);
        const real f2x = -(f0x + f1x), f2y = -(f0y + f1y);  // e_0 + e_1 + e_2 = 0
        fx[I] -= f0x;
        fx[J] -= f1x;
        fx[K] -= f2x;
        fy[I] -= f0y;
        fy[J] -= f1y;
        fy[K] -= f2y;
        if constexpr (Geometry::axisymmetric) {
            const real hoop = s.zz * g.a2 / 12;  // 0.5 sigma_tt A / 3 per corner
            fx[I] -= hoop;
            fx[J] -= hoop;
            fx[K] -= hoop;
        }
    }

    /// One zone: strain increments, stress updates and the 8 corner forces (into cf).
    /// Returns false when a triangle is inverted or degenerate (checked in large strain).
    template <bool Large, class Material>
    static bool zone_kernel(const Material& mat, const std::array<std::uint32_t, 4>& q, const real* X, const real* Y, const real* VX,
                            const real* VY, SymTensor* S, state* ST, real* cf, real dt) noexcept {
        const real px[4]{X[q[0]], X[q[1]], X[q[2]], X[q[3]]};
        const real py[4]{Y[q[0]], Y[q[1]], Y[q[2]], Y[q[3]]};
        const real vx[4]{VX[q[0]], VX[q[1]], VX[q[2]], VX[q[3]]};
        const real vy[4]{VY[q[0]], VY[q[1]], VY[q[2]], VY[q[3]]};
        std::array<SymTensor, 4> de;
        // triangles abc, acd (overlay A), abd, bcd (overlay B): = tri_nodes
        const TriKin g0 = kinematics<0, 1, 2>(px, py, vx, vy, dt, de[0]);
        const TriKin g1 = kinematics<0, 2, 3>(px, py, vx, vy, dt, de[1]);
        const TriKin g2 = kinematics<0, 1, 3>(px, py, vx, vy, dt, de[2]);
        const TriKin g3 = kinematics<1, 2, 3>(px, py, vx, vy, dt, de[3]);
        const std::array<real, 4> w{0.5 * g0.a2 * g0.wgt, 0.5 * g1.a2 * g1.wgt, 0.5 * g2.a2 * g2.wgt,
                                    0.5 * g3.a2 * g3.wgt};
        Discretization::template combine<Geometry>(de, w);
        real fx[4]{0, 0, 0, 0}, fy[4]{0, 0, 0, 0};
        forces<Large, 0, 1, 2>(mat, g0, de[0], S[0], ST[0], fx, fy);
        forces<Large, 0, 2, 3>(mat, g1, de[1], S[1], ST[1], fx, fy);
        forces<Large, 0, 1, 3>(mat, g2, de[2], S[2], ST[2], fx, fy);
        forces<Large, 1, 2, 3>(mat, g3, de[3], S[3], ST[3], fx, fy);
        for (int k = 0; k < 4; ++k) {
            cf[2 * k] = fx[k];
            cf[2 * k + 1] = fy[k];
        }
        if constexpr (Large) return g0.a2 > 0 && g1.a2 > 0 && g2.a2 > 0 && g3.a2 > 0;
        return true;
    }

    template <bool Large>
    void step_impl(real dt) {
        const std::size_t nn = node_count(), nz = zone_count();
        // a local copy: the material's constants stay in registers
        const typename prepared_material<Constitutive>::type mat = prepared_material<Constitutive>::get(mat_);
        const Damping damp = damping_;
        const std::array<std::uint32_t, 4>* const zones = zone_nodes_.data();
        real* const X = gx_.data();
        real* const Y = gy_.data();
        real* const VX = v_.x.data();
        real* const VY = v_.y.data();
        real* const UX = u_.x.data();
        real* const UY = u_.y.data();
        const real* const VPX = vp_.x.data();
        const real* const VPY = vp_.y.data();
        const real* const EX = fext_.x.data();
        const real* const EY = fext_.y.data();
        const real* const CX = fc_.x.data();
        const real* const CY = fc_.y.data();
        const real* const M = mass_.data();
        const real* const IM = inv_mass_.data();
        const unsigned char* const FIX = fixed_.data();
        const std::uint32_t* const CB = corner_begin_.data();
        const std::uint32_t* const CO = corner_.data();
        SymTensor* const S = stress_.data();
        state* const ST = state_.data();
        real* const CF = cf_.data();
        real* const PART = partial_.data();
        const real gx = g_.x(), gy = g_.y();
        const real vlim2 = velocity_limit_ * velocity_limit_;
        const std::size_t nblocks = partial_.size();
        std::size_t bad_zone = nz, bad_node = nn;
        real max_unb2 = 0;
        [[maybe_unused]] const bool parallel = nz >= parallel_zones;
        DFCOUPLE_FDM_OMP(omp parallel if (parallel))
        {
            DFCOUPLE_FDM_OMP(omp for schedule(static) reduction(min : bad_zone))
            for (std::size_t z = 0; z < nz; ++z)
                if (!zone_kernel<Large>(mat, zones[z], X, Y, VX, VY, S + 4 * z, ST + 4 * z, CF + 8 * z, dt))
                    bad_zone = std::min(bad_zone, z);
            DFCOUPLE_FDM_OMP(omp for schedule(static) nowait reduction(max : max_unb2) reduction(min : bad_node))
            for (std::size_t b = 0; b < nblocks; ++b) {
                real sum = 0;
                const std::size_t end = std::min(nn, (b + 1) * sum_block);
                for (std::size_t i = b * sum_block; i < end; ++i) {
                    real Fx = 0, Fy = 0, Ax = 0, Ay = 0;
                    for (std::uint32_t c = CB[i]; c < CB[i + 1]; ++c) {
                        const real x = CF[CO[c]], y = CF[CO[c] + 1];
                        Fx += x;
                        Fy += y;
                        Ax += std::abs(x);
                        Ay += std::abs(y);
                    }
                    const real m = M[i], mgx = m * gx, mgy = m * gy;
                    Fx += EX[i] + CX[i] + mgx;
                    Fy += EY[i] + CY[i] + mgy;
                    Ax += std::abs(EX[i]) + std::abs(CX[i]) + std::abs(mgx);
                    Ay += std::abs(EY[i]) + std::abs(CY[i]) + std::abs(mgy);
                    sum += std::sqrt(Ax * Ax + Ay * Ay);
                    real vx = VX[i], vy = VY[i];
                    real ux = 0, uy = 0;  // unbalanced (free components only)
                    const real dtm = dt * IM[i];
                    if (FIX[i] & 1U) {
                        vx = VPX[i];
                    } else {
                        ux = Fx;
                        vx += dtm * damp(Fx, vx);
                    }
                    if (FIX[i] & 2U) {
                        vy = VPY[i];
                    } else {
                        uy = Fy;
                        vy += dtm * damp(Fy, vy);
                    }
                    max_unb2 = std::max(max_unb2, ux * ux + uy * uy);
                    if (!(vx * vx + vy * vy <= vlim2)) bad_node = std::min(bad_node, i);
                    VX[i] = vx;
                    VY[i] = vy;
                    UX[i] += dt * vx;
                    UY[i] += dt * vy;
                    if constexpr (Large) {
                        X[i] += dt * vx;
                        Y[i] += dt * vy;
                    }
                }
                PART[b] = sum;
            }
        }
        real sum_applied = 0;
        for (std::size_t b = 0; b < nblocks; ++b) sum_applied += PART[b];
        ++steps_;
        time_ += dt;
        max_unbalanced_ = std::sqrt(max_unb2);
        const real mean_applied = sum_applied / static_cast<real>(nn);
        ratio_ = mean_applied > 0 ? max_unbalanced_ / mean_applied : (max_unbalanced_ > 0 ? 1 : 0);
        if (bad_zone != nz) {
            const Quad& q = mesh_.zone(bad_zone);
            throw instability_error(fmt::format(
                "dfcouple: fdm step {} (t = {} s): zone {} (nodes {}, {}, {}, {}) has inverted or collapsed in large "
                "strain (a sub-zone triangle's area reached zero): the deformation is too large for the mesh",
                steps_, time_, bad_zone, q[0], q[1], q[2], q[3]));
        }
        if (bad_node != nn) {
            const real speed2 = v_.x[bad_node] * v_.x[bad_node] + v_.y[bad_node] * v_.y[bad_node];
            throw instability_error(fmt::format(
                "dfcouple: fdm step {} (t = {} s, dt = {} s, critical_dt = {} s): node {} at ({}, {}) has velocity "
                "({}, {}) m/s, {} the runaway limit {} m/s: the run is unstable (reduce dt)",
                steps_, time_, dt, critical_dt_, bad_node, x0_[bad_node].x(), x0_[bad_node].y(), v_.x[bad_node],
                v_.y[bad_node], std::isfinite(speed2) ? "above" : "not finite, so not below", velocity_limit_));
        }
    }

    /// A 2D field over nodes as two plain arrays.
    struct NodeField {
        std::vector<real> x, y;
        void assign(std::size_t n) {
            x.assign(n, 0.0);
            y.assign(n, 0.0);
        }
        [[nodiscard]] Vec2 operator[](std::size_t i) const { return {x[i], y[i]}; }
        void add(std::size_t i, const Vec2& f) {
            x[i] += f.x();
            y[i] += f.y();
        }
        [[nodiscard]] std::vector<real>& c(int component) { return component == 0 ? x : y; }
        [[nodiscard]] const std::vector<real>& c(int component) const { return component == 0 ? x : y; }
    };

    /// What save() writes first: the file kind, its version and the domain's type.
    [[nodiscard]] static std::string signature() {
        return fmt::format("dfcouple fdm::Domain state v1; {} / {}; params {} B, state {} B, damping {} B",
                           Geometry::name, Discretization::name, sizeof(params), sizeof(state), sizeof(Damping));
    }
    struct Writer {
        std::ofstream& f;
        void header(const std::string& sig) {
            pod(sig.size());
            f.write(sig.data(), static_cast<std::streamsize>(sig.size()));
        }
        template <class T>
        void pod(const T& x) {
            f.write(reinterpret_cast<const char*>(&x), sizeof(T));
        }
        template <class T>
        void vec(const std::vector<T>& v) {
            pod(v.size());
            f.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
        }
        void zones(const std::vector<Quad>& z) { vec(z); }
    };
    struct Reader {
        std::ifstream& f;
        const std::filesystem::path& path;
        void check() {
            if (!f)
                throw io_error(fmt::format("dfcouple: fdm::Domain::restore: '{}' is truncated or unreadable",
                                           path.string()));
        }
        void header(const std::string& sig) {
            const auto n = pod<std::size_t>();
            if (n > 4096) bad_kind(sig);
            std::string s(n, '\0');
            f.read(s.data(), static_cast<std::streamsize>(n));
            check();
            if (s != sig) bad_kind(sig, s);
        }
        [[noreturn]] void bad_kind(const std::string& sig, const std::string& got = "not a domain state") {
            throw state_error(fmt::format("dfcouple: fdm::Domain::restore: '{}' holds \"{}\", this domain needs \"{}\"",
                                          path.string(), got, sig));
        }
        template <class T>
        T pod() {
            T x{};
            f.read(reinterpret_cast<char*>(&x), sizeof(T));
            check();
            return x;
        }
        template <class T>
        std::vector<T> vec(std::size_t n) {
            const auto m = pod<std::size_t>();
            if (m != n)
                throw io_error(fmt::format("dfcouple: fdm::Domain::restore: '{}' has an array of {} entries where {} "
                                           "were expected (corrupt file)",
                                           path.string(), m, n));
            std::vector<T> v(n);
            f.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
            check();
            return v;
        }
        std::vector<Quad> zones(std::size_t n) { return vec<Quad>(n); }
        void end() {
            f.peek();
            if (!f.eof())
                throw io_error(fmt::format("dfcouple: fdm::Domain::restore: '{}' has trailing data (corrupt file)",
                                           path.string()));
        }
    };

    Mesh mesh_;
    params mat_;
    real rho_;
    Damping damping_;
    std::vector<Vec2> x0_;
    NodeField u_, v_, vp_, fext_, fc_;
    std::vector<real> gx_, gy_;         // geometry coordinates: x0 in small strain, current in large
    std::vector<real> mass_;            // physical lumped masses
    std::vector<real> inv_mass_;        // 1 / inertial mass (scaled with mass scaling)
    std::vector<unsigned char> fixed_;  // bit 0: x, bit 1: y
    std::vector<SymTensor> stress_;     // 4 per zone
    std::vector<state> state_;          // 4 per zone
    std::vector<real> cf_;              // 8 per zone: corner forces (x, y) of corners a, b, c, d
    std::vector<std::uint32_t> corner_begin_, corner_;  // node -> its corners' offsets into cf_
    std::vector<std::array<std::uint32_t, 4>> zone_nodes_;  // the zones' nodes, 32-bit (half the traffic)
    std::vector<real> partial_;         // per block of sum_block nodes: sum of applied force magnitudes
    std::map<std::pair<std::size_t, std::size_t>, BoundaryEdge> edges_;
    Vec2 g_ = Vec2::Zero();
    real cp_ = 0, critical_dt_ = 0, physical_critical_dt_ = 0, velocity_limit_ = 0, axis_tol_ = 0;
    real ratio_ = 0, max_unbalanced_ = 0, time_ = 0, mass_scaling_dt_ = 0;
    std::size_t steps_ = 0;
    bool allow_unstable_ = false, large_strain_ = false;
};

static_assert(ContinuumDomain<Domain<>>);
static_assert(ContinuumDomain<Domain<Elastic, Axisymmetric, NoDamping, ConstantStrain>>);

}  // namespace dfcouple::fdm

#undef DFCOUPLE_FDM_OMP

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
//   2. the stress update by the Constitutive policy (one stress and state per triangle);
//   3. nodal forces from the triangle stresses, each overlay weighted 1/2;
//   4. per node: + external loads, gravity, coupling force; damping (Damping policy);
//      v += dt F / m (lumped mass); fixed and prescribed components; u += dt v.
// Small strain: the geometry is the initial one (node_position reports x0 + u).
// So after step n the stresses belong to the displacement before the step's
// position update (the usual staggering of the explicit scheme).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <string_view>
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

namespace dfcouple::fdm {

/// What solve() did: the steps it took, the unbalanced-force ratio it reached, and
/// whether that is at or below the target.
struct SolveResult {
    std::size_t steps = 0;
    real ratio = 0;
    bool converged = false;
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

    /// mesh: checked (Mesh::validate); material: checked (Constitutive::validate);
    /// density rho (kg/m^3) > 0.
    Domain(Mesh mesh, const params& material, real density, Damping damping = Damping{})
        : mesh_(std::move(mesh)), mat_(material), rho_(density), damping_(damping) {
        mesh_.validate();
        Constitutive::validate(mat_);
        require_positive("fdm::Domain density", rho_);
        damping_.validate();
        const std::size_t nn = mesh_.node_count(), nz = mesh_.zone_count();
        for (std::size_t i = 0; i < nn; ++i) Geometry::check_node(i, mesh_.node(i));
        x0_ = mesh_.nodes();
        for (NodeField* f : {&u_, &v_, &vp_, &fz_, &fabs_, &fext_, &fc_}) f->assign(nn);
        mass_.assign(nn, 0);
        fixed_.assign(nn, 0);
        stress_.assign(4 * nz, SymTensor{});
        state_.assign(4 * nz, state{});
        tri_.resize(4 * nz);
        cp_ = std::sqrt(Constitutive::wave_modulus(mat_) / rho_);
        require_positive("fdm::Domain p-wave speed sqrt(wave_modulus / density)", cp_);
        velocity_limit_ = cp_;
        real min_ratio = std::numeric_limits<real>::infinity();
        real scale = 0;
        for (std::size_t z = 0; z < nz; ++z) {
            const Quad& q = mesh_.zone(z);
            for (int t = 0; t < 4; ++t) {
                const Vec2& p0 = x0_[q[triangles[t][0]]];
                const Vec2& p1 = x0_[q[triangles[t][1]]];
                const Vec2& p2 = x0_[q[triangles[t][2]]];
                Tri& g = tri_[4 * z + t];
                const real a2 = cross(p1 - p0, p2 - p0);  // > 0: the mesh is convex and ccw
                g.area = 0.5 * a2;
                g.sum_x = p0.x() + p1.x() + p2.x();
                g.vol = g.area * Geometry::weight(g.sum_x);
                // grad N_k from the edge opposite node k (Gauss): (y_j - y_l, x_l - x_j) / 2A
                const std::array<const Vec2*, 3> p{&p0, &p1, &p2};
                for (int k = 0; k < 3; ++k) {
                    const Vec2& pj = *p[(k + 1) % 3];
                    const Vec2& pl = *p[(k + 2) % 3];
                    g.bx[k] = (pj.y() - pl.y()) / a2;
                    g.by[k] = (pl.x() - pj.x()) / a2;
                }
                scale = std::max({scale, (p1 - p0).norm(), (p2 - p1).norm(), (p0 - p2).norm()});
                for (int k = 0; k < 3; ++k)  // lumped mass: a third of each triangle, overlay weight 1/2
                    mass_[q[triangles[t][k]]] += 0.5 * rho_ * g.vol / 3;
            }
        }
        for (std::size_t z = 0; z < nz; ++z) {
            const Quad& q = mesh_.zone(z);
            const real dmax = std::max((x0_[q[2]] - x0_[q[0]]).norm(), (x0_[q[3]] - x0_[q[1]]).norm());
            min_ratio = std::min(min_ratio, mesh_.zone_area(z) / dmax);
        }
        critical_dt_ = dt_constant * min_ratio / cp_;
        for (std::size_t i = 0; i < nn; ++i)
            if (!(mass_[i] > 0))
                fail_input(fmt::format("fdm node {} mass", i), mass_[i],
                           "must be > 0: the node belongs to no zone (remove it or attach it to a zone)");
        axis_tol_ = 1e-12 * scale;
        if constexpr (Geometry::axisymmetric)  // u_r = 0 on the axis
            for (std::size_t i = 0; i < nn; ++i)
                if (on_axis(i)) fixed_[i] |= 1U;
        build_boundary_edges();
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

    // --- ContinuumDomain -------------------------------------------------------
    [[nodiscard]] std::size_t node_count() const noexcept { return x0_.size(); }
    /// Current position x0 + u (m).
    [[nodiscard]] Vec2 node_position(std::size_t i) const { return x0_[i] + u_[i]; }
    /// Half-step (leapfrog) velocity of the last step (m/s).
    [[nodiscard]] Vec2 node_velocity(std::size_t i) const { return v_[i]; }
    /// Lumped mass (kg per unit thickness, or per radian when axisymmetric).
    [[nodiscard]] real node_mass(std::size_t i) const { return mass_[i]; }
    /// Replaces node i's coupling force for the following steps (N, or N/rad).
    void set_coupling_force(std::size_t i, const Vec2& f) {
        require_index("fdm coupling force node", i, node_count());
        fc_.x[i] = f.x();
        fc_.y[i] = f.y();
    }
    /// Conservative estimate of the stability limit (s): see dt_constant.
    [[nodiscard]] real critical_dt() const noexcept { return critical_dt_; }

    /// One explicit step of dt (s). dt above critical_dt() is refused (input_error
    /// naming dt) unless allow_unstable_steps(true); a runaway or non-finite nodal
    /// velocity throws instability_error naming the node.
    void step(real dt) {
        if (!(std::isfinite(dt) && dt > 0)) fail_input("fdm::Domain::step dt", dt, "must be finite and > 0");
        if (!allow_unstable_ && dt > critical_dt_ * (1 + 1e-12))
            fail_input("fdm::Domain::step dt", dt,
                       fmt::format("exceeds the critical time step {} s (zone geometry and p-wave speed {} m/s); "
                                   "use a smaller dt, or allow_unstable_steps(true) to bypass the check",
                                   critical_dt_, cp_));
        zone_pass(dt);
        node_pass(dt);
        ++steps_;
        time_ += dt;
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
    [[nodiscard]] Vec2 node_force(std::size_t i) const { return fz_[i] + fext_[i] + fc_[i] + mass_[i] * g_; }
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
    /// Zone stress: the mean of its two overlays, each the weighted mean of its triangles.
    [[nodiscard]] SymTensor zone_stress(std::size_t z) const {
        SymTensor s;
        for (int o = 0; o < 2; ++o) {
            const std::size_t t0 = 4 * z + 2 * o, t1 = t0 + 1;
            const real w0 = tri_[t0].vol / (tri_[t0].vol + tri_[t1].vol), w1 = 1 - w0;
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
        for (int t = 0; t < 2; ++t) {  // overlay A tiles the zone
            const Quad& q = mesh_.zone(z);
            const Vec2 ct = (x0_[q[triangles[t][0]]] + x0_[q[triangles[t][1]]] + x0_[q[triangles[t][2]]]) / 3;
            c += tri_[4 * z + t].area * ct;
            a += tri_[4 * z + t].area;
        }
        return c / a;
    }
    [[nodiscard]] const Mesh& mesh() const noexcept { return mesh_; }
    [[nodiscard]] const params& material() const noexcept { return mat_; }
    [[nodiscard]] real density() const noexcept { return rho_; }
    [[nodiscard]] real p_wave_speed() const noexcept { return cp_; }
    [[nodiscard]] std::size_t steps_taken() const noexcept { return steps_; }
    [[nodiscard]] real time() const noexcept { return time_; }
    /// Kinetic energy with the half-step velocities (J, or J/rad).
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

private:
    static constexpr int tri_nodes[4][3] = {{0, 1, 2}, {0, 2, 3}, {0, 1, 3}, {1, 2, 3}};  // = triangles
    struct Tri {
        real bx[3] = {0, 0, 0}, by[3] = {0, 0, 0};  // gradients of the linear shape functions
        real area = 0, vol = 0, sum_x = 0;
    };
    struct BoundaryEdge {
        std::size_t zone = 0;
        int count = 0;
        bool ccw = true;  // a -> b runs counter-clockwise around the zone
    };

    /// In axisymmetry, a node on the axis (r <= 1e-12 times the largest triangle side).
    [[nodiscard]] bool on_axis(std::size_t i) const { return x0_[i].x() <= axis_tol_; }

    [[nodiscard]] Vec2 applied(std::size_t i) const {
        return {fabs_.x[i] + std::abs(fext_.x[i]) + std::abs(fc_.x[i]) + std::abs(mass_[i] * g_.x()),
                fabs_.y[i] + std::abs(fext_.y[i]) + std::abs(fc_.y[i]) + std::abs(mass_[i] * g_.y())};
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

    // The hot loops work on plain arrays (structure of arrays), no small-vector types.
    void zone_pass(real dt) {
        std::fill(fz_.x.begin(), fz_.x.end(), 0.0);
        std::fill(fz_.y.begin(), fz_.y.end(), 0.0);
        std::fill(fabs_.x.begin(), fabs_.x.end(), 0.0);
        std::fill(fabs_.y.begin(), fabs_.y.end(), 0.0);
        const std::size_t nz = zone_count();
        const std::vector<Quad>& zones = mesh_.zones();
        const real* const vxs = v_.x.data();
        const real* const vys = v_.y.data();
        real* const fxs = fz_.x.data();
        real* const fys = fz_.y.data();
        real* const axs = fabs_.x.data();
        real* const ays = fabs_.y.data();
        for (std::size_t z = 0; z < nz; ++z) {
            const Quad& q = zones[z];
            const real vx[4]{vxs[q[0]], vxs[q[1]], vxs[q[2]], vxs[q[3]]};
            const real vy[4]{vys[q[0]], vys[q[1]], vys[q[2]], vys[q[3]]};
            std::array<SymTensor, 4> de;
            std::array<real, 4> w;
            for (int t = 0; t < 4; ++t) {
                const Tri& g = tri_[4 * z + t];
                real lxx = 0, lxy = 0, lyx = 0, lyy = 0, svx = 0;
                for (int k = 0; k < 3; ++k) {
                    const int n = tri_nodes[t][k];
                    lxx += vx[n] * g.bx[k];
                    lxy += vx[n] * g.by[k];
                    lyx += vy[n] * g.bx[k];
                    lyy += vy[n] * g.by[k];
                    svx += vx[n];
                }
                de[t] = {lxx * dt, lyy * dt, Geometry::out_of_plane_rate(svx, g.sum_x) * dt, 0.5 * (lxy + lyx) * dt};
                w[t] = g.vol;
            }
            Discretization::template combine<Geometry>(de, w);
            real fx[4]{0, 0, 0, 0}, fy[4]{0, 0, 0, 0};
            for (int t = 0; t < 4; ++t) {
                const Tri& g = tri_[4 * z + t];
                SymTensor& s = stress_[4 * z + t];
                Constitutive::update(mat_, state_[4 * z + t], s, de[t]);
                const real c = 0.5 * g.vol;  // overlay weight 1/2
                for (int k = 0; k < 3; ++k) {
                    const int n = tri_nodes[t][k];
                    fx[n] -= c * (s.xx * g.bx[k] + s.xy * g.by[k]);
                    fy[n] -= c * (s.xy * g.bx[k] + s.yy * g.by[k]);
                    if constexpr (Geometry::axisymmetric) fx[n] -= 0.5 * s.zz * g.area / 3;  // hoop stress
                }
            }
            for (int k = 0; k < 4; ++k) {
                fxs[q[k]] += fx[k];
                fys[q[k]] += fy[k];
                axs[q[k]] += std::abs(fx[k]);
                ays[q[k]] += std::abs(fy[k]);
            }
        }
    }

    void node_pass(real dt) {
        const std::size_t nn = node_count();
        real max_unb2 = 0, sum_applied = 0;
        std::size_t bad = nn;
        const real vlim2 = velocity_limit_ * velocity_limit_;
        const real gx = g_.x(), gy = g_.y();
        for (std::size_t i = 0; i < nn; ++i) {
            const real m = mass_[i];
            const real Fx = fz_.x[i] + fext_.x[i] + fc_.x[i] + m * gx;
            const real Fy = fz_.y[i] + fext_.y[i] + fc_.y[i] + m * gy;
            real& vx = v_.x[i];
            real& vy = v_.y[i];
            real ux = 0, uy = 0;  // unbalanced (free components only)
            if (fixed_[i] & 1U) {
                vx = vp_.x[i];
            } else {
                ux = Fx;
                vx += dt * damping_(Fx, vx) / m;
            }
            if (fixed_[i] & 2U) {
                vy = vp_.y[i];
            } else {
                uy = Fy;
                vy += dt * damping_(Fy, vy) / m;
            }
            max_unb2 = std::max(max_unb2, ux * ux + uy * uy);
            const real ax = fabs_.x[i] + std::abs(fext_.x[i]) + std::abs(fc_.x[i]) + std::abs(m * gx);
            const real ay = fabs_.y[i] + std::abs(fext_.y[i]) + std::abs(fc_.y[i]) + std::abs(m * gy);
            sum_applied += std::sqrt(ax * ax + ay * ay);
            if (!(vx * vx + vy * vy <= vlim2) && bad == nn) bad = i;
            u_.x[i] += dt * vx;
            u_.y[i] += dt * vy;
        }
        max_unbalanced_ = std::sqrt(max_unb2);
        const real mean_applied = sum_applied / static_cast<real>(nn);
        ratio_ = mean_applied > 0 ? max_unbalanced_ / mean_applied : (max_unbalanced_ > 0 ? 1 : 0);
        if (bad != nn) {
            const real speed2 = v_.x[bad] * v_.x[bad] + v_.y[bad] * v_.y[bad];
            throw instability_error(fmt::format(
                "dfcouple: fdm step {} (t = {} s, dt = {} s, critical_dt = {} s): node {} at ({}, {}) has velocity "
                "({}, {}) m/s, {} the runaway limit {} m/s: the run is unstable (reduce dt)",
                steps_ + 1, time_ + dt, dt, critical_dt_, bad, x0_[bad].x(), x0_[bad].y(), v_.x[bad], v_.y[bad],
                std::isfinite(speed2) ? "above" : "not finite, so not below", velocity_limit_));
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

    Mesh mesh_;
    params mat_;
    real rho_;
    Damping damping_;
    std::vector<Vec2> x0_;
    NodeField u_, v_, vp_, fz_, fabs_, fext_, fc_;
    std::vector<real> mass_;
    std::vector<unsigned char> fixed_;  // bit 0: x, bit 1: y
    std::vector<SymTensor> stress_;     // 4 per zone
    std::vector<state> state_;          // 4 per zone
    std::vector<Tri> tri_;              // 4 per zone
    std::map<std::pair<std::size_t, std::size_t>, BoundaryEdge> edges_;
    Vec2 g_ = Vec2::Zero();
    real cp_ = 0, critical_dt_ = 0, velocity_limit_ = 0, axis_tol_ = 0;
    real ratio_ = 0, max_unbalanced_ = 0, time_ = 0;
    std::size_t steps_ = 0;
    bool allow_unstable_ = false;
};

static_assert(ContinuumDomain<Domain<>>);
static_assert(ContinuumDomain<Domain<Elastic, Axisymmetric, NoDamping, ConstantStrain>>);

}  // namespace dfcouple::fdm

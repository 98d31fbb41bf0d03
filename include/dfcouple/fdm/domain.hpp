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
// Materials (docs/fdm.md, "Several materials"): every zone carries a material index;
// the domain holds parameter sets of its Constitutive policy and a density per
// material (add_material), given to zones by zone group or by a predicate on the zone
// centroid (assign_material). Material 0 is the constructor's and holds every zone
// until then. Masses, the critical step and mass scaling use each zone's own density
// and wave modulus.
//
// Runtime features (docs/fdm-runtime.md): mass scaling for static solutions
// (enable_mass_scaling), large strain, OpenMP over zones and nodes (when compiled
// with OpenMP; bit-identical results for every thread count), save()/restore().
//
// This class is the front that composes the parts, each in its own file:
//   force_pass.hpp           the zone kernel (steps 1-3) and the node -> corner lists
//   integrator.hpp           one explicit step: the force pass, then step 4
//   boundary_conditions.hpp  fixities, prescribed velocities, loads, boundary edges
//   mass_scaling.hpp         lumped and scaled nodal masses
//   timestep.hpp             the critical time step rule
//   materials.hpp            parameter sets, densities, the zones' material indices
//   diagnostics.hpp          zone stress, centroid, kinetic energy, unbalanced ratio
//   node_field.hpp           a 2D nodal field as two arrays
//   state_io.hpp             save() / restore() and the checks of a restored state
// It owns the arrays (nodes, zones, triangle stresses and states), the clock and the
// modes, and checks its input; the parts touch only what it hands them.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <concepts>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/concepts.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/parallel.hpp"
#include "dfcouple/core/state.hpp"
#include "dfcouple/core/type_name.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/fdm/boundary.hpp"
#include "dfcouple/fdm/boundary_conditions.hpp"
#include "dfcouple/fdm/checks.hpp"
#include "dfcouple/fdm/damping.hpp"
#include "dfcouple/fdm/diagnostics.hpp"
#include "dfcouple/fdm/discretization.hpp"
#include "dfcouple/fdm/elastic.hpp"
#include "dfcouple/fdm/force_pass.hpp"
#include "dfcouple/fdm/geometry.hpp"
#include "dfcouple/fdm/integrator.hpp"
#include "dfcouple/fdm/mass_scaling.hpp"
#include "dfcouple/fdm/materials.hpp"
#include "dfcouple/fdm/mesh.hpp"
#include "dfcouple/fdm/node_field.hpp"
#include "dfcouple/fdm/state_io.hpp"
#include "dfcouple/fdm/timestep.hpp"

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
    static constexpr std::array<std::array<int, 3>, 4> triangles = zone_triangles;

    /// The time-step rule (timestep.hpp, docs/fdm.md): critical_dt = dt_constant * min
    /// over zones of A / (c_p d_max) (zone area over its longer diagonal; 0.566 h / c_p
    /// for a square of side h).
    static constexpr real dt_constant = critical_dt_constant;

    /// Zones at or above which a step runs its loops on OpenMP threads (below it the
    /// fork costs more than it saves; the results are the same either way): the
    /// threshold of core/parallel.hpp.
    static constexpr std::size_t parallel_zones = parallel::min_items;

    /// mesh: checked (Mesh::validate); material (material 0, of every zone): checked
    /// (Constitutive::validate); density rho (kg/m^3) > 0.
    Domain(Mesh mesh, const params& material, real density, Damping damping = Damping{})
        : mesh_(std::move(mesh)), damping_(damping) {
        mesh_.validate();
        mats_ = Materials<Constitutive>(material, density, mesh_.zone_count());
        damping_.validate();
        const std::size_t nn = mesh_.node_count(), nz = mesh_.zone_count();
        if (nz > (std::size_t{1} << 28))
            fail_input("fdm mesh zone count", nz, "must be <= 2^28 (corner indices are 32-bit)");
        if (nn > (std::size_t{1} << 31))
            fail_input("fdm mesh node count", nn, "must be <= 2^31 (node indices are 32-bit in the zone loop)");
        for (std::size_t i = 0; i < nn; ++i) Geometry::check_node(i, mesh_.nodes()[i]);
        x0_ = mesh_.nodes();
        for (NodeField* f : {&u_, &v_, &fc_}) f->assign(nn);
        gx_.resize(nn);
        gy_.resize(nn);
        for (std::size_t i = 0; i < nn; ++i) {
            gx_[i] = x0_[i].x();
            gy_[i] = x0_[i].y();
        }
        stress_.assign(4 * nz, SymTensor{});
        state_.assign(4 * nz, state{});
        cf_.assign(8 * nz, 0.0);
        real scale = 0;
        for (std::size_t z = 0; z < nz; ++z) {
            const Quad& q = mesh_.zones()[z];
            for (int k = 0; k < 4; ++k) scale = std::max(scale, (x0_[q[(k + 1) % 4]] - x0_[q[k]]).norm());
            scale = std::max({scale, (x0_[q[2]] - x0_[q[0]]).norm(), (x0_[q[3]] - x0_[q[1]]).norm()});
        }
        set_material_dependent();
        bc_ = BoundaryConditions<Geometry>(mesh_, x0_, 1e-12 * scale);  // u_r = 0 on the axis
        corners_ = CornerLists(mesh_);
        partial_.assign((nn + node_sum_block - 1) / node_sum_block, 0.0);
    }

    // --- boundary conditions and loads (boundary_conditions.hpp) -----------------
    /// Fixes the given velocity components (to zero) on a node group.
    void fix(std::string_view group, Fix f) { prescribe_velocity(group, Vec2::Zero(), f); }
    void fix_node(std::size_t i, Fix f) { prescribe_node_velocity(i, Vec2::Zero(), f); }

    /// Prescribes the given velocity components on a node group (the others stay free).
    void prescribe_velocity(std::string_view group, const Vec2& v, Fix f) {
        for (const std::size_t i : mesh_.node_group(group)) prescribe_node_velocity(i, v, f);
    }
    void prescribe_node_velocity(std::size_t i, const Vec2& v, Fix f) {
        require_index("fdm::Domain::prescribe_node_velocity node", i, node_count());
        checks::finite_vector("fdm::Domain::prescribe_node_velocity node", i, "velocity", v);
        bc_.prescribe(i, v, f, v_);
    }
    /// Frees the given components of a node group again (except u_r on the axis).
    void release(std::string_view group, Fix f) {
        for (const std::size_t i : mesh_.node_group(group)) bc_.release(x0_, i, f);
    }

    /// Adds a uniform normal pressure p (Pa, > 0 pushes into the body) on a group of
    /// boundary edges; its nodal forces are computed once (small strain).
    void add_pressure(std::string_view edge_group, real p) { bc_.add_pressure(mesh_, x0_, edge_group, p); }
    /// Adds a uniform traction vector t (Pa) on a group of boundary edges.
    void add_traction(std::string_view edge_group, const Vec2& t) { bc_.add_traction(mesh_, x0_, edge_group, t); }
    /// Adds a constant force (N, or N/rad) to node i.
    void add_node_force(std::size_t i, const Vec2& f) {
        require_index("fdm::Domain::add_node_force node", i, node_count());
        checks::finite_vector("fdm::Domain::add_node_force node", i, "force", f);
        bc_.add_node_force(i, f);
    }
    /// How many zones have the edge a-b (either order): 1 for a boundary edge, 2 for an
    /// inner edge, 0 when a and b are not the ends of a zone edge. The interface checks its
    /// elements with it (couple/interface.hpp): particles can touch a boundary edge only.
    [[nodiscard]] int edge_zone_count(std::size_t a, std::size_t b) const {
        require_index("fdm::Domain::edge_zone_count node a", a, node_count());
        require_index("fdm::Domain::edge_zone_count node b", b, node_count());
        return bc_.edge_zone_count(a, b);
    }
    /// Removes all edge and node loads (not gravity, not coupling forces).
    void clear_loads() { bc_.fext.assign(node_count()); }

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

    /// Runaway limit on nodal speed (m/s; default the p-wave speed, the largest of the
    /// materials): step() throws an instability_error naming the node when a speed
    /// exceeds it or is not finite.
    void set_velocity_limit(real v) {
        require_positive("fdm velocity limit", v);
        velocity_limit_ = v;
        velocity_limit_set_ = true;
    }
    /// true (default): a dt above critical_dt() is an input_error; false: step() accepts
    /// any dt > 0 (stability studies; a runaway is still detected). The same name in
    /// dem::Domain and the coupler's options.
    void set_check_stable_step(bool check) noexcept { allow_unstable_ = !check; }
    [[nodiscard]] bool check_stable_step() const noexcept { return !allow_unstable_; }
    /// true: a step that finds a runaway node or an inverted zone leaves the domain exactly
    /// as it was (the step writes into a second set of arrays, swapped in when it
    /// succeeds: integrator.hpp), so a caller can catch, lower dt and go on. It costs one
    /// more set of the arrays a step writes and, on a mesh larger than the caches, about
    /// 8 % per step (40 000 zones, one thread: 78 -> 85 ns a zone); false (default): the
    /// step is applied in place. Kept by restore(); not part of the state file.
    void set_atomic_steps(bool on) {
        atomic_steps_ = on;
        if (!on) out_ = {};
    }
    [[nodiscard]] bool atomic_steps() const noexcept { return atomic_steps_; }

    // --- materials (materials.hpp) -------------------------------------------------
    /// Adds a material (params checked by Constitutive::validate, density in kg/m^3
    /// > 0) and returns its index; no zone has it until assign_material() gives it one.
    std::size_t add_material(const params& material, real density) { return mats_.add(material, density); }
    /// Gives material m to every zone of a zone group (Mesh::add_zone_group); returns
    /// the number of zones. An empty group is an input_error (it would assign nothing).
    std::size_t assign_material(std::string_view zone_group, std::size_t m) {
        const std::vector<std::size_t>& zones = mesh_.zone_group(zone_group);
        if (zones.empty())
            fail_input(fmt::format("fdm::Domain::assign_material zone group \"{}\"", zone_group), "empty",
                       "must hold at least one zone");
        return assign_zones(zones, m);
    }
    /// Gives material m to every zone whose centroid (reference geometry) satisfies
    /// pred; returns the number of zones. A predicate that selects no zone is an
    /// input_error (a region put where the mesh is not).
    template <class Pred>
        requires std::predicate<Pred&, const Vec2&>
    std::size_t assign_material(Pred&& pred, std::size_t m) {
        std::vector<std::size_t> zones;
        for (std::size_t z = 0; z < zone_count(); ++z)
            if (pred(zone_centroid(z))) zones.push_back(z);
        if (zones.empty())
            fail_input("fdm::Domain::assign_material predicate", "no zone",
                       "must select at least one zone centroid (check the region against the mesh)");
        return assign_zones(zones, m);
    }
    /// Gives material m to zone z.
    void set_zone_material(std::size_t z, std::size_t m) { (void)assign_zones({z}, m); }
    [[nodiscard]] std::size_t material_count() const noexcept { return mats_.count(); }
    [[nodiscard]] std::size_t zone_material(std::size_t z) const {
        require_index("fdm::Domain::zone_material zone", z, zone_count());
        return mats_.of_zone(z);
    }
    /// Parameters and density of material m (0: the constructor's).
    [[nodiscard]] const params& material(std::size_t m) const { return mats_.material(m); }
    [[nodiscard]] real density(std::size_t m) const { return mats_.density(m); }

    /// Sets every zone's constitutive state (all four triangles) to f(z, zone centroid),
    /// e.g. a state variable that varies with depth or with the zone's material.
    template <class F>
        requires std::is_invocable_r_v<state, F&, std::size_t, const Vec2&>
    void initialize_state(F&& f) {
        for (std::size_t z = 0; z < zone_count(); ++z) {
            const state st = f(z, zone_centroid(z));
            for (int t = 0; t < 4; ++t) state_[4 * z + t] = st;
        }
    }

    // --- mass scaling (static solutions of the continuum alone; mass_scaling.hpp) --
    /// Replaces the inertial nodal masses by scaled ones so that steps of `dt` (s, default
    /// 1) are stable, FLAC's mass scaling for static solutions. Each node gets
    ///   m_i = (dt^2 / 4) * sum over its triangles of (1/2) M V_t s_k S_t,
    ///   s_k = |b_x^k| + |b_y^k| (+ 1 / sum_x, the hoop gradient, in axisymmetry), S_t = sum_k s_k,
    /// (M = Constitutive::wave_modulus of the zone's material, V_t the triangle volume, b^k the shape-function
    /// gradients of its corner k, 1/2 the overlay weight): an upper bound on the row sums
    /// of the constant-strain stiffness, so by Gershgorin's theorem the highest frequency
    /// satisfies omega dt <= 2 (the mixed discretization is softer, so it holds there too),
    /// on any mesh, whatever the zone shapes; times 1 + alpha with local damping (which can
    /// amplify a force by that much). Then critical_dt() == dt. On a graded mesh,
    /// where the smallest zone limits the physical step, a static solution takes far fewer
    /// steps; a unique static answer (an elastic problem, a collapse load) does not depend on
    /// the masses, but an end state along a plastic load path does, through the ramp's
    /// dynamics (docs/fdm-runtime.md, "Mass scaling and the load path"). Gravity and node_mass()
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
        // local damping scales a force by up to 1 + alpha (when it opposes the velocity),
        // which raises the effective stiffness by as much (measured: without this margin
        // a graded mesh runs away at dt)
        real amplification = 1;
        if constexpr (requires { real(damping_.alpha); }) amplification += damping_.alpha;
        set_inverse_masses(scaled_masses<Geometry>(
            mesh_, x0_, [this](std::size_t z) { return mats_.modulus_of_zone(z); }, dt, amplification));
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
    [[nodiscard]] real node_inertial_mass(std::size_t i) const {
        check_node("fdm::Domain::node_inertial_mass node", i);
        return 1 / inv_mass_[i];
    }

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
    // The node and zone accessors check their index (input_error naming it and the
    // count); the step's loops use the arrays directly.
    /// Current position x0 + u (m).
    [[nodiscard]] Vec2 node_position(std::size_t i) const {
        check_node("fdm::Domain::node_position node", i);
        return x0_[i] + u_[i];
    }
    /// Half-step (leapfrog) velocity of the last step (m/s).
    [[nodiscard]] Vec2 node_velocity(std::size_t i) const {
        check_node("fdm::Domain::node_velocity node", i);
        return v_[i];
    }
    /// Lumped physical mass (kg per unit thickness, or per radian when axisymmetric).
    [[nodiscard]] real node_mass(std::size_t i) const {
        check_node("fdm::Domain::node_mass node", i);
        return mass_[i];
    }
    /// Replaces node i's coupling force for the following steps (N, or N/rad). A non-zero
    /// force while mass scaling is on is a state_error (a coupled run needs real masses).
    void set_coupling_force(std::size_t i, const Vec2& f) {
        require_index("fdm coupling force node", i, node_count());
        checks::finite_vector("fdm::Domain::set_coupling_force node", i, "force", f);
        if (mass_scaled() && (f.x() != 0 || f.y() != 0))
            throw state_error(fmt::format(
                "dfcouple: fdm::Domain::set_coupling_force(node {}): mass scaling is on; a coupled run needs the "
                "physical masses and time step (call disable_mass_scaling() first)",
                i));
        fc_.x[i] = f.x();
        fc_.y[i] = f.y();
    }
    /// Node i's coupling force, as the last set_coupling_force() left it (N, or N/rad).
    [[nodiscard]] Vec2 coupling_force(std::size_t i) const {
        require_index("fdm coupling force node", i, node_count());
        return fc_[i];
    }
    /// Conservative estimate of the stability limit (s): see dt_constant (with mass
    /// scaling: the scaling dt).
    [[nodiscard]] real critical_dt() const noexcept { return critical_dt_; }

    /// One explicit step of dt (s). dt above critical_dt() is refused (input_error
    /// naming dt) unless set_check_stable_step(false); a runaway or non-finite nodal
    /// velocity throws instability_error naming the node; in large strain an inverted
    /// zone throws instability_error naming the zone. A refused dt changes nothing; after
    /// a runaway or an inversion the step has been applied (and counted), unless
    /// set_atomic_steps(true).
    void step(real dt) {
        if (!(std::isfinite(dt) && dt > 0)) fail_input("fdm::Domain::step dt", dt, "must be finite and > 0");
        if (!allow_unstable_ && dt > critical_dt_ * (1 + 1e-12))
            fail_input("fdm::Domain::step dt", dt,
                       fmt::format("exceeds the critical time step {} s (zone geometry and p-wave speed {} m/s{}); "
                                   "use a smaller dt, or set_check_stable_step(false) to bypass the check",
                                   critical_dt_, cp_, mass_scaled() ? ", mass scaled" : ""));
        if (large_strain_)
            step_impl<true>(dt);
        else
            step_impl<false>(dt);
    }

    /// Steps with dt = safety * critical_dt() until the unbalanced-force ratio is at or
    /// below `ratio` (checked after every step) or max_steps (>= 1) have been taken.
    /// converged is true only when a step of this call reached the ratio; otherwise the
    /// result holds the ratio of the last step. safety lies in [1e-6, 1]; above 1 (a
    /// stability study) only with set_check_stable_step(false).
    [[nodiscard]] SolveResult solve(real ratio, std::size_t max_steps, real safety = 0.9) {
        require_positive("fdm::Domain::solve ratio", ratio);
        if (max_steps < 1) fail_input("fdm::Domain::solve max_steps", max_steps, "must be >= 1");
        if (allow_unstable_)
            require_in_range("fdm::Domain::solve safety", safety, 1e-6, 1e6);
        else if (!(safety >= 1e-6 && safety <= 1.0))
            fail_input("fdm::Domain::solve safety", safety,
                       "must lie in [1e-6, 1] while the stable-step check is on (set_check_stable_step(false) for "
                       "a stability study)");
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

    // --- state (state.hpp) ---------------------------------------------------------
    /// Writes the whole evolving state (displacements, velocities, geometry, stresses,
    /// constitutive states, corner forces, loads, fixities, masses, materials and the
    /// zones' material indices, clock and modes) to a binary file; io_error naming the path on failure.
    void save(const std::filesystem::path& path) const { save_state_file(*this, path); }
    /// Writes the state as the section "fdm::Domain" of a larger state file.
    void save(StateWriter& w) const { StateIO<Domain>::save(*this, w); }

    /// Reads a state written by save() into this domain, which must be of the same type
    /// and built on the same mesh (state_error otherwise); the materials, damping and all
    /// the evolving state come from the file, so the run continues bit-identically.
    /// io_error naming the path when the file cannot be read or is truncated, or naming
    /// the field, node or zone and value that a valid state cannot hold (state_io.hpp:
    /// every value checked as the API checks it, derived values against their
    /// derivation). The domain is unchanged when it throws.
    void restore(const std::filesystem::path& path) { restore_state_file(*this, path); }
    /// Reads the section "fdm::Domain" of a larger state file (see restore(path)).
    void restore(StateReader& r) { StateIO<Domain>::restore(*this, r); }

    // --- results and diagnostics -------------------------------------------------
    /// The unbalanced-force ratio of the last step (docs/fdm.md): the largest
    /// unbalanced force over the free components of all nodes, divided by the mean over
    /// all nodes of the applied force magnitude (the norm of the per-component sums of
    /// |f| over every force acting on the node: zone corners, loads, gravity, coupling).
    /// 0 when nothing acts at all.
    [[nodiscard]] real unbalanced_force_ratio() const noexcept { return ratio_; }
    /// The largest unbalanced force of the last step (N, or N/rad).
    [[nodiscard]] real max_unbalanced_force() const noexcept { return max_unbalanced_; }
    /// Total force on node i in the last step, fixed components included (at a support
    /// it is minus the reaction): zones + loads + gravity + coupling (before damping).
    [[nodiscard]] Vec2 node_force(std::size_t i) const {
        check_node("fdm::Domain::node_force node", i);
        real fx = 0, fy = 0, ax = 0, ay = 0;
        gather(i, fx, fy, ax, ay);
        return Vec2(fx, fy) + bc_.fext[i] + fc_[i] + mass_[i] * g_;
    }
    /// The applied force magnitude of node i in the last step (see unbalanced_force_ratio).
    [[nodiscard]] real node_applied_force(std::size_t i) const {
        check_node("fdm::Domain::node_applied_force node", i);
        return applied(i).norm();
    }
    /// Sum of the support reactions over the fixed components of a node group.
    [[nodiscard]] Vec2 reaction(std::string_view group) const {
        Vec2 r = Vec2::Zero();
        for (const std::size_t i : mesh_.node_group(group)) {
            const Vec2 f = node_force(i);
            for (int c = 0; c < 2; ++c)
                if (bc_.is_fixed(i, c)) r[c] -= f[c];
        }
        return r;
    }
    [[nodiscard]] Vec2 node_displacement(std::size_t i) const {
        check_node("fdm::Domain::node_displacement node", i);
        return u_[i];
    }
    [[nodiscard]] Vec2 node_reference_position(std::size_t i) const {
        check_node("fdm::Domain::node_reference_position node", i);
        return x0_[i];
    }
    [[nodiscard]] bool is_fixed(std::size_t i, int component) const {
        check_node("fdm::Domain::is_fixed node", i);
        if (component != 0 && component != 1) fail_input("fdm::Domain::is_fixed component", component, "must be 0 or 1");
        return bc_.is_fixed(i, component);
    }
    [[nodiscard]] std::size_t zone_count() const noexcept { return mesh_.zone_count(); }
    /// Zone stress: the mean of its two overlays, each the weighted mean of its triangles
    /// (weights: the triangle volumes in the current geometry).
    [[nodiscard]] SymTensor zone_stress(std::size_t z) const {
        return fdm::zone_stress<Geometry>(mesh_.zone(z), gx_, gy_, stress_.data() + 4 * z);
    }
    /// Stress of sub-zone triangle t (0..3: abc, acd, abd, bcd) of zone z.
    [[nodiscard]] const SymTensor& triangle_stress(std::size_t z, int t) const {
        check_triangle("fdm::Domain::triangle_stress", z, t);
        return stress_[4 * z + t];
    }
    [[nodiscard]] const state& triangle_state(std::size_t z, int t) const {
        check_triangle("fdm::Domain::triangle_state", z, t);
        return state_[4 * z + t];
    }
    /// Area centroid of zone z in the reference geometry.
    [[nodiscard]] Vec2 zone_centroid(std::size_t z) const { return fdm::zone_centroid(mesh_.zone(z), x0_); }
    [[nodiscard]] const Mesh& mesh() const noexcept { return mesh_; }
    /// Material 0 (the constructor's) and its density.
    [[nodiscard]] const params& material() const noexcept { return mats_.material(0); }
    [[nodiscard]] real density() const noexcept { return mats_.density(0); }
    /// The p-wave speed sqrt(wave_modulus / density), the largest of the materials (m/s).
    [[nodiscard]] real p_wave_speed() const noexcept { return cp_; }
    [[nodiscard]] std::size_t step_count() const noexcept { return steps_; }
    [[nodiscard]] real time() const noexcept { return time_; }
    /// Kinetic energy with the half-step velocities and the physical masses (J, or
    /// J/rad; with mass scaling a pseudo-quantity).
    [[nodiscard]] real kinetic_energy() const { return fdm::kinetic_energy(mass_, v_); }
    /// Sets node i's velocity (e.g. an initial condition); prescribed components keep
    /// their prescribed value.
    void set_node_velocity(std::size_t i, const Vec2& v) {
        require_index("fdm node", i, node_count());
        checks::finite_vector("fdm::Domain::set_node_velocity node", i, "velocity", v);
        for (int c = 0; c < 2; ++c) v_.c(c)[i] = bc_.is_fixed(i, c) ? bc_.vp.c(c)[i] : v[c];
    }
    /// The thread count a step uses (parallel::threads: 1 without OpenMP, below
    /// parallel_zones zones or inside a parallel region).
    [[nodiscard]] int threads() const noexcept { return parallel::threads(zone_count(), parallel_zones); }

private:
    friend struct StateIO<Domain>;  // the state file section (state_io.hpp)
    void check_node(const char* what, std::size_t i) const { checks::index(what, i, node_count()); }
    void check_triangle(const char* what, std::size_t z, int t) const { checks::triangle(what, z, t, zone_count()); }

    /// Adds node i's corner forces of the last step to (fx, fy) and their magnitudes per
    /// component to (ax, ay), in ascending zone order.
    void gather(std::size_t i, real& fx, real& fy, real& ax, real& ay) const noexcept {
        corners_.gather(cf_.data(), i, fx, fy, ax, ay);
    }

    [[nodiscard]] Vec2 applied(std::size_t i) const {
        real fx = 0, fy = 0, ax = 0, ay = 0;
        gather(i, fx, fy, ax, ay);
        return {ax + std::abs(bc_.fext.x[i]) + std::abs(fc_.x[i]) + std::abs(mass_[i] * g_.x()),
                ay + std::abs(bc_.fext.y[i]) + std::abs(fc_.y[i]) + std::abs(mass_[i] * g_.y())};
    }

    void set_inverse_masses(const std::vector<real>& m) {
        inv_mass_.resize(m.size());
        for (std::size_t i = 0; i < m.size(); ++i) inv_mass_[i] = 1 / m[i];
    }

    using Kernel = ZoneKernel<Constitutive, Geometry, Discretization>;
    using Prepared = typename prepared_material<Constitutive>::type;

    std::size_t assign_zones(const std::vector<std::size_t>& zones, std::size_t m) {
        if (steps_ > 0)
            throw state_error(fmt::format("dfcouple: fdm::Domain::assign_material after {} steps: assign the materials "
                                          "before the first step (they set the masses and the critical step)",
                                          steps_));
        mats_.check_index(m);
        for (const std::size_t z : zones) mats_.assign(z, m);
        set_material_dependent();
        if (mass_scaled()) enable_mass_scaling(mass_scaling_dt_);
        return zones.size();
    }

    /// The lumped masses, the critical step (timestep.hpp) and the p-wave speed from
    /// each zone's own density and wave modulus.
    void set_material_dependent() {
        mass_ = lumped_masses<Geometry>(mesh_, x0_, [this](std::size_t z) { return mats_.density_of_zone(z); });
        for (std::size_t i = 0; i < node_count(); ++i)
            if (!(mass_[i] > 0))
                fail_input(fmt::format("fdm node {} mass", i), mass_[i],
                           "must be > 0: the node belongs to no zone (remove it or attach it to a zone)");
        physical_critical_dt_ = critical_dt_ = fdm::critical_dt(mesh_, x0_, mats_);
        cp_ = mats_.max_wave_speed();
        if (!velocity_limit_set_) velocity_limit_ = cp_;
        set_inverse_masses(mass_);
    }

    template <bool Large>
    void step_impl(real dt) {
        const std::size_t nn = node_count(), nz = zone_count();
        const bool atomic = atomic_steps_;
        if (atomic) out_.size(nn, nz, Large);
        const StepArrays<state> a{.zones = corners_.zone_nodes.data(),
                                  .X = gx_.data(),
                                  .Y = gy_.data(),
                                  .VX = v_.x.data(),
                                  .VY = v_.y.data(),
                                  .UX = u_.x.data(),
                                  .UY = u_.y.data(),
                                  .XO = Large ? (atomic ? out_.gx : gx_).data() : nullptr,
                                  .YO = Large ? (atomic ? out_.gy : gy_).data() : nullptr,
                                  .VXO = (atomic ? out_.v : v_).x.data(),
                                  .VYO = (atomic ? out_.v : v_).y.data(),
                                  .UXO = (atomic ? out_.u : u_).x.data(),
                                  .UYO = (atomic ? out_.u : u_).y.data(),
                                  .VPX = bc_.vp.x.data(),
                                  .VPY = bc_.vp.y.data(),
                                  .EX = bc_.fext.x.data(),
                                  .EY = bc_.fext.y.data(),
                                  .CX = fc_.x.data(),
                                  .CY = fc_.y.data(),
                                  .M = mass_.data(),
                                  .IM = inv_mass_.data(),
                                  .FIX = bc_.fixed.data(),
                                  .CB = corners_.begin.data(),
                                  .CO = corners_.corner.data(),
                                  .S = stress_.data(),
                                  .ST = state_.data(),
                                  .SO = (atomic ? out_.stress : stress_).data(),
                                  .STO = (atomic ? out_.state : state_).data(),
                                  .CF = (atomic ? out_.cf : cf_).data(),
                                  .PART = partial_.data(),
                                  .nn = nn,
                                  .nz = nz,
                                  .nblocks = partial_.size(),
                                  .gx = g_.x(),
                                  .gy = g_.y(),
                                  .vlim2 = velocity_limit_ * velocity_limit_};
        const int nt = threads();
        StepOutcome o;
        if (mats_.count() == 1) {
            o = explicit_step<Kernel, Large>(OneMaterial<Prepared>{prepared_material<Constitutive>::get(mats_.material(0))},
                                             damping_, a, dt, nt);
        } else {
            prepared_.clear();
            for (const params& p : mats_.all()) prepared_.push_back(prepared_material<Constitutive>::get(p));
            o = explicit_step<Kernel, Large>(MaterialPerZone<Prepared>{prepared_.data(), mats_.zone_index().data()},
                                             damping_, a, dt, nt);
        }
        if (atomic) {
            // a step that fails is not applied (integrator.hpp): its results stay in out_
            if (o.bad_zone != nz || o.bad_node != nn) throw_step_fault(o, dt, atomic);
            out_.swap_in(v_, u_, gx_, gy_, stress_, state_, cf_, Large);
        }
        ++steps_;
        time_ += dt;
        max_unbalanced_ = std::sqrt(o.max_unb2);
        ratio_ = fdm::unbalanced_ratio(max_unbalanced_, o.sum_applied, nn);
        if (o.bad_zone != nz || o.bad_node != nn) throw_step_fault(o, dt, atomic);
    }

    /// The instability_error of a step that found an inverted zone or a runaway node;
    /// `atomic`: the step was not applied (its results are in out_), else it was.
    [[noreturn]] void throw_step_fault(const StepOutcome& o, real dt, bool atomic) const {
        const std::size_t step = atomic ? steps_ + 1 : steps_;
        const real t = atomic ? time_ + dt : time_;
        const char* applied = atomic ? "the step was not applied" : "the step was applied";
        if (o.bad_zone != zone_count()) {
            const Quad& q = mesh_.zones()[o.bad_zone];
            throw instability_error(fmt::format(
                "dfcouple: fdm step {} (t = {} s): zone {} (nodes {}, {}, {}, {}) has inverted or collapsed in large "
                "strain (a sub-zone triangle's area reached zero): the deformation is too large for the mesh; {}",
                step, t, o.bad_zone, q[0], q[1], q[2], q[3], applied));
        }
        const std::size_t b = o.bad_node;
        const NodeField& v = atomic ? out_.v : v_;
        const real vx = v.x[b], vy = v.y[b], speed2 = vx * vx + vy * vy;
        throw instability_error(fmt::format(
            "dfcouple: fdm step {} (t = {} s, dt = {} s, critical_dt = {} s): node {} at ({}, {}) has velocity "
            "({}, {}) m/s, {} the runaway limit {} m/s: the run is unstable (reduce dt); {}",
            step, t, dt, critical_dt_, b, x0_[b].x(), x0_[b].y(), vx, vy,
            std::isfinite(speed2) ? "above" : "not finite, so not below", velocity_limit_, applied));
    }

    /// The section of the state file: its version and the policy types it records.
    static constexpr std::uint32_t state_version = 3;  // 3: a section of the core state file
    static constexpr std::string_view state_section = "fdm::Domain";
    [[nodiscard]] static constexpr std::array<StateType, 4> policy_types() noexcept {
        return {{{"constitutive model", type_name<Constitutive>()}, {"geometry", type_name<Geometry>()},
                {"damping", type_name<Damping>()}, {"discretization", type_name<Discretization>()}}};
    }
    /// The sizes of the types whose bytes the state holds (a check of the build layout).
    /// The sizes of the types the state stores as raw bytes (which must be trivially copyable).
    static constexpr std::array<std::uint64_t, 3> layout() noexcept {
        static_assert(std::is_trivially_copyable_v<state> && std::is_trivially_copyable_v<params> &&
                          std::is_trivially_copyable_v<Damping>,
                      "fdm::Domain::save needs trivially copyable params, state and damping");
        return {sizeof(params), sizeof(state), sizeof(Damping)};
    }

    Mesh mesh_;
    Materials<Constitutive> mats_;
    std::vector<Prepared> prepared_;    // per material, the constants of the step (several materials)
    Damping damping_;
    std::vector<Vec2> x0_;
    NodeField u_, v_, fc_;              // displacement, velocity, coupling force
    BoundaryConditions<Geometry> bc_;   // fixities, prescribed velocities, external loads
    std::vector<real> gx_, gy_;         // geometry coordinates: x0 in small strain, current in large
    std::vector<real> mass_;            // physical lumped masses
    std::vector<real> inv_mass_;        // 1 / inertial mass (scaled with mass scaling)
    std::vector<SymTensor> stress_;     // 4 per zone
    std::vector<state> state_;          // 4 per zone
    std::vector<real> cf_;              // 8 per zone: corner forces (x, y) of corners a, b, c, d
    CornerLists corners_;               // node -> its corners' offsets into cf_; the zones' nodes, 32-bit
    std::vector<real> partial_;         // per block of node_sum_block nodes: sum of applied force magnitudes
    StepBuffers<state> out_;            // with atomic steps: what a step writes, swapped in when it succeeds
    bool atomic_steps_ = false;         // set_atomic_steps; a mode of this object, not of the state file
    Vec2 g_ = Vec2::Zero();
    real cp_ = 0, critical_dt_ = 0, physical_critical_dt_ = 0, velocity_limit_ = 0;
    real ratio_ = 0, max_unbalanced_ = 0, time_ = 0, mass_scaling_dt_ = 0;
    std::size_t steps_ = 0;
    bool allow_unstable_ = false, large_strain_ = false, velocity_limit_set_ = false;
};

static_assert(ContinuumDomain<Domain<>>);
static_assert(ContinuumDomain<Domain<Elastic, Axisymmetric, NoDamping, ConstantStrain>>);

}  // namespace dfcouple::fdm

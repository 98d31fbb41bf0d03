#pragma once
// dfcouple::dem::Domain: the reference 2D DEM of discs and clumps against segment
// walls. It satisfies dfcouple::DiscreteDomain, so the coupler drives it directly.
//
//   Domain<ContactLaw = LinearContact, Damping = NoDamping>
//
// The front class: it owns the parts below, keeps their invariants (when the lists
// are stale, when the stiffness sums are refreshed, the step counters) and checks
// every input. The parts, each in its own file that says what it owns:
//   particles.hpp       bodies and pebbles (structure of arrays), motion since the pass
//   contact_list.hpp    Verlet lists with the contacts' history; skin test and rebuild
//   force_pass.hpp      the pebble-pair pass (disc fast path, clump path, threads)
//   wall_pass.hpp       the pebble-wall pass (one contact per vertex, hand-over, tunnelling)
//   bond_list.hpp       contact bonds evaluated at any gap until they break
//   force_sink.hpp      the one routine through which a contact force acts on bodies
//   contact_timing.hpp  the correction of a dashpot's jump at contact onset and release
//   energy_accounts.hpp friction, dashpot, damping, breakage and wall-work books
//   integrator.hpp      semi-implicit Euler with the damping policy
//   stable_step.hpp     the critical step from the stiffness sums (rule: timestep.hpp)
//   diagnostics.hpp     energies, momenta, contact statistics, the contact network
//   renumber.hpp        bodies in bin order (sort_bodies)
//   state_io.hpp        the checks of a restored state (restore)
//
// - Shear increments come from the relative DISPLACEMENT of the contact points since
//   the last force pass (a wall's own displacement included: the coupler holds walls
//   still during substeps and moves them between windows); dashpots from velocities
//   at the time of the pass: the stored velocities (half a step behind the positions)
//   advanced by dt/2 with the previous step's acceleration, which makes the dashpot
//   second-order accurate (the restitution error falls as dt^2, not dt).
// - Time step: critical_dt(); integrate() refuses dt > safety x critical_dt() unless
//   DomainOptions::check_stable_step is false, and stops with an instability_error
//   naming the body when the state turns non-finite, a body moves more than its radius
//   in one step, or a pebble goes through a wall (tunnelling).
// - save() / restore(): the whole state to a binary file, or as the section
//   "dem::Domain" of a larger one (core/state.hpp); a restored run continues
//   bit-identically; every restored value is checked before it is used (state_io.hpp).
// - Speed (docs/dem.md, "Where the time goes"): a fast path for bodies that are single
//   discs at their centre, a compact pair list, and OpenMP (when built with it, through
//   core/parallel.hpp) over the pair pass and the body loop of integrate():
//   deterministic for a given thread count.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <numbers>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/concepts.hpp"
#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/parallel.hpp"
#include "dfcouple/core/geometry.hpp"
#include "dfcouple/core/state.hpp"
#include "dfcouple/core/type_name.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/contact/linear_contact.hpp"
#include "dfcouple/dem/bodies.hpp"
#include "dfcouple/dem/bond_list.hpp"
#include "dfcouple/dem/clump.hpp"
#include "dfcouple/dem/contact_list.hpp"
#include "dfcouple/dem/damping.hpp"
#include "dfcouple/dem/diagnostics.hpp"
#include "dfcouple/dem/energy_accounts.hpp"
#include "dfcouple/dem/force_pass.hpp"
#include "dfcouple/dem/integrator.hpp"
#include "dfcouple/dem/options.hpp"
#include "dfcouple/dem/particles.hpp"
#include "dfcouple/dem/renumber.hpp"
#include "dfcouple/dem/stable_step.hpp"
#include "dfcouple/dem/state_io.hpp"
#include "dfcouple/dem/timestep.hpp"
#include "dfcouple/dem/wall_pass.hpp"
#include "dfcouple/dem/walls.hpp"

namespace dfcouple::dem {

template <ContactModel Law = LinearContact, DampingPolicy Damping = NoDamping>
class Domain {
public:
    using law_type = Law;
    using damping_type = Damping;
    using law_params = typename Law::params;
    using law_state = typename Law::state;
    using damping_params = Damping;  ///< the policy is its own parameters (core/damping.hpp)
    using Renumbering = dem::Renumbering;

    explicit Domain(law_params law, DomainOptions options = {}, damping_params damping = {})
        : law_(law), wall_laws_{law}, damp_(damping), opt_(options) {
        Law::validate(law_);
        damp_.validate();
        require_positive("DomainOptions.thickness", opt_.thickness);
        require_finite("DomainOptions.gravity x", opt_.gravity.x());
        require_finite("DomainOptions.gravity y", opt_.gravity.y());
        require_non_negative("DomainOptions.skin", opt_.skin);
        require_positive("DomainOptions.safety", opt_.safety);
        check_safety(opt_.safety, opt_.check_stable_step);
    }

    // --- building ---------------------------------------------------------------------
    /// Room for `bodies` bodies and, when clumps are coming, `pebbles` pebbles in all,
    /// without regrowing the arrays: a large assembly then holds no spare capacity.
    void reserve(std::size_t bodies, std::size_t pebbles = 0) {
        p_.reserve(bodies, pebbles);
        stiff_.reserve(bodies);
        c_.at_build.reserve(std::max(bodies, pebbles));
    }

    /// A disc of radius r and density rho (kg/m^3) centred at x; returns its body index.
    std::size_t add_disc(const Vec2& x, real radius, real density, const Vec2& v = Vec2::Zero(), real omega = 0) {
        require_positive("dem::Domain disc radius", radius);
        require_positive("dem::Domain disc density", density);
        check_point("dem::Domain disc centre", x);
        check_motion("dem::Domain::add_disc", p_.body_count(), v, omega);
        const real m = density * opt_.thickness * std::numbers::pi * radius * radius;
        const index_t b = p_.push_disc(x, radius, m, v, omega);
        stiff_.emplace_back();
        dirty_ = true;
        return b;
    }

    /// A clump of the template's pebbles, rigid, of density rho: its centre of mass (the
    /// centroid of the pebbles' union) is placed at x and the template is turned by
    /// `angle`. Mass and inertia are those of the union (clump.hpp). Returns its body index.
    std::size_t add_clump(const ClumpTemplate& shape, const Vec2& x, real angle, real density,
                          const Vec2& v = Vec2::Zero(), real omega = 0) {
        require_positive("dem::Domain clump density", density);
        require_finite("dem::Domain clump angle", angle);
        check_point("dem::Domain clump centre", x);
        check_motion("dem::Domain::add_clump", p_.body_count(), v, omega);
        const AreaProperties ap = union_properties(shape.pebbles);
        const real m = density * opt_.thickness * ap.area;
        const real j = density * opt_.thickness * ap.polar;
        real bound = 0;
        std::vector<std::pair<Vec2, real>> local;
        local.reserve(shape.pebbles.size());
        for (const Pebble& p : shape.pebbles) {
            bound = std::max(bound, (p.centre - ap.centroid).norm() + p.radius);
            local.emplace_back(p.centre - ap.centroid, p.radius);
        }
        const index_t b = p_.push_clump(local, x, angle, bound, m, j, v, omega);
        stiff_.emplace_back();
        dirty_ = true;
        return b;
    }

    /// A wall from a to b (two-sided; a disc touches its face and its end points), whose
    /// contacts follow wall law `law` (0, the default wall law, or one of add_wall_law).
    std::size_t add_wall(const Vec2& a, const Vec2& b, std::size_t law = 0) {
        check_point("dem::Domain wall end a", a);
        check_point("dem::Domain wall end b", b);
        if (!((b - a).norm() > 0)) fail_input("dem::Domain wall length", (b - a).norm(), "must be > 0");
        require_index("dem::Domain::add_wall law", law, wall_laws_.size());
        walls_.push(a, b, static_cast<std::uint32_t>(law));
        dirty_ = true;
        return walls_.size() - 1;
    }

    // Wall contact laws. Pebble-wall contacts have their own parameters (seed Table 1
    // gives wall stiffnesses; a symmetry axis must be smooth while the particle-soil
    // interface has its friction; a platen may be rough). Wall law 0 is the default of
    // every wall; it starts as the pebble-pebble parameters.
    /// Sets wall law 0, the law of every wall not given another one.
    void set_wall_contact_params(const law_params& p) {
        Law::validate(p);
        wall_laws_[0] = p;
        dirty_ = true;  // the next pass refreshes the stiffness sums of the critical step
    }
    /// Adds a wall law; returns its index for add_wall / set_wall_law.
    std::size_t add_wall_law(const law_params& p) {
        Law::validate(p);
        if (wall_laws_.size() >= (std::size_t{1} << 31)) fail_input("dem::Domain wall law count", wall_laws_.size(), "must be < 2^31");
        wall_laws_.push_back(p);
        return wall_laws_.size() - 1;
    }
    /// Wall w's contacts follow wall law `law` from the next pass on.
    void set_wall_law(std::size_t w, std::size_t law) {
        require_index("dem::Domain::set_wall_law wall", w, walls_.size());
        require_index("dem::Domain::set_wall_law law", law, wall_laws_.size());
        walls_.law[w] = static_cast<std::uint32_t>(law);
        dirty_ = true;
    }
    [[nodiscard]] std::size_t wall_law_count() const noexcept { return wall_laws_.size(); }
    [[nodiscard]] std::size_t wall_law(std::size_t w) const { return walls_.law.at(w); }

    /// The velocity at the next pass keeps its half-step offset from the stored one; the
    /// displacement since the last pass stays the one the old velocity made.
    void set_velocity(std::size_t b, const Vec2& v) {
        require_index("dem::Domain set_velocity body", b, p_.body_count());
        check_motion("dem::Domain::set_velocity", b, v, 0);
        p_.store_displacements();
        p_.bodies.v[b] = v;
    }
    void set_spin(std::size_t b, real omega) {
        require_index("dem::Domain set_spin body", b, p_.body_count());
        check_motion("dem::Domain::set_spin", b, Vec2::Zero(), omega);
        p_.store_displacements();
        p_.bodies.omega[b] = omega;
    }

    /// Renumbers the bodies (and pebbles) in bin order for memory locality (renumber.hpp);
    /// returns the new index of every old body and pebble. For a packing that flows, call
    /// it again every few thousand steps (LAMMPS: every 1000).
    Renumbering sort_bodies() {
        Renumbering out = renumber_bodies(p_, stiff_, c_, bonds_);
        dirty_ = true;  // the next pass rebuilds the neighbour lists and maps the bonds again
        return out;
    }

    // --- DiscreteDomain -----------------------------------------------------------------
    [[nodiscard]] std::size_t wall_count() const noexcept { return walls_.size(); }

    void set_wall(std::size_t w, const WallKinematics& k) {
        require_index("dem::Domain wall", w, walls_.size());
        check_wall(w, k);
        walls_.now[w] = k;
    }

    /// A force pass at the current positions: neighbour lists (rebuilt if needed),
    /// contact forces, wall loads, the stiffness sums of the critical step.
    void compute_forces() {
        // the stiffness sums of critical_dt() (which the stable-step guard reads) are
        // refreshed after each neighbour rebuild and on every 16th pass, not on every pass
        stiff_pass_ = passes_ % 16 == 0;
        if (dirty_ || c_.needs_rebuild(p_, walls_)) {
            rebuild();
            stiff_pass_ = true;
        }
        for (std::size_t w = 0; w < walls_.size(); ++w) {
            walls_.contacts[w].clear();
            walls_.stiffness[w] = 0;
        }
        const PassSetup<Law> s{&law_, wall_laws_.data(), opt_.gravity, stiff_pass_ ? stiff_.data() : nullptr,
                               opt_.correct_contact_timing && p_.last_dt > 0, opt_.energy_accounts};
        // two pebbles through each other: stop before the walls and the bookkeeping, as the
        // wall pass's tunnelling does (no body moved, nothing counted, the motion since
        // the last pass kept, so a second try finds them again)
        if (const std::size_t q = pair_pass_.pairs(p_, c_, s, energy_); q != ForcePass<Law>::no_pair) [[unlikely]]
            ForcePass<Law>::throw_crossed(p_, c_, q, steps_, time_);
        if (!bonds_.empty())
            bonds_.pass(p_, c_, law_, ForceSink{p_.bodies.force.data(), p_.bodies.torque.data(), s.stiff},
                        opt_.energy_accounts, energy_);
        wall_pass_.run(p_, c_, walls_, s, energy_, steps_, time_);
        p_.passed();
        walls_.last = walls_.now;
        if (stiff_pass_) crit_ = -1;  // new stiffness sums: a new estimate
        ++passes_;
    }

    [[nodiscard]] std::span<const WallContact> wall_contacts(std::size_t w) const { return walls_.contacts.at(w); }
    [[nodiscard]] real wall_stiffness(std::size_t w) const { return walls_.stiffness.at(w); }

    /// Advance the bodies by dt with the forces of the last pass (damping applied here).
    /// A refusal (input_error for dt, instability_error for a body) leaves the domain as
    /// it was: the integrator swaps its update in only when no body failed (integrator.hpp).
    void integrate(real dt) {
        check_dt(dt);
        advance(dt, opt_.check_stable_step && (stiff_pass_ || dt != p_.last_dt));
    }

    /// One DEM step: a force pass, then integration by dt. All or nothing: dt is checked
    /// against the stable step of the last refreshing pass before the pass (afterwards
    /// only when there is no estimate yet, at the first pass after a body, wall, bond or
    /// law was added: the estimate of a pass that refreshes the sums is checked at the
    /// next step), and a body that fails the update leaves every body where it was. So
    /// a refused step leaves positions, velocities, contacts with their history, wall
    /// loads, time and counters exactly as they were (except that refusal after the pass
    /// on a fresh domain, which leaves the pass's forces; tunnelling and two pebbles
    /// through each other, found by the pass, belong to the step before, which has
    /// already moved them through; the failing step's pair pass stays done).
    /// docs/reliability.md lists the cases.
    void step(real dt) {
        check_dt(dt);
        const bool estimated = !dirty_ && passes_ > 0;  // the stiffness sums of a refreshing pass
        if (opt_.check_stable_step && estimated) check_stable(dt);
        compute_forces();
        advance(dt, opt_.check_stable_step && !estimated);
    }

    /// The stability limit estimate (s), rule in timestep.hpp, from the stiffness sums
    /// of the last refreshing pass (every neighbour rebuild and every 16th pass).
    /// The stable-step estimate (s). It changes only when a pass refreshes the stiffness
    /// sums (or the bodies, walls or laws change), so it is kept between those: the
    /// coupler asks for it at every step.
    [[nodiscard]] real critical_dt() const {
        if (crit_ >= 0 && !dirty_) return crit_;
        const real dt = critical_step<Law>(p_, stiff_, law_, wall_laws_);
        if (!dirty_) crit_ = dt;
        return dt;
    }
    /// The body that limits critical_dt().
    [[nodiscard]] std::size_t critical_body() const {
        std::size_t b = 0;
        (void)max_omega2<Law>(p_, stiff_, law_, wall_laws_, &b);
        return b;
    }

    // --- state --------------------------------------------------------------------------
    [[nodiscard]] std::size_t body_count() const noexcept { return p_.body_count(); }
    [[nodiscard]] std::size_t pebble_count() const noexcept { return p_.pebble_count(); }
    [[nodiscard]] const BodyArrays& bodies() const noexcept { return p_.bodies; }
    /// The pebbles' centres and radii, pebble_count() of each. While every body is a disc
    /// added by add_disc (no clump yet), pebble p is body p and these are the bodies'
    /// arrays: the domain keeps no pebble arrays then.
    [[nodiscard]] std::span<const Vec2> pebble_positions() const noexcept { return p_.positions(); }
    [[nodiscard]] std::span<const real> pebble_radii() const noexcept { return p_.radii(); }
    /// The body pebble p belongs to.
    [[nodiscard]] std::size_t pebble_body(std::size_t p) const {
        require_index("dem::Domain pebble", p, pebble_count());
        return p_.pbody(static_cast<index_t>(p));
    }
    /// Pebble p's centre in its body's frame, relative to the centre of mass (m).
    [[nodiscard]] Vec2 pebble_offset(std::size_t p) const {
        require_index("dem::Domain pebble", p, pebble_count());
        return p_.implicit ? Vec2(Vec2::Zero()) : p_.pebbles.offset[p];
    }
    [[nodiscard]] const WallKinematics& wall(std::size_t w) const { return walls_.now.at(w); }
    [[nodiscard]] Vec2 position(std::size_t b) const { return p_.bodies.x.at(b); }
    [[nodiscard]] Vec2 velocity(std::size_t b) const { return p_.bodies.v.at(b); }
    [[nodiscard]] real spin(std::size_t b) const { return p_.bodies.omega.at(b); }
    [[nodiscard]] real angle(std::size_t b) const { return p_.bodies.theta.at(b); }
    [[nodiscard]] real mass(std::size_t b) const { return p_.bodies.mass.at(b); }
    [[nodiscard]] real inertia(std::size_t b) const { return p_.bodies.inertia.at(b); }
    /// Unbalanced force of the last pass (contacts + gravity, before damping) (N).
    [[nodiscard]] Vec2 force(std::size_t b) const { return p_.bodies.force.at(b); }
    [[nodiscard]] real torque(std::size_t b) const { return p_.bodies.torque.at(b); }
    [[nodiscard]] const law_params& contact_params() const noexcept { return law_; }
    /// Wall law `law` (0: the default wall law).
    [[nodiscard]] const law_params& wall_contact_params(std::size_t law = 0) const { return wall_laws_.at(law); }
    [[nodiscard]] const DomainOptions& options() const noexcept { return opt_; }
    /// DomainOptions::check_stable_step after construction (the same name in fdm::Domain).
    /// Turning the check on with DomainOptions.safety above 1 is an input_error.
    void set_check_stable_step(bool check) {
        check_safety(opt_.safety, check);
        opt_.check_stable_step = check;
    }
    [[nodiscard]] bool check_stable_step() const noexcept { return opt_.check_stable_step; }
    /// The thread count a pass uses (parallel::threads: 1 without OpenMP, below
    /// parallel_min pairs or inside a parallel region).
    [[nodiscard]] int threads() const noexcept { return parallel::threads(c_.pairs.size(), parallel_min); }
    [[nodiscard]] real time() const noexcept { return time_; }
    [[nodiscard]] std::size_t step_count() const noexcept { return steps_; }
    [[nodiscard]] std::size_t neighbour_builds() const noexcept { return c_.builds; }
    [[nodiscard]] real skin() const noexcept { return c_.skin; }

    /// Bytes the domain's arrays hold now (their capacities): bodies, pebbles, walls,
    /// contact lists, bonds, thread buffers. Between passes the neighbour search holds
    /// nothing; during a rebuild it holds its candidate lists on top.
    [[nodiscard]] std::size_t memory_bytes() const noexcept {
        std::size_t n = p_.memory_bytes() + c_.memory_bytes() + pair_pass_.memory_bytes() +
                        wall_pass_.memory_bytes() + integrator_.memory_bytes();
        const auto add = [&n](const auto& v) { n += v.capacity() * sizeof(v[0]); };
        add(walls_.now); add(walls_.last); add(walls_.at_build); add(walls_.stiffness); add(walls_.contacts);
        for (const auto& c : walls_.contacts) add(c);
        add(stiff_); add(bonds_.bonds);
        return n;
    }

    // --- energy and diagnostics (diagnostics.hpp) ---------------------------------------
    [[nodiscard]] real translational_kinetic_energy() const noexcept { return dem::translational_kinetic_energy(p_); }
    [[nodiscard]] real rotational_kinetic_energy() const noexcept { return dem::rotational_kinetic_energy(p_); }
    [[nodiscard]] real kinetic_energy() const noexcept { return translational_kinetic_energy() + rotational_kinetic_energy(); }
    /// Kinetic energy at the time of the last force pass, for energy balances of leapfrog
    /// runs. Call it right after compute_forces(), dt = the step in use (J).
    [[nodiscard]] real kinetic_energy_at_pass(real dt) const noexcept {
        return dem::kinetic_energy_at_pass<Damping>(p_, damp_, dt);
    }
    [[nodiscard]] real strain_energy() const noexcept { return dem::strain_energy(view()); }
    [[nodiscard]] real gravity_potential_energy() const noexcept { return dem::gravity_potential_energy(p_, opt_.gravity); }
    /// Pebble-pebble contacts of the last pass (bodies in contact at two pebble pairs count twice).
    [[nodiscard]] std::size_t contact_count() const noexcept { return c_.touching_pairs(); }
    /// Pebble-wall contacts of the last pass (after the one-per-vertex rule).
    [[nodiscard]] std::size_t wall_contact_count() const noexcept { return c_.touching_walls(); }
    /// Coordination number (2 N_pp + N_pw) / N_bodies: contacts per body, a wall contact
    /// counted once (at its body), a body-body contact at both bodies.
    [[nodiscard]] real coordination_number() const noexcept {
        if (body_count() == 0) return 0;
        return static_cast<real>(2 * contact_count() + wall_contact_count()) / static_cast<real>(body_count());
    }
    [[nodiscard]] Vec2 momentum() const noexcept { return dem::momentum(p_); }
    /// sum m (x - o) x v + I omega about o (kg m^2/s).
    [[nodiscard]] real angular_momentum(const Vec2& o = Vec2::Zero()) const noexcept {
        return dem::angular_momentum(p_, o);
    }
    template <class F>
        requires std::is_invocable_v<F&, const ContactInfo&>
    void for_each_contact(F&& f) const {
        dem::for_each_contact(view(), std::forward<F>(f));
    }
    /// Friction, dashpot, damping and bond-breakage dissipation and the walls' work since
    /// construction (DomainOptions::energy_accounts). The balance
    ///   kinetic_energy_at_pass(dt) + strain_energy() + gravity_potential_energy()
    ///     + dissipated() - wall_work
    /// stays constant up to the integrator's O(dt^2) error.
    [[nodiscard]] const EnergyAccounts& energy_accounts() const noexcept { return energy_; }
    [[nodiscard]] ContactStatistics contact_statistics() const noexcept { return dem::contact_statistics(view()); }
    [[nodiscard]] real unbalanced_force_ratio() const noexcept { return dem::unbalanced_force_ratio(view()); }

    // --- bonds (bond_list.hpp) ----------------------------------------------------------
    /// Bond pebbles i and j (of two different bodies) at their present gap, which may be
    /// any: the bond holds them in tension and shear until it breaks. A touching pair
    /// keeps its shear force as the bond's. Returns the number of intact bonds.
    std::size_t bond(std::size_t i, std::size_t j, const BondParams& p) {
        require_index("dem::Domain bond pebble i", i, pebble_count());
        require_index("dem::Domain bond pebble j", j, pebble_count());
        const index_t bi = p_.pbody(static_cast<index_t>(i)), bj = p_.pbody(static_cast<index_t>(j));
        if (bi == bj)
            throw input_error(fmt::format("dfcouple: dem::Domain bond: pebbles {} and {} belong to one body ({})", i, j, bi));
        bonds_.insert(bonds_.make(p_, c_, !dirty_, law_, static_cast<index_t>(std::min(i, j)),
                                  static_cast<index_t>(std::max(i, j)), p));
        dirty_ = true;  // the next pass maps the bond onto its candidate pair
        return bonds_.size();
    }

    /// Bond every pair of pebbles of different bodies whose gap is <= `gap` (m, 0: the
    /// touching ones) and for which keep(body_i, body_j) is true, e.g. "same cluster".
    /// `gap` must not exceed the neighbour skin (skin()). Returns the number of new bonds.
    template <class Keep>
        requires std::is_invocable_r_v<bool, Keep, std::size_t, std::size_t>
    std::size_t bond_touching(const BondParams& p, real gap, Keep&& keep) {
        require_non_negative("dem::Domain bond_touching gap", gap);
        if (dirty_ || c_.needs_rebuild(p_, walls_)) rebuild();
        if (gap > c_.skin)
            fail_input("dem::Domain bond_touching gap", gap, fmt::format("must be <= the neighbour skin {:.6g} m", c_.skin));
        std::vector<Bond> fresh;
        for (std::size_t q = 0; q < c_.pairs.size(); ++q) {
            const auto& c = c_.pairs[q];
            if (c_.flags[q] & bonded_bit) continue;
            const real dist = (p_.px(c.j) - p_.px(c.i)).norm();
            if (dist - p_.pr(c.i) - p_.pr(c.j) > gap) continue;
            if (!keep(std::size_t{p_.pbody(c.i)}, std::size_t{p_.pbody(c.j)})) continue;
            fresh.push_back(bonds_.make(p_, c_, !dirty_, law_, c.i, c.j, p));
        }
        if (!fresh.empty()) {
            bonds_.merge(fresh);
            dirty_ = true;
        }
        return fresh.size();
    }
    std::size_t bond_touching(const BondParams& p, real gap = 0) {
        return bond_touching(p, gap, [](std::size_t, std::size_t) { return true; });
    }

    [[nodiscard]] std::size_t bond_count() const noexcept { return bonds_.size(); }
    /// Bonds broken so far in tension (normal strength exceeded) and in shear.
    [[nodiscard]] std::size_t broken_bonds_tension() const noexcept { return bonds_.broken_tension; }
    [[nodiscard]] std::size_t broken_bonds_shear() const noexcept { return bonds_.broken_shear; }
    [[nodiscard]] std::size_t broken_bond_count() const noexcept { return bonds_.broken_tension + bonds_.broken_shear; }
    /// The intact bonds (sorted by pebble pair) with the forces of the last pass.
    [[nodiscard]] std::vector<BondInfo> bonds() const { return bonds_.infos(); }

    // --- save / restore (core/state.hpp) -------------------------------------------------
    /// Writes the whole state (parameters, bodies, pebbles, walls, contact lists with their
    /// history, bonds, energy accounts, time and counters) to a binary file.
    void save(const std::filesystem::path& path) const { save_state_file(*this, path); }
    /// Writes the state as the section "dem::Domain" of a larger state file.
    void save(StateWriter& w) const {
        w.begin_part(state_section, policy_types(), state_version, layout());
        io(w, *this);
        w.end_section();
    }
    /// Replaces this domain's whole state by the one in the file (same Law and Damping
    /// types, same build); io_error naming the path (and both types) when the file does
    /// not fit, or naming the field, index and value that a valid state cannot hold
    /// (state_io.hpp: every value is checked as the API checks it, every index and flag
    /// against its arrays). The domain is unchanged when it throws.
    void restore(const std::filesystem::path& path) { restore_state_file(*this, path); }
    /// Reads the section "dem::Domain" of a larger state file (see restore(path)).
    void restore(StateReader& r) {
        static constexpr const char* what[] = {"sizeof(law params)", "sizeof(law state)", "sizeof(damping params)",
                                               "sizeof(pair contact)"};
        r.part(state_section, policy_types(), state_version, layout(), what);
        Domain tmp(*this);
        io(r, tmp);
        r.end_section();
        StateIO<Domain>::check(tmp, r.path());  // every value, index and flag, before they are used
        tmp.p_.update_discs();
        tmp.p_.update_inverse();
        StateIO<Domain>::check_step(tmp, r.path());
        tmp.c_.forget_span();  // the pair list is another one now
        tmp.crit_ = -1;
        *this = std::move(tmp);
    }

private:
    friend struct StateIO<Domain>;  // the checks of a restored state (state_io.hpp)
    static constexpr std::uint32_t state_version = 8;  // 8: wall laws per wall
    static constexpr std::string_view state_section = "dem::Domain";
    static constexpr std::array<StateType, 2> policy_types() noexcept {
        return {{{"contact law", type_name<Law>()}, {"damping", type_name<Damping>()}}};
    }
    /// The sizes of the types whose bytes the state holds (a check of the build layout).
    /// The sizes of the types the state stores as raw bytes (which must be trivially copyable).
    static constexpr std::array<std::uint64_t, 4> layout() noexcept {
        static_assert(std::is_trivially_copyable_v<law_params> && std::is_trivially_copyable_v<law_state> &&
                          std::is_trivially_copyable_v<damping_params>,
                      "dem::Domain::save needs trivially copyable law parameters, law state and damping parameters");
        return {sizeof(law_params), sizeof(law_state), sizeof(damping_params), sizeof(PairContact<Law>)};
    }

    /// One list of the members, for writing (W = StateWriter, D = const Domain) and
    /// reading (StateReader, Domain). Scratch buffers (candidates, hits, new lists, the
    /// cell grid, thread buffers) are rebuilt when needed and are not part of the state.
    template <class IO, class D>
    static void io(IO& s, D& d) {
        s.value(d.law_);
        s.vector(d.wall_laws_);
        s.value(d.damp_);
        if constexpr (std::is_const_v<D>)
            s.value(state_bytes(d.opt_));  // the padding zeroed: one state, one file
        else
            read_options(s, d.opt_);  // its flags checked as bytes (state_io.hpp)
        Particles::io(s, d.p_);
        s.vector(d.walls_.now);
        s.vector(d.walls_.last);
        s.vector(d.walls_.at_build);
        s.vector(d.walls_.stiffness);
        s.vector(d.walls_.law);
        std::size_t nw = d.walls_.contacts.size();
        s.count(nw, sizeof(std::uint64_t));
        if constexpr (!std::is_const_v<D>) d.walls_.contacts.resize(static_cast<std::size_t>(nw));
        for (auto& c : d.walls_.contacts) s.vector(c);
        s.vector(d.stiff_);
        ContactList<Law>::io(s, d.c_);
        BondList<Law>::io(s, d.bonds_);
        s.value(d.energy_);
        s.flag(d.dirty_, "the lists-stale flag");
        s.flag(d.stiff_pass_, "the stiffness-pass flag");
        s.value(d.time_);
        s.value(d.steps_);
        s.value(d.passes_);
    }

    /// A safety factor above 1 allows steps above the critical one: only for a stability
    /// study, with the stable-step check off.
    static void check_safety(real safety, bool checked) {
        if (checked && safety > 1)
            fail_input("DomainOptions.safety", safety,
                       "must be <= 1 while the stable-step check is on (a step above critical_dt() is unstable); set "
                       "DomainOptions.check_stable_step = false for a stability study");
    }
    /// A body's velocity and spin as given: finite, else an input_error naming the call,
    /// the body and the value.
    static void check_motion(const char* what, std::size_t b, const Vec2& v, real omega) {
        if (std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(omega)) [[likely]]
            return;
        if (!std::isfinite(omega)) fail_input(fmt::format("{} body {} spin", what, b), omega, "must be finite");
        fail_input(fmt::format("{} body {} velocity", what, b), fmt::format("({}, {})", v.x(), v.y()), "must be finite");
    }
    /// Wall w's ends and end velocities: finite (formatted only for a wall that fails).
    static void check_wall(std::size_t w, const WallKinematics& k) {
        if (std::isfinite(k.a.x() + k.a.y() + k.b.x() + k.b.y() + k.va.x() + k.va.y() + k.vb.x() + k.vb.y()))
            [[likely]] return;
        const std::pair<const char*, const Vec2*> parts[] = {{"end a", &k.a}, {"end b", &k.b},
                                                             {"end a velocity", &k.va}, {"end b velocity", &k.vb}};
        for (const auto& [name, x] : parts)
            if (!(std::isfinite(x->x()) && std::isfinite(x->y())))
                fail_input(fmt::format("dem::Domain::set_wall wall {} {}", w, name),
                           fmt::format("({}, {})", x->x(), x->y()), "must be finite");
        // finite parts whose sum overflowed: nothing to refuse
    }

    static void check_dt(real dt) {
        if (!(std::isfinite(dt) && dt > 0)) fail_input("dem::Domain step dt", dt, "must be finite and > 0");
    }
    /// dt <= safety x critical_dt(), else the input_error of the stable-step check.
    void check_stable(real dt) const {
        const real crit = critical_dt();
        if (dt > opt_.safety * crit) {
            throw input_error(fmt::format(
                "dfcouple: dem::Domain step dt = {:.6g} s exceeds the stable limit safety x critical_dt = {:.6g} x "
                "{:.6g} = {:.6g} s (body {} limits it); reduce dt, or set DomainOptions.check_stable_step = false "
                "for a stability study",
                dt, opt_.safety, crit, opt_.safety * crit, critical_body()));
        }
    }
    /// The update by dt (the stable-step check first when `check`); nothing changes when it throws.
    void advance(real dt, bool check) {
        if (check) check_stable(dt);
        const bool discs = p_.implicit || (p_.discs && !dirty_);
        const IntegrationResult r = integrator_.run(p_, c_, damp_, opt_.energy_accounts, dt, discs, energy_);
        if (r.fault == BodyFault::non_finite)
            throw instability_error(fmt::format(
                "dfcouple: dem::Domain body {} has a non-finite state at step {} (t = {:.6g} s, dt = {:.6g} s): "
                "the run is unstable; reduce dt (critical_dt estimate {:.6g} s); the step was not applied",
                r.body, steps_, time_, dt, critical_dt()));
        if (r.fault == BodyFault::moved_too_far) {
            const Vec2 v = r.velocity;
            throw instability_error(fmt::format(
                "dfcouple: dem::Domain body {} moved {:.6g} m in the refused step, more than its radius {:.6g} m, "
                "at step {} (t = {:.6g} s, dt = {:.6g} s, speed {:.6g} m/s): the run is unstable or the step too "
                "large (critical_dt estimate {:.6g} s); the step was not applied",
                r.body, (dt * v).norm(), p_.bodies.radius[r.body], steps_, time_, dt, v.norm(), critical_dt()));
        }
        time_ += dt;
        ++steps_;
    }

    static void check_point(const char* field, const Vec2& x) {
        // set_wall runs for every interface wall at every coupled step: the field names
        // are formatted only for the message of a point that fails
        if (std::isfinite(x.x()) && std::isfinite(x.y())) return;
        require_finite(fmt::format("{} x", field), x.x());
        require_finite(fmt::format("{} y", field), x.y());
    }

    [[nodiscard]] DemView<Law> view() const noexcept { return {p_, c_, bonds_, walls_, law_, wall_laws_}; }

    void rebuild() {
        c_.rebuild(p_, walls_, opt_.skin);
        dirty_ = false;
        bonds_.map(c_);
    }

    law_params law_;
    std::vector<law_params> wall_laws_;  ///< wall law 0 (the default) first; WallArrays::law indexes it
    [[no_unique_address]] damping_params damp_;
    DomainOptions opt_;
    Particles p_;
    WallArrays walls_;
    ContactList<Law> c_;
    BondList<Law> bonds_;
    ForcePass<Law> pair_pass_;
    WallPass<Law> wall_pass_;
    Integrator<Damping> integrator_;
    std::vector<BodyStiffness> stiff_;  ///< stiffness sums of the last refreshing pass (stable_step.hpp)
    EnergyAccounts energy_;
    bool dirty_ = true;       ///< the lists are stale (a body, wall or bond was added, the bodies renumbered)
    bool stiff_pass_ = true;  ///< the last pass refreshed the stiffness sums (stiff_)
    mutable real crit_ = -1;  ///< critical_dt() since the last refreshing pass; < 0: not known
    real time_ = 0;
    std::size_t steps_ = 0, passes_ = 0;
};

static_assert(DiscreteDomain<Domain<>>);
static_assert(DiscreteDomain<Domain<LinearContact, LocalDamping>>);

}  // namespace dfcouple::dem

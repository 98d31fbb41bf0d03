#pragma once
// dfcouple::dem::Domain: the reference 2D DEM of discs and clumps against segment
// walls. It satisfies dfcouple::DiscreteDomain, so the coupler drives it directly.
//
//   Domain<ContactLaw = LinearContact, Damping = NoDamping>
//
// - Bodies (discs and clumps) and their pebbles in structure-of-arrays storage
//   (bodies.hpp, clump.hpp); masses are density x area x thickness.
// - Walls: segments with moving end points (walls.hpp), one contact per shared vertex.
// - Neighbours: cell grid + Verlet lists with a skin (neighbours.hpp); the law's
//   per-contact state is kept across steps and across rebuilds.
// - Contacts: every contact goes through one routine that applies -F^[C] to side 1
//   and +F^[C] to side 2 at one point (walls record F^[C]), so action-reaction and
//   moment balance hold by construction.
// - Shear increments come from the relative DISPLACEMENT of the contact points since
//   the last force pass (a wall's own displacement included: the coupler holds walls
//   still during substeps and moves them between windows); dashpots from velocities
//   at the time of the pass: the stored velocities (half a step behind the positions)
//   advanced by dt/2 with the previous step's acceleration, which makes the dashpot
//   second-order accurate (the restitution error falls as dt^2, not dt).
// - Integration: semi-implicit Euler (v += dt F/m; x += dt v), i.e. leapfrog with
//   velocities half a step behind positions; exact for linear and angular momentum.
// - Time step: critical_dt() (timestep.hpp); integrate() refuses dt > safety x
//   critical_dt() unless DomainOptions::check_stable_step is false, and stops with an
//   instability_error naming the body when the state turns non-finite, a body moves
//   more than its radius in one step, or a pebble goes through a wall (tunnelling).
// - Bonds (bond(), bond_touching()): a list of bonded pebble pairs evaluated in every
//   force pass at any gap, in tension too, until the bond breaks at its normal
//   (tensile) or shear strength; the pair then continues as an ordinary contact of
//   the law, and a pair that touches for the first time later is unbonded.
// - Read-only views: for_each_contact() (the contact network of the last pass),
//   energy_accounts() (friction, dashpot and damping dissipation, bond breakage, wall
//   work), contact_statistics(), unbalanced_force_ratio().
// - save() / restore(): the whole state to a binary file (state.hpp); a restored run
//   continues bit-identically.
// - Speed (docs/dem.md, "Where the time goes"): a fast path for bodies that are single
//   discs at their centre, a compact pair list, and OpenMP (when built with it) over the
//   pair pass (per-thread force buffers added in thread order) and the body loop of
//   integrate(): deterministic for a given thread count.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <numbers>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "dfcouple/core/concepts.hpp"
#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/geometry.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/couple/linear_contact.hpp"
#include "dfcouple/dem/bodies.hpp"
#include "dfcouple/dem/clump.hpp"
#include "dfcouple/dem/damping.hpp"
#include "dfcouple/dem/neighbours.hpp"
#include "dfcouple/dem/state.hpp"
#include "dfcouple/dem/timestep.hpp"
#include "dfcouple/dem/walls.hpp"

namespace dfcouple::dem {

struct DomainOptions {
    real thickness = 1;              ///< slice thickness (m): masses and inertias are per this thickness
    Vec2 gravity = Vec2::Zero();     ///< (m/s^2)
    real skin = 0;                   ///< Verlet skin (m); 0: half the smallest pebble radius
    real safety = 0.5;               ///< a step may be at most safety x critical_dt()
    bool check_stable_step = true;   ///< false: no refusal (stability studies); runaway is still detected
    bool energy_accounts = true;     ///< false: no friction / dashpot / damping / wall-work bookkeeping in the passes
    /// true: the part of a contact force that jumps when a contact starts or ends (a
    /// dashpot's c v: the law evaluated at zero overlap) is charged for the part of the
    /// step the contact really lasted (docs/dem.md, "Contact timing"); this makes the
    /// restitution error second order in dt instead of first order. false: the plain
    /// sampled scheme (as LAMMPS), e.g. for like-for-like comparisons.
    bool correct_contact_timing = true;
};

/// What kind of contact a ContactInfo describes.
enum class ContactKind : unsigned char { pebble_pebble, pebble_wall };

/// One contact of the last force pass, as for_each_contact() reports it.
struct ContactInfo {
    static constexpr std::size_t no_body = static_cast<std::size_t>(-1);
    ContactKind kind = ContactKind::pebble_pebble;
    std::size_t pebble1 = 0, body1 = 0;  ///< side 1: a pebble and its body
    std::size_t side2 = 0;               ///< the other pebble (pebble_pebble) or the wall (pebble_wall)
    std::size_t body2 = no_body;         ///< body of the other pebble; no_body for a wall
    Vec2 point = Vec2::Zero();           ///< contact point: middle of the overlap, or the closest point on the wall
    Vec2 normal = Vec2::UnitY();         ///< unit normal, side 1 -> side 2
    Vec2 force = Vec2::Zero();           ///< F^[C], the force on side 2 (side 1 receives -force) (N)
    real normal_force = 0;               ///< force . normal, > 0 in compression (N)
    real shear_force = 0;                ///< force . perp(normal) (N)
    real overlap = 0;                    ///< > 0 in contact; <= 0 only for a bond held in tension (m)
    bool bonded = false;                 ///< an intact bond
};

/// Strength and stiffness of a bond between two pebbles.
struct BondParams {
    real normal_strength = 0;  ///< tensile force at which it breaks (N), > 0
    real shear_strength = 0;   ///< shear force at which it breaks (N), > 0
    real kn = 0;  ///< normal stiffness in tension (N/m); 0: the law's normal stiffness at zero overlap
    real ks = 0;  ///< shear stiffness (N/m); 0: the law's shear stiffness at zero overlap
};

/// One intact bond as bonds() reports it.
struct BondInfo {
    std::size_t pebble1 = 0, pebble2 = 0;
    real normal_force = 0, shear_force = 0;  ///< of the last pass (N), normal > 0 in compression
    real gap = 0;                            ///< centre distance - radii (m), < 0 when overlapping
};

/// Energy bookkeeping since construction (J); all terms >= 0 except wall_work.
struct EnergyAccounts {
    real friction = 0;       ///< slip work at the Coulomb limit: -(F_s,old + F_s) du_s / 2 - (F_s^2 - F_s,old^2) / (2 k_s)
    real dashpot = 0;        ///< viscous contact dashpots: c (V.n)^2 dt
    real local_damping = 0;  ///< work taken out by the damping policy: -(dF . v + dT omega) dt
    real bond_breakage = 0;  ///< strain energy a bond held when it broke, minus what the contact keeps
    real wall_work = 0;      ///< work done by the walls on the discs: -F^[C] . (wall point displacement)
    [[nodiscard]] real dissipated() const noexcept { return friction + dashpot + local_damping + bond_breakage; }
};

/// Contact force and overlap statistics of the last pass (pebble-pebble, pebble-wall and bonds).
struct ContactStatistics {
    std::size_t contacts = 0;  ///< contacts counted (touching, or bonded)
    real mean_force = 0, max_force = 0;      ///< |F^[C]| (N)
    real mean_overlap = 0, max_overlap = 0;  ///< over the contacts with overlap > 0 (m)
};

template <ContactModel Law = LinearContact, DampingPolicy Damping = NoDamping>
class Domain {
public:
    using law_type = Law;
    using damping_type = Damping;
    using law_params = typename Law::params;
    using law_state = typename Law::state;
    using damping_params = typename Damping::params;

    explicit Domain(law_params law, DomainOptions options = {}, damping_params damping = {})
        : law_(law), wall_law_(law), damp_(damping), opt_(options) {
        Law::validate(law_);
        Damping::validate(damp_);
        require_positive("DomainOptions.thickness", opt_.thickness);
        require_finite("DomainOptions.gravity x", opt_.gravity.x());
        require_finite("DomainOptions.gravity y", opt_.gravity.y());
        require_non_negative("DomainOptions.skin", opt_.skin);
        require_positive("DomainOptions.safety", opt_.safety);
    }

    // --- building ---------------------------------------------------------------------
    /// Room for `bodies` bodies and, when clumps are coming, `pebbles` pebbles in all,
    /// without regrowing the arrays: a large assembly then holds no spare capacity.
    void reserve(std::size_t bodies, std::size_t pebbles = 0) {
        for (auto* v : {&bodies_.x, &bodies_.v, &bodies_.force}) v->reserve(bodies);
        for (auto* v : {&bodies_.omega, &bodies_.theta, &bodies_.radius, &bodies_.mass, &bodies_.inertia,
                        &bodies_.torque})
            v->reserve(bodies);
        kick_.reserve(bodies);
        stiff_.reserve(bodies);
        inverse_.reserve(bodies);
        if (pebbles > 0) {  // discs alone keep no pebble arrays (implicit_)
            bodies_.first_pebble.reserve(bodies);
            bodies_.pebble_count.reserve(bodies);
            pebbles_.x.reserve(pebbles);
            pebbles_.offset.reserve(pebbles);
            pebbles_.radius.reserve(pebbles);
            pebbles_.body.reserve(pebbles);
        }
        p_at_build_.reserve(std::max(bodies, pebbles));
    }

    /// A disc of radius r and density rho (kg/m^3) centred at x; returns its body index.
    std::size_t add_disc(const Vec2& x, real radius, real density, const Vec2& v = Vec2::Zero(), real omega = 0) {
        require_positive("dem::Domain disc radius", radius);
        require_positive("dem::Domain disc density", density);
        check_point("dem::Domain disc centre", x);
        const real m = density * opt_.thickness * std::numbers::pi * radius * radius;
        const auto b = static_cast<index_t>(bodies_.size());
        if (!implicit_) {
            bodies_.first_pebble.push_back(static_cast<index_t>(pebbles_.size()));
            bodies_.pebble_count.push_back(1);
            pebbles_.push(x, Vec2::Zero(), radius, b);
        }
        bodies_.push(x, v, omega, 0, radius, m, 0.5 * m * radius * radius);
        grow_body_arrays();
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
        const AreaProperties ap = union_properties(shape.pebbles);
        const real m = density * opt_.thickness * ap.area;
        const real j = density * opt_.thickness * ap.polar;
        real bound = 0;
        for (const Pebble& p : shape.pebbles) bound = std::max(bound, (p.centre - ap.centroid).norm() + p.radius);
        make_pebbles_explicit();
        const auto b = static_cast<index_t>(bodies_.size());
        bodies_.first_pebble.push_back(static_cast<index_t>(pebbles_.size()));
        bodies_.pebble_count.push_back(static_cast<index_t>(shape.pebbles.size()));
        bodies_.push(x, v, omega, angle, bound, m, j);
        for (const Pebble& p : shape.pebbles) {
            const Vec2 local = p.centre - ap.centroid;
            pebbles_.push(x + rotate(local, angle), local, p.radius, b);
        }
        grow_body_arrays();
        dirty_ = true;
        return b;
    }

    /// A wall from a to b (two-sided; a disc touches its face and its end points).
    std::size_t add_wall(const Vec2& a, const Vec2& b) {
        check_point("dem::Domain wall end a", a);
        check_point("dem::Domain wall end b", b);
        if (!((b - a).norm() > 0)) fail_input("dem::Domain wall length", (b - a).norm(), "must be > 0");
        walls_.push(a, b);
        dirty_ = true;
        return walls_.size() - 1;
    }

    /// Separate law parameters for pebble-wall contacts (seed Table 1 has its own wall
    /// stiffnesses); by default they are the pebble-pebble parameters.
    void set_wall_contact_params(const law_params& p) {
        Law::validate(p);
        wall_law_ = p;
    }

    /// The velocity at the next pass keeps its half-step offset from the stored one; the
    /// displacement since the last pass stays the one the old velocity made.
    void set_velocity(std::size_t b, const Vec2& v) {
        require_index("dem::Domain set_velocity body", b, bodies_.size());
        store_displacements();
        bodies_.v[b] = v;
    }
    void set_spin(std::size_t b, real omega) {
        require_index("dem::Domain set_spin body", b, bodies_.size());
        store_displacements();
        bodies_.omega[b] = omega;
    }

    // --- renumbering -------------------------------------------------------------------
    /// Renumbers the bodies in bin order, and their pebbles with them (a body's pebbles
    /// stay consecutive): square bins of the largest body diameter, taken row by row
    /// along the longer side of the bodies' bounding box, each row in the same direction.
    /// The pair pass walks the bodies in index order, so a contact's two bodies are then
    /// near in memory and the bodies it needs at a time (about three rows) stay in cache,
    /// as when LAMMPS sorts its atoms into bins; the partners in the next row then also
    /// come in ascending order (with every other row backwards, they would run against
    /// the sweep: 3 % slower at 160 000 discs). Contacts keep their history, bonds and walls
    /// their state; the physics is unchanged, the forces are summed in another order.
    /// Returns the new index of every old body and pebble. Ties keep the old order, so the
    /// result is deterministic, and sorting a sorted domain changes nothing. For a packing
    /// that flows, call it again every few thousand steps (LAMMPS: every 1000).
    struct Renumbering {
        std::vector<std::size_t> body;    ///< new index of old body b
        std::vector<std::size_t> pebble;  ///< new index of old pebble p
    };
    Renumbering sort_bodies() {
        const std::size_t nb = bodies_.size(), np = pebble_count();
        Renumbering out;
        out.body.resize(nb);
        out.pebble.resize(np);
        if (nb == 0) return out;
        Vec2 lo = bodies_.x[0], hi = bodies_.x[0];
        real bin = 0;
        for (std::size_t b = 0; b < nb; ++b) {
            lo = lo.cwiseMin(bodies_.x[b]);
            hi = hi.cwiseMax(bodies_.x[b]);
            bin = std::max(bin, 2 * bodies_.radius[b]);
        }
        const int along = hi.x() - lo.x() >= hi.y() - lo.y() ? 0 : 1;  // rows along the longer side
        const auto cell = [&](const Vec2& x, int axis) {  // >= 0, finite: positions are checked
            return static_cast<std::uint64_t>(std::min((x[axis] - lo[axis]) / bin, 1.0e9));
        };
        const std::uint64_t per_row = cell(hi, along) + 1;
        std::vector<std::pair<std::uint64_t, index_t>> key(nb);
        for (std::size_t b = 0; b < nb; ++b) {
            const std::uint64_t row = cell(bodies_.x[b], 1 - along), c = cell(bodies_.x[b], along);
            key[b] = {row * per_row + c, static_cast<index_t>(b)};
        }
        std::sort(key.begin(), key.end());
        std::vector<index_t> order(nb), porder;  // old index of new body k, of new pebble k
        porder.reserve(np);
        for (std::size_t k = 0; k < nb; ++k) {
            const index_t b = key[k].second;
            order[k] = b;
            out.body[b] = k;
            const index_t p0 = implicit_ ? b : bodies_.first_pebble[b];
            const index_t p1 = implicit_ ? b + 1 : p0 + bodies_.pebble_count[b];
            for (index_t p = p0; p < p1; ++p) {
                out.pebble[p] = porder.size();
                porder.push_back(p);
            }
        }
        release(key);
        const auto by = [](const std::vector<index_t>& o) {
            return [&o](auto& v) {
                if (v.size() != o.size()) return;  // not held now (du_, dth_, p_at_build_)
                std::remove_reference_t<decltype(v)> t(v.size());
                for (std::size_t k = 0; k < o.size(); ++k) t[k] = v[o[k]];
                v.swap(t);
            };
        };
        const auto body_perm = by(order);
        body_perm(bodies_.x); body_perm(bodies_.v); body_perm(bodies_.omega); body_perm(bodies_.theta);
        body_perm(bodies_.radius); body_perm(bodies_.mass); body_perm(bodies_.inertia); body_perm(bodies_.force);
        body_perm(bodies_.torque); body_perm(bodies_.pebble_count);
        body_perm(du_); body_perm(dth_); body_perm(stiff_); body_perm(inverse_); body_perm(kick_);
        index_t first = 0;
        for (std::size_t k = 0; k < bodies_.first_pebble.size(); ++k) {
            bodies_.first_pebble[k] = first;
            first += bodies_.pebble_count[k];
        }
        const auto pebble_perm = by(porder);  // empty pebble arrays (implicit_) stay empty
        pebble_perm(pebbles_.x); pebble_perm(pebbles_.offset); pebble_perm(pebbles_.radius);
        pebble_perm(pebbles_.body); pebble_perm(p_at_build_);
        for (index_t& b : pebbles_.body) b = static_cast<index_t>(out.body[b]);
        // pairs keep i < j: exchanging the sides leaves a contact-frame state as it is
        // (n and perp(n) turn over with the force on side 2), so the state moves unchanged
        const auto renumber = [&out](index_t& i, index_t& j) {
            i = static_cast<index_t>(out.pebble[i]);
            j = static_cast<index_t>(out.pebble[j]);
            if (i > j) std::swap(i, j);
        };
        std::vector<index_t> q(pp_.size());
        for (std::size_t c = 0; c < pp_.size(); ++c) {
            renumber(pp_[c].i, pp_[c].j);
            q[c] = static_cast<index_t>(c);
        }
        std::sort(q.begin(), q.end(), [this](index_t a, index_t b) {
            return pair_key(pp_[a].i, pp_[a].j) < pair_key(pp_[b].i, pp_[b].j);
        });
        const auto pair_perm = by(q);
        pair_perm(pp_);
        pair_perm(ppf_);
        release(q);
        span_build_ = no_span;
        for (WallPair& c : pw_) c.pebble = static_cast<index_t>(out.pebble[c.pebble]);
        std::sort(pw_.begin(), pw_.end(),
                  [](const WallPair& a, const WallPair& b) { return pair_key(a.pebble, a.wall) < pair_key(b.pebble, b.wall); });
        for (Bond& b : bonds_) renumber(b.i, b.j);
        std::sort(bonds_.begin(), bonds_.end(),
                  [](const Bond& a, const Bond& b) { return pair_key(a.i, a.j) < pair_key(b.i, b.j); });
        dirty_ = true;  // the next pass rebuilds the neighbour lists and maps the bonds again
        return out;
    }

    // --- DiscreteDomain -----------------------------------------------------------------
    [[nodiscard]] std::size_t wall_count() const noexcept { return walls_.size(); }

    void set_wall(std::size_t w, const WallKinematics& k) {
        require_index("dem::Domain wall", w, walls_.size());
        check_point("dem::Domain wall end a", k.a);
        check_point("dem::Domain wall end b", k.b);
        walls_.now[w] = k;
    }

    /// A force pass at the current positions: neighbour lists (rebuilt if needed),
    /// contact forces, wall loads, the stiffness sums of the critical step.
    void compute_forces() {
        // the stiffness sums of critical_dt() (which the stable-step guard reads) are
        // refreshed after each neighbour rebuild and on every 16th pass, not on every pass
        stiff_pass_ = passes_ % 16 == 0;
        if (dirty_ || needs_rebuild()) {
            rebuild();
            stiff_pass_ = true;
        }
        for (std::size_t w = 0; w < walls_.size(); ++w) {
            walls_.contacts[w].clear();
            walls_.stiffness[w] = 0;
        }
        pair_contacts();
        if (!bonds_.empty()) bond_pass();
        wall_contacts_pass();
        if (unpassed_ >= 2) {  // the stored displacements are consumed
            release(du_);
            release(dth_);
        }
        unpassed_ = 0;
        walls_.last = walls_.now;
        ++passes_;
    }

    [[nodiscard]] std::span<const WallContact> wall_contacts(std::size_t w) const { return walls_.contacts.at(w); }
    [[nodiscard]] real wall_stiffness(std::size_t w) const { return walls_.stiffness.at(w); }

    /// Advance the bodies by dt with the forces of the last pass (damping applied here).
    void integrate(real dt) {
        if (!(std::isfinite(dt) && dt > 0)) fail_input("dem::Domain step dt", dt, "must be finite and > 0");
        if (opt_.check_stable_step && (stiff_pass_ || dt != last_dt_)) {
            const real crit = critical_dt();
            if (dt > opt_.safety * crit) {
                throw input_error(fmt::format(
                    "dfcouple: dem::Domain step dt = {:.6g} s exceeds the stable limit safety x critical_dt = {:.6g} x "
                    "{:.6g} = {:.6g} s (body {} limits it); reduce dt, or set DomainOptions.check_stable_step = false "
                    "for a stability study",
                    dt, opt_.safety, crit, opt_.safety * crit, critical_body()));
            }
        }
        const std::size_t nb = bodies_.size();
        const bool discs = implicit_ || (discs_ && !dirty_);
        store_displacements();  // a second step without a pass: the displacements add up in du_, dth_
        const BodyPointers h = body_pointers();
        real moved2 = 0;  // largest squared pebble displacement since the neighbour build
        std::size_t bad = nb;
        int why = 0;
#ifdef _OPENMP
        const int nt = omp_get_max_threads();
        if (nt > 1 && nb >= parallel_min && !omp_in_parallel()) {
            // bodies in static chunks; the damping work summed per thread, then in thread order
            thread_energy_.assign(static_cast<std::size_t>(nt), EnergyAccounts{});
            std::vector<std::size_t> first(static_cast<std::size_t>(nt), nb);
            std::vector<int> code(static_cast<std::size_t>(nt), 0);
            std::vector<real> moved(static_cast<std::size_t>(nt), 0);
            int team = 1;
#pragma omp parallel num_threads(nt)
            {
                const auto t = static_cast<std::size_t>(omp_get_thread_num());
#pragma omp single nowait
                team = omp_get_num_threads();
                // the thread's sums in locals: slots next to another thread's would share
                // a cache line that both write on every body
                real ed = 0, d2 = 0;
#pragma omp for schedule(static)
                for (std::size_t b = 0; b < nb; ++b) {
                    const int c = advance(h, b, dt, discs, ed, d2);
                    if (c != 0 && first[t] == nb) {
                        first[t] = b;
                        code[t] = c;
                    }
                }
                thread_energy_[t].local_damping = ed;
                moved[t] = d2;
            }
            for (std::size_t t = 0; t < static_cast<std::size_t>(team); ++t) {
                energy_.local_damping += thread_energy_[t].local_damping;
                moved2 = std::max(moved2, moved[t]);
                if (first[t] < bad) {
                    bad = first[t];
                    why = code[t];
                }
            }
        } else
#endif
        {
            for (std::size_t b = 0; b < nb; ++b) {
                why = advance(h, b, dt, discs, energy_.local_damping, moved2);
                if (why != 0) {
                    bad = b;
                    break;
                }
            }
        }
        if (bad < nb) {
            const std::size_t b = bad;
            if (why == 1)
                throw instability_error(fmt::format(
                    "dfcouple: dem::Domain body {} has a non-finite state at step {} (t = {:.6g} s, dt = {:.6g} s): "
                    "the run is unstable; reduce dt (critical_dt estimate {:.6g} s)",
                    b, steps_, time_, dt, critical_dt()));
            const Vec2 dx = dt * bodies_.v[b];
            throw instability_error(fmt::format(
                "dfcouple: dem::Domain body {} moved {:.6g} m in one step, more than its radius {:.6g} m, at step "
                "{} (t = {:.6g} s, dt = {:.6g} s, speed {:.6g} m/s): the run is unstable or the step too large "
                "(critical_dt estimate {:.6g} s)",
                b, dx.norm(), bodies_.radius[b], steps_, time_, dt, bodies_.v[b].norm(), critical_dt()));
        }
        unpassed_ = std::min(unpassed_ + 1, 2);
        max_moved2_ = h.at_build ? moved2 : std::numeric_limits<real>::infinity();
        time_ += dt;
        last_dt_ = dt;
        ++steps_;
    }

    /// One DEM step: a force pass, then integration by dt.
    void step(real dt) {
        compute_forces();
        integrate(dt);
    }

    /// The stability limit estimate (s), rule in timestep.hpp, from the stiffness sums
    /// of the last refreshing pass (every neighbour rebuild and every 16th pass).
    [[nodiscard]] real critical_dt() const {
        const real w2 = max_omega2(nullptr);
        const real f = std::min(damping_step_factor<Law>(law_), damping_step_factor<Law>(wall_law_));
        return w2 > 0 ? f * 2 / std::sqrt(w2) : std::numeric_limits<real>::infinity();
    }
    /// The body that limits critical_dt().
    [[nodiscard]] std::size_t critical_body() const {
        std::size_t b = 0;
        (void)max_omega2(&b);
        return b;
    }

    // --- state --------------------------------------------------------------------------
    [[nodiscard]] std::size_t body_count() const noexcept { return bodies_.size(); }
    [[nodiscard]] std::size_t pebble_count() const noexcept { return implicit_ ? bodies_.size() : pebbles_.size(); }
    [[nodiscard]] const BodyArrays& bodies() const noexcept { return bodies_; }
    /// The pebbles' centres and radii, pebble_count() of each. While every body is a disc
    /// added by add_disc (no clump yet), pebble p is body p and these are the bodies'
    /// arrays: the domain keeps no pebble arrays then.
    [[nodiscard]] std::span<const Vec2> pebble_positions() const noexcept {
        return implicit_ ? std::span<const Vec2>(bodies_.x) : std::span<const Vec2>(pebbles_.x);
    }
    [[nodiscard]] std::span<const real> pebble_radii() const noexcept {
        return implicit_ ? std::span<const real>(bodies_.radius) : std::span<const real>(pebbles_.radius);
    }
    /// The body pebble p belongs to.
    [[nodiscard]] std::size_t pebble_body(std::size_t p) const {
        require_index("dem::Domain pebble", p, pebble_count());
        return pbody(static_cast<index_t>(p));
    }
    /// Pebble p's centre in its body's frame, relative to the centre of mass (m).
    [[nodiscard]] Vec2 pebble_offset(std::size_t p) const {
        require_index("dem::Domain pebble", p, pebble_count());
        return implicit_ ? Vec2(Vec2::Zero()) : pebbles_.offset[p];
    }
    [[nodiscard]] const WallKinematics& wall(std::size_t w) const { return walls_.now.at(w); }
    [[nodiscard]] Vec2 position(std::size_t b) const { return bodies_.x.at(b); }
    [[nodiscard]] Vec2 velocity(std::size_t b) const { return bodies_.v.at(b); }
    [[nodiscard]] real spin(std::size_t b) const { return bodies_.omega.at(b); }
    [[nodiscard]] real angle(std::size_t b) const { return bodies_.theta.at(b); }
    [[nodiscard]] real mass(std::size_t b) const { return bodies_.mass.at(b); }
    [[nodiscard]] real inertia(std::size_t b) const { return bodies_.inertia.at(b); }
    /// Unbalanced force of the last pass (contacts + gravity, before damping) (N).
    [[nodiscard]] Vec2 force(std::size_t b) const { return bodies_.force.at(b); }
    [[nodiscard]] real torque(std::size_t b) const { return bodies_.torque.at(b); }
    [[nodiscard]] const law_params& contact_params() const noexcept { return law_; }
    [[nodiscard]] const law_params& wall_contact_params() const noexcept { return wall_law_; }
    [[nodiscard]] const DomainOptions& options() const noexcept { return opt_; }
    [[nodiscard]] real time() const noexcept { return time_; }
    [[nodiscard]] std::size_t step_count() const noexcept { return steps_; }
    [[nodiscard]] std::size_t neighbour_builds() const noexcept { return builds_; }
    [[nodiscard]] real skin() const noexcept { return skin_; }

    /// Bytes the domain's arrays hold now (their capacities): bodies, pebbles, walls,
    /// contact lists, bonds, thread buffers. Between passes the neighbour search holds
    /// nothing; during a rebuild it holds its candidate lists on top.
    [[nodiscard]] std::size_t memory_bytes() const noexcept {
        std::size_t n = 0;
        const auto add = [&n](const auto& v) { n += v.capacity() * sizeof(v[0]); };
        add(bodies_.x); add(bodies_.v); add(bodies_.omega); add(bodies_.theta); add(bodies_.radius);
        add(bodies_.mass); add(bodies_.inertia); add(bodies_.force); add(bodies_.torque);
        add(bodies_.first_pebble); add(bodies_.pebble_count);
        add(pebbles_.x); add(pebbles_.offset); add(pebbles_.radius); add(pebbles_.body);
        add(walls_.now); add(walls_.last); add(walls_.at_build); add(walls_.stiffness); add(walls_.contacts);
        for (const auto& c : walls_.contacts) add(c);
        add(du_); add(dth_); add(stiff_); add(inverse_); add(kick_); add(p_at_build_);
        add(pp_); add(ppf_); add(pw_); add(new_pw_); add(cand_pw_); add(hits_); add(bonds_);
        add(thread_force_); add(thread_torque_); add(thread_stiff_); add(thread_energy_);
        return n;
    }

    // --- energy and diagnostics ---------------------------------------------------------
    /// sum 1/2 m |v|^2 with the stored velocities (half a step behind the positions) (J).
    [[nodiscard]] real translational_kinetic_energy() const noexcept {
        real e = 0;
        for (std::size_t b = 0; b < bodies_.size(); ++b) e += 0.5 * bodies_.mass[b] * bodies_.v[b].squaredNorm();
        return e;
    }
    /// sum 1/2 I omega^2 (J).
    [[nodiscard]] real rotational_kinetic_energy() const noexcept {
        real e = 0;
        for (std::size_t b = 0; b < bodies_.size(); ++b)
            e += 0.5 * bodies_.inertia[b] * bodies_.omega[b] * bodies_.omega[b];
        return e;
    }
    [[nodiscard]] real kinetic_energy() const noexcept { return translational_kinetic_energy() + rotational_kinetic_energy(); }
    /// Kinetic energy at the time of the last force pass: the stored velocities advanced
    /// by dt/2 with that pass's accelerations (damped, with a damping policy), for energy balances of
    /// leapfrog runs. Call it right after compute_forces(), dt = the step in use (J).
    [[nodiscard]] real kinetic_energy_at_pass(real dt) const noexcept {
        real e = 0;
        for (std::size_t b = 0; b < bodies_.size(); ++b) {
            Vec2 f = bodies_.force[b];
            real t = bodies_.torque[b];
            if constexpr (Damping::enabled) Damping::apply(damp_, f, t, bodies_.v[b], bodies_.omega[b]);
            const Vec2 v = bodies_.v[b] + (0.5 * dt / bodies_.mass[b]) * f;
            const real w = bodies_.omega[b] + 0.5 * dt * t / bodies_.inertia[b];
            e += 0.5 * bodies_.mass[b] * v.squaredNorm() + 0.5 * bodies_.inertia[b] * w * w;
        }
        return e;
    }
    /// Elastic energy stored in the contacts and bonds at the last pass (J); the law's
    /// part is 0 for a law without `energy(params, state, overlap)`.
    [[nodiscard]] real strain_energy() const noexcept {
        real e = 0;
        if constexpr (requires(const law_state& s) { { Law::energy(law_, s, real(0)) } -> std::convertible_to<real>; }) {
            for (std::size_t q = 0; q < pp_.size(); ++q)
                if (ppf_[q] == touching_bit) e += Law::energy(law_, pp_[q].s, pair_overlap(pp_[q]));
            for (const WallPair& c : pw_)
                if (c.touching) e += Law::energy(wall_law_, c.s, c.overlap);
        }
        for (const Bond& b : bonds_) e += bond_energy(b, b.overlap, b.fs);
        return e;
    }
    /// -sum m g . x (J), zero without gravity.
    [[nodiscard]] real gravity_potential_energy() const noexcept {
        real e = 0;
        for (std::size_t b = 0; b < bodies_.size(); ++b) e -= bodies_.mass[b] * opt_.gravity.dot(bodies_.x[b]);
        return e;
    }
    /// Pebble-pebble contacts of the last pass (bodies in contact at two pebble pairs count twice).
    [[nodiscard]] std::size_t contact_count() const noexcept {
        std::size_t n = 0;
        for (const std::uint8_t f : ppf_) n += f == touching_bit ? 1 : 0;
        return n;
    }
    /// Pebble-wall contacts of the last pass (after the one-per-vertex rule).
    [[nodiscard]] std::size_t wall_contact_count() const noexcept {
        std::size_t n = 0;
        for (const WallPair& c : pw_) n += c.touching ? 1 : 0;
        return n;
    }
    /// Coordination number (2 N_pp + N_pw) / N_bodies: contacts per body, a wall contact
    /// counted once (at its body), a body-body contact at both bodies.
    [[nodiscard]] real coordination_number() const noexcept {
        if (bodies_.size() == 0) return 0;
        return static_cast<real>(2 * contact_count() + wall_contact_count()) / static_cast<real>(bodies_.size());
    }
    [[nodiscard]] Vec2 momentum() const noexcept {
        Vec2 p = Vec2::Zero();
        for (std::size_t b = 0; b < bodies_.size(); ++b) p += bodies_.mass[b] * bodies_.v[b];
        return p;
    }
    /// sum m (x - o) x v + I omega about o (kg m^2/s).
    [[nodiscard]] real angular_momentum(const Vec2& o = Vec2::Zero()) const noexcept {
        real l = 0;
        for (std::size_t b = 0; b < bodies_.size(); ++b)
            l += bodies_.mass[b] * cross(bodies_.x[b] - o, bodies_.v[b]) + bodies_.inertia[b] * bodies_.omega[b];
        return l;
    }

    // --- bonds --------------------------------------------------------------------------
    /// Bond pebbles i and j (of two different bodies) at their present gap, which may be
    /// any: the bond holds them in tension and shear until it breaks (see bond_pass). A
    /// touching pair keeps its shear force as the bond's. Returns the number of intact bonds.
    std::size_t bond(std::size_t i, std::size_t j, const BondParams& p) {
        require_index("dem::Domain bond pebble i", i, pebble_count());
        require_index("dem::Domain bond pebble j", j, pebble_count());
        if (pbody(static_cast<index_t>(i)) == pbody(static_cast<index_t>(j)))
            throw input_error(fmt::format("dfcouple: dem::Domain bond: pebbles {} and {} belong to one body ({})", i, j,
                                          pbody(static_cast<index_t>(i))));
        Bond b = make_bond(static_cast<index_t>(std::min(i, j)), static_cast<index_t>(std::max(i, j)), p);
        const std::uint64_t key = pair_key(b.i, b.j);
        const auto it = std::lower_bound(bonds_.begin(), bonds_.end(), key,
                                         [](const Bond& x, std::uint64_t k) { return pair_key(x.i, x.j) < k; });
        if (it != bonds_.end() && pair_key(it->i, it->j) == key)
            throw input_error(fmt::format("dfcouple: dem::Domain bond: pebbles {} and {} are already bonded", b.i, b.j));
        bonds_.insert(it, b);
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
        if (dirty_ || needs_rebuild()) rebuild();
        if (gap > skin_)
            fail_input("dem::Domain bond_touching gap", gap, fmt::format("must be <= the neighbour skin {:.6g} m", skin_));
        std::size_t added = 0;
        std::vector<Bond> fresh;
        for (std::size_t q = 0; q < pp_.size(); ++q) {
            const PairContact& c = pp_[q];
            if (ppf_[q] & bonded_bit) continue;
            const real dist = (px(c.j) - px(c.i)).norm();
            if (dist - pr(c.i) - pr(c.j) > gap) continue;
            const std::size_t bi = pbody(c.i), bj = pbody(c.j);
            if (!keep(bi, bj)) continue;
            fresh.push_back(make_bond(c.i, c.j, p));
            ++added;
        }
        if (added > 0) {
            std::vector<Bond> merged;
            merged.reserve(bonds_.size() + fresh.size());
            std::merge(bonds_.begin(), bonds_.end(), fresh.begin(), fresh.end(), std::back_inserter(merged),
                       [](const Bond& a, const Bond& b) { return pair_key(a.i, a.j) < pair_key(b.i, b.j); });
            bonds_.swap(merged);
            dirty_ = true;
        }
        return added;
    }
    std::size_t bond_touching(const BondParams& p, real gap = 0) {
        return bond_touching(p, gap, [](std::size_t, std::size_t) { return true; });
    }

    [[nodiscard]] std::size_t bond_count() const noexcept { return bonds_.size(); }
    /// Bonds broken so far in tension (normal strength exceeded) and in shear.
    [[nodiscard]] std::size_t broken_bonds_tension() const noexcept { return broken_tension_; }
    [[nodiscard]] std::size_t broken_bonds_shear() const noexcept { return broken_shear_; }
    [[nodiscard]] std::size_t broken_bond_count() const noexcept { return broken_tension_ + broken_shear_; }
    /// The intact bonds (sorted by pebble pair) with the forces of the last pass.
    [[nodiscard]] std::vector<BondInfo> bonds() const {
        std::vector<BondInfo> out;
        out.reserve(bonds_.size());
        for (const Bond& b : bonds_) out.push_back({b.i, b.j, b.fn, b.fs, -b.overlap});
        return out;
    }

    // --- contact network ----------------------------------------------------------------
    /// Calls f(const ContactInfo&) for every touching contact of the last force pass and
    /// every intact bond: pebble pairs by (i, j), then bonds by (i, j), then pebble-wall
    /// contacts by (pebble, wall). Shear forces (and a bond's or a wall contact's normal
    /// force) are the last pass's; point, normal, overlap and a pebble pair's normal force
    /// are computed at the call (pair_normal_force), so right after compute_forces() the
    /// snapshot is the last pass's, to rounding (after integrate() one step ahead).
    template <class F>
        requires std::is_invocable_v<F&, const ContactInfo&>
    void for_each_contact(F&& f) const {
        ContactInfo ci;
        const auto pair_info = [&](index_t i, index_t j, real fn, real fs, bool bonded) {
            const Vec2 d = px(j) - px(i);
            const real dist = d.norm();
            ci.kind = ContactKind::pebble_pebble;
            ci.pebble1 = i;
            ci.body1 = pbody(i);
            ci.side2 = j;
            ci.body2 = pbody(j);
            ci.normal = dist > 0 ? Vec2(d / dist) : Vec2(Vec2::UnitX());
            ci.overlap = pr(i) + pr(j) - dist;
            ci.point = px(i) + (pr(i) - 0.5 * ci.overlap) * ci.normal;
            ci.normal_force = fn;
            ci.shear_force = fs;
            ci.force = fn * ci.normal + fs * perp(ci.normal);
            ci.bonded = bonded;
            f(static_cast<const ContactInfo&>(ci));
        };
        for (std::size_t q = 0; q < pp_.size(); ++q)
            if (ppf_[q] == touching_bit)
                pair_info(pp_[q].i, pp_[q].j, pair_normal_force(pp_[q]), shear_force_of(pp_[q]), false);
        for (const Bond& b : bonds_) pair_info(b.i, b.j, b.fn, b.fs, true);
        for (const WallPair& c : pw_) {
            if (!c.touching) continue;
            const WallKinematics& wk = walls_.now[c.wall];
            const Vec2 xp = px(c.pebble);
            const SegmentPoint q = closest_on_segment(wk.a, wk.b, xp);
            const Vec2 d = q.point - xp;
            const real dist = d.norm();
            ci.kind = ContactKind::pebble_wall;
            ci.pebble1 = c.pebble;
            ci.body1 = pbody(c.pebble);
            ci.side2 = c.wall;
            ci.body2 = ContactInfo::no_body;
            ci.point = q.point;
            ci.normal = dist > 0 ? Vec2(d / dist) : Vec2(perp(wk.b - wk.a).normalized());
            ci.overlap = pr(c.pebble) - dist;
            ci.normal_force = c.fn;
            ci.shear_force = shear_force_of(c);
            ci.force = c.fn * ci.normal + ci.shear_force * perp(ci.normal);
            ci.bonded = false;
            f(static_cast<const ContactInfo&>(ci));
        }
    }

    /// Friction, dashpot, damping and bond-breakage dissipation and the walls' work since
    /// construction (DomainOptions::energy_accounts). The balance
    ///   kinetic_energy_at_pass(dt) + strain_energy() + gravity_potential_energy()
    ///     + dissipated() - wall_work
    /// stays constant up to the integrator's O(dt^2) error.
    [[nodiscard]] const EnergyAccounts& energy_accounts() const noexcept { return energy_; }

    /// Force and overlap statistics over the contacts of the last pass (bonds included).
    [[nodiscard]] ContactStatistics contact_statistics() const noexcept {
        ContactStatistics st;
        std::size_t no = 0;
        const auto add = [&](real fn, real fs, real overlap) {
            const real f = std::hypot(fn, fs);
            ++st.contacts;
            st.mean_force += f;
            st.max_force = std::max(st.max_force, f);
            if (overlap > 0) {
                ++no;
                st.mean_overlap += overlap;
                st.max_overlap = std::max(st.max_overlap, overlap);
            }
        };
        for (std::size_t q = 0; q < pp_.size(); ++q)
            if (ppf_[q] == touching_bit) add(pair_normal_force(pp_[q]), shear_force_of(pp_[q]), pair_overlap(pp_[q]));
        for (const Bond& b : bonds_) add(b.fn, b.fs, b.overlap);
        for (const WallPair& c : pw_)
            if (c.touching) add(c.fn, shear_force_of(c), c.overlap);
        if (st.contacts > 0) st.mean_force /= static_cast<real>(st.contacts);
        if (no > 0) st.mean_overlap /= static_cast<real>(no);
        return st;
    }

    /// PFC's unbalanced-force ratio of the last pass: the mean over bodies of |F_b| (the
    /// net force, contacts + gravity, before damping) over the mean contact force
    /// magnitude (contact_statistics().mean_force). 0 at equilibrium; 0 for an empty
    /// domain, +inf when bodies carry a net force but no contact has any.
    [[nodiscard]] real unbalanced_force_ratio() const noexcept {
        if (bodies_.size() == 0) return 0;
        real fu = 0;
        for (std::size_t b = 0; b < bodies_.size(); ++b) fu += bodies_.force[b].norm();
        fu /= static_cast<real>(bodies_.size());
        const real fc = contact_statistics().mean_force;
        if (fc > 0) return fu / fc;
        return fu > 0 ? std::numeric_limits<real>::infinity() : 0;
    }

    // --- save / restore -----------------------------------------------------------------
    /// Writes the whole state (parameters, bodies, pebbles, walls, contact lists with their
    /// history, bonds, energy accounts, time and counters) to a binary file (state.hpp).
    void save(const std::filesystem::path& path) const {
        static_assert(std::is_trivially_copyable_v<law_params> && std::is_trivially_copyable_v<law_state> &&
                          std::is_trivially_copyable_v<damping_params>,
                      "dem::Domain::save needs trivially copyable law parameters, law state and damping parameters");
        detail::StateWriter w(path);
        w.value(state_version);
        w.value(static_cast<std::uint64_t>(sizeof(law_params)));
        w.value(static_cast<std::uint64_t>(sizeof(law_state)));
        w.value(static_cast<std::uint64_t>(sizeof(damping_params)));
        w.value(static_cast<std::uint64_t>(sizeof(PairContact)));
        io(w, *this);
        w.close();
    }
    /// Replaces this domain's whole state by the one in the file (same Law and Damping
    /// types, same build); io_error naming the path when the file does not fit.
    void restore(const std::filesystem::path& path) {
        detail::StateReader r(path);
        r.expect(state_version, "the format version");
        r.expect(static_cast<std::uint64_t>(sizeof(law_params)), "sizeof(law params)");
        r.expect(static_cast<std::uint64_t>(sizeof(law_state)), "sizeof(law state)");
        r.expect(static_cast<std::uint64_t>(sizeof(damping_params)), "sizeof(damping params)");
        r.expect(static_cast<std::uint64_t>(sizeof(PairContact)), "sizeof(pair contact)");
        Domain tmp(*this);
        io(r, tmp);
        tmp.update_discs();
        tmp.inverse_.resize(tmp.bodies_.size());
        for (std::size_t b = 0; b < tmp.bodies_.size(); ++b)
            tmp.inverse_[b] = Vec2(1 / tmp.bodies_.mass[b], 1 / tmp.bodies_.inertia[b]);
        tmp.span_build_ = no_span;  // the pair list is another one now
        *this = std::move(tmp);
    }

private:
    static constexpr std::uint32_t state_version = 5;  // 4: unpassed_, du_/dth_ only when stored; 5: no fn in
    // pairs, no pebble records for plain discs, build positions and kicks in single precision

    /// One list of the members, for writing (W = StateWriter, D = const Domain) and
    /// reading (StateReader, Domain). Scratch buffers (candidates, hits, new lists, the
    /// cell grid) are rebuilt by the next rebuild and are not part of the state.
    template <class IO, class D>
    static void io(IO& s, D& d) {
        s.value(d.law_);
        s.value(d.wall_law_);
        s.value(d.damp_);
        s.value(d.opt_);
        s.vector(d.bodies_.x);
        s.vector(d.bodies_.v);
        s.vector(d.bodies_.omega);
        s.vector(d.bodies_.theta);
        s.vector(d.bodies_.radius);
        s.vector(d.bodies_.mass);
        s.vector(d.bodies_.inertia);
        s.vector(d.bodies_.force);
        s.vector(d.bodies_.torque);
        s.vector(d.bodies_.first_pebble);
        s.vector(d.bodies_.pebble_count);
        s.vector(d.pebbles_.x);
        s.vector(d.pebbles_.offset);
        s.vector(d.pebbles_.radius);
        s.vector(d.pebbles_.body);
        s.value(d.implicit_);
        s.vector(d.walls_.now);
        s.vector(d.walls_.last);
        s.vector(d.walls_.at_build);
        s.vector(d.walls_.stiffness);
        std::uint64_t nw = d.walls_.contacts.size();
        s.value(nw);
        if constexpr (!std::is_const_v<D>) d.walls_.contacts.resize(static_cast<std::size_t>(nw));
        for (auto& c : d.walls_.contacts) s.vector(c);
        s.vector(d.du_);
        s.vector(d.dth_);
        s.vector(d.stiff_);
        s.vector(d.kick_);
        s.vector(d.p_at_build_);
        s.value(d.build_rounding_);
        s.vector(d.pp_);
        s.vector(d.ppf_);
        s.vector(d.pw_);
        s.vector(d.bonds_);
        s.value(d.energy_);
        s.value(d.broken_tension_);
        s.value(d.broken_shear_);
        s.value(d.dirty_);
        s.value(d.stiff_pass_);
        s.value(d.skin_);
        s.value(d.time_);
        s.value(d.last_dt_);
        s.value(d.steps_);
        s.value(d.passes_);
        s.value(d.builds_);
        s.value(d.unpassed_);
        s.value(d.max_moved2_);
    }


    static constexpr index_t no_pair = std::numeric_limits<index_t>::max();
    /// Fewer pairs or bodies than this run serially: a parallel region costs more.
    static constexpr std::size_t parallel_min = 2048;
    /// The law evaluates from the contact frame too (ContactFrame, force_in_frame).
    static constexpr bool frame_law = requires(const law_params& p, law_state& s, const ContactFrame& f) {
        { Law::force_in_frame(p, s, f) } -> std::same_as<ContactForce>;
    };
    static constexpr bool has_shear_state = requires(law_state s) {
        { s.shear } -> std::convertible_to<real>;
    };
    /// A law whose state carries its shear force as `shear` (and reports it as
    /// ContactForce::shear) needs no stored copy of it: the slot is empty then.
    struct NoSlot {};
    using shear_slot = std::conditional_t<has_shear_state, NoSlot, real>;

    /// A candidate pebble pair: no padding for the common laws (16 bytes with a shear
    /// state); its flags are in ppf_ (touching_bit, bonded_bit); its overlap and normal
    /// force are recomputed where they are reported (pair_overlap, pair_normal_force).
    struct PairContact {
        index_t i = 0, j = 0;  ///< pebbles, i < j
        law_state s{};
        [[no_unique_address]] shear_slot fs{};  ///< F^[C] . perp(n), for laws without state.shear
    };
    static constexpr std::uint8_t touching_bit = 1;  ///< in contact at the last pass
    static constexpr std::uint8_t bonded_bit = 2;    ///< an intact bond holds the pair: the bond pass evaluates it
    [[nodiscard]] real pair_overlap(const PairContact& c) const noexcept {
        return pr(c.i) + pr(c.j) - (px(c.j) - px(c.i)).norm();
    }
    /// F^[C] . n of a pair: the law at the current positions and the velocities at the
    /// pass, with the state the last pass left and no further shear increment. Between
    /// compute_forces() and integrate() that is the last pass's value (to rounding).
    [[nodiscard]] real pair_normal_force(const PairContact& c) const noexcept {
        const Vec2 d = px(c.j) - px(c.i);
        const real dist = d.norm();
        if (!(dist > 0)) return 0;
        Vec2 ai, aj;
        ContactKinematics k = pair_kinematics(c.i, c.j, Vec2(d / dist), pair_overlap(c), ai, aj);
        k.displacement = Vec2::Zero();
        law_state s = c.s;
        return Law::force(law_, s, k).normal;
    }
    struct WallPair {
        index_t pebble = 0, wall = 0;
        law_state s{};
        real overlap = 0;
        real fn = 0;
        [[no_unique_address]] shear_slot fs{};
        bool touching = false;
        signed char side = 0;  ///< side of the wall's line the pebble centre was on at the last pass (0: unknown)
    };
    struct Bond {
        index_t i = 0, j = 0;     ///< pebbles, i < j
        index_t pair = no_pair;   ///< its entry in pp_, or no_pair when not a candidate
        real kn = 0, ks = 0;      ///< resolved stiffnesses (N/m)
        real normal_strength = 0, shear_strength = 0;
        real fn = 0, fs = 0;      ///< forces of the last pass
        real overlap = 0;         ///< of the last pass (< 0: gap)
    };
    static constexpr bool has_damping_param = requires(const law_params& p) {
        { p.damping } -> std::convertible_to<real>;
    };
    static constexpr bool has_energy = requires(const law_params& p, const law_state& s) {
        { Law::energy(p, s, real(0)) } -> std::convertible_to<real>;
    };

    static void check_point(const char* field, const Vec2& x) {
        require_finite(fmt::format("{} x", field), x.x());
        require_finite(fmt::format("{} y", field), x.y());
    }

    void grow_body_arrays() {
        inverse_.emplace_back(1 / bodies_.mass.back(), 1 / bodies_.inertia.back());
        store_displacements();
        if (unpassed_ >= 2) {  // a new body has not moved since the last pass
            du_.back() = Vec2::Zero();
            dth_.back() = 0;
        }
        stiff_.emplace_back();
        kick_.emplace_back();
    }

    /// Advances body b by dt (integrate()); 0, or 1 for a non-finite state, 2 for a move
    /// longer than its radius (the body's pebbles are then not updated). ed: damping work.
    /// The body arrays integrate() touches, as plain pointers: vectorised stores may
    /// alias anything, so the vectors' data pointers would be reloaded after each.
    using BuildPoint = Eigen::Matrix<float, 2, 1, Eigen::DontAlign>;
    /// (dt/2) x the last step's linear and angular acceleration, per body.
    struct Kick {
        float vx = 0, vy = 0, w = 0;
        [[nodiscard]] Vec2 v() const noexcept { return Vec2(vx, vy); }
        [[nodiscard]] static Kick of(const Vec2& dv, real dw) noexcept {
            return {static_cast<float>(dv.x()), static_cast<float>(dv.y()), static_cast<float>(dw)};
        }
    };
    [[nodiscard]] Vec2 pass_velocity(std::size_t b) const noexcept { return bodies_.v[b] + kick_[b].v(); }
    [[nodiscard]] real pass_spin(std::size_t b) const noexcept { return bodies_.omega[b] + kick_[b].w; }
    [[nodiscard]] static Vec2 widen(const BuildPoint& p) noexcept { return Vec2(p.x(), p.y()); }
    struct BodyPointers {
        Vec2 *x, *v, *du, *px;
        real *omega, *theta, *dth;
        Kick* kick;
        const Vec2* force;
        const real* torque;
        const Vec2* inverse;  ///< (1 / mass, 1 / inertia)
        const real* radius;
        const BuildPoint* at_build;  ///< pebble positions at the neighbour build; nullptr when out of date
    };
    [[nodiscard]] BodyPointers body_pointers() noexcept {
        const bool stored = unpassed_ >= 2;
        return {bodies_.x.data(), bodies_.v.data(), stored ? du_.data() : nullptr,
                implicit_ ? nullptr : pebbles_.x.data(), bodies_.omega.data(), bodies_.theta.data(),
                stored ? dth_.data() : nullptr, kick_.data(), bodies_.force.data(), bodies_.torque.data(),
                inverse_.data(), bodies_.radius.data(),
                p_at_build_.size() == pebble_count() ? p_at_build_.data() : nullptr};
    }

    /// Advances body b by dt (integrate()); 0, or 1 for a non-finite state, 2 for a move
    /// longer than its radius (the body's pebbles are then not updated). ed: damping work;
    /// d2: the largest squared pebble displacement since the neighbour build so far.
    int advance(const BodyPointers& h, std::size_t b, real dt, bool discs, real& ed, real& d2) noexcept {
        Vec2 f = h.force[b];
        real t = h.torque[b];
        if constexpr (Damping::enabled) Damping::apply(damp_, f, t, h.v[b], h.omega[b]);
        const Vec2 inv = h.inverse[b];
        const Vec2 acc = inv.x() * f;
        const real alpha = inv.y() * t;
        if constexpr (Damping::enabled) {
            if (opt_.energy_accounts) {  // the damping force's work at the mid-step velocity v(t)
                const Vec2 vm = h.v[b] + (0.5 * dt) * acc;
                const real wm = h.omega[b] + 0.5 * dt * alpha;
                ed -= ((f - h.force[b]).dot(vm) + (t - h.torque[b]) * wm) * dt;
            }
        } else {
            (void)ed;
        }
        const Vec2 v = h.v[b] + dt * acc;
        const real w = h.omega[b] + dt * alpha;
        h.v[b] = v;
        h.omega[b] = w;
        // the velocity at the next pass: half a step on with this step's acceleration
        h.kick[b] = Kick::of((0.5 * dt) * acc, 0.5 * dt * alpha);
        const Vec2 dx = dt * v;
        const Vec2 x0 = h.x[b];
        const real th0 = h.theta[b];
        const Vec2 x = x0 + dx;
        const real th = th0 + dt * w;
        h.x[b] = x;
        h.theta[b] = th;
        if (h.du) {
            h.du[b] += dx;
            h.dth[b] += dt * w;
        }
        // one test for all six: a NaN or an infinity anywhere makes the sum non-finite
        if (!std::isfinite(x.x() + x.y() + v.x() + v.y() + w + th)) return 1;
        if (dx.squaredNorm() > h.radius[b] * h.radius[b]) return 2;
        if (discs) {
            if (h.px) h.px[b] = x;  // no pebble arrays while every body is a disc (implicit_)
            if (h.at_build) d2 = std::max(d2, (x - widen(h.at_build[b])).squaredNorm());
            return 0;
        }
        const index_t p0 = bodies_.first_pebble[b], np = bodies_.pebble_count[b];
        if (np == 1 && pebbles_.offset[p0].isZero(0)) {
            h.px[p0] = x;
        } else {
            const real c = std::cos(th), s = std::sin(th);
            for (index_t p = p0; p < p0 + np; ++p) {
                const Vec2& o = pebbles_.offset[p];
                h.px[p] = x + Vec2(c * o.x() - s * o.y(), s * o.x() + c * o.y());
            }
        }
        if (h.at_build)
            for (index_t p = p0; p < p0 + np; ++p)
                d2 = std::max(d2, (h.px[p] - widen(h.at_build[p])).squaredNorm());
        return 0;
    }

    void update_discs() noexcept {
        discs_ = implicit_ || pebbles_.size() == bodies_.size();
        if (implicit_) return;
        for (std::size_t b = 0; discs_ && b < bodies_.size(); ++b)
            discs_ = bodies_.first_pebble[b] == b && bodies_.pebble_count[b] == 1 && pebbles_.offset[b].isZero(0) &&
                     pebbles_.radius[b] == bodies_.radius[b];
    }

    [[nodiscard]] const Vec2& px(index_t p) const noexcept { return implicit_ ? bodies_.x[p] : pebbles_.x[p]; }
    [[nodiscard]] real pr(index_t p) const noexcept { return implicit_ ? bodies_.radius[p] : pebbles_.radius[p]; }
    [[nodiscard]] index_t pbody(index_t p) const noexcept { return implicit_ ? p : pebbles_.body[p]; }
    /// Before the first clump: every disc gets its pebble record (at its centre).
    void make_pebbles_explicit() {
        if (!implicit_) return;
        const std::size_t nb = bodies_.size();
        pebbles_.x = bodies_.x;
        pebbles_.offset.assign(nb, Vec2::Zero());
        pebbles_.radius = bodies_.radius;
        pebbles_.body.resize(nb);
        bodies_.first_pebble.resize(nb);
        bodies_.pebble_count.assign(nb, 1);
        for (std::size_t b = 0; b < nb; ++b) pebbles_.body[b] = bodies_.first_pebble[b] = static_cast<index_t>(b);
        implicit_ = false;
    }

    [[nodiscard]] bool needs_rebuild() const noexcept {
        const real half = 0.5 * skin_;
        // integrate() found the largest displacement since the build while moving the pebbles
        real dp = max_moved2_;
        if (!(dp < std::numeric_limits<real>::infinity())) {
            dp = 0;
            const std::span<const Vec2> x = pebble_positions();
            for (std::size_t p = 0; p < x.size(); ++p)
                dp = std::max(dp, (x[p] - widen(p_at_build_[p])).squaredNorm());
        }
        // the build positions are kept in single precision: their rounding is added
        dp = std::sqrt(dp) + build_rounding_;
        if (dp > half) return true;
        real dw = 0;
        for (std::size_t w = 0; w < walls_.size(); ++w)
            dw = std::max({dw, (walls_.now[w].a - walls_.at_build[w].a).norm(),
                           (walls_.now[w].b - walls_.at_build[w].b).norm()});
        return dp + dw > skin_;
    }

    void rebuild() {
        if (opt_.skin > 0) {
            skin_ = opt_.skin;
        } else {
            real rmin = std::numeric_limits<real>::infinity();
            for (real r : pebble_radii()) rmin = std::min(rmin, r);
            skin_ = std::isfinite(rmin) ? 0.5 * rmin : 0;
        }
        update_discs();
        // only touching pairs carry history: keep those alone (in place) before the new list is
        // built, so the whole old list and the new one are not both held
        std::size_t kept = 0;
        for (std::size_t q = 0; q < pp_.size(); ++q)
            if (ppf_[q] & touching_bit) {
                pp_[kept] = pp_[q];
                ppf_[kept++] = ppf_[q];
            }
        pp_.resize(kept);
        ppf_.resize(kept);
        pp_.shrink_to_fit();
        ppf_.shrink_to_fit();
        // the new list is built to the last build's count and a margin (it grows by doubling
        // beyond), all fresh; then each old pair finds itself in it (both in key order, and a
        // pair that touched is still a candidate but for a move beyond the skin) and hands
        // over its history; the old list is released after
        std::vector<PairContact> fresh;
        fresh.reserve(candidates_ + candidates_ / 16);
        grid_.build(
            pebble_positions(), pebble_radii(), implicit_ ? nullptr : pebbles_.body.data(), walls_, skin_,
            [&fresh](index_t i, const index_t* js, std::size_t n) {
                for (std::size_t k = 0; k < n; ++k) fresh.push_back(PairContact{i, js[k], law_state{}, shear_slot{}});
            },
            cand_pw_);
        std::vector<std::uint8_t> fresh_flags(fresh.size(), 0);
        for (std::size_t o = 0, f = 0; o < pp_.size(); ++o) {
            const std::uint64_t key = pair_key(pp_[o].i, pp_[o].j);
            while (f < fresh.size() && pair_key(fresh[f].i, fresh[f].j) < key) ++f;
            if (f == fresh.size()) break;
            if (pair_key(fresh[f].i, fresh[f].j) == key) {
                fresh[f] = pp_[o];
                fresh_flags[f] = ppf_[o];
            }
        }
        candidates_ = fresh.size();
        pp_.swap(fresh);
        span_build_ = no_span;
        ppf_.swap(fresh_flags);
        release(fresh);
        release(fresh_flags);
        new_pw_.clear();
        new_pw_.reserve(cand_pw_.size());
        std::size_t o = 0;
        for (const WallCandidate& c : cand_pw_) {
            const std::uint64_t key = pair_key(c.pebble, c.wall);
            while (o < pw_.size() && pair_key(pw_[o].pebble, pw_[o].wall) < key) ++o;
            if (o < pw_.size() && pair_key(pw_[o].pebble, pw_[o].wall) == key)
                new_pw_.push_back(pw_[o]);
            else
                new_pw_.push_back(WallPair{c.pebble, c.wall, law_state{}, 0, 0, shear_slot{}, false, 0});
        }
        pw_.swap(new_pw_);
        release(new_pw_);
        release(cand_pw_);
        {
            const std::span<const Vec2> x = pebble_positions();
            p_at_build_.resize(x.size());
            build_rounding_ = 0;
            for (std::size_t p = 0; p < x.size(); ++p) {
                p_at_build_[p] = BuildPoint(static_cast<float>(x[p].x()), static_cast<float>(x[p].y()));
                build_rounding_ = std::max(build_rounding_, (x[p] - widen(p_at_build_[p])).norm());
            }
            p_at_build_.shrink_to_fit();
        }
        max_moved2_ = 0;
        walls_.at_build = walls_.now;
        dirty_ = false;
        ++builds_;
        map_bonds();
    }

    /// Index of pair (i, j), i < j, in pp_ (sorted by key), or no_pair.
    [[nodiscard]] index_t find_pair(index_t i, index_t j) const noexcept {
        const std::uint64_t key = pair_key(i, j);
        const auto it = std::lower_bound(pp_.begin(), pp_.end(), key,
                                         [](const PairContact& c, std::uint64_t k) { return pair_key(c.i, c.j) < k; });
        if (it == pp_.end() || pair_key(it->i, it->j) != key) return no_pair;
        return static_cast<index_t>(it - pp_.begin());
    }

    /// After a rebuild: every intact bond finds its candidate pair, which the pair pass skips.
    void map_bonds() noexcept {
        for (std::uint8_t& f : ppf_) f = static_cast<std::uint8_t>(f & ~bonded_bit);
        for (Bond& b : bonds_) {
            b.pair = find_pair(b.i, b.j);
            if (b.pair == no_pair) continue;
            PairContact& c = pp_[b.pair];
            ppf_[b.pair] = bonded_bit;
            c.s = law_state{};
            set_shear_force(c, 0);
        }
    }

    /// Where a pass's sums go: F, T (and S, when not null) by body. With a band (threads),
    /// the bodies from `band` on go to BF, BT (BS) at (body - band): a thread's chunk owns
    /// the bodies below `band` and reaches at most a band beyond.
    struct Sink {
        Vec2* F;
        real* T;
        BodyStiffness* S;
        std::size_t band = std::numeric_limits<std::size_t>::max();
        Vec2* BF = nullptr;
        real* BT = nullptr;
        BodyStiffness* BS = nullptr;
        [[nodiscard]] Vec2& f(std::size_t k) const noexcept { return k < band ? F[k] : BF[k - band]; }
        [[nodiscard]] real& t(std::size_t k) const noexcept { return k < band ? T[k] : BT[k - band]; }
        [[nodiscard]] BodyStiffness& s(std::size_t k) const noexcept { return k < band ? S[k] : BS[k - band]; }
    };

    /// The one place a contact force acts on a body: the body at `b` receives `sign` F^[C]
    /// at `arm` from its centre of mass (sign -1 for side 1, the particle; +1 for side 2).
    void apply(index_t b, const Vec2& arm, const Vec2& f, real sign) noexcept {
        bodies_.force[b] += sign * f;
        bodies_.torque[b] += sign * cross(arm, f);
    }

    // --- displacement since the last pass ------------------------------------------------
    // After exactly one integrate() since the last pass (every step()) a body moved by
    // dt v and turned by dt omega, its velocities as they are now: nothing is stored.
    // After none it did not move. After several, or when a velocity is set in between,
    // du_ and dth_ hold the sums (store_displacements()), and the pass releases them.
    struct Displacements {
        const Vec2* du;
        const real* dth;
        real scale;  ///< displacement = scale (du[b] + dth[b] x arm)
        bool velocities;  ///< du, dth are the bodies' v and omega
    };
    [[nodiscard]] Displacements displacements() const noexcept {
        if (unpassed_ >= 2) return {du_.data(), dth_.data(), 1, false};
        return {bodies_.v.data(), bodies_.omega.data(), unpassed_ == 1 ? last_dt_ : real(0), true};
    }
    /// From "one step since the pass" to stored sums (du_ = dt v, dth_ = dt omega).
    void store_displacements() {
        if (unpassed_ != 1) return;
        const std::size_t nb = bodies_.size();
        du_.resize(nb);
        dth_.resize(nb);
        for (std::size_t b = 0; b < nb; ++b) {
            du_[b] = last_dt_ * bodies_.v[b];
            dth_[b] = last_dt_ * bodies_.omega[b];
        }
        unpassed_ = 2;
    }
    /// Displacement of the material point at `arm` of body b since the last pass.
    [[nodiscard]] Vec2 point_displacement(index_t b, const Vec2& arm) const noexcept {
        const Displacements D = displacements();
        return D.scale * (D.du[b] + cross(D.dth[b], arm));
    }
    /// Velocity at the time of the pass of the material point at `arm` of body b.
    [[nodiscard]] Vec2 point_velocity(index_t b, const Vec2& arm) const noexcept {
        return pass_velocity(b) + cross(pass_spin(b), arm);
    }

    [[nodiscard]] Bond make_bond(index_t i, index_t j, const BondParams& p) const {
        require_positive("BondParams.normal_strength", p.normal_strength);
        require_positive("BondParams.shear_strength", p.shear_strength);
        require_non_negative("BondParams.kn", p.kn);
        require_non_negative("BondParams.ks", p.ks);
        ContactKinematics k0;
        k0.overlap = 0;
        k0.radius = pr(i) * pr(j) / (pr(i) + pr(j));
        Bond b;
        b.i = i;
        b.j = j;
        b.kn = p.kn > 0 ? p.kn : static_cast<real>(Law::normal_stiffness(law_, k0));
        b.ks = p.ks > 0 ? p.ks : shear_stiffness_of<Law>(law_, k0);
        if (!(b.kn > 0)) fail_input("BondParams.kn", p.kn, "must be > 0: the contact law has no stiffness at zero overlap");
        if (!(b.ks > 0)) fail_input("BondParams.ks", p.ks, "must be > 0: the contact law has no shear stiffness at zero overlap");
        b.normal_strength = p.normal_strength;
        b.shear_strength = p.shear_strength;
        const real dist = (px(j) - px(i)).norm();
        b.overlap = pr(i) + pr(j) - dist;
        if (!dirty_) {  // a touching pair hands its shear force to the bond
            const index_t k = find_pair(i, j);
            if (k != no_pair && (ppf_[k] & touching_bit)) b.fs = shear_force_of(pp_[k]);
        }
        return b;
    }

    /// Kinematics of pebble pair (i, j) at the current positions; arms from the bodies' centres.
    [[nodiscard]] ContactKinematics pair_kinematics(index_t i, index_t j, const Vec2& n, real overlap, Vec2& ai,
                                                    Vec2& aj) const noexcept {
        const real ri = pr(i), rj = pr(j);
        const Vec2 xc = px(i) + (ri - 0.5 * overlap) * n;  // middle of the overlap
        const index_t bi = pbody(i), bj = pbody(j);
        ai = xc - bodies_.x[bi];
        aj = xc - bodies_.x[bj];
        ContactKinematics k;
        k.overlap = overlap;
        k.normal = n;
        k.velocity = point_velocity(bj, aj) - point_velocity(bi, ai);
        k.displacement = point_displacement(bj, aj) - point_displacement(bi, ai);
        const real mi = bodies_.mass[bi], mj = bodies_.mass[bj];
        k.mass = mi * mj / (mi + mj);
        k.radius = ri * rj / (ri + rj);
        k.dt = last_dt_;
        return k;
    }

    // --- contact timing (DomainOptions::correct_contact_timing) ----------------------
    // The force of a pass acts over the window [t - dt/2, t + dt/2]. A contact that
    // starts tau before its first pass (tau = overlap / closing speed <= dt) should see
    // the force's jump J (the law at zero overlap: a dashpot's c v, zero for a purely
    // elastic law) for tau + dt/2, not dt: the first pass adds (tau/dt - 1/2) J. A
    // contact found open at a pass, gap / opening speed = s <= dt after it ended, had J
    // over the previous window until dt/2 - s after its end: this pass adds
    // (1/2 - s/dt) J. Elastic parts are continuous and need no correction.
    [[nodiscard]] bool timing_on() const noexcept { return opt_.correct_contact_timing && last_dt_ > 0; }
    /// The law's force at zero overlap (the part that jumps) for kinematics k and state s.
    [[nodiscard]] static Vec2 jump_force(const law_params& p, const law_state& s, ContactKinematics k) noexcept {
        k.overlap = std::numeric_limits<real>::min();
        k.displacement = Vec2::Zero();
        law_state s0 = s;
        return Law::force(p, s0, k).force;
    }
    /// (tau/dt - 1/2) for a contact's first pass; 0 when it cannot be a new contact
    /// (not closing, or deeper than one step of approach).
    [[nodiscard]] real onset_fraction(real overlap, const ContactKinematics& k) const noexcept {
        const real closing = -k.velocity.dot(k.normal);
        if (!(closing > 0) || overlap > closing * last_dt_) return 0;
        return overlap / (closing * last_dt_) - 0.5;
    }
    /// (1/2 - s/dt) for a contact found open by gap >= 0 at opening speed `opening`; 0
    /// when it opened more than one step ago.
    [[nodiscard]] real release_fraction(real gap, real opening) const noexcept {
        if (!(opening > 0) || !(gap >= 0) || gap > opening * last_dt_) return 0;
        return 0.5 - gap / (opening * last_dt_);
    }
    /// Release correction of a pebble pair found apart at centre distance dist.
    void pair_release(PairContact& c, const Vec2& d, real dist, const Sink& K) const noexcept {
        const Vec2 n = d / dist;
        const real gap = dist - pr(c.i) - pr(c.j);
        Vec2 ai, aj;
        const ContactKinematics k = pair_kinematics(c.i, c.j, n, -gap, ai, aj);
        const real f = release_fraction(gap, k.velocity.dot(n));
        if (f == 0) return;
        const Vec2 j = f * jump_force(law_, c.s, k);
        const index_t bi = pbody(c.i), bj = pbody(c.j);
        K.f(bi) -= j;
        K.t(bi) -= cross(ai, j);
        K.f(bj) += j;
        K.t(bj) += cross(aj, j);
    }

    /// Friction (slip) and dashpot dissipation of one law evaluation; shear_old is the
    /// state's shear force before it.
    void account(const law_params& p, real shear_old, const ContactKinematics& k, const ContactForce& cf) noexcept {
        account(energy_, p, shear_old, k, cf);
    }
    static void account(EnergyAccounts& energy, const law_params& p, real shear_old, const ContactKinematics& k,
                        const ContactForce& cf) noexcept {
        if constexpr (has_shear_state) {
            // the work the bodies do on the shear spring (trapezoid) minus the change of its
            // elastic energy; identically 0 on a step without slip
            if (cf.sliding) {
                const real ks = shear_stiffness_of<Law>(p, k);
                if (ks > 0) {
                    const real fs = cf.shear;
                    energy.friction += -0.5 * (shear_old + fs) * k.displacement.dot(perp(k.normal)) +
                                        (shear_old * shear_old - fs * fs) / (2 * ks);
                }
            }
        } else {
            (void)shear_old;
        }
        if constexpr (has_damping_param) {
            if (p.damping > 0) {
                const real vn = k.velocity.dot(k.normal);
                energy.dashpot += 2 * p.damping * std::sqrt(Law::normal_stiffness(p, k) * k.mass) * vn * vn * k.dt;
            }
        }
    }

    /// The shear force of the last pass of a pair or wall contact.
    template <class C>
    [[nodiscard]] static real shear_force_of(const C& c) noexcept {
        if constexpr (has_shear_state)
            return static_cast<real>(c.s.shear);
        else
            return c.fs;
    }
    template <class C>
    static void set_shear_force(C& c, real fs) noexcept {
        if constexpr (has_shear_state)
            (void)fs;  // state.shear holds it
        else
            c.fs = fs;
    }

    [[nodiscard]] static real shear_of(const law_state& s) noexcept {
        if constexpr (has_shear_state)
            return static_cast<real>(s.shear);
        else
            return 0;
    }

    /// The pebble-pair pass, after the bodies' sums are reset. Serial, or with OpenMP on
    /// more than one thread: the contact list is cut into one fixed chunk per thread, each
    /// thread sums into the bodies it owns and into a band buffer for the few beyond, and
    /// the bands are added in thread order (pair_contacts_parallel). A run is thus
    /// deterministic for a given thread count; different thread counts differ by the
    /// rounding of the sums.
    void pair_contacts() {
#ifdef _OPENMP
        const int nt = omp_get_max_threads();
        if (nt > 1 && pp_.size() >= parallel_min && !omp_in_parallel()) {
            pair_contacts_parallel(nt);
            return;
        }
#endif
        const std::size_t nb = bodies_.size();
        for (std::size_t b = 0; b < nb; ++b) reset_sums(b);
        pair_range<false>(0, pp_.size(), Sink{bodies_.force.data(), bodies_.torque.data(),
                                              stiff_pass_ ? stiff_.data() : nullptr},
                          energy_);
    }

    /// The largest body(j) - body(i) of the pair list (pebbles are numbered in body order,
    /// so it is >= 0), kept per neighbour build: how far beyond its bodies a chunk reaches.
    [[nodiscard]] std::size_t pair_span() noexcept {
        if (span_build_ != builds_) {
            max_span_ = 0;
            for (const PairContact& c : pp_)
                max_span_ = std::max<std::size_t>(max_span_, pbody(c.j) - pbody(c.i));
            span_build_ = builds_;
        }
        return max_span_;
    }

    /// A body's sums before a pass: gravity, no torque, no stiffness.
    void reset_sums(std::size_t b) noexcept {
        bodies_.force[b] = bodies_.mass[b] * opt_.gravity;
        bodies_.torque[b] = 0;
        if (stiff_pass_) stiff_[b] = {};
    }

#ifdef _OPENMP
    /// The pair list in one chunk per thread, cut where the first body changes: chunk u
    /// owns the bodies from its first pair's first body to the next chunk's, and sums into
    /// them directly; the few bodies it reaches beyond (at most pair_span() on) go to its
    /// band buffer, added in thread order after all chunks are done.
    void pair_contacts_parallel(int nt) {
        const std::size_t nb = bodies_.size(), nc = pp_.size();
        const bool stiff = stiff_pass_;
        const std::size_t span = std::min(pair_span() + 1, nb);
        const auto extra = static_cast<std::size_t>(nt - 1);
        if (thread_force_.size() != extra * span) {
            thread_force_.resize(extra * span);
            thread_torque_.resize(extra * span);
        }
        if (stiff && thread_stiff_.size() != extra * span) thread_stiff_.resize(extra * span);
        thread_energy_.assign(static_cast<std::size_t>(nt), EnergyAccounts{});
        int team = 1;
#pragma omp parallel num_threads(nt)
        {
            const auto t = static_cast<std::size_t>(omp_get_thread_num());
            const auto m = static_cast<std::size_t>(omp_get_num_threads());
#pragma omp single nowait
            team = static_cast<int>(m);
            const auto start = [&](std::size_t u) -> std::size_t {
                std::size_t c = nc * u / m;
                while (c > 0 && c < nc && pbody(pp_[c].i) == pbody(pp_[c - 1].i)) ++c;
                return c;
            };
            const auto first_body = [&](std::size_t u) -> std::size_t {
                if (u == 0) return 0;
                const std::size_t c = start(u);
                return c < nc ? pbody(pp_[c].i) : nb;
            };
            const auto band_length = [&](std::size_t u) { return std::min(span, nb - first_body(u + 1)); };
            Sink K{bodies_.force.data(), bodies_.torque.data(), stiff ? stiff_.data() : nullptr};
            if (t + 1 < m) {
                K.band = first_body(t + 1);
                K.BF = thread_force_.data() + t * span;
                K.BT = thread_torque_.data() + t * span;
                const std::size_t len = band_length(t);
                std::fill(K.BF, K.BF + len, Vec2::Zero());
                std::fill(K.BT, K.BT + len, real(0));
                if (stiff) {
                    K.BS = thread_stiff_.data() + t * span;
                    std::fill(K.BS, K.BS + len, BodyStiffness{});
                }
            }
#pragma omp for schedule(static)
            for (std::size_t b = 0; b < nb; ++b) reset_sums(b);
            pair_range<true>(start(t), start(t + 1), K, thread_energy_[t]);
#pragma omp barrier
#pragma omp single
            for (std::size_t u = 0; u + 1 < m; ++u) {
                const std::size_t b0 = first_body(u + 1), len = band_length(u);
                for (std::size_t k = 0; k < len; ++k) {
                    bodies_.force[b0 + k] += thread_force_[u * span + k];
                    bodies_.torque[b0 + k] += thread_torque_[u * span + k];
                    if (stiff) stiff_[b0 + k].merge(thread_stiff_[u * span + k]);
                }
            }
        }
        for (int t = 0; t < team; ++t) {
            const EnergyAccounts& e = thread_energy_[static_cast<std::size_t>(t)];
            energy_.friction += e.friction;
            energy_.dashpot += e.dashpot;
        }
    }
#endif

    /// Contacts [c0, c1) into the sink (Banded: it has a band).
    template <bool Banded>
    void pair_range(std::size_t c0, std::size_t c1, const Sink& K, EnergyAccounts& E) noexcept {
        if (discs_) {
            const bool extras = timing_on() || opt_.energy_accounts;
            if (K.S)
                extras ? disc_pairs<true, true, Banded>(c0, c1, K, E) : disc_pairs<true, false, Banded>(c0, c1, K, E);
            else
                extras ? disc_pairs<false, true, Banded>(c0, c1, K, E) : disc_pairs<false, false, Banded>(c0, c1, K, E);
        } else {
            pebble_pairs(c0, c1, K, E);
        }
    }

    /// An open pair that touched at the last pass: the timing correction of its release,
    /// then an all-zero record.
    void open_pair(PairContact& c, std::uint8_t& flags, const Vec2& d, real d2, const Sink& K) const noexcept {
        if (d2 > 0 && timing_on()) pair_release(c, d, std::sqrt(d2), K);
        c.s = law_state{};
        flags = 0;
        set_shear_force(c, 0);
    }

    /// Contacts [c0, c1) of pp_ when every body is one disc at its centre with the body's
    /// index (discs_): positions and radii are the bodies', the arms lie along the normal.
    /// Blocks of candidates are first sifted for touching pairs without a branch on the
    /// (unpredictable) outcome; the touching ones are then evaluated, their data still in
    /// cache. Forces summed into out (per body); Stiff: the stiffness sums too; Extras: the
    /// contact-timing correction and the energy accounts, when either is on; Banded: the
    /// second body of a pair may lie in out's band (a thread's chunk; the first never does).
    template <bool Stiff, bool Extras, bool Banded>
    void disc_pairs(std::size_t c0, std::size_t c1, const Sink& out, EnergyAccounts& E) noexcept {
        Vec2* F = out.F;
        real* T = out.T;
        [[maybe_unused]] BodyStiffness* S = out.S;
        const auto second = [&](index_t b) -> std::pair<Vec2&, real&> {
            if constexpr (Banded) return {out.f(b), out.t(b)};
            else return {F[b], T[b]};
        };
        // the arrays as local pointers: the force stores cannot then make the compiler
        // reload the vectors' data pointers
        const Vec2* X = bodies_.x.data();
        const real* R = bodies_.radius.data();
        const Vec2* V = bodies_.v.data();
        const real* W = bodies_.omega.data();
        const Kick* K = kick_.data();
        const real* M = bodies_.mass.data();
        const Displacements D = displacements();
        PairContact* P = pp_.data();
        std::uint8_t* FL = ppf_.data();
        const law_params law = law_;
        const real dt = last_dt_;
        const bool timing = timing_on(), books = opt_.energy_accounts;
        constexpr std::size_t block = 128;
        std::uint8_t hit[block];
        for (std::size_t q0 = c0; q0 < c1; q0 += block) {
            const std::size_t q1 = std::min(c1, q0 + block);
            std::size_t nh = 0;
            for (std::size_t q = q0; q < q1; ++q) {
                const PairContact& c = P[q];
                const Vec2 d = X[c.j] - X[c.i];
                const real reach = R[c.i] + R[c.j];
                const real d2 = d.squaredNorm();
                const std::uint8_t flags = FL[q];
                const unsigned touch = unsigned(d2 < reach * reach) & unsigned(d2 > 0) & unsigned(!(flags & bonded_bit));
                hit[nh] = static_cast<std::uint8_t>(q - q0);
                nh += touch;
                // touching at the last pass, not now: one comparison, no branch on `touch`
                if (unsigned(flags & touching_bit) > touch) [[unlikely]]
                    open_pair(P[q], FL[q], d, d2, out);
            }
            for (std::size_t h = 0; h < nh; ++h) {
                const std::size_t q = q0 + hit[h];
                PairContact& c = P[q];
                const index_t bi = c.i, bj = c.j;
                const Vec2 d = X[bj] - X[bi];
                const real ri = R[bi], rj = R[bj];
                const real reach = ri + rj;
                const real dist = std::sqrt(d.squaredNorm());
                const Vec2 n = d / dist;
                const real overlap = reach - dist;
                // arms si n and -sj n: the spins add along t = perp(n) only
                const real si = ri - 0.5 * overlap, sj = rj - 0.5 * overlap;
                const Vec2 t(-n.y(), n.x());
                ContactKinematics k;
                k.overlap = overlap;
                k.normal = n;
                // after one step since the pass, the displacement is dt x the velocities,
                // which the pass velocities (v + kick) start from: read them once
                const Vec2 dV = V[bj] - V[bi];
                const Vec2 du = D.velocities ? dV : Vec2(D.du[bj] - D.du[bi]);
                const real wi = W[bi], wj = W[bj];
                const real dthi = D.velocities ? wi : D.dth[bi], dthj = D.velocities ? wj : D.dth[bj];
                const Vec2 dv = dV + (K[bj].v() - K[bi].v());
                k.velocity = dv - ((wj + K[bj].w) * sj + (wi + K[bi].w) * si) * t;
                k.displacement = D.scale * (du - (dthj * sj + dthi * si) * t);
                const real mi = M[bi], mj = M[bj];
                k.mass = mi * mj / (mi + mj);
                k.radius = ri * rj / reach;
                k.dt = dt;
                const real shear_old = shear_of(c.s);
                ContactForce cf;
                if constexpr (frame_law) {
                    // the frame straight from the bodies: the spins' parts lie along t alone,
                    // so a law that reads V . n and du . t needs neither the spins' rates
                    // nor the full vectors (k's vectors are then left unused, and not computed)
                    ContactFrame fr;
                    fr.overlap = overlap;
                    fr.normal = n;
                    fr.normal_velocity = dv.dot(n);
                    fr.shear_velocity = dv.dot(t) - ((wj + K[bj].w) * sj + (wi + K[bi].w) * si);
                    fr.normal_displacement = D.scale * du.dot(n);
                    fr.shear_displacement = D.scale * (du.dot(t) - (dthj * sj + dthi * si));
                    fr.mass = k.mass;
                    fr.radius = k.radius;
                    fr.dt = dt;
                    cf = Law::force_in_frame(law, c.s, fr);
                } else {
                    cf = Law::force(law, c.s, k);
                }
                Vec2 f = cf.force;
                if constexpr (Extras) {
                    if (books) account(E, law, shear_old, k, cf);
                    if (timing && !(FL[q] & touching_bit)) {
                        const real frac = onset_fraction(overlap, k);
                        if (frac != 0) f += frac * jump_force(law, law_state{}, k);
                    }
                } else {
                    (void)shear_old;
                }
                const real cn = n.x() * f.y() - n.y() * f.x();  // cross(n, f)
                F[bi] -= f;
                T[bi] -= si * cn;
                const auto [Fj, Tj] = second(bj);
                Fj += f;
                Tj -= sj * cn;
                if constexpr (Stiff) {
                    const real kn = Law::normal_stiffness(law, k), ks = shear_stiffness_of<Law>(law, k);
                    S[bi].add(kn, ks, n, si * n, 2);
                    (Banded ? out.s(bj) : S[bj]).add(kn, ks, n, -sj * n, 2);
                }
                FL[q] = touching_bit;
                set_shear_force(c, cf.shear);
            }
        }
    }

    /// Contacts [c0, c1) of pp_ between pebbles of any bodies (clumps); forces summed into
    /// out (per body), with the stiffness sums when out.S is not null.
    void pebble_pairs(std::size_t c0, std::size_t c1, const Sink& out, EnergyAccounts& E) noexcept {
        // a clump exists (else the disc pass runs), so the pebble arrays do too
        const Vec2* X = pebbles_.x.data();
        const real* R = pebbles_.radius.data();
        PairContact* P = pp_.data();
        std::uint8_t* FL = ppf_.data();
        const law_params law = law_;
        const bool timing = timing_on(), books = opt_.energy_accounts;
        for (std::size_t q = c0; q < c1; ++q) {
            PairContact& c = P[q];
            const std::uint8_t flags = FL[q];
            if (flags & bonded_bit) continue;
            const Vec2 d = X[c.j] - X[c.i];
            const real reach = R[c.i] + R[c.j];
            const real d2 = d.squaredNorm();
            if (d2 >= reach * reach || d2 <= 0) {
                if (flags & touching_bit) open_pair(c, FL[q], d, d2, out);
                continue;
            }
            const real dist = std::sqrt(d2);
            const Vec2 n = d / dist;
            const real overlap = reach - dist;
            const index_t bi = pebbles_.body[c.i], bj = pebbles_.body[c.j];
            Vec2 ai, aj;
            const ContactKinematics k = pair_kinematics(c.i, c.j, n, overlap, ai, aj);
            const real shear_old = shear_of(c.s);
            const ContactForce cf = Law::force(law, c.s, k);
            if (books) account(E, law, shear_old, k, cf);
            Vec2 f = cf.force;
            if (!(flags & touching_bit) && timing) {
                const real frac = onset_fraction(overlap, k);
                if (frac != 0) f += frac * jump_force(law, law_state{}, k);
            }
            out.f(bi) -= f;
            out.f(bj) += f;
            out.t(bi) -= cross(ai, f);
            out.t(bj) += cross(aj, f);
            if (out.S) {
                const real kn = Law::normal_stiffness(law, k), ks = shear_stiffness_of<Law>(law, k);
                out.s(bi).add(kn, ks, n, ai, 2);
                out.s(bj).add(kn, ks, n, aj, 2);
            }
            FL[q] = touching_bit;
            set_shear_force(c, cf.shear);
        }
    }

    /// Strain energy of a bond at overlap (J): the law's normal energy in compression,
    /// kn overlap^2 / 2 in tension, fs^2 / (2 ks) in shear.
    [[nodiscard]] real bond_energy(const Bond& b, real overlap, real fs) const noexcept {
        real e = b.ks > 0 ? 0.5 * fs * fs / b.ks : 0;
        if (overlap > 0) {
            if constexpr (has_energy) e += Law::energy(law_, law_state{}, overlap);
        } else {
            e += 0.5 * b.kn * overlap * overlap;
        }
        return e;
    }

    /// The bonded pairs, at any gap: the law's normal force in compression (shear
    /// ignored), kn overlap in tension, an incremental shear spring ks without a
    /// Coulomb limit. A bond whose tension exceeds its normal strength or whose |shear|
    /// exceeds its shear strength breaks: this evaluation is then the law's, from the
    /// bond's shear force, and the pair stays an ordinary contact.
    void bond_pass() {
        bool any_broken = false;
        for (Bond& b : bonds_) {
            const Vec2 d = px(b.j) - px(b.i);
            const real dist = d.norm();
            if (!(dist > 0)) continue;  // coincident centres: normal undefined
            const Vec2 n = d / dist;
            const real overlap = pr(b.i) + pr(b.j) - dist;
            const index_t bi = pbody(b.i), bj = pbody(b.j);
            Vec2 ai, aj;
            const ContactKinematics k = pair_kinematics(b.i, b.j, n, overlap, ai, aj);
            real fn = 0;
            if (overlap > 0) {
                law_state scratch{};
                ContactKinematics kn0 = k;
                kn0.displacement = Vec2::Zero();
                fn = Law::force(law_, scratch, kn0).normal;
            } else {
                fn = b.kn * overlap;
            }
            const Vec2 t = perp(n);
            const real fs = b.fs - b.ks * k.displacement.dot(t);
            if (!(-fn > b.normal_strength) && !(std::abs(fs) > b.shear_strength)) {
                const Vec2 f = fn * n + fs * t;
                apply(bi, ai, f, -1);
                apply(bj, aj, f, +1);
                if (stiff_pass_) {
                    stiff_[bi].add(b.kn, b.ks, n, ai, 2);
                    stiff_[bj].add(b.kn, b.ks, n, aj, 2);
                }
                b.fn = fn;
                b.fs = fs;
                b.overlap = overlap;
                continue;
            }
            // broken: the law's evaluation, continuing from the bond's shear force
            any_broken = true;
            if (-fn > b.normal_strength)
                ++broken_tension_;
            else
                ++broken_shear_;
            const real e_bond = bond_energy(b, overlap, fs);
            real e_after = 0;
            law_state s{};
            if constexpr (has_shear_state) s.shear = b.fs;
            ContactForce cf{};
            if (overlap > 0) {
                cf = Law::force(law_, s, k);
                apply(bi, ai, cf.force, -1);
                apply(bj, aj, cf.force, +1);
                if (stiff_pass_) {
                    stiff_[bi].add(Law::normal_stiffness(law_, k), shear_stiffness_of<Law>(law_, k), n, ai, 2);
                    stiff_[bj].add(Law::normal_stiffness(law_, k), shear_stiffness_of<Law>(law_, k), n, aj, 2);
                }
                if constexpr (has_energy) e_after = Law::energy(law_, s, overlap);
            } else {
                s = law_state{};
            }
            if (opt_.energy_accounts) energy_.bond_breakage += std::max(real(0), e_bond - e_after);
            if (b.pair != no_pair) {
                PairContact& c = pp_[b.pair];
                ppf_[b.pair] = overlap > 0 ? touching_bit : 0;
                c.s = s;
                set_shear_force(c, cf.shear);
            }
            b.i = b.j = no_pair;  // removed below
        }
        if (any_broken)
            bonds_.erase(std::remove_if(bonds_.begin(), bonds_.end(), [](const Bond& b) { return b.i == no_pair; }),
                         bonds_.end());
    }

    void wall_contacts_pass() {
        std::size_t k0 = 0;
        while (k0 < pw_.size()) {
            const index_t p = pw_[k0].pebble;
            std::size_t k1 = k0;
            while (k1 < pw_.size() && pw_[k1].pebble == p) ++k1;
            const Vec2 xp = px(p);
            const real r = pr(p);
            hits_.clear();
            for (std::size_t k = k0; k < k1; ++k) {
                const WallKinematics& wk = walls_.now[pw_[k].wall];
                hits_.push_back({pw_[k].wall, disc_segment_contact(xp, r, wk.a, wk.b), true});
            }
            if (k1 - k0 > 1) {
                keep_one_contact_per_vertex(hits_, walls_.now, 1e-6 * r);
                hand_over(k0, k1, 1e-6 * r);
            }
            const index_t b = pbody(p);
            for (std::size_t k = k0; k < k1; ++k) {
                WallPair& c = pw_[k];
                const WallHit& h = hits_[k - k0];
                check_tunnelling(c, h, xp);
                if (!h.geometry.touching || !h.keep) {
                    if (c.touching && !h.geometry.touching && timing_on()) wall_release(c, h, xp, r);
                    c.s = law_state{};
                    c.touching = false;
                    c.overlap = 0;
                    c.fn = 0;
                    set_shear_force(c, 0);
                    continue;
                }
                const WallKinematics& wk = walls_.now[c.wall];
                const WallKinematics& wl = walls_.last[c.wall];
                const real xi = h.geometry.xi;
                const Vec2 arm = h.geometry.point - bodies_.x[b];
                ContactKinematics ck;
                ck.overlap = h.geometry.overlap;
                ck.normal = h.geometry.normal;
                ck.velocity = ((1 - xi) * wk.va + xi * wk.vb) - point_velocity(b, arm);  // seed Eq. 5
                ck.displacement = ((1 - xi) * (wk.a - wl.a) + xi * (wk.b - wl.b)) - point_displacement(b, arm);
                ck.mass = bodies_.mass[b];
                ck.radius = r;
                ck.dt = last_dt_;
                const real shear_old = shear_of(c.s);
                const real fn_old = c.fn, fs_old = shear_force_of(c);  // last pass's F^[C] parts
                const ContactForce cf = Law::force(wall_law_, c.s, ck);
                if (opt_.energy_accounts) {
                    account(wall_law_, shear_old, ck, cf);
                    // work of the wall on the disc over the wall's displacement since the last pass (trapezoid)
                    const Vec2 dw = (1 - xi) * (wk.a - wl.a) + xi * (wk.b - wl.b);
                    const Vec2 f_old = fn_old * ck.normal + fs_old * perp(ck.normal);
                    energy_.wall_work -= 0.5 * (f_old + cf.force).dot(dw);
                }
                Vec2 f = cf.force;
                if (!c.touching && timing_on()) {
                    const real frac = onset_fraction(ck.overlap, ck);
                    if (frac != 0) f += frac * jump_force(wall_law_, law_state{}, ck);
                }
                apply(b, arm, f, -1);
                walls_.contacts[c.wall].push_back({h.geometry.point, f});
                const real kn = Law::normal_stiffness(wall_law_, ck);
                walls_.stiffness[c.wall] += kn;
                if (stiff_pass_) stiff_[b].add(kn, shear_stiffness_of<Law>(wall_law_, ck), ck.normal, arm, 1);
                c.touching = true;
                c.overlap = ck.overlap;
                c.fn = cf.normal;
                set_shear_force(c, cf.shear);
            }
            k0 = k1;
        }
    }

    /// A contact that passes from one wall of a chain to the next (across their shared
    /// vertex) keeps its state: the wall contact that ended hands its shear spring and last
    /// forces to the one that began, and neither counts as a release or an onset. hits_
    /// holds the pass's geometry of the pebble's candidates pw_[k0, k1).
    void hand_over(std::size_t k0, std::size_t k1, real tol) noexcept {
        const auto now = [&](std::size_t k) { return hits_[k - k0].geometry.touching && hits_[k - k0].keep; };
        for (std::size_t k = k0; k < k1; ++k) {
            WallPair& from = pw_[k];
            if (!from.touching || now(k)) continue;
            const WallKinematics& wa = walls_.now[from.wall];
            for (std::size_t q = k0; q < k1; ++q) {
                WallPair& to = pw_[q];
                if (q == k || to.touching || !now(q)) continue;
                const WallKinematics& wb = walls_.now[to.wall];
                if (!detail::wall_has_vertex(wb, wa.a, tol) && !detail::wall_has_vertex(wb, wa.b, tol)) continue;
                to.s = from.s;
                to.fn = from.fn;
                set_shear_force(to, shear_force_of(from));
                to.touching = true;
                from.s = law_state{};
                from.touching = false;
                from.fn = 0;
                set_shear_force(from, 0);
                break;
            }
        }
    }

    /// Release correction of a pebble found apart from a wall it touched at the last pass
    /// (not a hand-over along a chain of walls: the geometry must say apart).
    void wall_release(WallPair& c, const WallHit& h, const Vec2& xp, real r) {
        const Vec2 d = h.geometry.point - xp;
        const real dist = d.norm();
        if (!(dist > 0)) return;
        const index_t b = pbody(c.pebble);
        const WallKinematics& wk = walls_.now[c.wall];
        const real xi = h.geometry.xi;
        const Vec2 arm = h.geometry.point - bodies_.x[b];
        ContactKinematics k;
        k.normal = d / dist;
        k.velocity = ((1 - xi) * wk.va + xi * wk.vb) - point_velocity(b, arm);
        k.mass = bodies_.mass[b];
        k.radius = r;
        k.dt = last_dt_;
        const real f = release_fraction(dist - r, k.velocity.dot(k.normal));
        if (f == 0) return;
        const Vec2 j = f * jump_force(wall_law_, c.s, k);
        apply(b, arm, j, -1);
        walls_.contacts[c.wall].push_back({h.geometry.point, j});
    }

    /// A pebble centre that changed sides of a wall's face since the last pass went
    /// through the wall (tunnelling): stop with a message.
    void check_tunnelling(WallPair& c, const WallHit& h, const Vec2& xp) {
        const WallKinematics& wk = walls_.now[c.wall];
        const real s = cross(wk.b - wk.a, xp - wk.a);
        const signed char side = s > 0 ? 1 : (s < 0 ? -1 : 0);
        const bool face = h.geometry.xi > 0 && h.geometry.xi < 1;
        if (face && c.side != 0 && side != 0 && side != c.side) {
            throw instability_error(fmt::format(
                "dfcouple: dem::Domain pebble {} of body {} went through wall {} (tunnelling) at step {} (t = {:.6g} s, "
                "dt = {:.6g} s, speed {:.6g} m/s, overlap limit {:.6g} m): the contact is too soft for the impact or "
                "the step too large",
                c.pebble, pbody(c.pebble), c.wall, steps_, time_, last_dt_,
                bodies_.v[pbody(c.pebble)].norm(), pr(c.pebble)));
        }
        if (side != 0) c.side = side;
    }

    /// omega_b^2 of body b (timestep.hpp).
    [[nodiscard]] real body_omega2(std::size_t b) const noexcept {
        const Vec2 inv = inverse_[b];
        if (stiff_[b].any()) return stiff_[b].omega2(inv.x(), inv.y());
        // no contact: one body contact along the worst direction
        ContactKinematics k0;
        k0.radius = bodies_.radius[b];
        k0.mass = bodies_.mass[b];
        const real k = std::max({Law::normal_stiffness(law_, k0), shear_stiffness_of<Law>(law_, k0),
                                 Law::normal_stiffness(wall_law_, k0), shear_stiffness_of<Law>(wall_law_, k0)});
        const real rb = bodies_.radius[b];
        return 2 * k * (inv.x() + rb * rb * inv.y());
    }

    /// max_b omega_b^2 (timestep.hpp); its body (the lowest of equal ones) in *which.
    [[nodiscard]] real max_omega2(std::size_t* which) const {
        const std::size_t nb = bodies_.size();
        // the largest omega^2 of bodies [b0, b1) and its first body, into (w2, wb)
        const auto sweep = [this](std::size_t b0, std::size_t b1, real& w2, std::size_t& wb) {
            for (std::size_t b = b0; b < b1; ++b) {
                const real o2 = body_omega2(b);
                if (o2 > w2) {
                    w2 = o2;
                    wb = b;
                }
            }
        };
        real w2 = 0;
        std::size_t wb = 0;
#ifdef _OPENMP
        const int nt = omp_get_max_threads();
        if (nt > 1 && nb >= parallel_min && !omp_in_parallel()) {
            // chunks in body order, then the threads' maxima in order: the serial result
            std::vector<real> tw(static_cast<std::size_t>(nt), 0);
            std::vector<std::size_t> tb(static_cast<std::size_t>(nt), 0);
#pragma omp parallel num_threads(nt)
            {
                const auto t = static_cast<std::size_t>(omp_get_thread_num());
                const auto m = static_cast<std::size_t>(omp_get_num_threads());
                sweep(nb * t / m, nb * (t + 1) / m, tw[t], tb[t]);
            }
            for (std::size_t t = 0; t < tw.size(); ++t)
                if (tw[t] > w2) {
                    w2 = tw[t];
                    wb = tb[t];
                }
        } else
#endif
        {
            sweep(0, nb, w2, wb);
        }
        if (which) *which = wb;
        return w2;
    }

    law_params law_, wall_law_;
    [[no_unique_address]] damping_params damp_;
    DomainOptions opt_;
    BodyArrays bodies_;
    PebbleArrays pebbles_;
    WallArrays walls_;
    std::vector<Vec2> du_;   ///< displacement since the last pass, when stored (displacements())
    std::vector<real> dth_;  ///< rotation since the last pass, when stored
    int unpassed_ = 0;       ///< integrate() calls since the last pass: 0, 1, 2 (2 or more: du_, dth_ hold them)
    /// max |pebble x - x at the build|^2 after the last integrate(); +inf: not known (recompute)
    real max_moved2_ = std::numeric_limits<real>::infinity();
    std::vector<BodyStiffness> stiff_;
    std::vector<Vec2> inverse_;  ///< (1 / mass, 1 / inertia) per body: integrate() multiplies
    /// The velocity at the next pass is v + kick: half a step on with the last step's
    /// acceleration. The kick is small against v, so single precision is plenty.
    std::vector<Kick> kick_;
    /// Pebble positions at the neighbour build, in single precision (the skin test needs
    /// a few digits); build_rounding_ is their largest rounding error (m), added to the
    /// measured displacements so that the test stays conservative.
    std::vector<BuildPoint> p_at_build_;
    real build_rounding_ = 0;
    std::vector<PairContact> pp_;
    std::vector<std::uint8_t> ppf_;  ///< flags of pp_ (touching_bit, bonded_bit)
    std::vector<WallPair> pw_, new_pw_;
    std::size_t candidates_ = 0;  ///< pebble pairs of the last neighbour build
    std::vector<WallCandidate> cand_pw_;
    std::vector<WallHit> hits_;
    std::vector<Bond> bonds_;
    EnergyAccounts energy_;
    std::size_t broken_tension_ = 0, broken_shear_ = 0;
    CellGrid grid_;
    bool discs_ = false;  ///< every body is one pebble at its centre, pebble index = body index (rebuild())
    /// Every body so far is a disc from add_disc (no clump): pebble p is body p at its
    /// centre, and pebbles_ holds nothing (the bodies' arrays serve); the first clump
    /// gives every disc its pebble record.
    bool implicit_ = true;
    std::vector<Vec2> thread_force_;    ///< OpenMP pair pass: the band buffers of threads 0 .. n-2 (scratch)
    std::vector<real> thread_torque_;
    std::vector<BodyStiffness> thread_stiff_;  ///< OpenMP stiffness-refreshing pass: their stiffness sums
    std::vector<EnergyAccounts> thread_energy_;
    static constexpr std::size_t no_span = std::numeric_limits<std::size_t>::max();
    std::size_t max_span_ = 0;         ///< pair_span() of the neighbour build span_build_
    std::size_t span_build_ = no_span;  ///< no_span: pair_span() is to be recomputed
    bool dirty_ = true;
    bool stiff_pass_ = true;  ///< the last pass refreshed the stiffness sums (stiff_)
    real skin_ = 0;
    real time_ = 0;
    real last_dt_ = 0;
    std::size_t steps_ = 0, passes_ = 0, builds_ = 0;
};

static_assert(DiscreteDomain<Domain<>>);
static_assert(DiscreteDomain<Domain<LinearContact, LocalDamping>>);

}  // namespace dfcouple::dem

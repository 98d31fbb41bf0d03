#pragma once
// The coupler: runs the staggered explicit step of a discrete domain D and a
// continuum domain C through an interface I.
//
// One call of step(dt) is one continuum step:
//   1. continuum -> discrete: every wall takes its nodes' positions x_n and velocities;
//   2. n times (n = substeps): discrete force pass; the wall loads are split onto the
//      nodes and their impulse (load x dt/n) accumulated; discrete integration by dt/n;
//   3. discrete -> continuum: each interface node gets the accumulated impulse / dt
//      as its coupling force;
//   4. continuum step by dt.
// With n = 1 this is a single central-difference integrator of the coupled system.
// With n > 1 the walls stay at x_n during the n substeps: that is a splitting of the
// coupled Hamiltonian (discrete system with frozen walls, then continuum), so it is
// symplectic and its energy stays bounded; the continuum receives exactly the sum of
// the substep impulses. Moving the walls linearly over the window and handing the
// continuum the average load of the previous window instead lags the load by half a
// step, and the energy then grows at any step (tests/test_coupler.cpp shows both).
// A wall's velocity (for dashpots) is that of its nodes; shear springs use the wall's
// displacement, so the step change of a frozen wall is seen at once.
//
// A refused step changes nothing. step(dt) first makes every check that can refuse it
// (dt, the coupled estimate, the continuum's and the discrete substep's own stable-step
// checks, the interface's validation), then keeps what the window may change: a copy of
// the discrete domain (copy-assigned into one kept object, so no allocation once grown;
// the dem::Domain's force passes change its contacts' history, which its own atomic
// integration does not undo), a copy of the interface (its split statistics), and for
// the continuum either its coupling forces on the interface nodes, when it has atomic
// steps (fdm::Domain: the coupler turns set_atomic_steps(true) on, a mode with the same
// arithmetic), or else a copy. A fault found in the window (an instability_error or an
// input_error from either domain, the interface or the observer) swaps them back and is
// rethrown: both domains, the interface and the coupler's time, step count and last
// exchange are as before, and a smaller dt goes on as a fresh run would. Types that
// cannot be copied are stepped without that undo (Coupler::atomic is then false), and
// set_undo_refused_steps(false) turns it off for a run that would stop at a fault
// anyway. docs/coupling.md ("A refused step changes nothing") gives the cost.
//
// save(path) / restore(path), offered when both domains offer save(StateWriter&) and
// restore(StateReader&): one state file (core/state.hpp) with the section "Coupler"
// (time, step count, options, the last exchange), followed by the discrete and the
// continuum domains' sections, so that a coupled run restarts bit-identically.
//
// set_phase_times(&t): an optional wall-clock account (steady_clock) of where step()
// spends its time (CouplerPhaseTimes); off (a null pointer, the default) it costs one
// test of that pointer per phase.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "dfcouple/core/concepts.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/state.hpp"
#include "dfcouple/couple/stable_step.hpp"

namespace dfcouple {

struct CouplerOptions {
    int substeps = 1;               ///< n discrete steps per continuum step, >= 1
    bool check_stable_step = true;  ///< throw when dt exceeds the coupled estimate (off for stability studies)
};

/// What one exchange moved across the interface.
struct ExchangeRecord {
    real dt = 0;                                  ///< the continuum step (s)
    real substep_dt = 0;                          ///< the discrete step dt / n (s)
    int substeps = 1;
    Vec2 substep_impulse = Vec2::Zero();          ///< sum over substeps of the (scaled) wall loads x dt/n (N s)
    Vec2 continuum_impulse = Vec2::Zero();        ///< sum over nodes of coupling force x dt (N s)
    CoupledStableStep stable;                     ///< the estimate at this step
};

/// An exchange record's bytes for a state file with its padding zeroed (after the ints,
/// a Vec2 or a real is 8- or 16-byte aligned): written as they are, two saves of one
/// state could differ. Every member is listed.
[[nodiscard]] inline std::array<unsigned char, sizeof(ExchangeRecord)> state_bytes(const ExchangeRecord& e) {
    std::array<unsigned char, sizeof(ExchangeRecord)> b{};
    const auto put = [&](const auto& m) {
        const auto at = reinterpret_cast<const unsigned char*>(&m) - reinterpret_cast<const unsigned char*>(&e);
        std::memcpy(b.data() + at, &m, sizeof m);
    };
    put(e.dt); put(e.substep_dt); put(e.substeps); put(e.substep_impulse); put(e.continuum_impulse);
    put(e.stable.continuum); put(e.stable.discrete); put(e.stable.interface_omega2); put(e.stable.substeps);
    put(e.stable.window);
    return b;
}

/// Seconds step() spent in each phase since the account was attached (or zeroed), on
/// std::chrono::steady_clock. The interface work is kinematics + loads + coupling.
struct CouplerPhaseTimes {
    double stable_step = 0;  ///< the coupled stable-step estimate (stable_step())
    double keep = 0;         ///< keeping what a refused step is undone from (see set_undo_refused_steps)
    double kinematics = 0;   ///< continuum -> discrete: apply_kinematics
    double discrete = 0;     ///< the discrete force passes and integrations (and the exchange observer)
    double loads = 0;        ///< discrete -> continuum: accumulate_loads
    double coupling = 0;     ///< setting the continuum's coupling forces
    double continuum = 0;    ///< the continuum step
    std::size_t steps = 0;   ///< steps timed
    [[nodiscard]] double interface() const noexcept { return kinematics + loads + coupling; }
    [[nodiscard]] double total() const noexcept { return stable_step + keep + interface() + discrete + continuum; }
};

template <DiscreteDomain D, ContinuumDomain C, Interface<D, C> I>
class Coupler {
public:
    Coupler(D& discrete, C& continuum, I& interface, CouplerOptions options = {})
        : d_(discrete), c_(continuum), i_(interface), opt_(options) {
        if (opt_.substeps < 1) fail_input("CouplerOptions.substeps", opt_.substeps, "must be >= 1");
        refresh();
    }

    /// Called at every exchange: after each substep's discrete force pass, when the walls
    /// sit on their nodes and carry the loads the continuum is about to receive (the
    /// moment to check force, moment and power balance: testing::BalanceMonitor).
    /// Arguments: the two domains, the interface, the substep index in [0, substeps).
    using ExchangeObserver = std::function<void(const D&, const C&, const I&, int)>;
    void set_exchange_observer(ExchangeObserver f) { observer_ = std::move(f); }

    /// Accumulate step()'s phase times into *t (nullptr: stop timing). The coupler does
    /// not own *t, which must outlive the timing.
    void set_phase_times(CouplerPhaseTimes* t) noexcept { times_ = t; }

    /// The coupled stable-step estimate for the current contacts (see stable_step.hpp).
    /// An interface or a continuum that grew since the last call is validated again first.
    [[nodiscard]] CoupledStableStep stable_step() {
        refresh_if_changed();
        for (std::size_t n : nodes_) stiffness_[n] = 0;
        for (const InterfaceElement& e : i_.elements()) {
            real k = dtraits::wall_stiffness(d_, e.wall);
            // a slice's forces reach the nodes scaled (F / t, or F r / t per radian): so does its stiffness
            if constexpr (requires { i_.stiffness_factor(c_, e); }) k *= i_.stiffness_factor(c_, e);
            stiffness_[e.node_a] += k;
            stiffness_[e.node_b] += k;
        }
        real w2 = 0;
        for (std::size_t n : nodes_) {
            const real m = ctraits::node_mass(c_, n);
            if (!(m > 0)) fail_input(fmt::format("continuum node {} mass", n), m, "must be > 0 on an interface node");
            w2 = std::max(w2, stiffness_[n] / m);
        }
        return coupled_stable_step(ctraits::critical_dt(c_), dtraits::critical_dt(d_), w2, opt_.substeps);
    }

    /// One continuum step of length dt, with `substeps` discrete steps of dt / n. All or
    /// nothing: every check that can refuse the step (dt, the coupled estimate, each
    /// domain's own stable-step check, the interface) runs before either domain moves,
    /// and a fault found while stepping (a DEM body that moves too far, a pebble through
    /// a wall or another pebble, a non-finite state or coupling force, an FDM runaway or
    /// inverted zone) leaves both domains, the interface and the coupler exactly as they
    /// were (see "A refused step" in the header comment); the caller can catch, lower dt
    /// and go on.
    void step(real dt) {
        if (!(std::isfinite(dt) && dt > 0)) fail_input("Coupler::step dt", dt, "must be finite and > 0");
        using clock = std::chrono::steady_clock;
        clock::time_point t0;
        if (times_) t0 = clock::now();
        // adds the time since the last lap to `phase` (only when timing)
        const auto lap = [&](double CouplerPhaseTimes::*phase) {
            if (!times_) return;
            const clock::time_point t1 = clock::now();
            times_->*phase += std::chrono::duration<double>(t1 - t0).count();
            t0 = t1;
        };
        ExchangeRecord rec;
        rec.stable = stable_step();
        lap(&CouplerPhaseTimes::stable_step);
        if (opt_.check_stable_step && dt > rec.stable.window) {
            throw input_error(fmt::format(
                "dfcouple: coupled step dt = {:.6g} s exceeds the stable estimate {:.6g} s (continuum alone {:.6g} s, "
                "discrete alone {:.6g} s, interface omega^2 {:.6g} 1/s^2, substeps {}); reduce dt or change substeps",
                dt, rec.stable.window, rec.stable.continuum, rec.stable.discrete, rec.stable.interface_omega2,
                opt_.substeps));
        }
        const int n = opt_.substeps;
        const real h = dt / n;
        check_domain_steps(dt, h, rec.stable);
        rec.dt = dt;
        rec.substep_dt = h;
        rec.substeps = n;

        if (!undo_) {
            window(rec, dt, h, lap);
        } else {
            keep();
            lap(&CouplerPhaseTimes::keep);
            try {
                window(rec, dt, h, lap);
            } catch (...) {
                roll_back();
                throw;
            }
        }
        if (times_) ++times_->steps;
        time_ += dt;
        ++steps_;
        last_ = rec;
    }

    /// true (default): a refused step is undone (above); false: the window runs without
    /// the copies (a coupled step 13 % shorter on the coupled block, docs/coupling.md), and a
    /// fault in it leaves the domains where it found them: restore() a saved state.
    /// A mode of this object, not of the state file (restore() keeps it).
    void set_undo_refused_steps(bool on) noexcept { undo_ = on && atomic; }
    [[nodiscard]] bool undo_refused_steps() const noexcept { return undo_; }

    /// How a refused step is undone for these domain types (see the header comment).
    /// discrete: the discrete domain is copied before the window (it must be copyable);
    /// continuum_atomic: the continuum's own steps are atomic (set_atomic_steps) and its
    /// coupling forces are kept; continuum_copy: the continuum is copied instead;
    /// interface: the interface (its statistics) is copied.
    static constexpr bool rolls_back_discrete = std::copyable<D>;
    static constexpr bool rolls_back_continuum_atomic = requires(C& c, const C& cc, std::size_t k, const Vec2& f) {
        { cc.atomic_steps() } -> std::convertible_to<bool>;
        c.set_atomic_steps(true);
        { cc.coupling_force(k) } -> std::convertible_to<Vec2>;
    };
    static constexpr bool rolls_back_continuum = rolls_back_continuum_atomic || std::copyable<C>;
    static constexpr bool rolls_back_interface = std::copyable<I>;
    /// A refused step leaves everything as it was (both domains and the interface roll back).
    static constexpr bool atomic = rolls_back_discrete && rolls_back_continuum && rolls_back_interface;

    /// Writes the coupler's time, step count, options and last exchange, then both
    /// domains, to one state file; io_error naming the path on failure.
    void save(const std::filesystem::path& path) const
        requires requires(const D& d, const C& c, StateWriter& w) {
            d.save(w);
            c.save(w);
        }
    {
        StateWriter w(path);
        save(w);
        w.close();
    }
    /// The same sections into an open writer (a scene adds its own around them).
    void save(StateWriter& w) const
        requires requires(const D& d, const C& c) {
            d.save(w);
            c.save(w);
        }
    {
        w.begin_section(state_section);
        w.value(state_version);
        w.value(time_);
        w.value(static_cast<std::uint64_t>(steps_));
        w.value(opt_.substeps);
        w.value(static_cast<std::uint8_t>(opt_.check_stable_step));
        w.value(state_bytes(last_));  // the padding zeroed: one state, one file
        w.end_section();
        d_.save(w);
        c_.save(w);
    }
    /// Restores what save() wrote: the coupler's time, step count, options and last
    /// exchange, and both domains (each refuses a section of other policy types or
    /// layout, naming the path and both types). When both domains are copyable, a
    /// refused file leaves the coupler and both domains as they were.
    void restore(const std::filesystem::path& path)
        requires requires(D& d, C& c, StateReader& r) {
            d.restore(r);
            c.restore(r);
        }
    {
        StateReader r(path);
        restore(r, true);
    }
    /// The same from an open reader. whole_file: the file must end after the domains
    /// (checked before anything is changed); otherwise the caller reads on.
    void restore(StateReader& r, bool whole_file = false)
        requires requires(D& d, C& c) {
            d.restore(r);
            c.restore(r);
        }
    {
        r.section(state_section);
        r.expect(state_version, "the format version");
        const real t = r.template value<real>();
        const auto n = r.template value<std::uint64_t>();
        CouplerOptions o;
        o.substeps = r.template value<int>();
        const auto check = r.template value<std::uint8_t>();
        o.check_stable_step = check != 0;
        const auto last = r.template value<ExchangeRecord>();
        r.end_section();
        if (o.substeps < 1 || check > 1 || !std::isfinite(t) || t < 0)
            throw io_error(fmt::format("dfcouple: Coupler::restore '{}': substeps = {}, check_stable_step = {}, "
                                       "time = {} (corrupt file)",
                                       r.path().string(), o.substeps, check, t));
        // the last exchange, as a step leaves it: steps and impulses finite, bounds > 0 (or +inf)
        const CoupledStableStep& s = last.stable;
        const auto fin = [](const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); };
        if (!(std::isfinite(last.dt) && last.dt >= 0 && std::isfinite(last.substep_dt) && last.substep_dt >= 0 &&
              last.substeps >= 1 && fin(last.substep_impulse) && fin(last.continuum_impulse) && s.continuum > 0 &&
              s.discrete > 0 && s.window > 0 && std::isfinite(s.interface_omega2) && s.interface_omega2 >= 0 &&
              s.substeps >= 1))
            throw io_error(fmt::format("dfcouple: Coupler::restore '{}': the last exchange (dt = {}, substep dt = {}, "
                                       "substeps = {}, impulses ({}, {}) and ({}, {}); stable step: continuum {}, "
                                       "discrete {}, interface omega^2 {}, substeps {}, window {}) is not one a step "
                                       "leaves (corrupt file)",
                                       r.path().string(), last.dt, last.substep_dt, last.substeps,
                                       last.substep_impulse.x(), last.substep_impulse.y(), last.continuum_impulse.x(),
                                       last.continuum_impulse.y(), s.continuum, s.discrete, s.interface_omega2,
                                       s.substeps, s.window));
        if constexpr (std::copyable<D> && std::copyable<C>) {
            D d = d_;
            C c = c_;
            d.restore(r);
            c.restore(r);
            whole_file ? r.end() : r.end_section();
            d_ = std::move(d);
            c_ = std::move(c);
        } else {
            d_.restore(r);
            c_.restore(r);
            whole_file ? r.end() : r.end_section();
        }
        time_ = t;
        steps_ = static_cast<std::size_t>(n);
        opt_ = o;
        last_ = last;
    }

    [[nodiscard]] real time() const noexcept { return time_; }
    [[nodiscard]] std::size_t step_count() const noexcept { return steps_; }
    [[nodiscard]] int substeps() const noexcept { return opt_.substeps; }
    [[nodiscard]] const ExchangeRecord& last_exchange() const noexcept { return last_; }
    /// The distinct continuum nodes the interface drives.
    [[nodiscard]] std::span<const std::size_t> interface_nodes() const noexcept { return nodes_; }

private:
    /// The window itself: kinematics, the n discrete substeps with their loads, the
    /// coupling forces, the continuum step. May throw at any point; step() rolls back.
    template <class Lap>
    void window(ExchangeRecord& rec, real dt, real h, const Lap& lap) {
        const int n = opt_.substeps;
        i_.apply_kinematics(c_, d_);
        for (std::size_t k : nodes_) nodal_[k] = Vec2::Zero();
        lap(&CouplerPhaseTimes::kinematics);
        for (int s = 0; s < n; ++s) {
            dtraits::compute_forces(d_);
            if (observer_) observer_(d_, c_, i_, s);
            lap(&CouplerPhaseTimes::discrete);
            rec.substep_impulse += i_.accumulate_loads(d_, c_, std::span<Vec2>(nodal_), h);
            lap(&CouplerPhaseTimes::loads);
            dtraits::integrate(d_, h);
            lap(&CouplerPhaseTimes::discrete);
        }
        // every coupling force is checked before the first is set (a partial set would
        // be one more thing to undo)
        for (std::size_t k : nodes_) {
            const Vec2 f = nodal_[k] / dt;
            if (!f.allFinite())
                throw instability_error(fmt::format("dfcouple: coupling force on continuum node {} is not finite "
                                                    "at step {} (t = {:.6g} s); the coupled step was not applied",
                                                    k, steps_, time_));
        }
        for (std::size_t k : nodes_) {
            const Vec2 f = nodal_[k] / dt;
            ctraits::set_coupling_force(c_, k, f);
            rec.continuum_impulse += f * dt;
        }
        lap(&CouplerPhaseTimes::coupling);
        ctraits::step(c_, dt);
        lap(&CouplerPhaseTimes::continuum);
    }

    /// The domains' own stable-step checks, made here before either moves (each would
    /// otherwise refuse inside the window): the continuum's dt against its critical_dt()
    /// when its check is on (fdm::Domain's criterion), the discrete substep against
    /// safety x critical_dt() when its check is on (dem::Domain's). The coupled estimate,
    /// when checked, already keeps dt below the continuum's; the discrete safety factor
    /// is the discrete domain's own.
    void check_domain_steps(real dt, real h, const CoupledStableStep& s) const {
        if constexpr (requires { { c_.check_stable_step() } -> std::convertible_to<bool>; }) {
            if (c_.check_stable_step() && dt > s.continuum * (1 + 1e-12))
                throw input_error(fmt::format(
                    "dfcouple: Coupler::step dt = {:.6g} s exceeds the continuum's critical time step {:.6g} s (its "
                    "stable-step check is on); reduce dt; neither domain was moved",
                    dt, s.continuum));
        }
        if constexpr (requires {
                          { d_.check_stable_step() } -> std::convertible_to<bool>;
                          { d_.options().safety } -> std::convertible_to<real>;
                      }) {
            const real safety = d_.options().safety;
            if (d_.check_stable_step() && h > safety * s.discrete)
                throw input_error(fmt::format(
                    "dfcouple: Coupler::step substep dt = {:.6g} s (dt = {:.6g} s / {} substeps) exceeds the discrete "
                    "domain's stable limit safety x critical_dt = {:.6g} x {:.6g} = {:.6g} s; reduce dt or raise "
                    "substeps; neither domain was moved",
                    h, dt, opt_.substeps, safety, s.discrete, safety * s.discrete));
        }
    }

    /// What a refused window must restore, taken before it starts (only the parts the
    /// types allow: see rolls_back_*). The copies are assigned into kept objects, so
    /// their arrays are reused and a step allocates nothing once they are grown.
    void keep() {
        if constexpr (rolls_back_discrete) {
            if (saved_d_) *saved_d_ = d_;
            else saved_d_.emplace(d_);
        }
        if constexpr (rolls_back_continuum_atomic) {
            // a continuum step that fails must not be applied: the coupler needs its atomic
            // mode (a mode of the object, not of the state file; the same arithmetic)
            if (!c_.atomic_steps()) c_.set_atomic_steps(true);
            saved_force_.resize(nodes_.size());
            for (std::size_t k = 0; k < nodes_.size(); ++k) saved_force_[k] = c_.coupling_force(nodes_[k]);
        } else if constexpr (std::copyable<C>) {
            if (saved_c_) *saved_c_ = c_;
            else saved_c_.emplace(c_);
        }
        if constexpr (rolls_back_interface) {
            if (saved_i_) *saved_i_ = i_;
            else saved_i_.emplace(i_);
        }
    }
    /// Puts back what keep() took (swapped: the kept objects keep their arrays).
    void roll_back() {
        using std::swap;
        if constexpr (rolls_back_discrete) swap(d_, *saved_d_);
        if constexpr (rolls_back_continuum_atomic) {
            for (std::size_t k = 0; k < nodes_.size(); ++k) ctraits::set_coupling_force(c_, nodes_[k], saved_force_[k]);
        } else if constexpr (std::copyable<C>) {
            swap(c_, *saved_c_);
        }
        if constexpr (rolls_back_interface) swap(i_, *saved_i_);
    }

    /// Validate the interface against both domains and take its node list.
    void refresh() {
        if constexpr (requires { i_.validate(d_, c_); }) i_.validate(d_, c_);
        nodal_.assign(ctraits::node_count(c_), Vec2::Zero());
        nodes_.clear();
        for (const InterfaceElement& e : i_.elements()) {
            nodes_.push_back(e.node_a);
            nodes_.push_back(e.node_b);
        }
        std::sort(nodes_.begin(), nodes_.end());
        nodes_.erase(std::unique(nodes_.begin(), nodes_.end()), nodes_.end());
        stiffness_.assign(nodal_.size(), 0);
        elements_ = i_.elements().size();
        walls_ = dtraits::wall_count(d_);
    }
    /// The interface or the domains changed since the last refresh (an element added after
    /// the coupler was built, nodes or walls added): validate again and take the new node
    /// list. step() calls it through stable_step(), before either domain moves.
    void refresh_if_changed() {
        if (i_.elements().size() != elements_ || ctraits::node_count(c_) != nodal_.size() ||
            dtraits::wall_count(d_) != walls_)
            refresh();
    }

    static constexpr std::uint32_t state_version = 1;
    static constexpr std::string_view state_section = "Coupler";
    using dtraits = discrete_traits<D>;
    using ctraits = continuum_traits<C>;

    D& d_;
    C& c_;
    I& i_;
    CouplerOptions opt_;
    std::vector<Vec2> nodal_;
    std::vector<std::size_t> nodes_;
    std::vector<real> stiffness_;  ///< per node: the wall stiffness of the last stable_step()
    ExchangeObserver observer_;
    std::size_t elements_ = 0, walls_ = 0;  ///< the interface's element and the discrete wall count at the last refresh()
    CouplerPhaseTimes* times_ = nullptr;
    // a refused step's undo (keep() / roll_back()): the discrete domain, the interface and
    // (without atomic continuum steps) the continuum as they were, or the coupling forces
    std::optional<D> saved_d_;
    std::optional<C> saved_c_;
    std::optional<I> saved_i_;
    std::vector<Vec2> saved_force_;
    bool undo_ = atomic;  ///< set_undo_refused_steps
    real time_ = 0;
    std::size_t steps_ = 0;
    ExchangeRecord last_;
};

}  // namespace dfcouple

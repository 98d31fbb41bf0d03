#pragma once
// dem::ForcePass: the pebble-pair pass of a dem::Domain. Owns the threads' band
// buffers; reads the particles and the law, writes the bodies' force, torque and
// stiffness sums (through ForceSink), the contacts' state and flags in the contact
// list, and the energy books. The bonds (bond_list.hpp) and the walls (wall_pass.hpp)
// have passes of their own.
//
// Two paths with one physics: a fast one while every body is a single disc at its
// centre (the arms lie along the normal, the frame comes straight from the bodies), and
// the general one over pebbles of any bodies (clumps). Both act through
// ForceSink::contact_moments; tests/[dem][paths] checks them against each other.
// The fast one's common case (a law with force_in_frame, no extras; with or without the
// stiffness sums) computes the touching pairs' frames over arrays of one field each,
// vectorized (lanes(); the blocks staged by lane_block.hpp).
//
// Threads (OpenMP, when built with it; core/parallel.hpp's parallel::team): the contact
// list is cut into one fixed chunk per thread where the first body changes; each thread
// sums into the bodies it owns and into a band buffer for the few beyond, and the bands
// are added in thread order. A run is thus deterministic for a given thread count;
// different thread counts differ by the rounding of the sums. (Its chunks are its own,
// not parallel::static_chunk: a chunk must own whole bodies to write their sums.)
//
// Two pebbles that passed through each other since the last pass (a contact too soft
// to stop them): a touching pair whose centre-to-centre vector d now points against the
// one of the last pass, d - (u_j - u_i) with u the centres' displacements since it
// (d . d_last < 0). For discs that is every crossing: each body moves less than its
// radius in a step (integrator.hpp), so |u_j - u_i| < r_i + r_j, and a pair apart at
// the last pass cannot have crossed, one touching then is still touching if it crossed.
// A clump's pebbles may be smaller than the clump's radius: the clump path also tests
// the pairs that touched at the last pass and are apart now (a pebble pair that jumps
// clean across, touching at neither pass, is not seen). The pass goes on (it cannot
// throw) and returns the first such pair in list order (the same for any thread
// count); the domain stops with its message.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/parallel.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/dem/contact_list.hpp"
#include "dfcouple/dem/contact_timing.hpp"
#include "dfcouple/dem/energy_accounts.hpp"
#include "dfcouple/dem/force_sink.hpp"
#include "dfcouple/dem/lane_block.hpp"
#include "dfcouple/dem/law_traits.hpp"
#include "dfcouple/dem/particles.hpp"
#include "dfcouple/dem/timestep.hpp"

namespace dfcouple::dem {

/// What one force pass is run with.
template <class Law>
struct PassSetup {
    const typename Law::params* law;       ///< pebble-pebble contacts
    const typename Law::params* wall_laws;  ///< pebble-wall contacts: the wall laws, indexed by WallArrays::law
    Vec2 gravity;
    BodyStiffness* stiff;  ///< the bodies' stiffness sums to refresh, or nullptr
    bool timing;           ///< the contact-timing correction (contact_timing.hpp)
    bool books;            ///< the energy books
};

/// Fewer pairs or bodies than this run serially: a parallel region costs more (the
/// threshold of core/parallel.hpp).
inline constexpr std::size_t parallel_min = parallel::min_items;

template <class Law>
class ForcePass {
public:
    using law_params = typename Law::params;
    using law_state = typename Law::state;
    using Pair = PairContact<Law>;
    /// pairs()' answer when no two pebbles passed through each other.
    static constexpr std::size_t no_pair = static_cast<std::size_t>(-1);

    /// The bodies' sums reset (gravity, no torque, no stiffness), then every candidate
    /// pebble pair that is not bonded. Returns the first pair (index in C.pairs) whose
    /// pebbles passed through each other since the last pass, or no_pair.
    std::size_t pairs(Particles& P, ContactList<Law>& C, const PassSetup<Law>& s, EnergyAccounts& E) {
        if (const int nt = parallel::threads(C.pairs.size(), parallel_min); nt > 1) return threaded(nt, P, C, s, E);
        reset_sums(P, s, 0, P.bodies.size());
        return range<false>(P, C, s, 0, C.pairs.size(),
                            ForceSink{P.bodies.force.data(), P.bodies.torque.data(), s.stiff}, E);
    }

    /// Stops the run at pair q of C, whose pebbles pairs() found through each other (the
    /// move of the step before the pass: `step`, `time` as the wall pass's tunnelling).
    [[noreturn]] static void throw_crossed(const Particles& P, const ContactList<Law>& C, std::size_t q,
                                           std::size_t step, real time) {
        const Pair& c = C.pairs[q];
        const index_t bi = P.pbody(c.i), bj = P.pbody(c.j);
        throw instability_error(fmt::format(
            "dfcouple: dem::Domain pebble {} of body {} and pebble {} of body {} passed through each other at step {} "
            "(t = {:.6g} s, dt = {:.6g} s, speeds {:.6g} and {:.6g} m/s, radii {:.6g} and {:.6g} m, centres now "
            "{:.6g} m apart): the contact is too soft for the impact or the step too large",
            c.i, bi, c.j, bj, step, time, P.last_dt, P.bodies.v[bi].norm(), P.bodies.v[bj].norm(), P.pr(c.i),
            P.pr(c.j), (P.px(c.j) - P.px(c.i)).norm()));
    }

    [[nodiscard]] std::size_t memory_bytes() const noexcept {
        std::size_t n = 0;
        const auto add = [&n](const auto& v) { n += v.capacity() * sizeof(v[0]); };
        add(thread_force_); add(thread_torque_); add(thread_stiff_); add(thread_energy_); add(thread_crossed_);
        return n;
    }

private:
    /// Bodies [b0, b1)'s sums before a pass: gravity, no torque, no stiffness. Over
    /// local pointers, the stiffness apart: one loop of stores the vectorizer takes.
    static void reset_sums(Particles& P, const PassSetup<Law>& s, std::size_t b0, std::size_t b1) noexcept {
        real* __restrict F = reinterpret_cast<real*>(P.bodies.force.data());
        real* __restrict T = P.bodies.torque.data();
        const real* __restrict M = P.bodies.mass.data();
        const real gx = s.gravity.x(), gy = s.gravity.y();
        for (std::size_t b = b0; b < b1; ++b) {
            F[2 * b] = M[b] * gx;
            F[2 * b + 1] = M[b] * gy;
            T[b] = 0;
        }
        if (s.stiff) std::fill(s.stiff + b0, s.stiff + b1, BodyStiffness{});
    }

    /// The pair list in one chunk per thread (parallel::team), cut where the first body
    /// changes: chunk u owns the bodies from its first pair's first body to the next
    /// chunk's, and sums into them directly; the few bodies it reaches beyond (at most
    /// pair_span() on) go to its band buffer, added in thread order after all chunks are
    /// done, as are the threads' energy books.
    std::size_t threaded(int nt, Particles& P, ContactList<Law>& C, const PassSetup<Law>& s, EnergyAccounts& E) {
        const std::size_t nb = P.bodies.size(), nc = C.pairs.size();
        const bool stiff = s.stiff != nullptr;
        const std::size_t span = std::min(C.pair_span(P) + 1, nb);
        const auto extra = static_cast<std::size_t>(nt - 1);
        if (thread_force_.size() != extra * span) {
            thread_force_.resize(extra * span);
            thread_torque_.resize(extra * span);
        }
        if (stiff && thread_stiff_.size() != extra * span) thread_stiff_.resize(extra * span);
        thread_energy_.assign(static_cast<std::size_t>(nt), EnergyAccounts{});
        thread_crossed_.assign(static_cast<std::size_t>(nt), no_pair);
        const Pair* pp = C.pairs.data();
        // chunk u's first pair and first body among m chunks
        const auto start = [&](std::size_t u, std::size_t m) -> std::size_t {
            std::size_t c = nc * u / m;
            while (c > 0 && c < nc && P.pbody(pp[c].i) == P.pbody(pp[c - 1].i)) ++c;
            return c;
        };
        const auto first_body = [&](std::size_t u, std::size_t m) -> std::size_t {
            if (u == 0) return 0;
            const std::size_t c = start(u, m);
            return c < nc ? P.pbody(pp[c].i) : nb;
        };
        const auto band_length = [&](std::size_t u, std::size_t m) { return std::min(span, nb - first_body(u + 1, m)); };
        const auto size = static_cast<std::size_t>(parallel::team(nt, [&](const parallel::Team& tm) {
            const std::size_t t = tm.thread, m = tm.size;
            ForceSink K{P.bodies.force.data(), P.bodies.torque.data(), s.stiff};
            if (t + 1 < m) {
                K.band = first_body(t + 1, m);
                K.BF = thread_force_.data() + t * span;
                K.BT = thread_torque_.data() + t * span;
                const std::size_t len = band_length(t, m);
                std::fill(K.BF, K.BF + len, Vec2::Zero());
                std::fill(K.BT, K.BT + len, real(0));
                if (stiff) {
                    K.BS = thread_stiff_.data() + t * span;
                    std::fill(K.BS, K.BS + len, BodyStiffness{});
                }
            }
            const parallel::Range own = tm.chunk(nb);
            reset_sums(P, s, own.begin, own.end);
            tm.barrier();
            thread_crossed_[t] = range<true>(P, C, s, start(t, m), start(t + 1, m), K, thread_energy_[t]);
        }));
        for (std::size_t u = 0; u + 1 < size; ++u) {
            const std::size_t b0 = first_body(u + 1, size), len = band_length(u, size);
            for (std::size_t k = 0; k < len; ++k) {
                P.bodies.force[b0 + k] += thread_force_[u * span + k];
                P.bodies.torque[b0 + k] += thread_torque_[u * span + k];
                if (stiff) s.stiff[b0 + k].merge(thread_stiff_[u * span + k]);
            }
        }
        std::size_t crossed = no_pair;
        for (std::size_t t = 0; t < size; ++t) {
            const EnergyAccounts& e = thread_energy_[t];
            E.friction += e.friction;
            E.dashpot += e.dashpot;
            crossed = std::min(crossed, thread_crossed_[t]);  // chunks in list order: the first pair
        }
        return crossed;
    }

    /// Contacts [c0, c1) into the sink (Banded: it has a band); the first pair of them
    /// whose pebbles passed through each other, or no_pair.
    template <bool Banded>
    static std::size_t range(Particles& P, ContactList<Law>& C, const PassSetup<Law>& s, std::size_t c0,
                             std::size_t c1, const ForceSink& K, EnergyAccounts& E) noexcept {
        if (P.discs) {
            const bool extras = s.timing || s.books;
            if constexpr (frame_law<Law>)
                if (!extras) return K.S ? lanes<Banded, true>(P, C, s, c0, c1, K) : lanes<Banded, false>(P, C, s, c0, c1, K);
            if (K.S)
                return extras ? discs<true, true, Banded>(P, C, s, c0, c1, K, E)
                              : discs<true, false, Banded>(P, C, s, c0, c1, K, E);
            return extras ? discs<false, true, Banded>(P, C, s, c0, c1, K, E)
                          : discs<false, false, Banded>(P, C, s, c0, c1, K, E);
        }
        return pebbles(P, C, s, c0, c1, K, E);
    }

    /// Release correction of a pebble pair found apart at centre distance dist.
    static void release(const Particles& P, const law_params& law, Pair& c, const Vec2& d, real dist,
                        const ForceSink& K) noexcept {
        const Vec2 n = d / dist;
        const real gap = dist - P.pr(c.i) - P.pr(c.j);
        Vec2 ai, aj;
        const ContactKinematics k = P.pair_kinematics(c.i, c.j, n, -gap, ai, aj);
        const real f = release_fraction(gap, k.velocity.dot(n), P.last_dt);
        if (f == 0) return;
        const Vec2 j = f * jump_force<Law>(law, c.s, k);
        K.contact(P.pbody(c.i), ai, P.pbody(c.j), aj, j);
    }

    /// An open pair that touched at the last pass: the timing correction of its release,
    /// then an all-zero record.
    static void open(const Particles& P, const PassSetup<Law>& s, Pair& c, std::uint8_t& flags, const Vec2& d, real d2,
                     const ForceSink& K) noexcept {
        if (d2 > 0 && s.timing) release(P, *s.law, c, d, std::sqrt(d2), K);
        clear_contact<Law>(c, flags);
    }

    using Block = LaneBlock<Law>;  ///< the staging of lanes()' blocks (lane_block.hpp)
    using Sifted = typename Block::Sifted;
    static constexpr std::size_t lane_block = Block::lane_block;

    /// Contacts [c0, c1) when every body is one disc at its centre with the body's index
    /// (Particles::discs): positions and radii are the bodies', the arms lie along the
    /// normal. Blocks of candidates are first sifted for touching pairs without a branch
    /// on the (unpredictable) outcome; the touching ones are then evaluated, their data
    /// still in cache. Stiff: the stiffness sums too; Extras: the contact-timing
    /// correction and the energy books, when either is on; Banded: the second body of a
    /// pair may lie in the sink's band (a thread's chunk; the first never does).
    template <bool Stiff, bool Extras, bool Banded>
    [[gnu::noinline]] static std::size_t discs(Particles& P, ContactList<Law>& C, const PassSetup<Law>& s, std::size_t c0, std::size_t c1,
                      const ForceSink& sink, EnergyAccounts& E) noexcept {
        // a copy of the sink that never escapes (open() gets `sink`): the flag stores
        // (bytes, which may alias anything) cannot then make the compiler reload its pointers
        const ForceSink out = sink;
        [[maybe_unused]] BodyStiffness* S = out.S;
        // the arrays as local pointers: the force stores cannot then make the compiler
        // reload the vectors' data pointers
        const Vec2* X = P.bodies.x.data();
        const real* R = P.bodies.radius.data();
        const Vec2* V = P.bodies.v.data();
        const real* W = P.bodies.omega.data();
        const Kick* K = P.kick.data();
        const real* M = P.bodies.mass.data();
        const Displacements D = P.displacements();
        Pair* PC = C.pairs.data();
        std::uint8_t* FL = C.flags.data();
        const law_params law = *s.law;
        const real dt = P.last_dt;
        const bool timing = s.timing, books = s.books;
        std::size_t crossed = no_pair;
        constexpr std::size_t block = 128;
        std::uint8_t hit[block];
        for (std::size_t q0 = c0; q0 < c1; q0 += block) {
            const std::size_t q1 = std::min(c1, q0 + block);
            std::size_t nh = 0;
            for (std::size_t q = q0; q < q1; ++q) {
                const Pair& c = PC[q];
                const Vec2 d = X[c.j] - X[c.i];
                const real reach = R[c.i] + R[c.j];
                const real d2 = d.squaredNorm();
                const std::uint8_t flags = FL[q];
                const unsigned touch = unsigned(d2 < reach * reach) & unsigned(!(flags & bonded_bit));
                hit[nh] = static_cast<std::uint8_t>(q - q0);
                nh += touch;
                // touching at the last pass, not now: one comparison, no branch on `touch`
                if (unsigned(flags & touching_bit) > touch) [[unlikely]]
                    open(P, s, PC[q], FL[q], d, d2, sink);
            }
            for (std::size_t h = 0; h < nh; ++h) {
                const std::size_t q = q0 + hit[h];
                Pair& c = PC[q];
                const index_t bi = c.i, bj = c.j;
                const Vec2 d = X[bj] - X[bi];
                const real ri = R[bi], rj = R[bj];
                const real reach = ri + rj;
                const real dist = std::sqrt(d.squaredNorm());
                // two coincident centres: the normal is +x from the pair's first disc
                // (deterministic, docs/dem.md); a contact is never missed
                const Vec2 n = dist > 0 ? Vec2(d / dist) : Vec2(Vec2::UnitX());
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
                // passed through each other: d against the last pass's d - D.scale du
                if (d.dot(d - D.scale * du) < 0) [[unlikely]]
                    crossed = std::min(crossed, q);
                const real wi = W[bi], wj = W[bj];
                const real dthi = D.velocities ? wi : D.dth[bi], dthj = D.velocities ? wj : D.dth[bj];
                const Vec2 dv = dV + (K[bj].v() - K[bi].v());
                k.velocity = dv - ((wj + K[bj].w) * sj + (wi + K[bi].w) * si) * t;
                k.displacement = D.scale * (du - (dthj * sj + dthi * si) * t);
                const real mi = M[bi], mj = M[bj];
                k.mass = mi * mj / (mi + mj);
                k.radius = ri * rj / reach;
                k.dt = dt;
                const real shear_old = shear_of<Law>(c.s);
                ContactForce cf;
                if constexpr (frame_law<Law>) {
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
                    if (books) book_contact<Law>(E, law, shear_old, k, cf);
                    if (timing && !(FL[q] & touching_bit)) {
                        const real frac = onset_fraction(overlap, k, dt);
                        if (frac != 0) f += frac * jump_force<Law>(law, law_state{}, k);
                    }
                } else {
                    (void)shear_old;
                }
                // arms si n and -sj n: both moments from one cross(n, f) (ForceSink::contact_on_normal)
                const real cn = n.x() * f.y() - n.y() * f.x();
                out.contact_on_normal<Banded>(bi, si, bj, sj, cn, f);
                if constexpr (Stiff) {
                    const real kn = Law::normal_stiffness(law, k), ks = shear_stiffness_of<Law>(law, k);
                    S[bi].add(kn, ks, n, si * n, 2);
                    (Banded ? out.s(bj) : S[bj]).add(kn, ks, n, -sj * n, 2);
                }
                FL[q] = touching_bit;
                set_shear_force<Law>(c, cf.shear);
            }
        }
        return crossed;
    }

    /// What add_stiffness() reads of a lanes() block: its bodies, frames (overlap, normal,
    /// arms, m_eff, r_eff) and the gathered velocities, spins and displacements.
    struct BlockFrames {
        const index_t* ij;  ///< the bodies of lane h at 2h, 2h + 1
        const real *ov, *nx, *ny, *si, *sj, *me, *re;
        const real *dvx, *dvy, *wi, *wj, *ux, *uy, *ti, *tj;
        real scale, dt;
    };

    /// The stiffness sums of contact h of a lanes() block, with the kinematics of discs()
    /// from the block's arrays (a law whose stiffnesses are constants reads none of them).
    template <bool Banded>
    static void add_stiffness(const law_params& law, BodyStiffness* S, const ForceSink& out, std::size_t h,
                              const BlockFrames& b) noexcept {
        const Vec2 n(b.nx[h], b.ny[h]), t(-b.ny[h], b.nx[h]);
        ContactKinematics k;
        k.overlap = b.ov[h];
        k.normal = n;
        k.velocity = Vec2(b.dvx[h], b.dvy[h]) - (b.wj[h] * b.sj[h] + b.wi[h] * b.si[h]) * t;
        k.displacement = b.scale * (Vec2(b.ux[h], b.uy[h]) - (b.tj[h] * b.sj[h] + b.ti[h] * b.si[h]) * t);
        k.mass = b.me[h];
        k.radius = b.re[h];
        k.dt = b.dt;
        const real kn = Law::normal_stiffness(law, k), ks = shear_stiffness_of<Law>(law, k);
        const index_t bi = b.ij[2 * h], bj = b.ij[2 * h + 1];
        S[bi].add(kn, ks, n, b.si[h] * n, 2);
        (Banded ? out.s(bj) : S[bj]).add(kn, ks, n, -b.sj[h] * n, 2);
    }

    /// The disc pass of discs() for a law with force_in_frame, without the extras (the
    /// common pass; Stiff: with the stiffness sums, every 16th pass): blocks of candidates
    /// sifted as there, the touching ones' data gathered into arrays of one field each
    /// (structure of arrays; both steps eight at a time with AVX-512 for a lane law, the
    /// gather one step after the pass: lane_block.hpp), their contact frames computed over
    /// those arrays by the compiler's vectorizer (the square roots eight or four at a
    /// time), then the law and the sums contact by contact. The same operations as discs()
    /// per contact; the vectorized dot products may contract to fused multiply-adds where
    /// discs()' do not (rounding only).
    /// A release is never corrected for its timing here (no extras).
    template <bool Banded, bool Stiff>
    [[gnu::noinline]] static std::size_t lanes(Particles& P, ContactList<Law>& C, const PassSetup<Law>& s,
                                               std::size_t c0, std::size_t c1, const ForceSink& sink) noexcept {
        const ForceSink out = sink;  // by value, as in discs()
        [[maybe_unused]] BodyStiffness* S = out.S;
        const Vec2* X = P.bodies.x.data();
        const real* R = P.bodies.radius.data();
        const Vec2* V = P.bodies.v.data();
        const real* W = P.bodies.omega.data();
        const Kick* K = P.kick.data();
        const real* M = P.bodies.mass.data();
        const Displacements D = P.displacements();
        Pair* PC = C.pairs.data();
        std::uint8_t* FL = C.flags.data();
        const law_params law = *s.law;
        const real dt = P.last_dt, scale = D.scale;
        std::size_t crossed = no_pair;
        constexpr std::size_t block = lane_block;
        // the touching pairs of a block, one array per field: inputs (the sift's: d,
        // |d|^2, r, bodies; the relative velocity at the pass and the spins with their
        // kicks, the displacements, masses). The vectorized loops run over whole groups
        // of eight lanes (no scalar remainder); the lanes past the block's touching ones
        // hold data of earlier candidates, or the zeros the arrays start with, and their
        // results are never read.
        Sifted sf{};
        std::uint8_t* hit = sf.hit;
        real *dx = sf.dx, *dy = sf.dy, *ri = sf.ri, *rj = sf.rj, *dist = sf.d2;
        const index_t* ij = sf.ij;
        alignas(64) real dvx[block]{}, dvy[block]{}, wi[block]{}, wj[block]{};
        alignas(64) real ux[block]{}, uy[block]{}, ti[block]{}, tj[block]{}, mi[block]{}, mj[block]{};
        // and the frame (n, overlap, arms, V . n, V . t, du . n, du . t, m_eff, r_eff, crossed)
        alignas(64) real nx[block], ny[block], ov[block], si[block], sj[block], vn[block], vs[block];
        alignas(64) real un[block], us[block], me[block], re[block];
        // a lane law's shear forces (old, then new) and forces
        [[maybe_unused]] real* shear = sf.shear;
        [[maybe_unused]] alignas(64) real fxs[block], fys[block];
        alignas(64) std::int64_t through[block];
        [[maybe_unused]] const BlockFrames frames{ij, ov, nx, ny, si, sj, me, re, dvx, dvy, wi, wj, ux, uy, ti, tj, scale, dt};
        for (std::size_t q0 = c0; q0 < c1; q0 += block) {
            const std::size_t q1 = std::min(c1, q0 + block);
            const std::size_t nh = Block::sift(PC, FL, X, R, q0, q1, sf);
            // gather the rest
            const auto gather = [&](auto velocities) {
                for (std::size_t h = 0; h < nh; ++h) {
                    const index_t bi = ij[2 * h], bj = ij[2 * h + 1];
                    const Vec2 dV = V[bj] - V[bi];
                    const Vec2 dv = dV + (K[bj].v() - K[bi].v());
                    dvx[h] = dv.x();
                    dvy[h] = dv.y();
                    const real wbi = W[bi], wbj = W[bj];
                    wi[h] = wbi + K[bi].w;
                    wj[h] = wbj + K[bj].w;
                    if constexpr (velocities) {
                        ux[h] = dV.x();
                        uy[h] = dV.y();
                        ti[h] = wbi;
                        tj[h] = wbj;
                    } else {
                        const Vec2 du = D.du[bj] - D.du[bi];
                        ux[h] = du.x();
                        uy[h] = du.y();
                        ti[h] = D.dth[bi];
                        tj[h] = D.dth[bj];
                    }
                    mi[h] = M[bi];
                    mj[h] = M[bj];
                }
            };
            const std::size_t nv = (nh + 7) & ~std::size_t(7);  // whole groups of eight
            // eight lanes at a time where it applies (not the spins with their kicks, which
            // only the stiffness sums read: wi, wj stay as they are, their lanes unread)
            bool gathered = false;
#if defined(__AVX512F__)
            if constexpr (Block::vector_sift && !Stiff)
                if (D.velocities) {
                    Block::gather8(V, K, W, M, ij, nv, dvx, dvy, ux, uy, ti, tj, mi, mj);
                    gathered = true;
                }
#endif
            if (!gathered) {
                if (D.velocities)
                    gather(std::true_type{});
                else
                    gather(std::false_type{});
            }
            Block::sqrt_lanes(dist, nv);
            // the frames, vectorized
            for (std::size_t h = 0; h < nv; ++h) {
                // two coincident centres: the normal is +x from the pair's first disc
                const real r = dist[h];
                const bool apart = r > 0;
                const real n0 = apart ? dx[h] / r : real(1), n1 = apart ? dy[h] / r : real(0);
                const real reach = ri[h] + rj[h];
                const real o = reach - r;
                const real a = ri[h] - 0.5 * o, b = rj[h] - 0.5 * o;
                // t = perp(n) = (-n1, n0)
                nx[h] = n0;
                ny[h] = n1;
                ov[h] = o;
                si[h] = a;
                sj[h] = b;
                vn[h] = dvx[h] * n0 + dvy[h] * n1;
                vs[h] = (dvy[h] * n0 - dvx[h] * n1) - (wj[h] * b + wi[h] * a);
                un[h] = scale * (ux[h] * n0 + uy[h] * n1);
                us[h] = scale * ((uy[h] * n0 - ux[h] * n1) - (tj[h] * b + ti[h] * a));
                me[h] = mi[h] * mj[h] / (mi[h] + mj[h]);
                re[h] = ri[h] * rj[h] / reach;
                // passed through each other: d against the last pass's d - scale du
                through[h] = dx[h] * (dx[h] - scale * ux[h]) + dy[h] * (dy[h] - scale * uy[h]) < 0;
            }
            // the law over the block's arrays, when it has that form (lane_law)
            if constexpr (lane_law<Law>) {
                Law::force_lanes(law, nv, ov, vn, us, me, nx, ny, shear, fxs, fys);
            }
            // the law (else) and the sums, in list order
            for (std::size_t h = 0; h < nh; ++h) {
                const std::size_t q = q0 + hit[h];
                Pair& c = PC[q];
                if (through[h]) [[unlikely]]
                    crossed = std::min(crossed, q);
                if constexpr (lane_law<Law>) {
                    const Vec2 f(fxs[h], fys[h]);
                    const real cn = nx[h] * f.y() - ny[h] * f.x();
                    out.contact_on_normal<Banded>(ij[2 * h], si[h], ij[2 * h + 1], sj[h], cn, f);
                    c.s.shear = shear[h];
                    FL[q] = touching_bit;
                    if constexpr (Stiff) add_stiffness<Banded>(law, S, out, h, frames);
                    continue;
                }
                ContactFrame fr;
                fr.overlap = ov[h];
                fr.normal = Vec2(nx[h], ny[h]);
                fr.normal_velocity = vn[h];
                fr.shear_velocity = vs[h];
                fr.normal_displacement = un[h];
                fr.shear_displacement = us[h];
                fr.mass = me[h];
                fr.radius = re[h];
                fr.dt = dt;
                const ContactForce cf = Law::force_in_frame(law, c.s, fr);
                const Vec2 f = cf.force;
                const real cn = nx[h] * f.y() - ny[h] * f.x();
                out.contact_on_normal<Banded>(ij[2 * h], si[h], ij[2 * h + 1], sj[h], cn, f);
                if constexpr (Stiff) add_stiffness<Banded>(law, S, out, h, frames);
                FL[q] = touching_bit;
                set_shear_force<Law>(c, cf.shear);
            }
        }
        return crossed;
    }

    /// Contacts [c0, c1) between pebbles of any bodies (clumps); stiffness sums when
    /// out.S is not null. Returns the first pair that passed through each other, or no_pair.
    static std::size_t pebbles(Particles& P, ContactList<Law>& C, const PassSetup<Law>& s, std::size_t c0, std::size_t c1,
                        const ForceSink& sink, EnergyAccounts& E) noexcept {
        const ForceSink out = sink;  // by value, as in discs()
        // a clump exists (else the disc pass runs), so the pebble arrays do too
        const Vec2* X = P.pebbles.x.data();
        const real* R = P.pebbles.radius.data();
        Pair* PC = C.pairs.data();
        std::uint8_t* FL = C.flags.data();
        const law_params law = *s.law;
        const bool timing = s.timing, books = s.books;
        std::size_t crossed = no_pair;
        for (std::size_t q = c0; q < c1; ++q) {
            Pair& c = PC[q];
            const std::uint8_t flags = FL[q];
            if (flags & bonded_bit) continue;
            const Vec2 d = X[c.j] - X[c.i];
            const real reach = R[c.i] + R[c.j];
            const real d2 = d.squaredNorm();
            const index_t bi = P.pebbles.body[c.i], bj = P.pebbles.body[c.j];
            // passed through each other: d against the last pass's, from the centres'
            // displacements with their bodies' turns; also for a pair that touched at the
            // last pass and is apart now (a clump's pebbles may be smaller than its reach)
            const auto through = [&] {
                const Vec2 du = P.point_displacement(bj, X[c.j] - P.bodies.x[bj]) -
                                P.point_displacement(bi, X[c.i] - P.bodies.x[bi]);
                return d.dot(d - du) < 0;
            };
            if (d2 >= reach * reach) {
                if (flags & touching_bit) {
                    if (crossed == no_pair && through()) [[unlikely]]
                        crossed = q;
                    open(P, s, c, FL[q], d, d2, sink);
                }
                continue;
            }
            if (crossed == no_pair && through()) [[unlikely]]
                crossed = q;
            const real dist = std::sqrt(d2);
            const Vec2 n = dist > 0 ? Vec2(d / dist) : Vec2(Vec2::UnitX());  // coincident: +x, as for discs
            const real overlap = reach - dist;
            Vec2 ai, aj;
            const ContactKinematics k = P.pair_kinematics(c.i, c.j, n, overlap, ai, aj);
            const real shear_old = shear_of<Law>(c.s);
            const ContactForce cf = Law::force(law, c.s, k);
            if (books) book_contact<Law>(E, law, shear_old, k, cf);
            Vec2 f = cf.force;
            if (!(flags & touching_bit) && timing) {
                const real frac = onset_fraction(overlap, k, P.last_dt);
                if (frac != 0) f += frac * jump_force<Law>(law, law_state{}, k);
            }
            out.contact(bi, ai, bj, aj, f);
            if (out.S) {
                const real kn = Law::normal_stiffness(law, k), ks = shear_stiffness_of<Law>(law, k);
                out.s(bi).add(kn, ks, n, ai, 2);
                out.s(bj).add(kn, ks, n, aj, 2);
            }
            FL[q] = touching_bit;
            set_shear_force<Law>(c, cf.shear);
        }
        return crossed;
    }

    std::vector<Vec2> thread_force_;    ///< the band buffers of threads 0 .. n-2 (scratch)
    std::vector<real> thread_torque_;
    std::vector<BodyStiffness> thread_stiff_;  ///< their stiffness sums, on a stiffness-refreshing pass
    std::vector<EnergyAccounts> thread_energy_;
    std::vector<std::size_t> thread_crossed_;  ///< each chunk's first crossed pair (scratch)
};

}  // namespace dfcouple::dem

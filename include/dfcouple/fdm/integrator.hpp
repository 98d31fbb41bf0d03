#pragma once
// The explicit step of fdm::Domain: the zone force pass (force_pass.hpp) over every
// zone, then per node the gather of its corner forces (ascending zone order) plus
// external loads, gravity and coupling force, damping (the Damping policy), the
// velocity update v += dt F / m (inertial mass: lumped, or scaled), fixed and
// prescribed components, and u += dt v (x += dt v in large strain); with the largest
// unbalanced force and the applied-force sums the unbalanced-force ratio is made of.
// Both loops run in one region of core/parallel.hpp's parallel::team_reduce (when
// compiled with OpenMP and the domain is large enough); the results are bit-identical
// for every thread count (the partials are minima, maxima and per-block sums).
//
// Owns: nothing but the loops. It reads the state through the StepArrays it is handed
// and writes the step's results (the nodal velocities, displacements, large-strain
// coordinates, triangle stresses and states, corner forces) into their output arrays
// (StepBuffers), and the per-block partial sums; the clock, the counters and the error
// messages stay with the domain.
//
// The outputs are the inputs (an update in place) or, with the domain's atomic steps,
// StepBuffers, which the domain swaps in (O(1)) only when no zone inverted and no node
// ran away: a step that throws then leaves the domain as it was. Checking first would
// need the step itself, a rollback a copy at every step; the second set of arrays costs
// no copy but the memory and, on a mesh larger than the caches, the traffic of writing
// elsewhere (about 8 % a step at 40 000 zones), so it is the caller's choice.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include <utility>
#include <vector>

#include "dfcouple/core/parallel.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/fdm/force_pass.hpp"
#include "dfcouple/fdm/node_field.hpp"

namespace dfcouple::fdm {

/// Nodes per partial sum of the applied-force magnitudes (the mean of the ratio).
inline constexpr std::size_t node_sum_block = 1024;

/// The raw arrays one step reads and writes (the loops see plain pointers).
template <class State>
struct StepArrays {
    const std::array<std::uint32_t, 4>* zones;  // the zones' nodes
    const real *X, *Y;                          // geometry coordinates (moved in large strain)
    const real *VX, *VY, *UX, *UY;              // velocities, displacements
    real *XO, *YO, *VXO, *VYO, *UXO, *UYO;      // their values after the step (XO, YO: large strain)
    const real *VPX, *VPY;                      // prescribed velocities
    const real *EX, *EY, *CX, *CY;              // external loads, coupling forces
    const real *M, *IM;                         // physical mass (gravity), 1 / inertial mass
    const unsigned char* FIX;                   // bit 0: x fixed, bit 1: y fixed
    const std::uint32_t *CB, *CO;               // corner lists (CornerLists::begin, corner)
    const SymTensor* S;                         // 4 per zone
    const State* ST;                            // 4 per zone
    SymTensor* SO;                              // after the step
    State* STO;
    real* CF;                                   // 8 per zone: written
    real* PART;                                 // per block of node_sum_block nodes
    std::size_t nn, nz, nblocks;
    real gx, gy;    // gravity
    real vlim2;     // the runaway limit, squared
};

/// The arrays a step writes, swapped with the domain's when the step succeeds.
template <class State>
struct StepBuffers {
    NodeField v, u;
    std::vector<real> gx, gy;  // large strain only
    std::vector<SymTensor> stress;
    std::vector<State> state;
    std::vector<real> cf;
    void size(std::size_t nn, std::size_t nz, bool large) {
        v.x.resize(nn); v.y.resize(nn); u.x.resize(nn); u.y.resize(nn);
        if (large) {
            gx.resize(nn);
            gy.resize(nn);
        }
        stress.resize(4 * nz);
        state.resize(4 * nz);
        cf.resize(8 * nz);
        // a law without state (fdm::Elastic) has a one-byte state no step writes: zeroed
        // here (4 bytes a zone), the state file does not hold what the heap held
        if constexpr (std::is_empty_v<State>) std::memset(static_cast<void*>(state.data()), 0, state.size() * sizeof(State));
    }
    /// The step's results become the domain's (and the old arrays the next step's).
    void swap_in(NodeField& v_, NodeField& u_, std::vector<real>& gx_, std::vector<real>& gy_,
                 std::vector<SymTensor>& stress_, std::vector<State>& state_, std::vector<real>& cf_, bool large) noexcept {
        std::swap(v, v_);
        std::swap(u, u_);
        if (large) {
            gx.swap(gx_);
            gy.swap(gy_);
        }
        stress.swap(stress_);
        state.swap(state_);
        cf.swap(cf_);
    }
};

/// What a step found: the squared largest unbalanced force, the sum of the applied
/// force magnitudes, the first inverted zone (nz: none), the first runaway node (nn:
/// none).
struct StepOutcome {
    real max_unb2 = 0, sum_applied = 0;
    std::size_t bad_zone = 0, bad_node = 0;
};

/// The material constants of every zone: one set for all (held by value, so that they
/// stay in registers), or one per material picked by the zone's material index.
template <class Material>
struct OneMaterial {
    Material m;
    [[nodiscard]] const Material& operator()(std::size_t) const noexcept { return m; }
};
template <class Material>
struct MaterialPerZone {
    const Material* m;           // per material
    const std::uint32_t* index;  // per zone
    [[nodiscard]] const Material& operator()(std::size_t z) const noexcept { return m[index[z]]; }
};

/// One explicit step of dt over the arrays a, with the material constants of zone z
/// materials(z) and the damping policy damp, on `threads` threads (parallel::team_reduce:
/// the zones, then the node blocks, in static chunks; a barrier between the two loops).
template <class Kernel, bool Large, class MaterialOfZone, class Damping, class State>
StepOutcome explicit_step(const MaterialOfZone& materials, const Damping& damping, const StepArrays<State>& a,
                          real step_dt, int threads) {
    StepOutcome out;
    out.bad_zone = a.nz;
    out.bad_node = a.nn;
    const StepOutcome none = out;  // a thread's partial before its chunks
    const auto loops = [&](const parallel::Team& team, StepOutcome& o) {
        // local copies (the thread's own): the constants stay in registers
        const real dt = step_dt;
        const MaterialOfZone mat = materials;
        const Damping damp = damping;
        const std::size_t nn = a.nn, nz = a.nz, nblocks = a.nblocks;
        const std::array<std::uint32_t, 4>* const zones = a.zones;
        const real* const X = a.X;
        const real* const Y = a.Y;
        const real* const VX = a.VX;
        const real* const VY = a.VY;
        const real* const UX = a.UX;
        const real* const UY = a.UY;
        real* const XO = a.XO;
        real* const YO = a.YO;
        real* const VXO = a.VXO;
        real* const VYO = a.VYO;
        real* const UXO = a.UXO;
        real* const UYO = a.UYO;
        const real* const VPX = a.VPX;
        const real* const VPY = a.VPY;
        const real* const EX = a.EX;
        const real* const EY = a.EY;
        const real* const CX = a.CX;
        const real* const CY = a.CY;
        const real* const M = a.M;
        const real* const IM = a.IM;
        const unsigned char* const FIX = a.FIX;
        const std::uint32_t* const CB = a.CB;
        const std::uint32_t* const CO = a.CO;
        const SymTensor* const S = a.S;
        const State* const ST = a.ST;
        SymTensor* const SO = a.SO;
        State* const STO = a.STO;
        real* const CF = a.CF;
        real* const PART = a.PART;
        const real gx = a.gx, gy = a.gy, vlim2 = a.vlim2;
        std::size_t bad_zone = o.bad_zone, bad_node = o.bad_node;
        real max_unb2 = o.max_unb2;
        const parallel::Range zr = team.chunk(nz);
        for (std::size_t z = zr.begin; z < zr.end; ++z) {
            SymTensor* const s = SO + 4 * z;
            State* const st = STO + 4 * z;
            if (s != S + 4 * z) {  // atomic steps: the kernel updates its copy, the old ones stay
                for (std::size_t t = 0; t < 4; ++t) s[t] = S[4 * z + t];
                // the states as bytes, padding included (an assignment copies the members
                // only): the state file after an atomic step is then the in-place one's
                if constexpr (std::is_empty_v<State>)
                    (void)st;  // nothing to copy (size() zeroed the bytes)
                else if constexpr (std::is_trivially_copyable_v<State>)
                    std::memcpy(static_cast<void*>(st), ST + 4 * z, 4 * sizeof(State));
                else
                    for (std::size_t t = 0; t < 4; ++t) st[t] = ST[4 * z + t];
            }
            if (!Kernel::template zone<Large>(mat(z), zones[z], X, Y, VX, VY, s, st, CF + 8 * z, dt))
                bad_zone = std::min(bad_zone, z);
        }
        team.barrier();  // every zone's corner forces before a node gathers them
        const parallel::Range br = team.chunk(nblocks);
        for (std::size_t b = br.begin; b < br.end; ++b) {
            real sum = 0;
            const std::size_t end = std::min(nn, (b + 1) * node_sum_block);
            for (std::size_t i = b * node_sum_block; i < end; ++i) {
                real Fx = 0, Fy = 0, Ax = 0, Ay = 0;
                CornerLists::gather(CB, CO, CF, i, Fx, Fy, Ax, Ay);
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
                VXO[i] = vx;
                VYO[i] = vy;
                UXO[i] = UX[i] + dt * vx;
                UYO[i] = UY[i] + dt * vy;
                if constexpr (Large) {
                    XO[i] = X[i] + dt * vx;
                    YO[i] = Y[i] + dt * vy;
                }
            }
            PART[b] = sum;
        }
        o.max_unb2 = max_unb2;
        o.bad_zone = bad_zone;
        o.bad_node = bad_node;
    };
    parallel::team_reduce(threads, out, none, loops, [](StepOutcome& t, const StepOutcome& o) {
        t.max_unb2 = std::max(t.max_unb2, o.max_unb2);
        t.bad_zone = std::min(t.bad_zone, o.bad_zone);
        t.bad_node = std::min(t.bad_node, o.bad_node);
    });
    // the applied-force sums per block, then in block order: the same for every thread count
    for (std::size_t b = 0; b < a.nblocks; ++b) out.sum_applied += a.PART[b];
    return out;
}

}  // namespace dfcouple::fdm

#pragma once
// dem::DomainOptions: the settings a dem::Domain is built with. Owns nothing else;
// every part of the domain (force pass, integrator, contact list) reads them.
#include <array>
#include <cstring>

#include "dfcouple/core/types.hpp"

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

/// The bytes of o as a state file stores them, with the padding zeroed: a raw copy
/// would write whatever the padding holds (after `thickness`, Vec2 is 16-byte aligned,
/// and after the flags), so two saves of one state could differ. Every member is listed.
[[nodiscard]] inline std::array<unsigned char, sizeof(DomainOptions)> state_bytes(const DomainOptions& o) {
    std::array<unsigned char, sizeof(DomainOptions)> b{};
    const auto put = [&](const auto& m) {
        const auto at = reinterpret_cast<const unsigned char*>(&m) - reinterpret_cast<const unsigned char*>(&o);
        std::memcpy(b.data() + at, &m, sizeof m);
    };
    put(o.thickness); put(o.gravity); put(o.skin); put(o.safety);
    put(o.check_stable_step); put(o.energy_accounts); put(o.correct_contact_timing);
    return b;
}

}  // namespace dfcouple::dem

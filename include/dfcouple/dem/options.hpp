#pragma once
// dem::DomainOptions: the settings a dem::Domain is built with. Owns nothing else;
// every part of the domain (force pass, integrator, contact list) reads them.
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

}  // namespace dfcouple::dem

#pragma once
// The two stiffness conventions of the linear contact law.
//
//  - Per contact: LinearContact::params carries the contact's kn and ks directly
//    (LAMMPS's hooke, the DEM peers' convention).
//  - Per entity, combined in series (PFC2D 4.0's linear model): every ball and wall
//    has its own k_n, k_s and a contact between entities A and B gets
//        k = k_A k_B / (k_A + k_B)
//    (two springs in series). The seed's Table 1 values are of this kind: balls
//    k_n = 0.42e7, k_s = 0.21e7 N/m, walls 1e7 N/m, which gives ball-ball contacts
//    0.21e7 / 0.105e7 N/m and ball-wall contacts 0.296e7 / 0.174e7 N/m.
// With one stiffness per entity kind, the series rule is a choice of parameters:
// pfc_series_params() turns entity stiffnesses into the pebble-pebble and the
// pebble-wall LinearContact::params (Domain::set_wall_contact_params takes the second).
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/contact/linear_contact.hpp"

namespace dfcouple::dem {

/// k_A k_B / (k_A + k_B); 0 when both are 0.
[[nodiscard]] inline real series_stiffness(real ka, real kb) noexcept {
    return ka + kb > 0 ? ka * kb / (ka + kb) : real(0);
}

/// An entity's own stiffnesses (PFC2D 4.0's ball or wall kn, ks) (N/m).
struct EntityStiffness {
    real kn = 0, ks = 0;
};

struct SeriesContactParams {
    LinearContact::params particle;  ///< pebble-pebble contacts
    LinearContact::params wall;      ///< pebble-wall contacts
};

/// The per-contact parameters of the series convention for uniform entity stiffnesses.
[[nodiscard]] inline SeriesContactParams pfc_series_params(EntityStiffness particle, EntityStiffness wall, real mu,
                                                           real damping = 0) {
    require_positive("EntityStiffness particle kn", particle.kn);
    require_non_negative("EntityStiffness particle ks", particle.ks);
    require_positive("EntityStiffness wall kn", wall.kn);
    require_non_negative("EntityStiffness wall ks", wall.ks);
    SeriesContactParams out;
    out.particle = {series_stiffness(particle.kn, particle.kn), series_stiffness(particle.ks, particle.ks), mu, damping};
    out.wall = {series_stiffness(particle.kn, wall.kn), series_stiffness(particle.ks, wall.ks), mu, damping};
    LinearContact::validate(out.particle);
    LinearContact::validate(out.wall);
    return out;
}

}  // namespace dfcouple::dem

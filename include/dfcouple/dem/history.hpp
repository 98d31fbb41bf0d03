#pragma once
// The standard history probes of a DEM domain, added to an io::History:
//   [prefix]step, [prefix]time   (only with a non-empty prefix: with an empty one the
//                                 writer's own step and time columns are this domain's)
//   [prefix]kinetic_energy        translational + rotational (J, or J/m in 2D)
//   [prefix]unbalanced_force_ratio
//   [prefix]contact_count         pebble-pebble contacts of the last pass
//   [prefix]coordination_number   (2 N_pp + N_pw) / N_bodies
//   [prefix]max_overlap           over all contacts of the last pass (m)
//
//   io::History h("out/dem.csv", dem, {.every = 100});
//   dem::add_history_probes(h, dem);
//
// The domain is held by reference: it must outlive the writer's last row.
#include <cstddef>
#include <string>

#include "dfcouple/core/types.hpp"
#include "dfcouple/io/history.hpp"

namespace dfcouple::dem {

template <class Domain>
    requires requires(const Domain& d) { d.contact_statistics().max_overlap; d.coordination_number(); }
io::History& add_history_probes(io::History& h, const Domain& d, const std::string& prefix = "") {
    io::add_clock_probes(h, d, prefix);
    h.add(prefix + "kinetic_energy", [&d] { return d.kinetic_energy(); });
    h.add(prefix + "unbalanced_force_ratio", [&d] { return d.unbalanced_force_ratio(); });
    h.add(prefix + "contact_count", [&d] { return static_cast<real>(d.contact_count()); });
    h.add(prefix + "coordination_number", [&d] { return d.coordination_number(); });
    h.add(prefix + "max_overlap", [&d] { return d.contact_statistics().max_overlap; });
    return h;
}

}  // namespace dfcouple::dem

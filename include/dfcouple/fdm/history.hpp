#pragma once
// The standard history probes of an FDM domain, added to an io::History:
//   [prefix]step, [prefix]time   (only with a non-empty prefix: with an empty one the
//                                 writer's own step and time columns are this domain's)
//   [prefix]unbalanced_force_ratio
//   [prefix]kinetic_energy        half-step velocities, physical masses (J, or J/rad)
//   [prefix]max_displacement      the largest |u| over the nodes (m)
//
//   io::History h("out/fdm.csv", soil, {.every = 100});
//   fdm::add_history_probes(h, soil);
//
// The domain is held by reference: it must outlive the writer's last row.
#include <algorithm>
#include <cstddef>
#include <string>

#include "dfcouple/core/types.hpp"
#include "dfcouple/io/history.hpp"

namespace dfcouple::fdm {

/// The largest nodal displacement magnitude |u| (m); 0 for a domain without nodes.
template <class Domain>
[[nodiscard]] real max_displacement(const Domain& d) {
    real m = 0;
    for (std::size_t i = 0; i < d.node_count(); ++i) m = std::max(m, static_cast<real>(d.node_displacement(i).norm()));
    return m;
}

template <class Domain>
    requires requires(const Domain& d) { d.unbalanced_force_ratio(); d.node_displacement(std::size_t{0}); }
io::History& add_history_probes(io::History& h, const Domain& d, const std::string& prefix = "") {
    io::add_clock_probes(h, d, prefix);
    h.add(prefix + "unbalanced_force_ratio", [&d] { return d.unbalanced_force_ratio(); });
    h.add(prefix + "kinetic_energy", [&d] { return d.kinetic_energy(); });
    h.add(prefix + "max_displacement", [&d] { return max_displacement(d); });
    return h;
}

}  // namespace dfcouple::fdm

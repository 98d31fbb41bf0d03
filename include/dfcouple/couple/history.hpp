#pragma once
// The standard history probes of a Coupler, added to any history writer with
// add(name, callable returning real) (io::History; couple/ includes no io header):
//   [prefix]step, [prefix]time   (only with a non-empty prefix: with an empty one the
//                                 writer's own step and time columns are the coupler's)
//   [prefix]substeps              discrete substeps per continuum step
//   [prefix]substep_impulse_x/_y  the last exchange's discrete-side impulse (N s)
//   [prefix]continuum_impulse_x/_y the last exchange's continuum-side impulse (N s)
//
//   io::History h("out/coupled.csv", coupler, {.every = 10});
//   add_history_probes(h, coupler);        // dfcouple::, beside Coupler
//   dem::add_history_probes(h, dem, "dem_");   // the discrete domain's own step and time
//   fdm::add_history_probes(h, soil, "fdm_");
//
// The coupler is held by reference: it must outlive the writer's last row.
#include <functional>
#include <string>

#include "dfcouple/core/types.hpp"

namespace dfcouple {

template <class Sink, class Coupler>
    requires requires(Sink& h, const Coupler& c, std::function<real()> f) {
        h.add(std::string(), f);
        c.last_exchange().substep_impulse;
        c.last_exchange().continuum_impulse;
    }
Sink& add_history_probes(Sink& h, const Coupler& c, const std::string& prefix = "") {
    if (!prefix.empty()) {
        h.add(prefix + "step", [&c] { return static_cast<real>(c.step_count()); });
        h.add(prefix + "time", [&c] { return static_cast<real>(c.time()); });
    }
    h.add(prefix + "substeps", [&c] { return static_cast<real>(c.substeps()); });
    h.add(prefix + "substep_impulse_x", [&c] { return static_cast<real>(c.last_exchange().substep_impulse.x()); });
    h.add(prefix + "substep_impulse_y", [&c] { return static_cast<real>(c.last_exchange().substep_impulse.y()); });
    h.add(prefix + "continuum_impulse_x", [&c] { return static_cast<real>(c.last_exchange().continuum_impulse.x()); });
    h.add(prefix + "continuum_impulse_y", [&c] { return static_cast<real>(c.last_exchange().continuum_impulse.y()); });
    return h;
}

}  // namespace dfcouple
